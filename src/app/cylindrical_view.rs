//! The Cylindrical tab: the paper's own view of the local stage (§3.3, Figs. 4c/g and 6). Both meshes
//! in the (u, v) plane of Eq. 17, the scan's triangles shaded by how squarely they face the cylinder's
//! rays (or in its colours), the generic's wireframe after the global stage over them, the landmarks and
//! the key points of Eqs. 2–3. Hovering a generic vertex shows the scan triangle it matched and the
//! layer it took, or why it is unmatched; a click selects it in the 3D view. Wheel zooms about the
//! pointer, a drag pans, a double click frames the generic again.

use std::sync::Arc;

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke};
use glam::Vec2;

use super::cylinder_chart::CylinderChart;
use super::document::Document;
use super::image_pane::MARKER_COLORS;
use super::legend::paint_legend;
use crate::adapt::local::VertexMatch;

/// The tab's own state: its chart (for the fit it was made from), zoom and pan, the hovered vertex.
#[derive(Default)]
pub struct CylindricalView {
    /// The chart and the address of the fit it shows.
    pub chart: Option<(usize, Arc<CylinderChart>)>,
    /// Chart point at the view's centre and screen points per chart unit; `None`: frame the generic.
    pub framing: Option<(Vec2, f32)>,
    /// The generic vertex under the pointer.
    pub hovered: Option<usize>,
    /// The scan's texture, uploaded once per scan (by the image's address).
    pub texture: Option<(usize, egui::TextureHandle)>,
    /// The last frame's rectangle, centre and scale, for `on_screen`.
    last_frame: Option<(Rect, Vec2, f32)>,
}

impl CylindricalView {
    /// Where the last frame drew chart point `uv`, in window points (for tests and scripted clicks).
    pub fn on_screen(&self, uv: Vec2) -> Option<Pos2> {
        self.last_frame
            .map(|(rect, centre, scale)| to_screen(uv, rect, centre, scale))
    }

    /// The chart shown, if any.
    pub fn chart(&self) -> Option<&CylinderChart> {
        self.chart.as_ref().map(|(_, c)| c.as_ref())
    }
}

/// The generic wireframe's colour.
const WIRE: Color32 = Color32::from_rgba_premultiplied(40, 170, 200, 170);
/// Unmatched vertices: grey where there is no scan, orange where its layers are far, magenta where the
/// match made a fold.
const NO_SCAN: Color32 = Color32::from_gray(150);
const FAR_LAYERS: Color32 = Color32::from_rgb(240, 150, 40);
const INCONSISTENT: Color32 = Color32::from_rgb(230, 60, 200);
/// Key points (Fig. 4d/h).
const KEY_POINT: Color32 = Color32::from_rgb(70, 220, 90);
/// The hovered vertex and its scan triangle.
const HOVER: Color32 = Color32::from_rgb(255, 230, 80);

/// The Cylindrical tab for the document's last fit: its chart is made once per fit, and a click selects
/// the vertex (`selected`, which the 3D view marks).
pub fn cylindrical_tab_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    state: &mut CylindricalView,
    selected: &mut Option<usize>,
) {
    let fit = doc.output.as_ref().and_then(|o| o.adapted.clone());
    let scan = doc
        .session
        .meshes
        .as_ref()
        .map(|m| (m.scan.clone(), m.scan_texture.clone()));
    match (&fit, &scan) {
        (Some(adapted), Some((mesh, _))) => {
            let key = Arc::as_ptr(adapted) as usize;
            if state.chart.as_ref().map(|(k, _)| *k) != Some(key) {
                let chart = CylinderChart::new(adapted, mesh.clone());
                state.chart = Some((key, Arc::new(chart)));
                state.hovered = None;
            }
        }
        _ => state.chart = None,
    }
    let texture = scan.as_ref().and_then(|(_, t)| t.as_ref());
    if let Some(vertex) = cylindrical_ui(ui, state, texture) {
        *selected = Some(vertex);
    }
    if let Some(vertex) = *selected {
        ui.painter().text(
            ui.max_rect().left_bottom() + egui::vec2(10.0, -10.0),
            egui::Align2::LEFT_BOTTOM,
            format!("vertex {vertex} selected: marked in the 3D view"),
            egui::FontId::proportional(13.0),
            Color32::from_gray(225),
        );
    }
}

