//! The Scan section of the left panel: the scan's unit. The unit is stated (by the scan file,
//! `facefit edit --units`, this field or a project) or unknown; unknown, every export estimates it
//! from the IOD of the scan's landmarks against the adult mean (`adapt::report::scan_units`), and the
//! panel says so with the estimate (the Notices area offers to state the unit it suggests).

use super::command::Command;
use super::document::Document;
use crate::adapt::report::mm_per_named_unit;

/// The units the field offers, by the names `report.json` and `--units` use.
pub const UNIT_CHOICES: [&str; 4] = ["mm", "cm", "m", "in"];

/// The Scan section: the unit field and, while the unit is unknown, the estimate.
pub fn scan_panel_ui(ui: &mut egui::Ui, doc: &Document, out: &mut Vec<Command>) {
    ui.label("Scan unit");
    let mut choice = doc.units.clone();
    ui.horizontal_wrapped(|ui| {
        ui.selectable_value(&mut choice, None, "unknown")
            .on_hover_text("Estimated from the IOD (adult mean 63 mm) when exporting");
        for unit in UNIT_CHOICES {
            ui.selectable_value(&mut choice, Some(unit.to_owned()), unit);
        }
    });
    if choice != doc.units {
        out.push(Command::SetUnits(choice.clone()));
    }
    let Some(stated) = choice else {
        unknown_unit_notice_ui(ui, doc);
        return;
    };
    // A unit from the file may be spelled another way ("millimeters"); say what it means.
    if !UNIT_CHOICES.contains(&stated.as_str()) {
        if let Some(mm) = mm_per_named_unit(&stated) {
            ui.weak(format!("{stated}: {mm} mm per unit"));
        }
    }
}

/// The line under an unknown unit: the estimate (the Notices area offers to state a unit).
fn unknown_unit_notice_ui(ui: &mut egui::Ui, doc: &Document) {
    let warn = ui.visuals().warn_fg_color;
    match doc.estimated_mm_per_unit() {
        Some(mm) => ui.colored_label(
            warn,
            format!(
                "estimated {mm:.3} mm per unit from the IOD (nearest: {})",
                nearest_unit(mm)
            ),
        ),
        None => ui.colored_label(
            warn,
            "estimated from the IOD once the eye corners are placed",
        ),
    };
}

/// The offered unit whose size is nearest `mm_per_unit` (by ratio).
pub fn nearest_unit(mm_per_unit: f64) -> &'static str {
    UNIT_CHOICES
        .into_iter()
        .min_by(|a, b| {
            let off = |u: &str| {
                (mm_per_named_unit(u).unwrap_or(1.0) / mm_per_unit)
                    .ln()
                    .abs()
            };
            off(a).total_cmp(&off(b))
        })
        .unwrap_or("mm")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_unit_goes_by_ratio() {
        assert_eq!(nearest_unit(0.95), "mm");
        assert_eq!(nearest_unit(9.0), "cm");
        assert_eq!(nearest_unit(1020.0), "m");
        assert_eq!(nearest_unit(24.0), "in");
    }
}
