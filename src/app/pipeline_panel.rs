//! The Pipeline panel: the stages with state marks and times, the method, Live, Run / Cancel, and the
//! stage selector that shows the model after each stage.

use egui::Color32;

use super::command::Command;
use super::document::Document;
use super::jobs::Jobs;
use super::scan_panel::scan_panel_ui;
use super::state::{ShownStage, Stage, StageMark};
use super::view_state::ViewState;
use crate::adapt::Method;

/// The left panel's Pipeline page.
pub fn pipeline_panel_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    ui.heading("Pipeline");
    ui.add_space(4.0);
    egui::Grid::new("stages")
        .num_columns(3)
        .spacing([8.0, 6.0])
        .show(ui, |ui| {
            for (stage, mark) in Stage::ALL.iter().zip(doc.marks.clone()) {
                // A painted dot, not a glyph: the bundled fonts have no geometric shapes.
                let (filled, color, what) = match &mark {
                    StageMark::Pending => (false, Color32::from_gray(140), "not run".to_owned()),
                    StageMark::Running => {
                        (true, Color32::from_rgb(240, 200, 60), "running".to_owned())
                    }
                    StageMark::Done { .. } => {
                        (true, Color32::from_rgb(90, 210, 110), "done".to_owned())
                    }
                    StageMark::Stale { .. } => (
                        false,
                        Color32::from_rgb(230, 160, 60),
                        "out of date".to_owned(),
                    ),
                    StageMark::Failed(message) => {
                        (true, Color32::from_rgb(240, 80, 80), message.clone())
                    }
                };
                let (rect, r) =
                    ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
                if filled {
                    ui.painter().circle_filled(rect.center(), 5.0, color);
                } else {
                    ui.painter()
                        .circle_stroke(rect.center(), 5.0, egui::Stroke::new(1.5, color));
                }
                r.on_hover_text(what);
                if *stage == Stage::Landmarks {
                    ui.label(format!(
                        "Landmarks {}/6 + {}/6",
                        doc.landmarks.generic.placed(),
                        doc.landmarks.scan.placed()
                    ));
                } else {
                    ui.label(stage.label());
                }
                match mark {
                    StageMark::Done { ms } if *stage != Stage::Landmarks => {
                        ui.monospace(view.ms_text(ms, 8))
                    }
                    StageMark::Stale { ms } => ui.weak(view.ms_text(ms, 8)),
                    _ => ui.label(""),
                };
                ui.end_row();
            }
        });
    ui.separator();

    ui.label("Method");
    let mut method = doc.method;
    ui.horizontal(|ui| {
        ui.radio_value(&mut method, Method::Paper, Method::Paper.name())
            .on_hover_text("The paper as printed: fast, reruns live while dragging");
        ui.radio_value(&mut method, Method::Refined, Method::Refined.name())
            .on_hover_text("Beyond the paper: runs on a worker thread");
    });
    if method != doc.method {
        out.push(Command::SetMethod(method));
    }
    let mut live = doc.live;
    ui.checkbox(&mut live, "Live").on_hover_text(
        "Rerun the pipeline while a landmark is dragged (refined: when the drag ends)",
    );
    if live != doc.live {
        out.push(Command::SetLive(live));
    }
    ui.add_space(4.0);
    ui.horizontal(|ui| {
        let can_run =
            doc.landmarks.complete() && doc.session.pipeline.is_some() && !jobs.runner.busy();
        if ui
            .add_enabled(
                can_run,
                super::shortcuts::menu_button(ui, "Run", &super::shortcuts::RUN),
            )
            .clicked()
        {
            out.push(Command::Run);
        }
        if jobs.runner.busy() && ui.button("Cancel").clicked() {
            out.push(Command::Cancel);
        }
    });
    if jobs.runner.busy() {
        let progress = jobs.runner.progress();
        ui.add(egui::ProgressBar::new(progress.fraction).text(format!(
            "{}  {:.0}%",
            progress.stage,
            progress.fraction * 100.0
        )));
    }
    if jobs.runner.stopping() > 0 {
        ui.weak("stopping the cancelled run...");
    }
    ui.separator();

    ui.label("Show the model after");
    ui.horizontal_wrapped(|ui| {
        for stage in ShownStage::ALL {
            let available = stage == ShownStage::Generic || doc.output.is_some();
            ui.add_enabled_ui(available, |ui| {
                ui.selectable_value(&mut view.shown, stage, stage.label());
            });
        }
    });
    ui.separator();
    scan_panel_ui(ui, doc, out);
}
