//! The 3D view tab: the `render` module's `SceneRenderer` draws the scan, the generic and the adapted
//! skin (at the stage the Pipeline panel's selector shows) into its own colour + depth target, which is
//! registered with egui-wgpu as a native texture and shown as an image. Orbit (left or middle drag),
//! pan (right drag, Shift + middle drag), wheel zoom about the cursor, Home/F frames everything,
//! 1 / 3 / 7 front, side and top.

use std::sync::Arc;

use egui::{Color32, Sense};
use glam::{Vec2, Vec3};

use super::editor::Editor;
use super::gizmo_math::ViewProjection;
use super::heatmap::{FitHeat, FitIssues};
use super::image_pane::MARKER_COLORS;
use super::muscle_overlay::{muscle_overlay, muscle_shapes, pick_muscle};
use super::shortcuts;
use super::state::ShownStage;
use super::viewport_state::{display_texture, AdaptedStyle, JawMeshes, ScanStyle, ViewportGpu};
use crate::geom::quality::flipped_triangle_ids;
use crate::geom::TriMesh;
use crate::render::context::msaa_samples;
use crate::render::scene::BACKGROUND;
use crate::render::{
    Camera, Depth, MeshStyle, OffscreenTarget, PointSet, Projection, Scene, SceneMesh,
    SceneRenderer, Surface, ViewPreset,
};

impl Editor {
    /// The skin positions the stage selector shows, with a key that changes when they do.
    fn shown_skin(&self) -> Option<(usize, &[Vec3])> {
        let meshes = self.doc.session.meshes.as_ref()?;
        if let Some(posed) = self.animated_skin() {
            return Some(posed);
        }
        let stage = match self.view.shown {
            ShownStage::Generic => None,
            ShownStage::Global => Some(0),
            ShownStage::Local => Some(1),
            ShownStage::Muscles => Some(2),
        };
        match (stage, &self.doc.output) {
            (Some(i), Some(out)) => {
                let positions = &out.stage_positions[i];
                Some((Arc::as_ptr(positions) as usize, positions.as_slice()))
            }
            _ => Some((0, meshes.generic.skin.positions.as_slice())),
        }
    }

