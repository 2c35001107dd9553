//! The Animate panel's ARKit section: one of ARKit's shapes driven by its weight, or the face posed
//! from a set of ARKit weights loaded from a file (JSON, `name,weight` CSV, or a frame of a capture
//! such as Live Link Face's CSV), through the controls `facefit export --morph-targets arkit` bakes.
//! Either sets the muscle sliders, as an expression does.

use std::collections::BTreeMap;

use super::command::Command;
use super::view_state::ViewState;
use crate::sim::arkit::ArkitShapes;

/// The ARKit section of the Animate panel.
pub fn arkit_section_ui(ui: &mut egui::Ui, view: &mut ViewState, out: &mut Vec<Command>) {
    let shapes = match ArkitShapes::bundled() {
        Ok(shapes) => shapes,
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
            return;
        }
    };
    let made: Vec<String> = shapes.made().map(|s| s.name.clone()).collect();
    let mut drive = false;
    ui.horizontal(|ui| {
        let label = ui.label("Shape");
        let shown = if view.arkit.shape.is_empty() {
            "pick one".to_owned()
        } else {
            view.arkit.shape.clone()
        };
        egui::ComboBox::from_id_salt("arkit_shape")
            .selected_text(shown)
            // Tall enough for the whole list on a laptop screen, so no name hides below a scroll.
            .height(900.0)
            .show_ui(ui, |ui| {
                for name in &made {
                    drive |= ui
                        .selectable_value(&mut view.arkit.shape, name.clone(), name)
                        .changed();
                }
            })
            .response
            .labelled_by(label.id);
    });
    if drive && view.arkit.weight == 0.0 {
        view.arkit.weight = 1.0;
    }
    drive |= ui
        .add_enabled(
            !view.arkit.shape.is_empty(),
            egui::Slider::new(&mut view.arkit.weight, 0.0..=1.0).text("weight"),
        )
        .changed();
    if let Some(note) = shapes
        .made()
        .find(|s| s.name == view.arkit.shape)
        .and_then(|s| s.approximate.as_ref())
    {
        ui.weak(format!("approximate: {note}"));
    }
    if drive && !view.arkit.shape.is_empty() {
        let weights = BTreeMap::from([(view.arkit.shape.clone(), view.arkit.weight)]);
        out.push(Command::ApplyArkitWeights(weights));
    }
    ui.horizontal(|ui| {
        let label = ui.label("Weights file");
        let entered = ui
            .text_edit_singleline(&mut view.arkit.path)
            .labelled_by(label.id)
            .lost_focus()
            && ui.input(|i| i.key_pressed(egui::Key::Enter));
        let mut chosen = entered.then(|| view.arkit.path.trim().into());
        if ui
            .button("Load weights...")
            .on_hover_text("ARKit weights: JSON {name: weight}, name,weight CSV, or a capture CSV (its first frame)")
            .clicked()
        {
            chosen = match view.arkit.path.trim() {
                "" => rfd::FileDialog::new()
                    .add_filter("ARKit weights", &["json", "csv"])
                    .pick_file(),
                typed => Some(typed.into()),
            };
        }
        if let Some(path) = chosen {
            let path: std::path::PathBuf = path;
            view.arkit.path = path.display().to_string();
            out.push(Command::LoadArkitWeights(path));
        }
    });
    if let Some((name, weights)) = &view.arkit.loaded {
        let strongest = weights
            .iter()
            .filter(|(_, w)| **w > 0.0)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(n, w)| format!(", strongest {n} {w:.2}"))
            .unwrap_or_default();
        ui.weak(format!("{name}: {} weights{strongest}", weights.len()));
    }
}
