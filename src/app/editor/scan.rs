//! The scan pane's work: which image it shows, placing landmarks from 3D points and landmark files, the
//! unit of the scan.

use super::Editor;
use crate::adapt::landmarks::{snap_points, Located};
use crate::adapt::report::mm_per_named_unit;
use crate::adapt::TargetLandmarks;
use crate::app::locate::PaneSource;
use crate::app::scan_pane::scan_render_busy;
use crate::app::scan_panel::UNIT_CHOICES;
use crate::app::scan_render::SCAN_RENDER_SIZE;
use crate::app::scan_view::{marker_pixel, pane_mode, pane_source};
use crate::app::state::{Level, Pick, ScanPaneMode, Side};
use crate::geom::bvh::MeshBvh;
use crate::io::landmarks::LandmarksFile;
use glam::Vec2;
use std::path::Path;

impl Editor {
    /// What the scan pane shows now: the render where the scan has no image, else the user's choice.
    pub fn scan_pane_mode(&self) -> ScanPaneMode {
        pane_mode(&self.doc.session, self.view.scan_pane_choice)
    }

    /// Switches the scan pane between the reflectance image and the render (where both exist).
    pub fn set_scan_pane_mode(&mut self, mode: ScanPaneMode) {
        self.view.set_scan_pane_choice(mode);
    }

    /// The scan pane's image and locator for what it shows now.
    pub(in crate::app) fn scan_pane_source(&self) -> Option<PaneSource> {
        pane_source(&self.doc.session, self.view.scan_pane_choice)
    }

    /// Where the scan pane draws a placed landmark: the render projects its 3D point; the reflectance
    /// image keeps the clicked pixel unless the point was placed elsewhere (on the render, in the 3D
    /// view), when its texture coordinates say where. `None` when the render's view hides it.
    pub(in crate::app) fn scan_marker_pixel(&self, pick: &Pick) -> Option<Vec2> {
        marker_pixel(&self.doc.session, self.view.scan_pane_choice, pick)
    }

    /// Where the scan pane draws scan landmark `index` now, in its image's pixels (for tests and
    /// scripted clicks); `None` when not placed or hidden in the render's view.
    pub fn scan_marker(&self, index: usize) -> Option<Vec2> {
        let pick = self.doc.landmarks.scan.picks.get(index)?.as_ref()?;
        self.scan_marker_pixel(pick)
    }

    /// Turns the scan's render by `delta = (yaw, pitch)` radians; the new view renders on a worker.
    pub fn orbit_scan_pane(&mut self, delta: (f32, f32)) {
        self.jobs.scan_orbit.turn(delta);
    }

    /// Turns the scan's render back to the front.
    pub fn scan_pane_front(&mut self) {
        self.jobs.scan_orbit.front();
    }

    /// True while a view of the scan's render is being made.
    pub fn scan_render_busy(&self) -> bool {
        scan_render_busy(&self.doc, &self.jobs)
    }

    /// Collects a finished view of the scan's render and starts the next; called every frame.
    pub(in crate::app) fn poll_scan_render(&mut self, ctx: &egui::Context, time: f64) {
        let Some(render) = self.doc.session.scan_render.as_ref() else {
            return;
        };
        let finished = self.jobs.scan_orbit.poll(render);
        match finished {
            Some(Ok(view)) => {
                if let Some(render) = self.doc.session.scan_render.as_mut() {
                    render.shown = view;
                }
                if self.scan_pane_mode() == ScanPaneMode::Render {
                    self.view.textures[1] = None;
                }
            }
            Some(Err(message)) => self.notify(Level::Error, message, None, time),
            None => {}
        }
        if self.scan_render_busy() {
            ctx.request_repaint();
        }
    }

    /// Places scan landmark `index` at the located scan surface point `located`: its pixel is where
    /// the scan pane shows it now.
    pub(in crate::app) fn place_scan_point(
        &mut self,
        index: usize,
        located: Located,
    ) -> Result<(), String> {
        let provisional = Pick {
            pixel: Vec2::ZERO,
            located,
        };
        let pixel = match (self.scan_pane_mode(), &self.doc.session.scan_render) {
            (ScanPaneMode::Render, Some(render)) => render
                .shown
                .camera
                .project(located.position, SCAN_RENDER_SIZE)
                .unwrap_or(Vec2::ZERO),
            _ => self.scan_marker_pixel(&provisional).unwrap_or(Vec2::ZERO),
        };
        let slot = self
            .doc
            .landmarks
            .scan
            .picks
            .get_mut(index)
            .ok_or_else(|| format!("there is no landmark {index}"))?;
        *slot = Some(Pick { pixel, located });
        self.inputs_changed();
        Ok(())
    }

    /// The scan's BVH: the render's where there is one, else built once for the 3D view.
    pub(in crate::app) fn scan_bvh(&mut self) -> Option<std::sync::Arc<MeshBvh>> {
        crate::app::scan_view::scan_bvh(&self.doc.session, &mut self.view.view3d)
    }