    /// This frame's scene.
    pub(super) fn build_scene(&mut self) -> Scene {
        let mut scene = Scene {
            background: BACKGROUND,
            ..Scene::default()
        };
        let Some(meshes) = self.doc.session.meshes.clone() else {
            return scene;
        };
        let view = &self.view.view3d;
        // The scan.
        let scan_surface = match view.scan_style {
            ScanStyle::Textured if meshes.scan_texture.is_some() => Surface::Textured,
            ScanStyle::Textured if meshes.scan.colors.is_some() => Surface::VertexColored,
            ScanStyle::Hidden => Surface::Hidden,
            _ => Surface::Shaded(SCAN_CLAY),
        };
        let mut scan = SceneMesh::new(
            "scan",
            meshes.scan.clone(),
            MeshStyle {
                surface: scan_surface,
                ..MeshStyle::default()
            },
        );
        if let Some(texture) = &meshes.scan_texture {
            scan = scan.with_texture(texture.clone());
        }
        scene.meshes.push(scan);
        // The whole generic, in its own frame.
        if view.show_generic {
            let parts = self.view.view3d.generic_parts.get_or_insert_with(|| {
                crate::render::model_scene::model_scene(
                    &meshes.generic,
                    meshes.generic_albedo.clone(),
                )
                .meshes
                .into_iter()
                .map(|mut m| {
                    m.name = format!("generic {}", m.name);
                    m.style.alpha = 0.5;
                    m
                })
                .collect()
            });
            scene.meshes.extend(parts.iter().cloned());
        }
        // The skin at the shown stage.
        if let Some((key, positions)) = self.shown_skin() {
            let stale = !matches!(&self.view.view3d.skin, Some((k, s, _)) if *k == key && *s == self.view.shown);
            if stale && positions.len() == meshes.generic.skin.positions.len() {
                let mut skin = meshes.generic.skin.clone();
                skin.positions = positions.to_vec();
                skin.normals = None;
                self.view.view3d.skin = Some((key, self.view.shown, Arc::new(skin)));
            }
        }
        // Eyes and teeth: the generic's before a run, the adapted model's after the muscle stage.
        let parts_model = match (self.view.shown, &self.doc.output) {
            (ShownStage::Generic, _) => Some(meshes.generic.clone()),
            (ShownStage::Muscles, Some(_)) => self.adapted_model(),
            _ => None,
        };
        if let Some(model) = parts_model {
            let key = Arc::as_ptr(&model) as usize;
            if !matches!(&self.view.view3d.parts, Some((k, _)) if *k == key) {
                let parts = crate::render::model_scene::model_scene(&model, None)
                    .meshes
                    .into_iter()
                    .filter(|m| m.name != crate::render::model_scene::SKIN)
                    .map(|mut m| {
                        m.name = format!("model {}", m.name);
                        m
                    })
                    .collect();
                self.view.view3d.parts = Some((key, parts));
            }
            // The mandible and the lower teeth follow the posed jaw; the skull layer on demand.
            let jaw = self.posed_jaw().map(|(deg, t)| (deg.to_bits(), t));
            let show_skull = self.view.view3d.show_skull;
            let jaw_key = (key, jaw.map_or(0, |(bits, _)| bits), show_skull);
            if (jaw.is_some() || show_skull)
                && self.view.view3d.jaw_meshes.as_ref().map(|(k, _)| *k) != Some(jaw_key)
            {
                let t = jaw.map(|(_, t)| t);
                let meshes = JawMeshes {
                    mandible: show_skull.then(|| on_jaw(&model.jaw, t)),
                    teeth_lower: t.map(|t| on_jaw(&model.teeth_lower, Some(t))),
                };
                self.view.view3d.jaw_meshes = Some((jaw_key, meshes));
            }
            let (mandible, teeth_lower) = match &self.view.view3d.jaw_meshes {
                Some((k, m)) if *k == jaw_key => (m.mandible.clone(), m.teeth_lower.clone()),
                _ => (None, None),
            };
            if self.view.view3d.adapted_style != AdaptedStyle::Hidden {
                if let Some((_, parts)) = &self.view.view3d.parts {
                    let lower = format!("model {}", crate::render::model_scene::TEETH_LOWER);
                    for part in parts {
                        let mut part = part.clone();
                        if let (Some(moved), true) = (&teeth_lower, part.name == lower) {
                            part.mesh = moved.clone();
                        }
                        scene.meshes.push(part);
                    }
                }
            }
            if show_skull {
                if self.view.view3d.skull.as_ref().map(|(k, _)| *k) != Some(key) {
                    let skull =
                        SceneMesh::new("skull", Arc::new(model.skull.clone()), bone_style());
                    self.view.view3d.skull = Some((key, skull));
                }
                if let Some((_, skull)) = &self.view.view3d.skull {
                    scene.meshes.push(skull.clone());
                }
                if let Some(mandible) = mandible {
                    scene
                        .meshes
                        .push(SceneMesh::new("mandible", mandible, bone_style()));
                }
            }
            self.view.view3d.muscle_shapes.clear();
            if self.view.view3d.show_muscles {
                if let Some((_, skin)) = self.shown_skin() {
                    let depth = if self.view.view3d.muscles_on_top {
                        Depth::OnTop
                    } else {
                        Depth::Occluded
                    };
                    // Coloured by what poses the face: the sliders, or the timeline at its playhead.
                    let contractions = if self.animating() {
                        self.posing_controls()
                            .map(|c| c.contractions)
                            .unwrap_or_default()
                    } else {
                        Vec::new()
                    };
                    let shapes = muscle_shapes(&model, skin);
                    let highlight: Vec<usize> = [
                        self.view.view3d.hovered_muscle,
                        self.view.view3d.selected_muscle,
                    ]
                    .into_iter()
                    .flatten()
                    .collect();
                    let (lines, points) = muscle_overlay(&shapes, &contractions, &highlight, depth);
                    self.view.view3d.muscle_shapes = shapes;
                    scene.lines.extend(lines);
                    scene.points.extend(points);
                }
            }
        }
        let heat_mesh = self.heat_mesh(&meshes);
        let view = &self.view.view3d;
        if let Some((_, _, skin)) = &view.skin {
            let style = match view.adapted_style {
                AdaptedStyle::Heatmap if heat_mesh.is_some() => MeshStyle {
                    surface: Surface::VertexColored,
                    ..MeshStyle::default()
                },
                AdaptedStyle::Heatmap => MeshStyle {
                    surface: Surface::Shaded(ADAPTED_CLAY),
                    ..MeshStyle::default()
                },
                AdaptedStyle::Shaded => MeshStyle {
                    surface: Surface::Shaded(ADAPTED_CLAY),
                    ..MeshStyle::default()
                },
                AdaptedStyle::Textured
                    if meshes.generic_albedo.is_some() || self.jobs.skin_bake.shown().is_some() =>
                {
                    MeshStyle {
                        surface: Surface::Textured,
                        ..MeshStyle::default()
                    }
                }
                AdaptedStyle::Textured => MeshStyle {
                    surface: Surface::Shaded(ADAPTED_CLAY),
                    ..MeshStyle::default()
                },
                AdaptedStyle::Wireframe => MeshStyle {
                    surface: Surface::Hidden,
                    wireframe: Some(WIRE),
                    ..MeshStyle::default()
                },
                AdaptedStyle::Hidden => MeshStyle {
                    surface: Surface::Hidden,
                    ..MeshStyle::default()
                },
            };
            let mut style = style;
            if view.show_skull {
                // The skin turns translucent so the skull layer inside it shows.
                style.alpha = SKIN_OVER_SKULL_ALPHA;
            }
            let skin = heat_mesh.unwrap_or_else(|| skin.clone());
            let mut mesh = SceneMesh::new("adapted skin", skin, style);
            // The scan's colour baked onto the skin once there is a bake, the generic's before.
            let albedo = self.jobs.skin_bake.shown().map(|b| b.image.clone());
            if let Some(albedo) = albedo.or_else(|| meshes.generic_albedo.clone()) {
                mesh = mesh.with_texture(albedo);
            }
            scene.meshes.push(mesh);
        }
        let (gizmo_lines, gizmo_points) = self.gizmo_overlay();
        scene.lines.extend(gizmo_lines);
        scene.points.extend(gizmo_points);
        let view = &self.view.view3d;
        if view.show_landmarks {
            for (index, pick) in self.doc.landmarks.scan.picks.iter().enumerate() {
                if let Some(pick) = pick {
                    let c = MARKER_COLORS[index];
                    scene.points.push(PointSet {
                        positions: vec![pick.point],
                        color: [
                            f32::from(c.r()) / 255.0,
                            f32::from(c.g()) / 255.0,
                            f32::from(c.b()) / 255.0,
                            1.0,
                        ],
                        size_px: 10.0,
                        depth: Depth::OnTop,
                    });
                }
            }
        }
        scene
    }

