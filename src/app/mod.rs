//! The eframe/egui editor: the Pipeline panel, the Landmarks view with guided picking on the generic's
//! rendered landmark image and the scan's reflectance image (or its render), the 3D view, the paper's
//! Cylindrical view, the Animate and Tune panels, undo, projects with autosave and recovery, export,
//! notices and the status bar.
//!
//! The editor is a `document::Document` (what is saved, undone and fitted), `jobs::Jobs` (work in
//! flight) and a `view_state::ViewState`. Panels are free functions over a read-only document that push
//! `command::Command`s; `Editor::apply` carries them out. `Editor::ui` draws a whole frame into a `Ui`;
//! `run` opens it in a window; the `egui_kittest` tests drive the same `Editor`.

pub mod adapt_backend;
pub mod anim_runtime;
pub mod animate;
pub mod apply;
pub mod arkit_panel;
pub mod command;
pub mod cylinder_chart;
pub mod cylindrical_view;
pub mod document;
pub mod drop_plan;
pub mod dropped;
pub mod editor;
pub mod export;
pub mod export_job;
pub mod gizmo;
pub mod gizmo_math;
pub mod heatmap;
pub mod image_pane;
pub mod jobs;
pub mod landmarks_view;
pub mod legend;
pub mod loader;
pub mod locate;
pub mod menu;
pub mod muscle_overlay;
pub mod notices;
pub mod open_job;
pub mod opening;
pub mod pipeline_panel;
pub mod posing;
pub mod project;
pub mod project_state;
pub mod prompts;
pub mod recent;
pub mod runner;
pub mod scan_pane;
pub mod scan_panel;
pub mod scan_render;
pub mod scan_view;
pub mod session;
pub mod shortcuts;
pub mod skin_bake;
pub mod skin_bake_job;
pub mod state;
pub mod status_bar;
pub mod timeline;
pub mod tune_panel;
pub mod undo;
pub mod view_scene;
pub mod view_state;
pub mod viewport;
pub mod viewport_state;
pub mod window;

pub use editor::Editor;
pub use loader::{build_session, SessionSource};
pub use locate::{Locator, PaneSource};
pub use session::{Pipeline, PipelineOutput, SampleTruth, Session, SessionMeshes};
pub use view_state::Tab;
pub use window::{run, EditorOptions};
