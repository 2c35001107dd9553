//! The Pipeline panel: the stages with state marks and times, the method, Live, Run / Cancel, and the
//! stage selector that shows the model after each stage.

use egui::Color32;

use super::editor::Editor;
use super::state::{MethodChoice, ShownStage, Stage, StageMark};

impl Editor {
    /// The left panel.
    pub(super) fn pipeline_panel_ui(&mut self, ui: &mut egui::Ui, time: f64) {
        ui.heading("Pipeline");
        ui.add_space(4.0);
        egui::Grid::new("stages")
            .num_columns(3)
            .spacing([8.0, 6.0])
            .show(ui, |ui| {
                for (stage, mark) in Stage::ALL.iter().zip(self.marks.clone()) {
                    let (symbol, color) = match &mark {
                        StageMark::Pending => ("○", Color32::from_gray(140)),
                        StageMark::Running => ("◔", Color32::from_rgb(240, 200, 60)),
                        StageMark::Done { .. } => ("●", Color32::from_rgb(90, 210, 110)),
                        StageMark::Stale { .. } => ("◐", Color32::from_rgb(230, 160, 60)),
                        StageMark::Failed(_) => ("✖", Color32::from_rgb(240, 80, 80)),
                    };
                    let r = ui.colored_label(color, symbol);
                    if let StageMark::Failed(message) = &mark {
                        r.on_hover_text(message);
                    }
                    if *stage == Stage::Landmarks {
                        ui.label(format!(
                            "Landmarks {}/6 + {}/6",
                            self.landmarks.generic.placed(),
                            self.landmarks.scan.placed()
                        ));
                    } else {
                        ui.label(stage.label());
                    }
                    match mark {
                        StageMark::Done { ms } if *stage != Stage::Landmarks => {
                            ui.monospace(format!("{ms:8.1} ms"))
                        }
                        StageMark::Stale { ms } => ui.weak(format!("{ms:8.1} ms")),
                        _ => ui.label(""),
                    };
                    ui.end_row();
                }
            });
        ui.separator();

        ui.label("Method");
        let before = self.method;
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.method, MethodChoice::Paper, "paper")
                .on_hover_text("The paper as printed: fast, reruns live while dragging");
            ui.radio_value(&mut self.method, MethodChoice::Refined, "refined")
                .on_hover_text("Beyond the paper: runs on a worker thread");
        });
        if self.method != before {
            self.inputs_changed();
        }
        ui.checkbox(&mut self.live, "Live").on_hover_text(
            "Rerun the pipeline while a landmark is dragged (refined: when the drag ends)",
        );
        ui.add_space(4.0);
        ui.horizontal(|ui| {
            let can_run =
                self.landmarks.complete() && self.session.pipeline.is_some() && !self.runner.busy();
            if ui
                .add_enabled(can_run, egui::Button::new("▶ Run  (Ctrl+R)"))
                .clicked()
            {
                self.run_pipeline(time);
            }
            if self.runner.busy() && ui.button("Cancel").clicked() {
                self.cancel_run(time);
            }
        });
        if self.runner.busy() {
            ui.add(egui::ProgressBar::new(self.runner.progress()).show_percentage());
        }
        ui.separator();

        ui.label("Show the model after");
        ui.horizontal_wrapped(|ui| {
            for stage in ShownStage::ALL {
                let available = stage == ShownStage::Generic || self.output.is_some();
                ui.add_enabled_ui(available, |ui| {
                    ui.selectable_value(&mut self.shown, stage, stage.label());
                });
            }
        });
    }
}
