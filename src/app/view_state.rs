//! How the editor is looking at the document: tabs, panes, cameras, toggles, prompts and notices.
//! None of it is saved in a project or undone.

use std::time::Instant;

use egui::TextureHandle;

use super::cylindrical_view::CylindricalView;
use super::gizmo_math::AxisDrag;
use super::image_pane::{PaneMapping, PaneView};
use super::prompts::{OpenKind, PathPrompt, SavePrompt};
use super::state::{ArkitPanel, Notice, Playback, ScanPaneMode, ShownStage, SidePanel, TunePanel};
use super::viewport_state::{AdaptedStyle, ScanStyle, Viewport3d};

/// The central area's tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tab {
    /// The 3D viewport.
    View3d,
    /// The two landmark image panes.
    Landmarks,
    /// The local stage in the (u, v) plane of Eq. 17.
    Cylindrical,
}

/// The editor's view of the document.
pub struct ViewState {
    /// The two landmark panes' zoom and pan.
    pub views: [PaneView; 2],
    /// Where each pane drew its image in the last frame.
    pub mappings: [Option<PaneMapping>; 2],
    /// The panes' images on the GPU.
    pub textures: [Option<TextureHandle>; 2],
    /// The central tab shown.
    pub tab: Tab,
    /// Which stage's skin the 3D view shows.
    pub shown: ShownStage,
    /// The notices raised so far (newest last).
    pub notices: Vec<Notice>,
    /// Smoothed frame time, milliseconds.
    pub frame_ms: f32,
    /// When the last frame started.
    pub last_frame: Option<Instant>,
    /// Help > Shortcuts is open.
    pub show_shortcuts: bool,
    /// The open-file prompt.
    pub prompt: Option<PathPrompt>,
    /// The save prompt (Save As, Export, Save screenshot).
    pub save_prompt: Option<SavePrompt>,
    /// The 3D view's state.
    pub view3d: Viewport3d,
    /// Wall-clock figures (frame, stage and pipeline times) shown as dashes, for pixel-exact snapshots.
    pub stable_display: bool,
    /// What the left panel shows.
    pub side_panel: SidePanel,
    /// The Animate panel's ARKit section.
    pub arkit: ArkitPanel,
    /// The Tune panel's part choice and mirror lock.
    pub tune_panel: TunePanel,
    /// A drag of the Tune gizmo in progress.
    pub tune_drag: Option<AxisDrag>,
    /// The timeline's playhead.
    pub playback: Playback,
    /// The scan pane's choice between the reflectance image and the render (where both exist).
    pub scan_pane_choice: ScanPaneMode,
    /// The Cylindrical tab's chart, zoom and hover.
    pub cylindrical: CylindricalView,
}

impl Default for ViewState {
    fn default() -> Self {
        Self {
            views: [PaneView::default(); 2],
            mappings: [None, None],
            textures: [None, None],
            tab: Tab::Landmarks,
            shown: ShownStage::Generic,
            notices: Vec::new(),
            frame_ms: 0.0,
            last_frame: None,
            show_shortcuts: false,
            prompt: None,
            save_prompt: None,
            view3d: Viewport3d::default(),
            stable_display: false,
            side_panel: SidePanel::Pipeline,
            arkit: ArkitPanel::default(),
            tune_panel: TunePanel::default(),
            tune_drag: None,
            playback: Playback::default(),
            scan_pane_choice: ScanPaneMode::Image,
            cylindrical: CylindricalView::default(),
        }
    }
}

impl ViewState {
    /// A wall-clock figure in milliseconds as the panels print it (`"  12.3 ms"`), or dashes in the
    /// stable display.
    pub fn ms_text(&self, ms: f64, width: usize) -> String {
        if self.stable_display {
            format!("{:>width$} ms", "-")
        } else {
            format!("{ms:width$.1} ms")
        }
    }

    /// Switches the scan pane between the reflectance image and the render (where both exist).
    pub fn set_scan_pane_choice(&mut self, mode: ScanPaneMode) {
        if mode != self.scan_pane_choice {
            self.scan_pane_choice = mode;
            // Another image: upload it, and fit it to the pane afresh.
            self.textures[1] = None;
            self.views[1] = Default::default();
        }
    }

    /// Opens the open-file prompt for `kind`, empty.
    pub fn open_prompt(&mut self, kind: OpenKind) {
        self.prompt = Some(PathPrompt {
            kind,
            text: String::new(),
            texture: String::new(),
        });
    }

    /// The fit's unmatched vertices: the heat map (grey where unmatched) on the fitted skin, the scan
    /// hidden.
    pub fn show_unmatched(&mut self) {
        self.tab = Tab::View3d;
        if matches!(self.shown, ShownStage::Generic | ShownStage::Global) {
            self.shown = ShownStage::Muscles;
        }
        self.view3d.adapted_style = AdaptedStyle::Heatmap;
        self.view3d.scan_style = ScanStyle::Hidden;
    }
}
