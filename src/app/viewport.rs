//! The 3D view tab: the `render` module's `SceneRenderer` draws the scan, the generic and the adapted
//! skin (at the stage the Pipeline panel's selector shows) into its own colour + depth target, which is
//! registered with egui-wgpu as a native texture and shown as an image. Orbit (left or middle drag),
//! pan (right drag, Shift + middle drag), wheel zoom about the cursor, Home/F frames everything,
//! 1 / 3 / 7 front, side and top.

use std::sync::Arc;

use egui::{Color32, Sense};
use glam::{Vec2, Vec3};

use super::command::Command;
use super::document::Document;
use super::gizmo::{gizmo_input, gizmo_overlay};
use super::gizmo_math::ViewProjection;
use super::heatmap::{FitHeat, FitIssues};
use super::jobs::Jobs;
use super::legend::paint_legend;
use super::muscle_overlay::{
    pick_muscle, FIG7_ATTACHMENT, FIG7_FIBRE, FIG7_INSERTION, FIG7_SKIN, FIG7_SPHINCTER,
};
use super::posing::{animating, posed_jaw, posing_controls};
use super::scan_view::scan_bvh;
use super::shortcuts;
use super::state::ShownStage;
use super::state::SidePanel;
use super::view_scene::{scene_for, SceneInputs, ADAPTED_SKIN};
use super::view_state::ViewState;
use super::viewport_state::{AdaptedStyle, MuscleColors, ScanStyle, ViewportGpu};
use crate::adapt::landmarks::locate_by_ray;
use crate::geom::quality::flipped_triangle_ids;
use crate::geom::TriMesh;
use crate::model::keypoints::{iod, KeyPoints};
use crate::render::context::msaa_samples;
use crate::render::scene::BACKGROUND;
use crate::render::{Camera, Projection, Scene, Surface, ViewPreset, ViewTarget};

/// This frame's scene, from the document, the simulation and the view.
pub fn build_scene(doc: &Document, jobs: &Jobs, view: &mut ViewState) -> Scene {
    let Some(meshes) = doc.session.meshes.clone() else {
        return Scene {
            background: BACKGROUND,
            ..Scene::default()
        };
    };
    let parts_model = match (view.shown, &doc.output) {
        (ShownStage::Generic, _) => Some(meshes.generic.clone()),
        (ShownStage::Muscles, Some(_)) => doc.adapted_model(),
        _ => None,
    };
    // Coloured by what poses the face: the sliders, or the timeline at its playhead.
    let contractions = if animating(view) {
        posing_controls(doc, jobs, view)
            .map(|c| c.contractions)
            .unwrap_or_default()
    } else {
        Vec::new()
    };
    let jaw = posed_jaw(jobs, view);
    let skin = shown_skin(doc, jobs, view);
    let inputs = SceneInputs {
        meshes: &meshes,
        shown: view.shown,
        skin,
        parts_model,
        jaw,
        contractions,
        landmarks: doc.landmarks.scan.picks.map(|p| p.map(|p| p.point())),
        baked_albedo: jobs.skin_bake.shown().map(|b| b.image.clone()),
        key_points: doc.landmarks.scan.points().map(|l| {
            let k = KeyPoints::from_landmarks(&l);
            [k.right_eye, k.left_eye, k.centre, k.mouth]
        }),
        marked_vertex: view
            .view3d
            .selected_vertex
            .and_then(|i| skin.and_then(|(_, s)| s.get(i).copied())),
    };
    // The skin borrowed from the document and the jobs ends here: the scene owns what it draws.
    let mut scene = scene_for(&inputs, &mut view.view3d);
    // The heat map replaces the skin's colours; the gizmo goes over everything.
    if let Some(heat) = heat_mesh(doc, view, &meshes) {
        if let Some(skin) = scene.meshes.iter_mut().find(|m| m.name == ADAPTED_SKIN) {
            skin.mesh = heat;
            skin.style.surface = Surface::VertexColored;
        }
    }
    let (gizmo_lines, gizmo_points) = gizmo_overlay(doc, view);
    scene.lines.extend(gizmo_lines);
    scene.points.extend(gizmo_points);
    scene
}

