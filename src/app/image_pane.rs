//! One zoomable, pannable image pane of the Landmarks view: the image, colour-coded labelled markers,
//! a magnifier loupe under the cursor, and the pointer gestures turned into `PaneEvent`s.
//!
//! Gestures: left click places, left drag on a marker moves it, right click on a marker removes it,
//! wheel zooms about the cursor, middle or right drag pans, double click resets the view. On a pane
//! that can turn (the scan's render), middle or right drag and Alt + left drag orbit instead, and
//! Shift + middle or right drag pans.

use egui::{Color32, Pos2, Rect, Sense, Stroke, StrokeKind, TextureHandle, Vec2 as EVec2};
use glam::Vec2;

use super::state::landmark_label;

/// Marker colours, one per landmark in `LANDMARK_NAMES` order (eyes warm/cool pairs, mouth green/violet).
pub const MARKER_COLORS: [Color32; 6] = [
    Color32::from_rgb(255, 80, 80),
    Color32::from_rgb(255, 170, 40),
    Color32::from_rgb(60, 200, 255),
    Color32::from_rgb(70, 110, 255),
    Color32::from_rgb(80, 220, 100),
    Color32::from_rgb(210, 90, 255),
];

/// How close (screen points) the pointer must be to a marker to grab or remove it.
const GRAB_RADIUS: f32 = 10.0;

/// The pane's view: zoom and the image pixel at the pane's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaneView {
    /// Magnification relative to "fit the whole image".
    pub zoom: f32,
    /// The image pixel shown at the centre of the pane; `None` means the image centre.
    pub center: Option<Vec2>,
    /// The marker being dragged, if any.
    dragging: Option<usize>,
}

impl Default for PaneView {
    fn default() -> Self {
        Self {
            zoom: 1.0,
            center: None,
            dragging: None,
        }
    }
}

/// What the user did in a pane this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PaneEvent {
    /// A left click away from any marker, at this image pixel (and screen position).
    Click {
        /// Image pixel.
        pixel: Vec2,
        /// Screen position, for a message at the cursor.
        screen: Vec2,
    },
    /// A marker is being dragged to this pixel.
    Drag {
        /// Landmark index.
        index: usize,
        /// Image pixel under the pointer.
        pixel: Vec2,
        /// Screen position.
        screen: Vec2,
    },
    /// The drag of a marker ended (the place to record an undo step and run a full pipeline).
    DragEnd {
        /// Landmark index.
        index: usize,
    },
    /// Right click on a marker.
    Remove {
        /// Landmark index.
        index: usize,
    },
    /// A drag that turns the pane's view (panes with `PaneContent::orbits`), in screen points.
    Orbit {
        /// The pointer's movement this frame.
        delta: Vec2,
    },
}

/// Maps between image pixels and screen positions for one frame.
#[derive(Clone, Copy, Debug)]
pub struct PaneMapping {
    rect: Rect,
    scale: f32,
    center: Vec2,
}

impl PaneMapping {
    /// The mapping for an image of `size` pixels shown in `rect` with `view`.
    pub fn new(rect: Rect, size: [usize; 2], view: &PaneView) -> Self {
        let (w, h) = (size[0].max(1) as f32, size[1].max(1) as f32);
        let fit = (rect.width() / w).min(rect.height() / h);
        let center = view.center.unwrap_or(Vec2::new(w * 0.5, h * 0.5));
        Self {
            rect,
            scale: fit * view.zoom,
            center,
        }
    }

    /// Screen position of image pixel coordinates.
    pub fn to_screen(&self, pixel: Vec2) -> Pos2 {
        let d = (pixel - self.center) * self.scale;
        self.rect.center() + EVec2::new(d.x, d.y)
    }

    /// Image pixel coordinates under a screen position.
    pub fn to_pixel(&self, screen: Pos2) -> Vec2 {
        let d = screen - self.rect.center();
        self.center + Vec2::new(d.x, d.y) / self.scale
    }

    /// Screen points per image pixel.
    pub fn scale(&self) -> f32 {
        self.scale
    }
}

/// Everything a pane draws.
pub struct PaneContent<'a> {
    /// The image as a texture.
    pub texture: &'a TextureHandle,
    /// Its size in pixels.
    pub size: [usize; 2],
    /// Marker pixels, one per landmark.
    pub markers: [Option<Vec2>; 6],
    /// The landmark the next click places on this pane, if any (drawn in the header).
    pub next: Option<usize>,
    /// The pane shows a render that can turn: the orbit gestures emit `PaneEvent::Orbit`.
    pub orbits: bool,
}