    /// The shown skin coloured by its distance to the scan, when the heatmap is chosen and the skin is
    /// in the scan's frame (a stage of a fit, not the generic in its own).
    fn heat_mesh(&mut self, meshes: &super::session::SessionMeshes) -> Option<Arc<TriMesh>> {
        if self.view.view3d.adapted_style != AdaptedStyle::Heatmap
            || self.view.shown == ShownStage::Generic
        {
            return None;
        }
        let (key, _, skin) = self.view.view3d.skin.clone()?;
        if let Some((k, _, mesh)) = &self.view.view3d.heat {
            if *k == key {
                return Some(mesh.clone());
            }
        }
        let bvh = self.scan_bvh()?;
        let iod = self
            .doc
            .output
            .as_ref()
            .and_then(|o| o.model.as_ref())
            .and_then(|m| {
                let eyes = &m.rig.eyes;
                Some(Vec3::from(eyes.first()?.centre).distance(Vec3::from(eyes.get(1)?.centre)))
            })
            .unwrap_or(0.0);
        let mut heat = FitHeat::measure(&skin.positions, &bvh, iod);
        // Unmatched vertices and flipped triangles belong to the local stage and what follows it.
        if let (Some(out), ShownStage::Local | ShownStage::Muscles) =
            (&self.doc.output, self.view.shown)
        {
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
        self.view.view3d.heat = Some((key, Arc::new(heat), colored.clone()));
        Some(colored)
    }

    /// The heatmap's figures, while it is shown.
    pub fn fit_heat(&self) -> Option<Arc<FitHeat>> {
        let (key, _, _) = self.view.view3d.skin.as_ref()?;
        match &self.view.view3d.heat {
            Some((k, heat, _))
                if k == key && self.view.view3d.adapted_style == AdaptedStyle::Heatmap =>
            {
                Some(heat.clone())
            }
            _ => None,
        }
    }

    /// The heatmap's legend (colour bar in scan units and % IOD) and the distance histogram, in the
    /// view's lower right corner.
    fn heat_legend_ui(&self, ui: &egui::Ui, rect: egui::Rect) {
        let Some(heat) = self.fit_heat() else {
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
    fn view_bounds(&self) -> Option<(Vec3, Vec3)> {
        let meshes = self.doc.session.meshes.as_ref()?;
        meshes
            .scan
            .bounds()
            .or_else(|| meshes.generic.skin.bounds())
    }

    /// The view's toolbar: display toggles and camera buttons.
    fn viewport_toolbar_ui(&mut self, ui: &mut egui::Ui) {
        let bounds = self.view_bounds();
        let view = &mut self.view.view3d;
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
                    ui.selectable_value(
                        &mut view.adapted_style,
                        AdaptedStyle::Textured,
                        "textured",
                    );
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

    /// The 3D view.
    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        self.viewport_toolbar_ui(ui);
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let Some(render_state) = self.render_state.clone() else {
            placeholder(ui, rect, "The 3D view needs the window's wgpu renderer");
            return;
        };
        let Some(bounds) = self.view_bounds() else {
            placeholder(ui, rect, "Nothing to show: open a scan");
            return;
        };
        let ppp = ui.ctx().pixels_per_point();
        let size = (
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        );
        let projection =
            self.view
                .view3d
                .camera
                .map(|camera| ViewProjection { camera, rect, size });
        // A grabbed gizmo axis holds the pointer: the view does not orbit under it.
        let gizmo_drag = self.gizmo_input(ui, &response, projection.as_ref());
        let camera = self.view.view3d.camera.get_or_insert_with(|| {
            Camera::preset(ViewPreset::Front, bounds, Projection::Perspective)
        });
        if let Some(preset) = self.view.view3d.preset.take() {
            camera.set_view(preset);
            camera.frame(bounds);
        }
        if gizmo_drag.is_none() {
            navigate(ui, &response, camera, bounds, rect, ppp, size);
        }
        self.view.view3d.last_size = Some(size);
        let camera = *camera;
        if self.animating() && response.hovered() && ui.input(|i| i.key_pressed(shortcuts::PLAY)) {
            self.toggle_playback();
        }
        let scene = self.build_scene();
        match self.draw_view(&render_state, &scene, &camera, size) {
            Ok(texture) => {
                ui.painter().image(
                    texture,
                    rect,
                    egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                    Color32::WHITE,
                );
                self.view.view3d.problem = None;
            }
            Err(message) => {
                placeholder(ui, rect, &message);
                self.view.view3d.problem = Some(message);
            }
        }
        ui.painter().text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            format!("showing: {}", self.view.shown.label()),
            egui::FontId::proportional(14.0),
            Color32::from_gray(220),
        );
        self.view.view3d.last_view = Some((rect, camera));
        self.muscle_picking(ui, &response);
        // A click on the scan (not on a muscle) places its next missing landmark.
        let on_scan = self.view.view3d.scan_style != ScanStyle::Hidden
            && self.view.view3d.hovered_muscle.is_none()
            && self.view.tune_drag.is_none();
        if let (true, true, Some(pos)) =
            (on_scan, response.clicked(), response.interact_pointer_pos())
        {
            let px = (pos - rect.min) * ppp;
            let time = ui.input(|i| i.time);
            let screen = Vec2::new(pos.x, pos.y);
            self.click_scan_in_view(&camera, Vec2::new(px.x, px.y), size, screen, time);
        }
        if let Some((pointer, text)) = gizmo_drag {
            paint_tag(ui, pointer + egui::vec2(16.0, 10.0), text);
        }
        self.heat_legend_ui(ui, rect);
    }

    /// Hovering a muscle's line names it beside the pointer; clicking it selects it in the Animate
    /// panel's muscle list (a click elsewhere clears the selection).
    fn muscle_picking(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let pointer = response.hover_pos().filter(|_| !response.dragged());
        let view = self.view.view3d.last_projection();
        let hovered = match (pointer, view, self.view.view3d.show_muscles) {
            (Some(pos), Some(view), true) => pick_muscle(
                &self.view.view3d.muscle_shapes,
                Vec2::new(pos.x, pos.y),
                |p| view.point(p),
            ),
            _ => None,
        };
        self.view.view3d.hovered_muscle = hovered;
        if response.clicked() && self.view.view3d.show_muscles {
            self.view.view3d.selected_muscle = hovered;
            if hovered.is_some() {
                self.view.side_panel = super::state::SidePanel::Animate;
                self.view.view3d.scroll_to_muscle = true;
            }
        }
        let (Some(index), Some(pos)) = (hovered, pointer) else {
            return;
        };
        let Some(shape) = self
            .view
            .view3d
            .muscle_shapes
            .iter()
            .find(|s| s.index == index)
        else {
            return;
        };
        let activation = if self.animating() {
            self.posing_controls()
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
        &mut self,
        rs: &egui_wgpu::RenderState,
        scene: &Scene,
        camera: &Camera,
        size: (u32, u32),
    ) -> Result<egui::TextureId, String> {
        let device = &rs.device;
        if self.view.view3d.gpu.is_none() {
            let samples = msaa_samples(&rs.adapter);
            let target = OffscreenTarget::new(device, size, samples).map_err(|e| e.to_string())?;
            let display = display_texture(device, size);
            let texture = rs.renderer.write().register_native_texture(
                device,
                &display.create_view(&wgpu::TextureViewDescriptor::default()),
                wgpu::FilterMode::Linear,
            );
            self.view.view3d.gpu = Some(ViewportGpu {
                renderer: SceneRenderer::new(device, samples),
                target,
                display,
                texture,
            });
        }
        let gpu = self
            .view
            .view3d
            .gpu
            .as_mut()
            .ok_or_else(|| "the 3D view has no GPU target".to_owned())?;
        if gpu.target.resize(device, size).map_err(|e| e.to_string())? {
            gpu.display = display_texture(device, size);
            rs.renderer.write().update_egui_texture_from_wgpu_texture(
                device,
                &gpu.display
                    .create_view(&wgpu::TextureViewDescriptor::default()),
                wgpu::FilterMode::Linear,
                gpu.texture,
            );
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("facefit 3D view"),
        });
        gpu.renderer
            .draw(device, &rs.queue, &mut encoder, &gpu.target, scene, camera)
            .map_err(|e| e.to_string())?;
        encoder.copy_texture_to_texture(
            gpu.target.color_texture().as_image_copy(),
            gpu.display.as_image_copy(),
            wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
        );
        rs.queue.submit([encoder.finish()]);
        Ok(gpu.texture)
    }
}

/// The adapted skin's clay: a cool tone, so it reads against a warm textured or clay scan.
const ADAPTED_CLAY: [f32; 4] = [0.62, 0.72, 0.86, 1.0];

/// The scan's clay when shaded.
const SCAN_CLAY: [f32; 4] = [0.80, 0.74, 0.68, 1.0];

/// Wireframe colour of the adapted skin.
const WIRE: [f32; 4] = [0.15, 0.85, 1.0, 1.0];

/// Bone, for the translucent skull layer.
const BONE: [f32; 4] = [0.93, 0.89, 0.80, 1.0];

/// Opacity of the skull layer: the skin's inside stays readable through it.
const BONE_ALPHA: f32 = 0.6;

/// Opacity of the skin while the skull layer shows.
const SKIN_OVER_SKULL_ALPHA: f32 = 0.45;

/// The translucent style of the skull layer.
fn bone_style() -> MeshStyle {
    MeshStyle {
        surface: Surface::Shaded(BONE),
        alpha: BONE_ALPHA,
        ..MeshStyle::default()
    }
}

/// `mesh` moved by `jaw` from rest (as it is at rest without one), normals to be recomputed.
fn on_jaw(mesh: &TriMesh, jaw: Option<glam::DAffine3>) -> Arc<TriMesh> {
    let mut m = mesh.clone();
    if let Some(t) = jaw {
        m.map_positions(|p| t.transform_point3(p.as_dvec3()).as_vec3());
    }
    m.normals = None;
    Arc::new(m)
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