/// The shown skin coloured by its distance to the scan, when the heatmap is chosen and the skin is in
/// the scan's frame (a stage of a fit, not the generic in its own).
fn heat_mesh(
    doc: &Document,
    view: &mut ViewState,
    meshes: &super::session::SessionMeshes,
) -> Option<Arc<TriMesh>> {
    if view.view3d.adapted_style != AdaptedStyle::Heatmap || view.shown == ShownStage::Generic {
        return None;
    }
    let (key, _, skin) = view.view3d.skin.clone()?;
    if let Some((k, _, mesh)) = &view.view3d.heat {
        if *k == key {
            return Some(mesh.clone());
        }
    }
    let bvh = scan_bvh(&doc.session, &mut view.view3d)?;
    let iod = doc
        .output
        .as_ref()
        .and_then(|o| o.model.as_ref())
        .and_then(|m| {
            let eyes = &m.rig.eyes;
            Some(iod(
                Vec3::from(eyes.first()?.centre),
                Vec3::from(eyes.get(1)?.centre),
            ))
        })
        .unwrap_or(0.0);
    let mut heat = FitHeat::measure(&skin.positions, &bvh, iod);
    // Unmatched vertices and flipped triangles belong to the local stage and what follows it.
    if let (Some(out), ShownStage::Local | ShownStage::Muscles) = (&doc.output, view.shown) {
        let matched = out.adapted.as_ref().map(|a| &a.stages.matched);
        let global = &out.stage_positions[0];
        let g = &meshes.generic;
        if let (Some(matched), [re, le, ..]) = (matched, g.rig.eyes.as_slice()) {
            if matched.len() == skin.positions.len() && global.len() == skin.positions.len() {
                let flipped = flipped_triangle_ids(&skin.triangles, global, &skin.positions)
                    .map(|t| t as u32)
                    .collect();
                heat.issues = FitIssues::of(
                    matched,
                    flipped,
                    &heat.distances,
                    &g.skin.positions,
                    (Vec3::from(re.centre), Vec3::from(le.centre)),
                );
            }
        }
    }
    let mut colored = (*skin).clone();
    colored.colors = Some(heat.colors(&skin.triangles));
    let colored = Arc::new(colored);
    view.view3d.heat = Some((key, Arc::new(heat), colored.clone()));
    Some(colored)
}

/// The heatmap's figures, while it is shown.
pub fn fit_heat(view: &ViewState) -> Option<Arc<FitHeat>> {
    let (key, _, _) = view.view3d.skin.as_ref()?;
    match &view.view3d.heat {
        Some((k, heat, _)) if k == key && view.view3d.adapted_style == AdaptedStyle::Heatmap => {
            Some(heat.clone())
        }
        _ => None,
    }
}

