//! The eframe/egui editor.