/// What a hover says about generic vertex `index`.
pub fn describe(index: usize, m: Option<&VertexMatch>) -> String {
    match m {
        Some(VertexMatch::Matched {
            triangle,
            layer,
            layers,
        }) => match layers {
            1 => format!("vertex {index}: on scan triangle {triangle} (the only layer its ray meets)"),
            n => format!(
                "vertex {index}: on scan triangle {triangle}, layer {} of {n} from outside",
                layer + 1
            ),
        },
        Some(VertexMatch::NoScan) => format!(
            "vertex {index}: unmatched, no scan under it (a hole or past the scan's edge); filled"
        ),
        Some(VertexMatch::FarLayers { layers }) => format!(
            "vertex {index}: unmatched, its ray meets {layers} layer(s), none near the vertex \
             (another part of the face); filled"
        ),
        Some(VertexMatch::Inconsistent) => format!(
            "vertex {index}: unmatched, its match folded a triangle its neighbours keep sound; filled"
        ),
        None => format!("vertex {index}"),
    }
}

/// The tab, for `chart`; `scan_image` is the scan's texture where it has one. Returns the generic
/// vertex clicked.
pub fn cylindrical_ui(
    ui: &mut egui::Ui,
    state: &mut CylindricalView,
    scan_image: Option<&Arc<image::RgbaImage>>,
) -> Option<usize> {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::from_gray(24));
    let Some((_, chart)) = state.chart.clone() else {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "Run the pipeline: this view shows its local stage in the cylinder's (u, v) plane",
            egui::FontId::proportional(14.0),
            ui.visuals().weak_text_color(),
        );
        return None;
    };
    let bounds = chart.generic_bounds()?;
    // Framing: the generic's chart with a margin, until the user zooms or pans.
    let (mut centre, mut scale) = state.framing.unwrap_or_else(|| {
        let size = (bounds.1 - bounds.0).max(Vec2::splat(1e-6));
        let scale = (rect.width() / size.x).min(rect.height() / size.y) * 0.9;
        ((bounds.0 + bounds.1) * 0.5, scale)
    });
    if response.double_clicked() {
        state.framing = None;
        return None;
    }
    if response.dragged() {
        let d = response.drag_delta();
        centre -= Vec2::new(d.x, -d.y) / scale;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if let (true, Some(p)) = (scroll != 0.0, response.hover_pos()) {
            let before = to_chart(p, rect, centre, scale);
            scale *= (scroll * 0.002).exp();
            let after = to_chart(p, rect, centre, scale);
            centre += before - after;
        }
    }
    if response.dragged() || ui.input(|i| i.smooth_scroll_delta.y) != 0.0 {
        state.framing = Some((centre, scale));
    }
    state.last_frame = Some((rect, centre, scale));
    let screen = |uv: Vec2| to_screen(uv, rect, centre, scale);

    painter.add(scan_mesh(&chart, &screen, state, ui.ctx(), scan_image));
    // The generic's wireframe after the global stage.
    let stroke = Stroke::new(1.0, WIRE);
    let mut wire = Vec::with_capacity(chart.generic_edges.len());
    for &[a, b] in &chart.generic_edges {
        let (pa, pb) = (
            screen(chart.generic_uv[a as usize]),
            screen(chart.generic_uv[b as usize]),
        );
        if rect.contains(pa) || rect.contains(pb) {
            wire.push(Shape::line_segment([pa, pb], stroke));
        }
    }
    painter.extend(wire);
    for (i, m) in chart.matches.iter().enumerate() {
        let color = match m {
            VertexMatch::Matched { .. } => continue,
            VertexMatch::NoScan => NO_SCAN,
            VertexMatch::FarLayers { .. } => FAR_LAYERS,
            VertexMatch::Inconsistent => INCONSISTENT,
        };
        painter.circle_filled(screen(chart.generic_uv[i]), 2.0, color);
    }
    // Landmarks: the scan's filled, the generic's (after the global stage) as rings; key points green.
    for (k, color) in MARKER_COLORS.iter().enumerate() {
        painter.circle_filled(screen(chart.landmarks[0][k]), 5.0, *color);
        painter.circle_stroke(screen(chart.landmarks[1][k]), 7.0, Stroke::new(2.0, *color));
    }
    for k in 0..4 {
        painter.circle_filled(screen(chart.key_points[0][k]), 4.0, KEY_POINT);
        painter.circle_stroke(
            screen(chart.key_points[1][k]),
            6.0,
            Stroke::new(2.0, KEY_POINT),
        );
    }

    // Hover: the vertex under the pointer, its scan triangle and what became of it.
    state.hovered = response.hover_pos().and_then(|p| {
        let uv = to_chart(p, rect, centre, scale);
        chart.vertex_near(uv, 8.0 / scale)
    });
    if let Some(i) = state.hovered {
        if let Some(VertexMatch::Matched { triangle, .. }) = chart.matches.get(i) {
            if let Some(t) = chart.scan.triangles.get(*triangle as usize) {
                let corners: Vec<Pos2> = t
                    .iter()
                    .map(|&v| screen(chart.scan_uv[v as usize]))
                    .collect();
                painter.add(Shape::closed_line(corners, Stroke::new(2.0, HOVER)));
            }
        }
        painter.circle_stroke(screen(chart.generic_uv[i]), 5.0, Stroke::new(2.0, HOVER));
        let text = describe(i, chart.matches.get(i));
        if let Some(p) = response.hover_pos() {
            let galley =
                painter.layout_no_wrap(text, egui::FontId::proportional(13.0), Color32::WHITE);
            let at = p + egui::vec2(14.0, 10.0);
            painter.rect_filled(
                Rect::from_min_size(at, galley.size()).expand(4.0),
                3.0,
                Color32::from_black_alpha(210),
            );
            painter.galley(at, galley, Color32::WHITE);
        }
    }
    legend(&painter, rect, &chart);
    response.clicked().then_some(state.hovered).flatten()
}

