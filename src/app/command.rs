//! What a panel asks the editor to do. Panels draw from a read-only view of the document and push
//! `Command`s; `Editor::apply` carries them out, so marking results stale, rerunning a live fit and
//! keeping the tuned model current happen in one place whichever panel, shortcut or script asked.

use std::collections::BTreeMap;
use std::path::PathBuf;

use glam::Vec2;

use super::export_job::ExportKind;
use super::prompts::OpenKind;
use super::state::{AnimControls, Level, Side};
use crate::adapt::landmarks::Located;
use crate::adapt::Method;
use crate::model::tune::{Part, PartTune, Tuning};

/// One edit or action on the document.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Places landmark `index` of `side` at image pixel `pixel` (or moves it there while `dragging`).
    /// `screen` is where a miss is reported, beside the cursor.
    PlaceLandmark {
        /// The pane.
        side: Side,
        /// Which of the six.
        index: usize,
        /// Pixel on the pane's image.
        pixel: Vec2,
        /// Part of a drag that has not ended.
        dragging: bool,
        /// The cursor, window points.
        screen: Option<Vec2>,
    },
    /// Places the scan's landmark `index` at the scan surface point `located` (a click on the scan in
    /// the 3D view). `screen` is where a failure is reported.
    PlaceScanPoint {
        /// Which of the six.
        index: usize,
        /// Where on the scan.
        located: Located,
        /// The cursor, window points.
        screen: Option<Vec2>,
    },
    /// A landmark drag ended (the refined fit reruns now).
    EndDrag,
    /// Removes landmark `index` of `side`.
    RemoveLandmark {
        /// The pane.
        side: Side,
        /// Which of the six.
        index: usize,
    },
    /// Switches the adaptation method.
    SetMethod(Method),
    /// Turns the live rerun on or off.
    SetLive(bool),
    /// Runs the fit now.
    Run,
    /// Cancels the fit in flight.
    Cancel,
    /// Goes back one edit.
    Undo,
    /// Reapplies the edit undone last.
    Redo,
    /// Opens a file as `kind`.
    Open {
        /// What it is opened as.
        kind: OpenKind,
        /// The file or folder.
        path: PathBuf,
        /// A scan's reflectance image (`None`: the texture the scan names).
        texture: Option<PathBuf>,
    },
    /// Saves the project to its file, or asks for one (File > Save).
    Save,
    /// Asks where to save the project (File > Save As).
    SaveAsPrompt,
    /// Saves the project to `path`.
    SaveProject(PathBuf),
    /// The save prompt was cancelled (a close waiting on it stays open).
    CancelSave,
    /// Writes the 3D view as a PNG at `scale` times its size.
    SaveScreenshot {
        /// The PNG.
        path: PathBuf,
        /// 1 or 2.
        scale: u32,
    },
    /// Writes the scan's six landmarks (`.json`, `.pp` or `.csv` by the extension).
    ExportLandmarks(PathBuf),
    /// Writes the animation script as `facefit-animation/1` JSON.
    SaveScript(PathBuf),
    /// Exports the adapted model.
    Export {
        /// What is written.
        kind: ExportKind,
        /// Where.
        path: PathBuf,
    },
    /// States the scan's unit (`None`: unknown, estimated from the IOD).
    SetUnits(Option<String>),
    /// Sets one eye's or teeth row's edit; with the mirror lock, its twin's mirror image too.
    TunePart {
        /// The part.
        part: Part,
        /// Its edit.
        edit: PartTune,
        /// The mirror lock.
        mirror: bool,
    },
    /// Replaces all the eye and teeth edits.
    SetTuning(Tuning),
    /// Sets the Animate panel's controls (sliders, expression choices, script).
    SetControls(AnimControls),
    /// Poses the face with the built-in expression of this name.
    ApplyExpression(String),
    /// Sets the sliders from the blend of the current and target expressions.
    Reblend,
    /// Poses the face with these ARKit weights (exact names).
    ApplyArkitWeights(BTreeMap<String, f32>),
    /// Loads ARKit weights from a file (the first frame of a capture) and poses the face with them.
    LoadArkitWeights(PathBuf),
    /// Keys the sliders into the animation script at the playhead.
    KeySliders,
    /// Deletes the script's key at the playhead.
    DeleteKey,
    /// Turns the scan's render by `(yaw, pitch)` radians.
    TurnScanRender((f32, f32)),
    /// Turns the scan's render back to the front.
    ScanRenderFront,
    /// Empties the Notices area (but for the standing unit notice).
    DismissNotices,
    /// Tells the user something (beside the cursor when `at` is given).
    Notify {
        /// How much it matters.
        level: Level,
        /// The message.
        text: String,
        /// The cursor, window points.
        at: Option<Vec2>,
    },
}
