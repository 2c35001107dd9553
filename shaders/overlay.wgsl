// Line and point overlays as screen-space quads (wgpu lines are one pixel wide): each instance is one
// segment or one marker, expanded to two triangles in the vertex shader at a width given in pixels.

struct Frame {
    clip_from_world: mat4x4<f32>,
    eye: vec4<f32>,
    key_light: vec4<f32>,
    fill_light: vec4<f32>,
    up_ambient: vec4<f32>,
    // (width, height) in pixels, overlay lift toward the eye (world units), unused.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

fn lift(p: vec3<f32>) -> vec3<f32> {
    // Move toward the eye along the view ray: same image position, drawn over the surface it lies on.
    return p + normalize(frame.eye.xyz - p * frame.eye.w) * frame.viewport.z;
}

// Corner i of a quad as (along in {0, 1}, side in {-1, 1}), two triangles.
fn quad_corner(i: u32) -> vec2<f32> {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    return corners[i];
}

struct LineIn {
    @location(0) start: vec3<f32>,
    @location(1) width_px: f32,
    @location(2) end: vec3<f32>,
    @location(3) color: vec4<f32>,
};

struct ColorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    // Marker-local position in pixels (points only).
    @location(1) local_px: vec2<f32>,
    @location(2) radius_px: f32,
};

@vertex
fn vs_line(@builtin(vertex_index) vi: u32, line: LineIn) -> ColorOut {
    var c0 = frame.clip_from_world * vec4<f32>(lift(line.start), 1.0);
    var c1 = frame.clip_from_world * vec4<f32>(lift(line.end), 1.0);
    // Clip the segment against a plane just in front of the eye so the divide below is safe.
    let eps = 1e-5;
    if (c0.w < eps && c1.w >= eps) {
        c0 = mix(c0, c1, (eps - c0.w) / (c1.w - c0.w));
    } else if (c1.w < eps && c0.w >= eps) {
        c1 = mix(c1, c0, (eps - c1.w) / (c0.w - c1.w));
    }
    let half_viewport = frame.viewport.xy * 0.5;
    let s0 = c0.xy / c0.w * half_viewport;
    let s1 = c1.xy / c1.w * half_viewport;
    var dir = vec2<f32>(1.0, 0.0);
    if (length(s1 - s0) > 1e-6) {
        dir = normalize(s1 - s0);
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    let corner = quad_corner(vi);
    var clip = mix(c0, c1, corner.x);
    let half_width = 0.5 * line.width_px;
    // Square caps: extend each end by half the width so joined segments leave no gaps.
    let offset_px = normal * corner.y * half_width + dir * (corner.x * 2.0 - 1.0) * half_width;
    clip = vec4<f32>(clip.xy + offset_px / half_viewport * clip.w, clip.zw);
    var out: ColorOut;
    out.clip = clip;
    out.color = line.color;
    out.local_px = vec2<f32>(0.0);
    out.radius_px = 0.0;
    return out;
}

@fragment
fn fs_line(in: ColorOut) -> @location(0) vec4<f32> {
    return in.color;
}

struct PointIn {
    @location(0) position: vec3<f32>,
    @location(1) size_px: f32,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_point(@builtin(vertex_index) vi: u32, point: PointIn) -> ColorOut {
    let centre = frame.clip_from_world * vec4<f32>(lift(point.position), 1.0);
    let corner = quad_corner(vi);
    // Map (along, side) in [0,1]x[-1,1] to a square [-1,1]^2, one pixel larger for the outline.
    let unit = vec2<f32>(corner.x * 2.0 - 1.0, corner.y);
    let radius = 0.5 * point.size_px;
    let offset_px = unit * (radius + 1.0);
    let half_viewport = frame.viewport.xy * 0.5;
    var out: ColorOut;
    out.clip = vec4<f32>(centre.xy + offset_px / half_viewport * centre.w, centre.zw);
    out.color = point.color;
    out.local_px = offset_px;
    out.radius_px = radius;
    return out;
}

@fragment
fn fs_point(in: ColorOut) -> @location(0) vec4<f32> {
    let r = length(in.local_px);
    if (r > in.radius_px) {
        discard;
    }
    // A dark rim so a marker reads on light and dark surfaces alike.
    let rim = min(1.5, in.radius_px * 0.3);
    if (r > in.radius_px - rim) {
        return vec4<f32>(in.color.rgb * 0.15, in.color.a);
    }
    return in.color;
}