/// The scan's projected triangles as one mesh: textured where it has a texture, else in its vertex
/// colours, else grey; each shaded by how squarely it faces the cylinder's rays.
fn scan_mesh(
    chart: &CylinderChart,
    screen: &impl Fn(Vec2) -> Pos2,
    state: &mut CylindricalView,
    ctx: &egui::Context,
    image: Option<&Arc<image::RgbaImage>>,
) -> Shape {
    let scan = &chart.scan;
    let texture = match (image, &scan.uvs) {
        (Some(image), Some(_)) => {
            let key = Arc::as_ptr(image) as usize;
            if state.texture.as_ref().map(|(k, _)| *k) != Some(key) {
                let size = [image.width() as usize, image.height() as usize];
                let color = egui::ColorImage::from_rgba_unmultiplied(size, image.as_raw());
                let handle =
                    ctx.load_texture("cylindrical_scan", color, egui::TextureOptions::LINEAR);
                state.texture = Some((key, handle));
            }
            state.texture.as_ref().map(|(_, h)| h.id())
        }
        _ => None,
    };
    let mut mesh = match texture {
        Some(id) => egui::Mesh::with_texture(id),
        None => egui::Mesh::default(),
    };
    mesh.vertices.reserve(scan.positions.len());
    for (v, &uv) in chart.scan_uv.iter().enumerate() {
        let shade = 0.35 + 0.65 * chart.scan_shade[v];
        let base = match (texture, &scan.colors) {
            (Some(_), _) => [255.0; 3],
            (None, Some(colors)) => {
                let c = colors[v];
                [c.x * 255.0, c.y * 255.0, c.z * 255.0]
            }
            (None, None) => [200.0, 190.0, 180.0],
        };
        let color = Color32::from_rgb(
            (base[0] * shade) as u8,
            (base[1] * shade) as u8,
            (base[2] * shade) as u8,
        );
        let tex = match (texture, &scan.uvs) {
            (Some(_), Some(uvs)) => egui::pos2(uvs[v].x, 1.0 - uvs[v].y),
            _ => egui::Pos2::ZERO,
        };
        mesh.vertices.push(egui::epaint::Vertex {
            pos: screen(uv),
            uv: tex,
            color,
        });
    }
    mesh.indices.extend_from_slice(&chart.scan_triangles);
    Shape::mesh(mesh)
}

/// What the colours mean, in the view's top left corner.
fn legend(painter: &egui::Painter, rect: Rect, chart: &CylinderChart) {
    let unmatched = |f: fn(&VertexMatch) -> bool| chart.matches.iter().filter(|m| f(m)).count();
    let rows = [
        (
            WIRE,
            "generic skin after the global stage (Eqs. 4-16)".to_owned(),
        ),
        (
            KEY_POINT,
            "key points (Eqs. 2-3): scan filled, generic ringed".to_owned(),
        ),
        (
            NO_SCAN,
            format!(
                "unmatched, no scan under it: {}",
                unmatched(|m| matches!(m, VertexMatch::NoScan))
            ),
        ),
        (
            FAR_LAYERS,
            format!(
                "unmatched, layers far from the vertex: {}",
                unmatched(|m| matches!(m, VertexMatch::FarLayers { .. }))
            ),
        ),
        (
            INCONSISTENT,
            format!(
                "unmatched, a fold: {}",
                unmatched(|m| matches!(m, VertexMatch::Inconsistent))
            ),
        ),
    ];
    paint_legend(
        painter,
        rect.left_top() + egui::vec2(10.0, 10.0),
        640.0,
        "Eq. 17: u = angle about the cylinder's axis (across), v = height (up); the scan shaded by \
         how squarely it faces the rays",
        &rows,
    );
}

/// Chart point -> screen point (v up).
fn to_screen(uv: Vec2, rect: Rect, centre: Vec2, scale: f32) -> Pos2 {
    let d = (uv - centre) * scale;
    rect.center() + egui::vec2(d.x, -d.y)
}

/// Screen point -> chart point.
fn to_chart(p: Pos2, rect: Rect, centre: Vec2, scale: f32) -> Vec2 {
    let d = p - rect.center();
    centre + Vec2::new(d.x, -d.y) / scale
}
