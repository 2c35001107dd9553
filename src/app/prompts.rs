//! The file prompts: what a file is opened or saved as, and the path fields of the open and save
//! prompts (typed, or chosen in the system's file dialog).

use std::path::PathBuf;

use crate::sim::bake::ShapeSet;

/// What a file is opened as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenKind {
    /// A `.facefit` project (DESIGN section 4): replaces the whole session and its edits.
    Project,
    /// A scan mesh (OBJ, PLY, STL, glTF/GLB) with the texture it names: replaces the scan side.
    Scan,
    /// The scan's reflectance image (PNG, JPEG, BMP, TIFF or TGA): the right landmark pane.
    Reflectance,
    /// A generic model folder (DESIGN section 4): replaces the generic side.
    Generic,
    /// A `facefit-animation/1` script: the Animate panel's timeline.
    AnimationScript,
    /// The scan's six landmarks: `facefit-landmarks/1` JSON, MeshLab `.pp` or `.csv`.
    Landmarks,
}

impl OpenKind {
    /// The kinds in menu order.
    pub const ALL: [OpenKind; 6] = [
        OpenKind::Project,
        OpenKind::Scan,
        OpenKind::Reflectance,
        OpenKind::Generic,
        OpenKind::AnimationScript,
        OpenKind::Landmarks,
    ];

    /// The menu item's text.
    pub fn label(self) -> &'static str {
        match self {
            OpenKind::Project => "Open project...",
            OpenKind::Scan => "Open scan...",
            OpenKind::Reflectance => "Open reflectance image...",
            OpenKind::Generic => "Open generic model folder...",
            OpenKind::AnimationScript => "Open animation script...",
            OpenKind::Landmarks => "Import landmarks (.json, .pp, .csv)...",
        }
    }

    /// The system dialog for this kind: a file with these extensions, or a folder.
    pub fn browse(self) -> Option<PathBuf> {
        let dialog = rfd::FileDialog::new();
        match self {
            OpenKind::Project => dialog
                .add_filter("facefit project", &["facefit"])
                .pick_file(),
            OpenKind::Scan => dialog
                .add_filter("scan mesh", &crate::io::mesh::MESH_EXTENSIONS)
                .pick_file(),
            OpenKind::Reflectance => dialog
                .add_filter("image", &crate::io::image::IMAGE_EXTENSIONS)
                .pick_file(),
            OpenKind::Generic => dialog.pick_folder(),
            OpenKind::AnimationScript => dialog
                .add_filter("facefit animation script", &["json"])
                .pick_file(),
            OpenKind::Landmarks => dialog
                .add_filter("landmarks", &["json", "pp", "csv"])
                .pick_file(),
        }
    }
}

/// The open-file prompt's state.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPrompt {
    /// What is being opened.
    pub kind: OpenKind,
    /// The typed path.
    pub text: String,
    /// For a scan: its reflectance image, when it is not the texture the mesh file names.
    pub texture: String,
}

/// What a path typed into the save prompt is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaveKind {
    /// File > Save As: the `.facefit` project.
    Project,
    /// File > Export > Adapted model folder: OBJ + MTL + texture + rig.json + report.json.
    ExportFolder,
    /// File > Export > glTF binary: one `.glb` with morph targets (expressions, muscles or ARKit's).
    ExportGlb,
    /// File > Save screenshot: the 3D view as PNG.
    Screenshot,
    /// The Animate panel's timeline: the script as `facefit-animation/1` JSON.
    AnimationScript,
    /// File > Export landmarks: the scan's six as 3D points (`.json`, `.pp` or `.csv`).
    Landmarks,
}

impl SaveKind {
    /// The prompt's title.
    pub fn title(self) -> &'static str {
        match self {
            SaveKind::Project => "Save project as",
            SaveKind::ExportFolder => "Export adapted model folder",
            SaveKind::ExportGlb => "Export glTF binary (.glb)",
            SaveKind::Screenshot => "Save screenshot (PNG)",
            SaveKind::AnimationScript => "Save animation script (JSON)",
            SaveKind::Landmarks => "Export landmarks (.json, .pp or .csv)",
        }
    }

    /// The system dialog for this kind.
    pub fn browse(self) -> Option<PathBuf> {
        let dialog = rfd::FileDialog::new();
        match self {
            SaveKind::Project => dialog
                .add_filter("facefit project", &["facefit"])
                .save_file(),
            SaveKind::ExportFolder => dialog.pick_folder(),
            SaveKind::ExportGlb => dialog.add_filter("glTF binary", &["glb"]).save_file(),
            SaveKind::Screenshot => dialog.add_filter("PNG image", &["png"]).save_file(),
            SaveKind::AnimationScript => dialog
                .add_filter("facefit animation script", &["json"])
                .save_file(),
            SaveKind::Landmarks => dialog
                .add_filter("landmarks", &["json", "pp", "csv"])
                .save_file(),
        }
    }
}

/// The save prompt's state: a typed path (and, for a screenshot, its scale).
#[derive(Clone, Debug, PartialEq)]
pub struct SavePrompt {
    /// What is saved.
    pub kind: SaveKind,
    /// The typed path.
    pub text: String,
    /// Screenshots: twice the view's size.
    pub double: bool,
    /// glTF: which morph targets to bake.
    pub shapes: ShapeSet,
}

impl SavePrompt {
    /// A prompt for `kind` with `text` typed in.
    pub fn new(kind: SaveKind, text: String) -> Self {
        Self {
            kind,
            text,
            double: false,
            shapes: ShapeSet::Expressions,
        }
    }

    /// A prompt for `kind` with `path` (where the file was last saved, if anywhere) typed in.
    pub fn at(kind: SaveKind, path: Option<&std::path::Path>) -> Self {
        Self::new(
            kind,
            path.map(|p| p.display().to_string()).unwrap_or_default(),
        )
    }
}
