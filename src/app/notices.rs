//! What the editor tells the user: the status bar's newest line, the refusal beside the cursor, and
//! the Notices area above the status bar. The area lists the warnings and errors of the current load,
//! fit and export (each source's list is replaced when it runs again), plus a standing notice while
//! the scan's unit is unknown, each with its action where one exists ("Set unit...", "Show
//! unmatched").

use super::command::Command;
use super::document::Document;
use super::scan_panel::{nearest_unit, UNIT_CHOICES};
use super::state::{Level, Notice, NoticeAction, NoticeSource};
use super::view_state::ViewState;
use crate::adapt::report::mm_per_named_unit;

/// How many notices of what the user did are kept (the status bar shows the newest).
pub const EDIT_NOTICES_KEPT: usize = 200;
/// How many refused edits the Notices area lists (the newest).
const EDIT_ERRORS_SHOWN: usize = 5;

/// Writes a notice to the log too (what a terminal or a bug report shows).
pub fn log_notice(level: Level, text: &str) {
    match level {
        Level::Info => log::info!("{text}"),
        Level::Warning | Level::Error => log::warn!("{text}"),
    }
}

/// What the Notices area lists now, in order: the standing unit notice, then the warnings and
/// errors of the load, the fit, the export and the last few refused edits.
pub fn notice_area(doc: &Document, view: &ViewState) -> Vec<Notice> {
    let mut shown = Vec::new();
    if let Some(text) = unit_notice_text(doc) {
        shown.push(Notice {
            text,
            level: Level::Warning,
            source: NoticeSource::Load,
            action: Some(NoticeAction::SetUnit),
            at: None,
            time: 0.0,
        });
    }
    let told = |source| {
        view.notices
            .iter()
            .filter(move |n| n.source == source && n.level != Level::Info)
    };
    for source in [NoticeSource::Load, NoticeSource::Fit, NoticeSource::Export] {
        shown.extend(told(source).cloned());
    }
    let edits: Vec<&Notice> = told(NoticeSource::Edit).collect();
    let skip = edits.len().saturating_sub(EDIT_ERRORS_SHOWN);
    shown.extend(edits.into_iter().skip(skip).cloned());
    shown
}

/// The standing notice while the scan's unit is unknown (none without a scan).
fn unit_notice_text(doc: &Document) -> Option<String> {
    if doc.units.is_some() || doc.session.meshes.is_none() {
        return None;
    }
    Some(match doc.estimated_mm_per_unit() {
        Some(mm) => format!(
            "Scan unit unknown: estimated {mm:.3} mm per unit from the IOD (adult mean 63 mm); \
             exports say \"estimated\""
        ),
        None => "Scan unit unknown: it is estimated from the IOD once the scan's eye corners \
                 are placed"
            .into(),
    })
}

/// The Notices area: a collapsible list above the status bar, hidden while there is nothing to
/// tell.
pub fn notices_ui(ui: &mut egui::Ui, doc: &Document, view: &mut ViewState, out: &mut Vec<Command>) {
    let shown = notice_area(doc, view);
    if shown.is_empty() {
        return;
    }
    egui::Panel::bottom("notices").show(ui, |ui| {
        let errors = shown.iter().filter(|n| n.level == Level::Error).count();
        let title = match errors {
            0 => format!("Notices ({})", shown.len()),
            e => format!("Notices ({}, {e} errors)", shown.len()),
        };
        egui::CollapsingHeader::new(title)
            .id_salt("notices_area")
            .default_open(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .max_height(120.0)
                    .auto_shrink([false, true])
                    .show(ui, |ui| {
                        for notice in &shown {
                            notice_row_ui(ui, doc, view, notice, out);
                        }
                    });
                if ui
                    .small_button("Dismiss")
                    .on_hover_text("Clear the list until the next load, fit or export")
                    .clicked()
                {
                    out.push(Command::DismissNotices);
                }
            });
    });
}

/// One line of the Notices area: the source, the text and the action's button.
fn notice_row_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    view: &mut ViewState,
    notice: &Notice,
    out: &mut Vec<Command>,
) {
    ui.horizontal(|ui| {
        let color = match notice.level {
            Level::Info => ui.visuals().text_color(),
            Level::Warning => ui.visuals().warn_fg_color,
            Level::Error => ui.visuals().error_fg_color,
        };
        ui.monospace(format!("{:<6}", notice.source.tag()));
        if notice.action == Some(NoticeAction::SetUnit) {
            set_unit_menu_ui(ui, doc, out);
        }
        let show_unmatched = notice.action == Some(NoticeAction::ShowUnmatched)
            && ui
                .button("Show unmatched")
                .on_hover_text("The heat map: unmatched vertices are grey")
                .clicked();
        if show_unmatched {
            view.show_unmatched();
        }
        ui.add(egui::Label::new(egui::RichText::new(&notice.text).color(color)).wrap());
    });
}

/// "Set unit...": the units facefit knows, the one nearest the estimate first.
fn set_unit_menu_ui(ui: &mut egui::Ui, doc: &Document, out: &mut Vec<Command>) {
    let estimate = doc.estimated_mm_per_unit();
    let mut units = UNIT_CHOICES.to_vec();
    if let Some(mm) = estimate {
        let nearest = nearest_unit(mm);
        units.sort_by_key(|u| *u != nearest);
    }
    ui.menu_button("Set unit...", |ui| {
        for (k, unit) in units.into_iter().enumerate() {
            let mm = mm_per_named_unit(unit).unwrap_or(1.0);
            let label = match (k, estimate) {
                (0, Some(_)) => format!("{unit} ({mm} mm, nearest the estimate)"),
                _ => format!("{unit} ({mm} mm)"),
            };
            if ui.button(label).clicked() {
                out.push(Command::SetUnits(Some(unit.to_owned())));
            }
        }
    });
}

/// The last notice raised at a cursor position, shown there for three seconds.
pub fn cursor_notice_ui(ctx: &egui::Context, view: &ViewState, time: f64) {
    let Some(notice) = view
        .notices
        .iter()
        .rev()
        .find(|n| n.at.is_some() && time - n.time < 3.0)
    else {
        return;
    };
    let Some(at) = notice.at else { return };
    ctx.request_repaint();
    egui::Area::new(egui::Id::unique("cursor_notice"))
        .fixed_pos(egui::pos2(at.x + 16.0, at.y - 28.0))
        .order(egui::Order::Tooltip)
        .interactable(false)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.colored_label(ui.visuals().error_fg_color, &notice.text);
            });
        });
}