/// Draws the pane into `rect` and returns what the user did.
pub fn pane_ui(
    ui: &mut egui::Ui,
    id: egui::Id,
    rect: Rect,
    content: &PaneContent<'_>,
    view: &mut PaneView,
) -> Vec<PaneEvent> {
    let mut events = Vec::new();
    let response = ui.interact(rect, id, Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::from_gray(28));

    // Zoom about the cursor: the pixel under the pointer stays under it.
    if let Some(hover) = response.hover_pos() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            let before = PaneMapping::new(rect, content.size, view);
            let pixel = before.to_pixel(hover);
            view.zoom = (view.zoom * (scroll * 0.004).exp()).clamp(0.25, 40.0);
            let after = PaneMapping::new(rect, content.size, view);
            let d = hover - rect.center();
            view.center = Some(pixel - Vec2::new(d.x, d.y) / after.scale());
        }
    }
    if response.double_clicked() {
        *view = PaneView::default();
    }

    let map = PaneMapping::new(rect, content.size, view);
    let nearest = |pos: Pos2| -> Option<usize> {
        content
            .markers
            .iter()
            .enumerate()
            .filter_map(|(i, m)| m.map(|p| (i, map.to_screen(p).distance(pos))))
            .filter(|(_, d)| *d <= GRAB_RADIUS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    };

    let pointer = response.interact_pointer_pos();
    let (alt, shift) = ui.input(|i| (i.modifiers.alt, i.modifiers.shift));
    let side_drag = response.dragged_by(egui::PointerButton::Middle)
        || response.dragged_by(egui::PointerButton::Secondary);
    let orbit = content.orbits
        && ((side_drag && !shift) || (alt && response.dragged_by(egui::PointerButton::Primary)));
    if orbit {
        let d = response.drag_delta();
        if d != EVec2::ZERO {
            events.push(PaneEvent::Orbit {
                delta: Vec2::new(d.x, d.y),
            });
        }
    }
    // Alt + left drag orbits: it neither grabs a marker nor places one.
    let alt_primary = content.orbits && alt;
    if response.drag_started_by(egui::PointerButton::Primary) && !alt_primary {
        view.dragging = pointer.and_then(|p| {
            // The press position, not the position after the drag threshold.
            let press = ui.input(|i| i.pointer.press_origin()).unwrap_or(p);
            nearest(press)
        });
    }
    if response.dragged_by(egui::PointerButton::Primary) {
        if let (Some(index), Some(p)) = (view.dragging, pointer) {
            events.push(PaneEvent::Drag {
                index,
                pixel: map.to_pixel(p),
                screen: Vec2::new(p.x, p.y),
            });
        }
    }
    if response.drag_stopped() {
        if let Some(index) = view.dragging.take() {
            events.push(PaneEvent::DragEnd { index });
        }
    }
    if side_drag && !orbit {
        let d = response.drag_delta();
        view.center = Some(map.center - Vec2::new(d.x, d.y) / map.scale());
    }
    if response.clicked() && !alt_primary {
        if let Some(p) = pointer {
            if nearest(p).is_none() {
                events.push(PaneEvent::Click {
                    pixel: map.to_pixel(p),
                    screen: Vec2::new(p.x, p.y),
                });
            }
        }
    }
    if response.secondary_clicked() {
        if let Some(index) = pointer.and_then(nearest) {
            events.push(PaneEvent::Remove { index });
        }
    }

    // The image.
    let (w, h) = (content.size[0] as f32, content.size[1] as f32);
    let image_rect = Rect::from_two_pos(map.to_screen(Vec2::ZERO), map.to_screen(Vec2::new(w, h)));
    let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
    painter.image(content.texture.id(), image_rect, uv, Color32::WHITE);

    // Markers: a ring with a dot at the exact pixel and its number beside it, outward from the face's
    // midline (the eye corners sit close together); the name while the pointer is near.
    let hover = response.hover_pos();
    for (index, marker) in content.markers.iter().enumerate() {
        let Some(pixel) = marker else { continue };
        let at = map.to_screen(*pixel);
        let near = hover.is_some_and(|p| p.distance(at) <= GRAB_RADIUS * 2.0);
        let color = MARKER_COLORS[index];
        painter.circle_stroke(at, 6.0, Stroke::new(2.0, Color32::BLACK));
        painter.circle_stroke(at, 6.0, Stroke::new(1.5, color));
        painter.circle_filled(at, 1.5, color);
        let label = if near {
            format!("{} {}", index + 1, landmark_label(index))
        } else {
            format!("{}", index + 1)
        };
        let galley = painter.layout_no_wrap(label, egui::FontId::proportional(12.0), color);
        // The subject's right eye corners and mouth corner appear on the viewer's left: label them leftward.
        let left_of_pair = matches!(index, 0 | 1 | 4);
        let text_pos = if left_of_pair {
            at + EVec2::new(-9.0 - galley.size().x, -galley.size().y - 4.0)
        } else {
            at + EVec2::new(9.0, -galley.size().y - 4.0)
        };
        painter.rect_filled(
            Rect::from_min_size(text_pos, galley.size()).expand(2.0),
            3.0,
            Color32::from_black_alpha(170),
        );
        painter.galley(text_pos, galley, color);
    }

    // The loupe: 8× the current view around the cursor, with a crosshair at the pixel clicked.
    if let Some(hover) = response.hover_pos() {
        loupe(ui, rect, hover, &map, content);
    }
    events
}

