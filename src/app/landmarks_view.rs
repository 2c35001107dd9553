//! The Landmarks view (§3.1): the generic's rendered landmark image and the scan's reflectance image
//! side by side, guided picking with a small face diagram, and the table of the twelve landmarks.

use egui::{Color32, Pos2, Rect, Stroke, TextureOptions, Vec2 as EVec2};

use super::editor::Editor;
use super::image_pane::{pane_ui, PaneContent, PaneEvent, MARKER_COLORS};
use super::state::{landmark_label, Level, MethodChoice, ScanPaneMode, Side};

/// Where each landmark sits on the face diagram, in a unit square (x right, y down), as the viewer sees
/// the face (the subject's right eye on the left).
const DIAGRAM: [[f32; 2]; 6] = [
    [0.18, 0.40],
    [0.40, 0.40],
    [0.60, 0.40],
    [0.82, 0.40],
    [0.36, 0.76],
    [0.64, 0.76],
];

impl Editor {
    /// The side and landmark the next click is for: the scan's first missing landmark, else the
    /// generic's (whose six normally come preset).
    pub fn next_to_place(&self) -> Option<(Side, usize)> {
        if let Some(i) = self.doc.landmarks.scan.next_missing() {
            return Some((Side::Scan, i));
        }
        self.doc
            .landmarks
            .generic
            .next_missing()
            .map(|i| (Side::Generic, i))
    }

    /// The two pane rectangles (generic left, scan right) inside the central area `central`.
    fn pane_rects(central: Rect) -> [Rect; 2] {
        let top = central.top() + GUIDE_HEIGHT;
        let bottom = central.bottom() - TABLE_HEIGHT;
        let gap = 8.0;
        let w = (central.width() - gap) * 0.5;
        [
            Rect::from_min_max(
                Pos2::new(central.left(), top),
                Pos2::new(central.left() + w, bottom),
            ),
            Rect::from_min_max(
                Pos2::new(central.right() - w, top),
                Pos2::new(central.right(), bottom),
            ),
        ]
    }

    /// The Landmarks tab.
    pub(super) fn landmarks_view_ui(&mut self, ui: &mut egui::Ui, time: f64) {
        self.ensure_textures(ui.ctx());
        let central = ui.available_rect_before_wrap();
        ui.scope_builder(
            egui::UiBuilder::new().max_rect(Rect::from_min_size(
                central.min,
                EVec2::new(central.width(), GUIDE_HEIGHT - 6.0),
            )),
            |ui| self.guide_ui(ui),
        );

        let rects = Self::pane_rects(central);
        for (slot, side) in [Side::Generic, Side::Scan].into_iter().enumerate() {
            let rect = rects[slot];
            let header = Rect::from_min_size(rect.min, EVec2::new(rect.width(), 20.0));
            let body = Rect::from_min_max(Pos2::new(rect.left(), header.bottom() + 2.0), rect.max);
            let placed = self.doc.landmarks.side(side).placed();
            let rendered = side == Side::Scan && self.scan_pane_mode() == ScanPaneMode::Render;
            let name = match side {
                Side::Generic => self.doc.session.generic.as_ref().map(|s| s.name.clone()),
                Side::Scan => self.scan_pane_source().map(|s| s.name),
            };
            let title = if rendered {
                "Scan (rendered)"
            } else {
                side.title()
            };
            ui.painter().text(
                header.left_center(),
                egui::Align2::LEFT_CENTER,
                format!(
                    "{title} - {}   ({placed}/6)",
                    name.as_deref().unwrap_or("not loaded")
                ),
                egui::FontId::proportional(14.0),
                ui.visuals().strong_text_color(),
            );
            if side == Side::Scan {
                ui.scope_builder(egui::UiBuilder::new().max_rect(header), |ui| {
                    self.scan_pane_header_ui(ui)
                });
            }
            let Some(texture) = self.view.textures[slot].clone() else {
                ui.painter().rect_filled(body, 0.0, Color32::from_gray(28));
                ui.painter().text(
                    body.center(),
                    egui::Align2::CENTER_CENTER,
                    match side {
                        Side::Generic => "No generic model loaded",
                        Side::Scan => "No scan loaded",
                    },
                    egui::FontId::proportional(14.0),
                    ui.visuals().weak_text_color(),
                );
                continue;
            };
            let set = *self.doc.landmarks.side(side);
            let markers = std::array::from_fn(|i| match (side, &set.picks[i]) {
                (Side::Scan, Some(pick)) => self.scan_marker_pixel(pick),
                (_, pick) => pick.map(|p| p.pixel),
            });
            let content = PaneContent {
                size: texture.size(),
                texture: &texture,
                markers,
                next: set.next_missing(),
                orbits: rendered,
            };
            self.view.mappings[slot] = Some(super::image_pane::PaneMapping::new(
                body,
                content.size,
                &self.view.views[slot],
            ));
            let events = pane_ui(
                ui,
                ui.scope_id().with(("landmark_pane", slot)),
                body,
                &content,
                &mut self.view.views[slot],
            );
            for event in events {
                self.pane_event(side, event, time);
            }
        }

        let table = Rect::from_min_max(
            Pos2::new(central.left(), central.bottom() - TABLE_HEIGHT + 6.0),
            central.max,
        );
        ui.scope_builder(egui::UiBuilder::new().max_rect(table), |ui| {
            self.table_ui(ui)
        });
        ui.allocate_rect(central, egui::Sense::hover());
    }

