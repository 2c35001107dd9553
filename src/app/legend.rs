//! A legend over a view: a title and rows of a coloured dot and a line of text, on a dark box.

use egui::{Color32, Pos2, Rect};

/// Height of one row, points.
const ROW: f32 = 18.0;

/// Paints the legend `title` with `rows` at `top_left`, `width` points wide.
pub fn paint_legend(
    painter: &egui::Painter,
    top_left: Pos2,
    width: f32,
    title: &str,
    rows: &[(Color32, String)],
) {
    painter.rect_filled(
        Rect::from_min_size(
            top_left - egui::vec2(6.0, 4.0),
            egui::vec2(width, 8.0 + ROW * (rows.len() + 1) as f32),
        ),
        4.0,
        Color32::from_black_alpha(170),
    );
    let font = egui::FontId::proportional(13.0);
    let text = Color32::from_gray(230);
    painter.text(top_left, egui::Align2::LEFT_TOP, title, font.clone(), text);
    let mut at = top_left;
    for (color, line) in rows {
        at.y += ROW;
        painter.circle_filled(at + egui::vec2(5.0, 8.0), 4.5, *color);
        painter.text(
            at + egui::vec2(16.0, 1.0),
            egui::Align2::LEFT_TOP,
            line,
            font.clone(),
            text,
        );
    }
}