/// Draws the magnifier beside the cursor (kept inside the pane).
fn loupe(ui: &egui::Ui, rect: Rect, hover: Pos2, map: &PaneMapping, content: &PaneContent<'_>) {
    const SIZE: f32 = 120.0;
    const MAGNIFY: f32 = 8.0;
    let (w, h) = (content.size[0].max(1) as f32, content.size[1].max(1) as f32);
    let pixel = map.to_pixel(hover);
    let half_pixels = SIZE * 0.5 / (map.scale() * MAGNIFY);
    let uv = Rect::from_min_max(
        Pos2::new((pixel.x - half_pixels) / w, (pixel.y - half_pixels) / h),
        Pos2::new((pixel.x + half_pixels) / w, (pixel.y + half_pixels) / h),
    );
    let mut origin = hover + EVec2::new(24.0, 24.0);
    if origin.x + SIZE > rect.right() {
        origin.x = hover.x - 24.0 - SIZE;
    }
    if origin.y + SIZE > rect.bottom() {
        origin.y = hover.y - 24.0 - SIZE;
    }
    let loupe_rect = Rect::from_min_size(origin, EVec2::splat(SIZE));
    let painter = ui.painter_at(rect);
    painter.rect_filled(loupe_rect, 0.0, Color32::from_gray(20));
    painter.image(content.texture.id(), loupe_rect, uv, Color32::WHITE);
    let c = loupe_rect.center();
    let cross = Stroke::new(1.0, Color32::from_rgb(255, 255, 0));
    painter.line_segment(
        [c - EVec2::new(10.0, 0.0), c + EVec2::new(10.0, 0.0)],
        cross,
    );
    painter.line_segment(
        [c - EVec2::new(0.0, 10.0), c + EVec2::new(0.0, 10.0)],
        cross,
    );
    painter.rect_stroke(
        loupe_rect,
        0.0,
        Stroke::new(1.0, Color32::from_gray(200)),
        StrokeKind::Outside,
    );
    let text = format!("{:.1}, {:.1} px", pixel.x, pixel.y);
    painter.text(
        loupe_rect.left_bottom() + EVec2::new(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        text,
        egui::FontId::monospace(11.0),
        Color32::from_rgb(255, 255, 0),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screen_and_pixel_mappings_are_inverse_at_any_zoom() {
        let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), EVec2::new(400.0, 300.0));
        let view = PaneView {
            zoom: 3.5,
            center: Some(Vec2::new(100.0, 80.0)),
            dragging: None,
        };
        let map = PaneMapping::new(rect, [512, 512], &view);
        let pixel = Vec2::new(123.25, 77.5);
        let back = map.to_pixel(map.to_screen(pixel));
        assert!((back - pixel).length() < 1e-3);
        // The centre pixel sits at the pane centre.
        assert!((map.to_screen(Vec2::new(100.0, 80.0)) - rect.center()).length() < 1e-3);
    }

    #[test]
    fn default_view_fits_the_whole_image() {
        let rect = Rect::from_min_size(Pos2::ZERO, EVec2::new(400.0, 200.0));
        let map = PaneMapping::new(rect, [100, 100], &PaneView::default());
        assert_eq!(map.to_screen(Vec2::new(0.0, 0.0)), Pos2::new(100.0, 0.0));
        assert_eq!(
            map.to_screen(Vec2::new(100.0, 100.0)),
            Pos2::new(300.0, 200.0)
        );
    }
}
