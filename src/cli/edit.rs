//! `facefit edit [--scan F] [--texture IMG] [--generic DIR] [--project P]`: the editor's arguments. The binary opens
//! the editor with them (the headless CLI never imports the editor); without `--scan` it opens the
//! bundled sample.

use std::path::PathBuf;

use clap::Args;

/// Arguments of `facefit edit`.
#[derive(Debug, Args)]
pub struct EditArgs {
    /// The scan mesh (OBJ, PLY, glTF/GLB); none opens the bundled sample.
    #[arg(long)]
    pub scan: Option<PathBuf>,
    /// The scan's reflectance image; by default the texture the mesh file names.
    #[arg(long, requires = "scan")]
    pub texture: Option<PathBuf>,
    /// The generic model folder.
    #[arg(long, default_value_os_t = super::adapt::default_generic())]
    pub generic: PathBuf,
    /// A `.facefit` project to open (it names its own scan and generic; the sample shows meanwhile).
    #[arg(long, conflicts_with = "scan")]
    pub project: Option<PathBuf>,
}
