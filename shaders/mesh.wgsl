// Lit meshes (shaded / textured / vertex-coloured) and their wireframe overlay.
// Lighting is a studio rig fixed to the camera: a key light from the upper left, a weaker fill from
// the right and a sky/ground ambient, computed in linear light (the target is sRGB). Both sides of a
// surface are lit the same (the normal is turned toward the viewer), so open scans look right from behind.

struct Frame {
    clip_from_world: mat4x4<f32>,
    // xyz: the eye position (w = 1, perspective) or the unit direction toward the eye (w = 0, orthographic).
    eye: vec4<f32>,
    // xyz: unit direction toward the key light (world); w: its intensity.
    key_light: vec4<f32>,
    // xyz: unit direction toward the fill light (world); w: its intensity.
    fill_light: vec4<f32>,
    // xyz: the image's up direction (world), for the sky/ground ambient; w: ambient intensity.
    up_ambient: vec4<f32>,
    // (width, height) in pixels, then overlay lift toward the eye (world units), unused.
    viewport: vec4<f32>,
};

struct MeshUniform {
    // Linear RGB for Shaded, and the surface's alpha.
    base_color: vec4<f32>,
    // Linear RGBA of the wireframe overlay.
    wire_color: vec4<f32>,
    // 0: shaded, 1: textured, 2: vertex-coloured.
    mode: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<uniform> mesh: MeshUniform;
@group(1) @binding(1) var albedo: texture_2d<f32>;
@group(1) @binding(2) var albedo_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec3<f32>,
};

fn toward_eye(p: vec3<f32>) -> vec3<f32> {
    return normalize(frame.eye.xyz - p * frame.eye.w);
}

@vertex
fn vs_mesh(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.position, 1.0);
    out.world_position = v.position;
    out.normal = v.normal;
    out.uv = v.uv;
    out.color = v.color;
    return out;
}

@fragment
fn fs_mesh(in: VertexOut) -> @location(0) vec4<f32> {
    let v = toward_eye(in.world_position);
    let len = length(in.normal);
    var n = v;
    if (len > 1e-12) {
        n = in.normal / len;
    }
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    // OBJ texture coordinates have v up; wgpu's texture origin is the top-left texel.
    let texel = textureSample(albedo, albedo_sampler, vec2<f32>(in.uv.x, 1.0 - in.uv.y));
    var base = mesh.base_color.rgb;
    if (mesh.mode == 1u) {
        base = texel.rgb;
    } else if (mesh.mode == 2u) {
        base = in.color;
    }
    let key = max(dot(n, frame.key_light.xyz), 0.0) * frame.key_light.w;
    let fill = max(dot(n, frame.fill_light.xyz), 0.0) * frame.fill_light.w;
    let sky = 0.5 + 0.5 * dot(n, frame.up_ambient.xyz);
    let ambient = frame.up_ambient.w * mix(0.55, 1.0, sky);
    let h = normalize(frame.key_light.xyz + v);
    let specular = pow(max(dot(n, h), 0.0), 48.0) * 0.10 * frame.key_light.w;
    let rgb = base * (ambient + key + fill) + vec3<f32>(specular);
    return vec4<f32>(rgb, mesh.base_color.a);
}

struct WireOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_wire(@location(0) position: vec3<f32>) -> WireOut {
    var out: WireOut;
    // Lift the edge toward the eye along its own view ray: the image position stays, and the line
    // wins the depth test against the surface it lies on.
    let lifted = position + toward_eye(position) * frame.viewport.z;
    out.clip = frame.clip_from_world * vec4<f32>(lifted, 1.0);
    return out;
}

@fragment
fn fs_wire() -> @location(0) vec4<f32> {
    return mesh.wire_color;
}
