//! The Landmarks view (§3.1): the generic's rendered landmark image and the scan's reflectance image
//! side by side, guided picking with a small face diagram, and the table of the twelve landmarks.

use egui::{Color32, Pos2, Rect, Stroke, TextureOptions, Vec2 as EVec2};

use super::command::Command;
use super::document::Document;
use super::image_pane::{pane_ui, PaneContent, PaneEvent, MARKER_COLORS};
use super::jobs::Jobs;
use super::scan_pane::scan_pane_header_ui;
use super::scan_view::{marker_pixel, pane_mode, pane_source};
use super::state::{landmark_label, Level, ScanPaneMode, Side};
use super::view_state::ViewState;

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

/// The Landmarks tab.
pub fn landmarks_view_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    ensure_textures(ui.ctx(), doc, view);
    let central = ui.available_rect_before_wrap();
    ui.scope_builder(
        egui::UiBuilder::new().max_rect(Rect::from_min_size(
            central.min,
            EVec2::new(central.width(), GUIDE_HEIGHT - 6.0),
        )),
        |ui| guide_ui(ui, doc, view),
    );

    let rects = pane_rects(central);
    for (slot, side) in [Side::Generic, Side::Scan].into_iter().enumerate() {
        let rect = rects[slot];
        let header = Rect::from_min_size(rect.min, EVec2::new(rect.width(), 20.0));
        let body = Rect::from_min_max(Pos2::new(rect.left(), header.bottom() + 2.0), rect.max);
        let placed = doc.landmarks.side(side).placed();
        let rendered = side == Side::Scan
            && pane_mode(&doc.session, view.scan_pane_choice) == ScanPaneMode::Render;
        let name = match side {
            Side::Generic => doc.session.generic.as_ref().map(|s| s.name.clone()),
            Side::Scan => pane_source(&doc.session, view.scan_pane_choice).map(|s| s.name),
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
                scan_pane_header_ui(ui, doc, jobs, view, out)
            });
        }
        let Some(texture) = view.textures[slot].clone() else {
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
        let set = *doc.landmarks.side(side);
        let markers = std::array::from_fn(|i| match (side, &set.picks[i]) {
            (Side::Scan, Some(pick)) => marker_pixel(&doc.session, view.scan_pane_choice, pick),
            (_, pick) => pick.map(|p| p.pixel),
        });
        let content = PaneContent {
            size: texture.size(),
            texture: &texture,
            markers,
            next: set.next_missing(),
            orbits: rendered,
        };
        view.mappings[slot] = Some(super::image_pane::PaneMapping::new(
            body,
            content.size,
            &view.views[slot],
        ));
        let events = pane_ui(
            ui,
            ui.scope_id().with(("landmark_pane", slot)),
            body,
            &content,
            &mut view.views[slot],
        );
        for event in events {
            pane_event(doc, side, event, out);
        }
    }

    let table = Rect::from_min_max(
        Pos2::new(central.left(), central.bottom() - TABLE_HEIGHT + 6.0),
        central.max,
    );
    ui.scope_builder(egui::UiBuilder::new().max_rect(table), |ui| {
        table_ui(ui, doc)
    });
    ui.allocate_rect(central, egui::Sense::hover());
}

/// What one pane gesture asks for.
fn pane_event(doc: &Document, side: Side, event: PaneEvent, out: &mut Vec<Command>) {
    match event {
        PaneEvent::Click { pixel, screen } => {
            let screen = Some(glam::Vec2::new(screen.x, screen.y));
            out.push(match doc.landmarks.side(side).next_missing() {
                Some(index) => Command::PlaceLandmark {
                    side,
                    index,
                    pixel,
                    dragging: false,
                    screen,
                },
                None => Command::Notify {
                    level: Level::Info,
                    text: "all six are placed here: drag a marker to move it, right-click to \
                           remove it"
                        .into(),
                    at: screen,
                },
            });
        }
        PaneEvent::Drag {
            index,
            pixel,
            screen,
        } => out.push(Command::PlaceLandmark {
            side,
            index,
            pixel,
            dragging: true,
            screen: Some(glam::Vec2::new(screen.x, screen.y)),
        }),
        PaneEvent::DragEnd { .. } => out.push(Command::EndDrag),
        PaneEvent::Remove { index } => out.push(Command::RemoveLandmark { side, index }),
        PaneEvent::Orbit { delta } => out.push(Command::TurnScanRender((
            -delta.x * ORBIT_RAD_PER_POINT,
            delta.y * ORBIT_RAD_PER_POINT,
        ))),
    }
}

/// Uploads the pane images once.
fn ensure_textures(ctx: &egui::Context, doc: &Document, view: &mut ViewState) {
    let scan = pane_source(&doc.session, view.scan_pane_choice);
    for (slot, source) in [doc.session.generic.as_ref(), scan.as_ref()]
        .into_iter()
        .enumerate()
    {
        if view.textures[slot].is_none() {
            if let Some(source) = source {
                view.textures[slot] = Some(ctx.load_texture(
                    format!("landmark_pane_{slot}"),
                    source.image.clone(),
                    TextureOptions::LINEAR,
                ));
            }
        }
    }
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

/// Radians of orbit per screen point dragged across the render pane: half a turn across about 600
/// points, as in the 3D view.
const ORBIT_RAD_PER_POINT: f32 = std::f32::consts::PI / 600.0;

/// The guidance line and the face diagram.
fn guide_ui(ui: &mut egui::Ui, doc: &Document, view: &ViewState) {
    ui.horizontal(|ui| {
        let (rect, _) = ui.allocate_exact_size(EVec2::new(64.0, GUIDE_HEIGHT - 10.0), egui::Sense::hover());
        let next = doc.next_to_place();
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
                    if pane_mode(&doc.session, view.scan_pane_choice) == ScanPaneMode::Render {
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
fn table_ui(ui: &mut egui::Ui, doc: &Document) {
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
                    match doc.landmarks.side(side).picks[index] {
                        Some(p) => ui.monospace(format!(
                            "({:6.1}, {:6.1}) -> ({:7.2}, {:7.2}, {:7.2})",
                            p.pixel.x,
                            p.pixel.y,
                            p.point().x,
                            p.point().y,
                            p.point().z
                        )),
                        None => ui.weak("-"),
                    };
                }
                ui.end_row();
            }
        });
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