/// The heatmap's legend (colour bar in scan units and % IOD) and the distance histogram, in the view's
/// lower right corner.
fn heat_legend_ui(ui: &egui::Ui, view: &ViewState, rect: egui::Rect) {
    let Some(heat) = fit_heat(view) else {
        return;
    };
    egui::Area::new(ui.scope_id().with("heat_legend"))
        .fixed_pos(rect.right_bottom() - egui::vec2(300.0, 270.0))
        .order(egui::Order::Foreground)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_width(272.0);
                ui.strong("Fit: distance to the scan");
                let (bar, _) = ui.allocate_exact_size(egui::vec2(272.0, 14.0), Sense::hover());
                let steps = 68;
                for i in 0..steps {
                    let t = i as f32 / (steps - 1) as f32;
                    let c = super::heatmap::heat_color(t);
                    let x0 = bar.left() + bar.width() * i as f32 / steps as f32;
                    let x1 = bar.left() + bar.width() * (i + 1) as f32 / steps as f32;
                    ui.painter().rect_filled(
                        egui::Rect::from_x_y_ranges(x0..=x1, bar.y_range()),
                        0.0,
                        Color32::from_rgb(
                            (c.x * 255.0) as u8,
                            (c.y * 255.0) as u8,
                            (c.z * 255.0) as u8,
                        ),
                    );
                }
                ui.horizontal(|ui| {
                    ui.monospace("0");
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                        ui.monospace(format!(
                            "{:.2} ({:.1}% IOD)",
                            heat.scale,
                            heat.percent_iod(heat.scale)
                        ));
                    });
                });
                ui.monospace(format!(
                    "mean {:.2} ({:.2}% IOD)  max {:.2}",
                    heat.mean,
                    heat.percent_iod(heat.mean),
                    heat.max
                ));
                let issues = &heat.issues;
                if !issues.worst_areas.is_empty() {
                    let worst: Vec<String> = issues
                        .worst_areas
                        .iter()
                        .take(3)
                        .map(|(a, d, u)| match u {
                            0 => format!("{a} {:.1}%", heat.percent_iod(*d)),
                            u => format!("{a} {:.1}% ({u} unmatched)", heat.percent_iod(*d)),
                        })
                        .collect();
                    ui.label(format!("Worst areas (mean, % IOD): {}", worst.join("; ")));
                    ui.label(format!(
                        "{} unmatched vertices (grey), {} flipped triangles (magenta)",
                        issues.unmatched.len(),
                        issues.flipped.len()
                    ));
                }
                let bin = f64::from(heat.scale) / heat.histogram.len() as f64;
                let bars = heat
                    .histogram
                    .iter()
                    .enumerate()
                    .map(|(i, n)| {
                        let c = super::heatmap::heat_color(
                            (i as f32 + 0.5) / heat.histogram.len() as f32,
                        );
                        egui_plot::Bar::new((i as f64 + 0.5) * bin, f64::from(*n))
                            .width(bin * 0.9)
                            .fill(Color32::from_rgb(
                                (c.x * 255.0) as u8,
                                (c.y * 255.0) as u8,
                                (c.z * 255.0) as u8,
                            ))
                    })
                    .collect();
                egui_plot::Plot::new("fit_histogram")
                    .height(110.0)
                    .width(272.0)
                    .allow_zoom(false)
                    .allow_drag(false)
                    .allow_scroll(false)
                    .allow_boxed_zoom(false)
                    .show_grid(false)
                    .show(ui, |plot| {
                        plot.bar_chart(egui_plot::BarChart::new("vertices", bars))
                    });
            });
        });
}

/// Bounds of what the view frames: the scan, else the shown skin.
fn view_bounds(doc: &Document) -> Option<(Vec3, Vec3)> {
    let meshes = doc.session.meshes.as_ref()?;
    meshes
        .scan
        .bounds()
        .or_else(|| meshes.generic.skin.bounds())
}