    /// Places the scan's six from the landmarks file `path` (`facefit-landmarks/1`): its `points3d`
    /// snapped onto the scan, or its `pixels` on the image the scan pane shows now. Nothing is placed
    /// unless all six are.
    pub fn apply_landmarks_file(&mut self, path: &Path, time: f64) -> Result<(), String> {
        let mut file = LandmarksFile::load(path).map_err(|e| e.to_string())?;
        // Pixels from a CSV name no image: they are on the one the scan pane shows.
        if file.image.is_none() && !file.pixels.is_empty() {
            let pane = self.scan_pane_source().ok_or("no scan is loaded")?;
            file.image = Some(crate::io::landmarks::LandmarkImage {
                path: String::new(),
                width: pane.image.size[0] as u32,
                height: pane.image.size[1] as u32,
            });
        }
        let (targets, both) =
            TargetLandmarks::from_file(&file).map_err(|m| format!("{}: {m}", path.display()))?;
        if both {
            let text = format!(
                "{}: both points3d and pixels are given; using points3d",
                path.display()
            );
            self.notify(Level::Info, text, None, time);
        }
        let before = self.doc.landmarks.scan;
        let result = self.place_targets(&targets);
        if let Err(message) = result {
            self.doc.landmarks.scan = before;
            self.inputs_changed();
            return Err(format!("{}: {message}", path.display()));
        }
        self.after_edit(false, time);
        Ok(())
    }

    /// Writes the scan's six as 3D points to `path`, in the format its extension names (`.json`,
    /// `.pp` or `.csv`), the form every other tool reads.
    pub fn export_landmarks(&self, path: &Path) -> Result<(), String> {
        let mut file = LandmarksFile {
            format: crate::io::landmarks::LANDMARKS_FORMAT.into(),
            ..Default::default()
        };
        for (name, pick) in crate::io::landmarks::LANDMARK_NAMES
            .iter()
            .zip(&self.doc.landmarks.scan.picks)
        {
            let pick = pick.ok_or("place all six scan landmarks before exporting them")?;
            file.points3d
                .insert(name.to_string(), pick.point().to_array());
        }
        file.save(path).map_err(|e| e.to_string())
    }

    /// What `facefit edit --units U --landmarks L` asks for at start: the unit stated and the six
    /// placed, as the state a new session starts from (nothing unsaved). Returns the first failure,
    /// also shown as a notice.
    pub fn apply_start_options(
        &mut self,
        units: Option<&str>,
        landmarks: Option<&Path>,
    ) -> Option<String> {
        let mut failed = None;
        if let Some(units) = units {
            if let Err(message) = self.set_units(Some(units)) {
                failed = Some(message);
            }
        }
        if let Some(path) = landmarks {
            if let Err(message) = self.apply_landmarks_file(path, 0.0) {
                failed = failed.or(Some(message));
            }
        }
        if let Some(message) = &failed {
            self.notify(Level::Error, message.clone(), None, 0.0);
        }
        self.mark_saved();
        failed
    }

    /// Places all six scan landmarks from `targets`.
    fn place_targets(&mut self, targets: &TargetLandmarks) -> Result<(), String> {
        match targets {
            TargetLandmarks::Points3d(points) => {
                let bvh = self.scan_bvh().ok_or("no scan is loaded")?;
                let snapped = snap_points(&bvh, points).map_err(|e| e.to_string())?;
                for (index, located) in snapped.into_iter().enumerate() {
                    self.place_scan_point(index, located)?;
                }
            }
            TargetLandmarks::Pixels { pixels, image_size } => {
                let pane = self.scan_pane_source().ok_or("no scan is loaded")?;
                let shown = (pane.image.size[0] as u32, pane.image.size[1] as u32);
                if shown != *image_size {
                    return Err(format!(
                        "the pixels are on a {} x {} image, but the scan pane shows a {} x {} one",
                        image_size.0, image_size.1, shown.0, shown.1
                    ));
                }
                for (index, pixel) in pixels.iter().enumerate() {
                    self.place(Side::Scan, index, *pixel, 0.0)?;
                }
            }
            TargetLandmarks::Located(located) => {
                for (index, located) in located.iter().enumerate() {
                    self.place_scan_point(index, *located)?;
                }
            }
        }
        Ok(())
    }
}

impl Editor {
    /// The scan's unit as stated, or `None` when unknown.
    pub fn units(&self) -> Option<&str> {
        self.doc.units.as_deref()
    }

    /// States the scan's unit (`None`: unknown, estimated from the IOD). Refused for a name facefit
    /// does not know, with the names it does.
    pub fn set_units(&mut self, units: Option<&str>) -> Result<(), String> {
        match units {
            Some(u) if mm_per_named_unit(u).is_none() => Err(format!(
                "unknown unit {u:?}; facefit knows {}",
                UNIT_CHOICES.join(", ")
            )),
            _ => {
                self.doc.units = units.map(str::to_owned);
                Ok(())
            }
        }
    }

    /// Millimetres per scan unit as an export would estimate them without a stated unit: from the
    /// IOD of the scan's four eye corners. `None` until those are placed.
    pub fn estimated_mm_per_unit(&self) -> Option<f64> {
        self.doc.estimated_mm_per_unit()
    }
}
