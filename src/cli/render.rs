//! `facefit render (--model DIR | --scan F [--texture IMG]) --view front|three-quarter|side --out F.png
//! [--size WxH]`: an offscreen wgpu render of a control model or a scan (DESIGN §5).
//!
//! The front view is orthographic: for the generic model it is the paper's landmark image (§3.1,
//! Fig. 4a). The three-quarter and side views are perspective, as a person would photograph a face.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context as _;

use crate::render::{
    render_to_image, Camera, GpuContext, MeshStyle, Projection, Scene, SceneMesh, Surface,
    ViewPreset,
};

/// Arguments of `facefit render`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["model", "scan"])))]
#[command(after_help = "\
Examples:
  facefit render --model adapted --view three-quarter --out face.png
  facefit render --scan head.obj --view front --size 640x480 --out landmark-image.png
  facefit render --scan head.stl --view side --out profile.png")]
pub struct RenderArgs {
    /// A control model folder (skin, eyes, teeth, rig.json, albedo): the skin is textured with its
    /// albedo, the eyes drawn in their colours, the teeth in enamel.
    #[arg(long, value_name = "DIR")]
    pub model: Option<PathBuf>,
    /// A scan mesh (OBJ, PLY, STL, glTF/GLB), textured when it names a texture or `--texture` is given.
    #[arg(long, value_name = "F")]
    pub scan: Option<PathBuf>,
    /// The scan's texture image, replacing any the mesh file names.
    #[arg(long, value_name = "IMG", requires = "scan")]
    pub texture: Option<PathBuf>,
    /// Which view: front (orthographic), three-quarter or side (perspective).
    #[arg(long, value_enum)]
    pub view: View,
    /// The PNG to write.
    #[arg(long, value_name = "F.png")]
    pub out: PathBuf,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1024x1024", value_parser = parse_size)]
    pub size: (u32, u32),
}

/// The views of `--view`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// From the front, orthographic (the landmark image).
    Front,
    /// Turned 35° toward the subject's left, slightly from above, perspective.
    ThreeQuarter,
    /// The subject's left profile, perspective.
    Side,
}

impl View {
    /// The camera looking from this view's direction at `bounds`.
    pub fn camera(self, bounds: (glam::Vec3, glam::Vec3)) -> Camera {
        match self {
            View::Front => Camera::preset(ViewPreset::Front, bounds, Projection::Orthographic),
            View::ThreeQuarter => Camera::three_quarter(bounds),
            View::Side => Camera::side(bounds),
        }
    }
}

/// Parses `WxH` (e.g. `1024x768`); each side 1 to 16384.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not a size: expected WxH, e.g. 1024x768");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(format!("`{text}`: each side must be 1 to 16384 pixels"));
    }
    Ok((w, h))
}

/// The scene of a scan file: textured when a texture is found and the mesh has UVs, else shaded.
fn scan_scene(args: &RenderArgs, scan: &std::path::Path) -> anyhow::Result<Scene> {
    let loaded = crate::io::mesh::load_mesh(scan)?;
    for warning in &loaded.warnings {
        log::warn!("{}: {warning}", scan.display());
    }
    let texture = match (&args.texture, &loaded.texture) {
        (Some(path), _) => Some(crate::io::image::load_image(path)?),
        (None, Some(source)) => match crate::io::image::load_texture(source) {
            Ok(image) => Some(image),
            Err(e) => {
                log::warn!("{e}; rendering shaded");
                None
            }
        },
        (None, None) => None,
    };
    if texture.is_some() && loaded.mesh.uvs.is_none() {
        log::warn!(
            "{} has no texture coordinates; rendering shaded",
            scan.display()
        );
    }
    let mut mesh = SceneMesh::new("scan", Arc::new(loaded.mesh), MeshStyle::default());
    if let Some(texture) = texture {
        mesh = mesh.with_texture(Arc::new(texture));
        mesh.style.surface = Surface::Textured;
    }
    Ok(Scene {
        meshes: vec![mesh],
        ..Default::default()
    })
}

/// Runs `facefit render`.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    use crate::io::guard::{check_output_file, Input};
    let inputs: Vec<Input<'_>> = [
        ("the model", &args.model),
        ("the scan", &args.scan),
        ("the texture", &args.texture),
    ]
    .into_iter()
    .filter_map(|(label, path)| path.as_deref().map(|p| Input::new(label, p)))
    .collect();
    check_output_file(&args.out, &inputs).map_err(anyhow::Error::msg)?;
    let scene = match (&args.model, &args.scan) {
        (Some(dir), _) => {
            let model = crate::model::folder::load_model(dir)?;
            // A model folder always names its albedo; a missing or unreadable one is worth a warning,
            // not a failure: the clay-shaded model still shows its form.
            let albedo = match model.texture.as_deref().map(crate::io::image::load_image) {
                Some(Ok(image)) => Some(Arc::new(image)),
                Some(Err(e)) => {
                    log::warn!("{e}; rendering the skin shaded");
                    None
                }
                None => None,
            };
            crate::render::model_scene::model_scene(&model, albedo)
        }
        (None, Some(scan)) => scan_scene(args, scan)?,
        (None, None) => anyhow::bail!("give --model DIR or --scan F"),
    };
    let bounds = scene
        .bounds()
        .context("the scene is empty: nothing to frame")?;
    let mut camera = args.view.camera(bounds);
    camera.frame_points(&scene.framing_points());
    let ctx = GpuContext::headless()?;
    log::info!("rendering on {}", ctx.adapter_description());
    let image = render_to_image(&ctx, &scene, &camera, args.size)?;
    crate::io::image::save_png(&args.out, &image)?;
    log::info!(
        "wrote {} ({}x{})",
        args.out.display(),
        args.size.0,
        args.size.1
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("1024x768"), Ok((1024, 768)));
        assert_eq!(parse_size("33X7"), Ok((33, 7)));
        assert!(parse_size("1024").unwrap_err().contains("expected WxH"));
        assert!(parse_size("0x10").unwrap_err().contains("1 to 16384"));
        assert!(parse_size("ax10").is_err());
    }
}