    /// Handles one pane gesture.
    fn pane_event(&mut self, side: Side, event: PaneEvent, time: f64) {
        match event {
            PaneEvent::Click { pixel, screen } => {
                let Some(index) = self.doc.landmarks.side(side).next_missing() else {
                    self.notify(
                        Level::Info,
                        "all six are placed here: drag a marker to move it, right-click to remove it".into(),
                        Some(screen),
                        time,
                    );
                    return;
                };
                if let Err(message) = self.place(side, index, pixel, time) {
                    self.notify(
                        Level::Error,
                        format!("{}: {message}", landmark_label(index)),
                        Some(screen),
                        time,
                    );
                } else {
                    self.after_edit(false, time);
                }
            }
            PaneEvent::Drag {
                index,
                pixel,
                screen,
            } => {
                // A miss while dragging keeps the last good position; the message follows the cursor.
                if let Err(message) = self.place(side, index, pixel, time) {
                    self.notify(
                        Level::Error,
                        format!("{}: {message}", landmark_label(index)),
                        Some(screen),
                        time,
                    );
                } else {
                    self.after_edit(true, time);
                }
            }
            PaneEvent::DragEnd { .. } => self.after_edit(false, time),
            PaneEvent::Remove { index } => self.remove(side, index),
            PaneEvent::Orbit { delta } => self.scan_pane_orbit_drag(delta),
        }
    }

    /// With Live on: reruns paper mode at once (every drag frame); refined mode only when a drag ends.
    pub(super) fn after_edit(&mut self, dragging: bool, time: f64) {
        if !self.doc.live || !self.doc.landmarks.complete() || self.doc.session.pipeline.is_none() {
            return;
        }
        if self.doc.method == MethodChoice::Paper || !dragging {
            self.run_pipeline(time);
        }
    }

    /// Uploads the pane images once.
    fn ensure_textures(&mut self, ctx: &egui::Context) {
        let scan = self.scan_pane_source();
        for (slot, source) in [self.doc.session.generic.as_ref(), scan.as_ref()]
            .into_iter()
            .enumerate()
        {
            if self.view.textures[slot].is_none() {
                if let Some(source) = source {
                    self.view.textures[slot] = Some(ctx.load_texture(
                        format!("landmark_pane_{slot}"),
                        source.image.clone(),
                        TextureOptions::LINEAR,
                    ));
                }
            }
        }
    }

    /// The guidance line and the face diagram.
    fn guide_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(EVec2::new(64.0, GUIDE_HEIGHT - 10.0), egui::Sense::hover());
            let next = self.next_to_place();
            face_diagram(ui.painter(), rect, next.map(|(_, i)| i));
            ui.vertical(|ui| {
                match next {
                    Some((side, index)) => {
                        ui.label(egui::RichText::new(format!("Next: {} - click it on the {} pane", landmark_label(index), match side {
                            Side::Generic => "left (generic)",
                            Side::Scan => "right (scan)",
                        }))
                        .size(16.0)
                        .color(MARKER_COLORS[index]));
                    }
                    None => {
                        ui.label(egui::RichText::new("All twelve landmarks placed").size(16.0).strong());
                    }
                }
                ui.label(
                    egui::RichText::new(
                        if self.scan_pane_mode() == ScanPaneMode::Render {
                            "Click places  |  drag moves  |  right-click removes  |  wheel zooms  |  right/middle or Alt+drag turns the scan  |  Shift+right drag pans  |  double-click resets"
                        } else {
                            "Click places  |  drag moves  |  right-click removes  |  wheel zooms  |  right/middle drag pans  |  double-click resets"
                        },
                    )
                    .weak(),
                );
            });
        });
    }

    /// The twelve landmarks: pixel and recovered 3D point on each side.
    fn table_ui(&mut self, ui: &mut egui::Ui) {
        egui::Grid::new("landmark_table")
            .striped(true)
            .num_columns(3)
            .spacing([24.0, 2.0])
            .show(ui, |ui| {
                ui.strong("landmark");
                ui.strong("generic: pixel -> point (mm)");
                ui.strong("scan: pixel -> point");
                ui.end_row();
                for (index, color) in MARKER_COLORS.iter().enumerate() {
                    ui.colored_label(*color, format!("{} {}", index + 1, landmark_label(index)));
                    for side in [Side::Generic, Side::Scan] {
                        match self.doc.landmarks.side(side).picks[index] {
                            Some(p) => ui.monospace(format!(
                                "({:6.1}, {:6.1}) -> ({:7.2}, {:7.2}, {:7.2})",
                                p.pixel.x, p.pixel.y, p.point.x, p.point.y, p.point.z
                            )),
                            None => ui.weak("-"),
                        };
                    }
                    ui.end_row();
                }
            });
    }
}

/// Height of the guidance strip above the panes.
const GUIDE_HEIGHT: f32 = 56.0;
/// Height of the landmark table below the panes.
const TABLE_HEIGHT: f32 = 150.0;

/// A small schematic face with the six landmark positions; the next one is ringed.
fn face_diagram(painter: &egui::Painter, rect: Rect, next: Option<usize>) {
    let stroke = Stroke::new(1.5, Color32::from_gray(160));
    painter.add(egui::Shape::ellipse_stroke(
        rect.center(),
        EVec2::new(rect.width() * 0.45, rect.height() * 0.48),
        stroke,
    ));
    let at = |p: [f32; 2]| {
        Pos2::new(
            rect.left() + p[0] * rect.width(),
            rect.top() + p[1] * rect.height(),
        )
    };
    for (index, p) in DIAGRAM.iter().enumerate() {
        let c = at(*p);
        painter.circle_filled(c, 2.5, MARKER_COLORS[index]);
        if next == Some(index) {
            painter.circle_stroke(c, 5.5, Stroke::new(2.0, Color32::WHITE));
        }
    }
    painter.line_segment([at([0.36, 0.76]), at([0.64, 0.76])], stroke);
}
