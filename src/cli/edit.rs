//! `facefit edit [--scan F] [--texture IMG] [--units U] [--landmarks L] [--generic DIR] [--project P]
//! [--smoke-test OUT.png]`: the editor's arguments. The binary opens the editor with them (the headless
//! CLI never imports the editor); without `--scan` it opens the bundled sample.

use std::path::PathBuf;

use clap::Args;

/// Arguments of `facefit edit`.
#[derive(Debug, Args)]
pub struct EditArgs {
    /// The scan mesh (OBJ, PLY, STL, glTF/GLB); none opens the bundled sample.
    /// A scan without a texture is landmarked on its own render.
    #[arg(long)]
    pub scan: Option<PathBuf>,
    /// The scan's reflectance image; by default the texture the mesh file names.
    #[arg(long, requires = "scan")]
    pub texture: Option<PathBuf>,
    /// The scan's unit; by default the one the scan file names, else unknown (estimated from the
    /// IOD, and said so in the editor and the report).
    #[arg(long, value_parser = ["mm", "cm", "m", "in"])]
    pub units: Option<String>,
    /// The scan's six landmarks to place at start (`facefit-landmarks/1`: `points3d`, or `pixels` on
    /// the image the scan pane shows: the reflectance image, else the scan's front render).
    #[arg(long, value_name = "L")]
    pub landmarks: Option<PathBuf>,
    /// The generic model folder ("bundled": the one built into facefit).
    #[arg(long, env = "FACEFIT_GENERIC", default_value = "bundled", value_parser = super::adapt::parse_generic)]
    pub generic: PathBuf,
    /// A `.facefit` project to open (it names its own scan and generic; the sample shows meanwhile).
    #[arg(long, conflicts_with_all = ["scan", "landmarks", "units"])]
    pub project: Option<PathBuf>,
    /// Place the landmarks, run the pipeline to the muscles stage, save a screenshot of the whole
    /// window to this PNG and exit (non-zero, with the reason, when any step fails).
    #[arg(long, value_name = "OUT.png")]
    pub smoke_test: Option<PathBuf>,
}