/// The view's toolbar: display toggles and camera buttons.
fn viewport_toolbar_ui(ui: &mut egui::Ui, doc: &Document, view: &mut ViewState) {
    let bounds = view_bounds(doc);
    let view = &mut view.view3d;
    ui.horizontal_wrapped(|ui| {
        let scan_label = ui.label("Scan");
        egui::ComboBox::from_id_salt("scan_style")
            .selected_text(match view.scan_style {
                ScanStyle::Textured => "colour",
                ScanStyle::Shaded => "shaded",
                ScanStyle::Hidden => "hidden",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut view.scan_style, ScanStyle::Textured, "colour")
                    .on_hover_text("Its texture, else its vertex colours");
                ui.selectable_value(&mut view.scan_style, ScanStyle::Shaded, "shaded");
                ui.selectable_value(&mut view.scan_style, ScanStyle::Hidden, "hidden");
            })
            .response
            .labelled_by(scan_label.id);
        let adapted_label = ui.label("Adapted");
        egui::ComboBox::from_id_salt("adapted_style")
            .selected_text(match view.adapted_style {
                AdaptedStyle::Shaded => "shaded",
                AdaptedStyle::Textured => "textured",
                AdaptedStyle::Wireframe => "wireframe",
                AdaptedStyle::Heatmap => "fit heatmap",
                AdaptedStyle::Hidden => "hidden",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut view.adapted_style, AdaptedStyle::Shaded, "shaded");
                ui.selectable_value(&mut view.adapted_style, AdaptedStyle::Textured, "textured");
                ui.selectable_value(
                    &mut view.adapted_style,
                    AdaptedStyle::Wireframe,
                    "wireframe",
                );
                ui.selectable_value(
                    &mut view.adapted_style,
                    AdaptedStyle::Heatmap,
                    "fit heatmap",
                );
                ui.selectable_value(&mut view.adapted_style, AdaptedStyle::Hidden, "hidden");
            })
            .response
            .labelled_by(adapted_label.id);
        ui.checkbox(&mut view.show_generic, "Generic");
        ui.checkbox(&mut view.show_landmarks, "Landmarks");
        ui.checkbox(&mut view.show_muscles, "Muscles")
            .on_hover_text(
                "Linear muscles attachment to insertion, sphincter ellipses; colour = activation",
            );
        ui.add_enabled(
            view.show_muscles,
            egui::Checkbox::new(&mut view.muscles_on_top, "x-ray"),
        )
        .on_hover_text("Draw the muscles over the skin instead of hidden by it");
        let colours_label = ui.label("colours");
        egui::ComboBox::from_id_salt("muscle_colors")
            .selected_text(match view.muscle_colors {
                MuscleColors::Activation => "activation",
                MuscleColors::Fig7 => "Fig. 7",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut view.muscle_colors,
                    MuscleColors::Activation,
                    "activation",
                )
                .on_hover_text("Blue at rest to red at full contraction");
                ui.selectable_value(&mut view.muscle_colors, MuscleColors::Fig7, "Fig. 7")
                    .on_hover_text(
                        "The paper's Fig. 7: insertions red, attachments green, sphincter \
                             points yellow, their skin points azure, fibres blue",
                    );
            })
            .response
            .labelled_by(colours_label.id);
        ui.checkbox(&mut view.show_key_points, "Key points")
            .on_hover_text("The key points of Eqs. 2-3 (eye centres, mid-eye, mouth) in green");
        ui.checkbox(&mut view.show_skull, "Skull")
            .on_hover_text("The skull and mandible as a layer under a translucent skin");
        ui.separator();
        for (label, preset) in [
            ("Front (1)", ViewPreset::Front),
            ("3/4", ViewPreset::ThreeQuarter),
            ("Side (3)", ViewPreset::Side),
            ("Top (7)", ViewPreset::Top),
        ] {
            if ui.button(label).clicked() {
                view.preset = Some(preset);
            }
        }
        let frame_all = ui
            .add(egui::Button::new("Frame all").shortcut_text(shortcuts::FRAME_ALL[1].name()))
            .clicked();
        if let (Some(camera), Some(bounds), true) = (view.camera.as_mut(), bounds, frame_all) {
            camera.frame(bounds);
        }
    });
}

