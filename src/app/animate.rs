//! The Animate panel: the expression presets as buttons, a blend slider from the current to a
//! target expression, the 23 muscle sliders grouped by region with a mirror lock for pairs, jaw and
//! eyelid sliders, Reset. The physics (`sim::animator::Animator`) runs live in the 3D view on the adapted
//! model, or on the generic before adaptation.

use super::arkit_panel::arkit_section_ui;
use super::command::Command;
use super::document::Document;
use super::jobs::Jobs;
use super::timeline::timeline_ui;
use super::view_state::ViewState;
use crate::sim::expression::EXPRESSION_NAMES;

/// The regions the muscle sliders are grouped by, top of the face first (the rig's `region` values).
const REGIONS: [&str; 6] = ["brow", "eye", "nose", "cheek", "mouth", "chin"];

/// A muscle's slider label: the name without the side, which the column says.
fn short_name(name: &str) -> String {
    name.trim_end_matches("_left")
        .trim_end_matches("_right")
        .replace('_', " ")
}

/// The Animate panel.
pub fn animate_panel_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    let Some(runtime) = jobs.anim_runtime.as_ref() else {
        ui.weak("Open a generic model to animate it.");
        return;
    };
    let mut anim = doc.anim.clone();
    ui.label(if doc.output.is_some() {
        "Animating the adapted model"
    } else {
        "Animating the generic (no fit yet)"
    });
    let posing = runtime.job.is_some();
    let max_jaw = runtime.max_jaw_deg.max(1.0);
    let names = runtime.names.clone();
    let regions = runtime.regions.clone();
    let mirror = runtime.mirror.clone();
    let sliders_before = (
        anim.contractions.clone(),
        anim.jaw_deg,
        anim.eyelids,
        anim.eyelids_each,
    );
    ui.horizontal(|ui| {
        if posing {
            ui.spinner();
            ui.weak("posing the face...");
        } else {
            ui.weak("pose at rest under these controls");
        }
    });
    ui.add_space(4.0);
    ui.label("Expression");
    let mut chosen = None;
    ui.horizontal_wrapped(|ui| {
        for (index, name) in EXPRESSION_NAMES.iter().enumerate() {
            if ui
                .selectable_label(anim.current == index && anim.blend == 0.0, *name)
                .clicked()
            {
                chosen = Some(*name);
            }
        }
    });
    let mut reblend = false;
    ui.horizontal(|ui| {
        let label = ui.label("Blend to");
        egui::ComboBox::from_id_salt("blend_target")
            .selected_text(EXPRESSION_NAMES.get(anim.target).copied().unwrap_or(""))
            .show_ui(ui, |ui| {
                for (index, name) in EXPRESSION_NAMES.iter().enumerate() {
                    reblend |= ui
                        .selectable_value(&mut anim.target, index, *name)
                        .changed();
                }
            })
            .response
            .labelled_by(label.id);
    });
    reblend |= ui
        .add(egui::Slider::new(&mut anim.blend, 0.0..=1.0).text("blend"))
        .changed();
    egui::CollapsingHeader::new("ARKit")
        .default_open(false)
        .show(ui, |ui| arkit_section_ui(ui, view, out));
    ui.separator();
    egui::CollapsingHeader::new("Timeline")
        .default_open(true)
        .show(ui, |ui| timeline_ui(ui, doc, view, out));
    ui.separator();

    ui.add(egui::Slider::new(&mut anim.jaw_deg, 0.0..=max_jaw).text("jaw (deg)"));
    ui.add(egui::Slider::new(&mut anim.eyelids, -0.5..=1.0).text("eyelids"));
    ui.horizontal(|ui| {
        ui.checkbox(&mut anim.mirror, "Mirror lock")
            .on_hover_text("A slider of one side moves its twin on the other side too");
        if ui.button("Reset").clicked() {
            anim.contractions.iter_mut().for_each(|c| *c = 0.0);
            anim.jaw_deg = 0.0;
            anim.eyelids = 0.0;
            anim.eyelids_each = [0.0; 2];
            anim.current = 0;
            anim.blend = 0.0;
        }
    });
    ui.separator();

    let mut moved: Option<(usize, f32)> = None;
    egui::ScrollArea::vertical()
        .id_salt("muscle_sliders")
        .show(ui, |ui| {
            let others = regions
                .iter()
                .filter(|r| !REGIONS.contains(&r.as_str()))
                .cloned();
            let mut order: Vec<String> = REGIONS.iter().map(|r| (*r).to_owned()).collect();
            order.extend(others);
            order.dedup();
            for region in order {
                let members: Vec<usize> =
                    (0..names.len()).filter(|&i| regions[i] == region).collect();
                if members.is_empty() {
                    continue;
                }
                let selected = view.view3d.selected_muscle;
                // A muscle clicked in the view opens its region to show its slider.
                let reveal =
                    view.view3d.scroll_to_muscle && selected.is_some_and(|s| members.contains(&s));
                egui::CollapsingHeader::new(format!("{region} ({})", members.len()))
                    .default_open(true)
                    .open(reveal.then_some(true))
                    .show(ui, |ui| {
                        for i in members {
                            let Some(value) = anim.contractions.get_mut(i) else {
                                continue;
                            };
                            let side = if names[i].ends_with("_left") {
                                " L"
                            } else if names[i].ends_with("_right") {
                                " R"
                            } else {
                                ""
                            };
                            let slider = egui::Slider::new(value, 0.0..=1.0)
                                .text(format!("{}{side}", short_name(&names[i])));
                            let response = if selected == Some(i) {
                                egui::Frame::new()
                                    .fill(ui.visuals().selection.bg_fill.gamma_multiply(0.6))
                                    .corner_radius(3.0)
                                    .show(ui, |ui| ui.add(slider))
                                    .inner
                            } else {
                                ui.add(slider)
                            }
                            .on_hover_text(&names[i]);
                            if selected == Some(i)
                                && std::mem::take(&mut view.view3d.scroll_to_muscle)
                            {
                                response.scroll_to_me(Some(egui::Align::Center));
                            }
                            if response.changed() {
                                moved = Some((i, *value));
                                // The slider in hand is the muscle the overlay shows white.
                                view.view3d.selected_muscle = Some(i);
                            }
                        }
                    });
            }
        });
    if let Some((i, value)) = moved {
        if anim.mirror {
            if let Some(Some(twin)) = mirror.get(i) {
                if let Some(slot) = anim.contractions.get_mut(*twin) {
                    *slot = value;
                }
            }
        }
    }
    if anim != doc.anim {
        out.push(Command::SetControls(anim.clone()));
    }
    if let Some(name) = chosen {
        out.push(Command::ApplyExpression(name.to_owned()));
    } else if reblend {
        out.push(Command::Reblend);
    }
    let sliders_after = (
        anim.contractions.clone(),
        anim.jaw_deg,
        anim.eyelids,
        anim.eyelids_each,
    );
    if sliders_after != sliders_before || chosen.is_some() || reblend {
        // The user posed the face by hand: the sliders take it back from the timeline.
        view.playback.engaged = false;
        view.playback.playing = false;
    }
}
