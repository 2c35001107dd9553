//! Writes the adapted model as facefit made it before the texture bake: the skin carries Eq. 20's
//! per-vertex scan texture coordinates and the scan's own texture is its albedo. The docs' before/after
//! texture renders (`scripts/texture_renders.sh`) draw it beside the baked model.
//!
//!   cargo run --release --example eq20_model -- SCAN LANDMARKS paper|refined OUT_DIR

use std::path::PathBuf;

use anyhow::Context as _;
use facefit::adapt::{self, AdaptOptions, Method};
use facefit::io::landmarks::LandmarksFile;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scan, landmarks, method, out] = args.as_slice() else {
        anyhow::bail!("usage: eq20_model SCAN LANDMARKS paper|refined OUT_DIR");
    };
    let method = match method.as_str() {
        "paper" => Method::Paper,
        "refined" => Method::Refined,
        other => anyhow::bail!("unknown method {other:?}: paper or refined"),
    };
    let loaded = facefit::io::mesh::load_mesh(&PathBuf::from(scan))?;
    let texture = loaded
        .texture
        .as_ref()
        .with_context(|| format!("{scan}: the scan names no texture"))?;
    let texture = facefit::io::image::load_texture(texture)?;
    let landmarks = PathBuf::from(landmarks);
    let file = LandmarksFile::load(&landmarks)?;
    let target = facefit::cli::adapt::target_landmarks(&file, &landmarks)?;
    let generic = facefit::model::folder::load_model(&facefit::cli::adapt::default_generic())?;
    let adapted = adapt::run(
        &generic,
        &loaded.mesh,
        &target,
        None,
        &AdaptOptions {
            method,
            ..Default::default()
        },
        &adapt::Control::none(),
    )?;
    let mut model = adapted.model.clone();
    model.skin.uvs = Some(
        adapted
            .stages
            .scan_uvs
            .clone()
            .context("the scan has no texture coordinates")?,
    );
    let albedo = image::DynamicImage::ImageRgba8(texture).to_rgb8();
    facefit::model::folder::save_model(&PathBuf::from(out), &model, &albedo)?;
    Ok(())
}