/// The 3D view: its toolbar, the scene drawn on `render_state`'s device, navigation, muscle picking,
/// the Tune gizmo and clicks that place the scan's next landmark (pushed to `out`).
pub fn viewport_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    render_state: Option<&egui_wgpu::RenderState>,
    out: &mut Vec<Command>,
) {
    viewport_toolbar_ui(ui, doc, view);
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let Some(render_state) = render_state else {
        placeholder(ui, rect, "The 3D view needs the window's wgpu renderer");
        return;
    };
    let Some(bounds) = view_bounds(doc) else {
        placeholder(ui, rect, "Nothing to show: open a scan");
        return;
    };
    let ppp = ui.ctx().pixels_per_point();
    let size = (
        (rect.width() * ppp).round().max(1.0) as u32,
        (rect.height() * ppp).round().max(1.0) as u32,
    );
    let projection = view
        .view3d
        .camera
        .map(|camera| ViewProjection { camera, rect, size });
    // A grabbed gizmo axis holds the pointer: the view does not orbit under it.
    let gizmo_drag = gizmo_input(ui, doc, view, &response, projection.as_ref(), out);
    let camera = view
        .view3d
        .camera
        .get_or_insert_with(|| Camera::preset(ViewPreset::Front, bounds, Projection::Perspective));
    if let Some(preset) = view.view3d.preset.take() {
        camera.set_view(preset);
        camera.frame(bounds);
    }
    if gizmo_drag.is_none() {
        navigate(ui, &response, camera, bounds, rect, ppp, size);
    }
    view.view3d.last_size = Some(size);
    let camera = *camera;
    if animating(view) && response.hovered() && ui.input(|i| i.key_pressed(shortcuts::PLAY)) {
        if let Some(script) = &doc.anim.script {
            view.playback.toggle(script);
        }
    }
    let scene = build_scene(doc, jobs, view);
    match draw_view(view, render_state, &scene, &camera, size) {
        Ok(texture) => {
            ui.painter().image(
                texture,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                Color32::WHITE,
            );
            view.view3d.problem = None;
        }
        Err(message) => {
            placeholder(ui, rect, &message);
            view.view3d.problem = Some(message);
        }
    }
    ui.painter().text(
        rect.left_top() + egui::vec2(8.0, 6.0),
        egui::Align2::LEFT_TOP,
        format!("showing: {}", view.shown.label()),
        egui::FontId::proportional(14.0),
        Color32::from_gray(220),
    );
    view.view3d.last_view = Some((rect, camera));
    muscle_picking(ui, doc, jobs, view, &response);
    // A click on the scan (not on a muscle) places its next missing landmark.
    let on_scan = view.view3d.scan_style != ScanStyle::Hidden
        && view.view3d.hovered_muscle.is_none()
        && view.tune_drag.is_none();
    if let (true, true, Some(pos)) = (on_scan, response.clicked(), response.interact_pointer_pos())
    {
        let px = (pos - rect.min) * ppp;
        click_scan(doc, view, &camera, Vec2::new(px.x, px.y), size, pos, out);
    }
    if let Some((pointer, text)) = gizmo_drag {
        paint_tag(ui, pointer + egui::vec2(16.0, 10.0), text);
    }
    heat_legend_ui(ui, view, rect);
    let view = &view.view3d;
    if view.show_muscles && view.muscle_colors == MuscleColors::Fig7 {
        fig7_legend(ui, rect);
    }
}

/// A click at `pixel` of a `size` view seen by `camera`: the scan's next missing landmark where the
/// ray meets the scan (nothing when all six are placed or the ray misses).
fn click_scan(
    doc: &Document,
    view: &mut ViewState,
    camera: &Camera,
    pixel: Vec2,
    size: (u32, u32),
    screen: egui::Pos2,
    out: &mut Vec<Command>,
) {
    let Some(index) = doc.landmarks.scan.next_missing() else {
        return;
    };
    let (Some(bvh), Some(meshes)) = (
        scan_bvh(&doc.session, &mut view.view3d),
        doc.session.meshes.as_ref(),
    ) else {
        return;
    };
    let (origin, dir) = camera.ray_through_pixel(pixel, size);
    if let Ok(located) = locate_by_ray(&meshes.scan, &bvh, origin, dir) {
        out.push(Command::PlaceScanPoint {
            index,
            located,
            screen: Some(Vec2::new(screen.x, screen.y)),
        });
    }
}

/// Hovering a muscle's line names it beside the pointer; clicking it selects it in the Animate panel's
/// muscle list (a click elsewhere clears the selection).
fn muscle_picking(
    ui: &egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    response: &egui::Response,
) {
    let pointer = response.hover_pos().filter(|_| !response.dragged());
    let projection = view.view3d.last_projection();
    let hovered = match (pointer, projection, view.view3d.show_muscles) {
        (Some(pos), Some(projection), true) => {
            pick_muscle(&view.view3d.muscle_shapes, Vec2::new(pos.x, pos.y), |p| {
                projection.point(p)
            })
        }
        _ => None,
    };
    view.view3d.hovered_muscle = hovered;
    if response.clicked() && view.view3d.show_muscles {
        view.view3d.selected_muscle = hovered;
        if hovered.is_some() {
            view.side_panel = super::state::SidePanel::Animate;
            view.view3d.scroll_to_muscle = true;
        }
    }
    let (Some(index), Some(pos)) = (hovered, pointer) else {
        return;
    };
    let Some(shape) = view.view3d.muscle_shapes.iter().find(|s| s.index == index) else {
        return;
    };
    let activation = if animating(view) {
        posing_controls(doc, jobs, view)
            .ok()
            .and_then(|c| c.contractions.get(index).copied())
            .unwrap_or(0.0)
    } else {
        0.0
    };
    let text = format!("{}  {:.0}%", shape.name, activation * 100.0);
    paint_tag(ui, pos + egui::vec2(14.0, -22.0), text);
}

/// Draws `scene` into the view's target (made or resized as needed) and returns its egui texture.
fn draw_view(
    view: &mut ViewState,
    rs: &egui_wgpu::RenderState,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
) -> Result<egui::TextureId, String> {
    let device = &rs.device;
    if view.view3d.gpu.is_none() {
        let samples = msaa_samples(&rs.adapter);
        let target = ViewTarget::new(device, samples, size).map_err(|e| e.to_string())?;
        let texture = rs.renderer.write().register_native_texture(
            device,
            &target.display_view(),
            wgpu::FilterMode::Linear,
        );
        view.view3d.gpu = Some(ViewportGpu { target, texture });
    }
    let gpu = view
        .view3d
        .gpu
        .as_mut()
        .ok_or_else(|| "the 3D view has no GPU target".to_owned())?;
    if gpu.target.resize(device, size).map_err(|e| e.to_string())? {
        rs.renderer.write().update_egui_texture_from_wgpu_texture(
            device,
            &gpu.target.display_view(),
            wgpu::FilterMode::Linear,
            gpu.texture,
        );
    }
    gpu.target
        .draw(device, &rs.queue, scene, camera)
        .map_err(|e| e.to_string())?;
    Ok(gpu.texture)
}

/// Orbit, pan, zoom and the view keys, from this frame's input over the view.
fn navigate(
    ui: &egui::Ui,
    response: &egui::Response,
    camera: &mut Camera,
    bounds: (Vec3, Vec3),
    rect: egui::Rect,
    ppp: f32,
    size: (u32, u32),
) {
    let delta = response.drag_delta() * ppp;
    let delta = Vec2::new(delta.x, delta.y);
    let shift = ui.input(|i| i.modifiers.shift);
    let pan = response.dragged_by(egui::PointerButton::Secondary)
        || (shift && response.dragged_by(egui::PointerButton::Middle));
    if pan {
        camera.pan_pixels(delta, size);
    } else if response.dragged_by(egui::PointerButton::Primary)
        || response.dragged_by(egui::PointerButton::Middle)
    {
        // Half a turn across the view's width feels like turning the head in the hand.
        let per_px = std::f32::consts::PI / size.0.max(1) as f32;
        camera.orbit(-delta.x * per_px, delta.y * per_px);
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            if let Some(pointer) = response.hover_pos() {
                let px = (pointer - rect.min) * ppp;
                camera.zoom_to_pixel((-scroll * 0.002).exp(), Vec2::new(px.x, px.y), size);
            }
        }
        let (frame_all, front, side, top) = ui.input(|i| {
            (
                shortcuts::FRAME_ALL.iter().any(|k| i.key_pressed(*k)),
                i.key_pressed(shortcuts::VIEW_FRONT),
                i.key_pressed(shortcuts::VIEW_SIDE),
                i.key_pressed(shortcuts::VIEW_TOP),
            )
        });
        for (pressed, preset) in [
            (front, ViewPreset::Front),
            (side, ViewPreset::Side),
            (top, ViewPreset::Top),
        ] {
            if pressed {
                camera.set_view(preset);
                camera.frame(bounds);
            }
        }
        if frame_all {
            camera.frame(bounds);
        }
    }
}

/// A label on a dark box with its top left at `at`, over the view: what the pointer is over or doing.
fn paint_tag(ui: &egui::Ui, at: egui::Pos2, text: String) {
    let painter = ui.painter();
    let galley = painter.layout_no_wrap(text, egui::FontId::proportional(13.0), Color32::WHITE);
    painter.rect_filled(
        egui::Rect::from_min_size(at, galley.size()).expand(4.0),
        3.0,
        Color32::from_black_alpha(210),
    );
    painter.galley(at, galley, Color32::WHITE);
}

/// A dark box with a message in place of the view.
fn placeholder(ui: &egui::Ui, rect: egui::Rect, text: &str) {
    ui.painter().rect_filled(rect, 0.0, Color32::from_gray(28));
    ui.painter().text(
        rect.center(),
        egui::Align2::CENTER_CENTER,
        text,
        egui::FontId::proportional(14.0),
        ui.visuals().weak_text_color(),
    );
}

/// The skin positions the 3D view shows, with a key that changes when they do: the posed skin while
/// animating, else the stage the selector shows (the generic's before a fit).
fn shown_skin<'a>(
    doc: &'a Document,
    jobs: &'a Jobs,
    view: &ViewState,
) -> Option<(usize, &'a [Vec3])> {
    let meshes = doc.session.meshes.as_ref()?;
    if view.side_panel == SidePanel::Animate {
        if let Some(runtime) = &jobs.anim_runtime {
            let (count, positions) = &runtime.posed;
            return Some((usize::MAX - *count, positions.as_slice()));
        }
    }
    let stage = match view.shown {
        ShownStage::Generic => None,
        ShownStage::Global => Some(0),
        ShownStage::Local => Some(1),
        ShownStage::Muscles => Some(2),
    };
    match (stage, &doc.output) {
        (Some(i), Some(out)) => {
            let positions = &out.stage_positions[i];
            Some((Arc::as_ptr(positions) as usize, positions.as_slice()))
        }
        _ => Some((0, meshes.generic.skin.positions.as_slice())),
    }
}

/// Fig. 7's legend, in the view's top right corner.
fn fig7_legend(ui: &egui::Ui, rect: egui::Rect) {
    let rows = [
        (FIG7_INSERTION, "insertion points (linear muscles)"),
        (FIG7_ATTACHMENT, "attachment points (linear muscles)"),
        (FIG7_SPHINCTER, "sphincter muscle points"),
        (FIG7_SKIN, "their points on the skin"),
        (FIG7_FIBRE, "central muscle fibres"),
    ]
    .map(|(c, text)| {
        let [r, g, b, _] = c.map(|v| (v * 255.0) as u8);
        (Color32::from_rgb(r, g, b), text.to_owned())
    });
    paint_legend(
        ui.painter(),
        rect.right_top() + egui::vec2(-250.0, 8.0),
        246.0,
        "Muscle points (Fig. 7)",
        &rows,
    );
}
