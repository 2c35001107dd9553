//! The pipeline: a small valid synthetic scan built once, fuzzed target landmarks (pixels or 3D points,
//! near the truth or anywhere, finite or not) and options. `run_prepared` returns Ok or Err, never
//! panics, and an Ok result has no NaN or infinity anywhere.
#![no_main]

use arbitrary::Arbitrary;
use facefit::adapt::local::LayerRule;
use facefit::adapt::refine::RefineOptions;
use facefit::adapt::{AdaptOptions, Method, Prepared, TargetLandmarks};
use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

#[path = "fit.rs"]
mod fit;

#[derive(Debug, Arbitrary)]
enum Where {
    /// The true landmark moved by `offset / 32768 × 2^scale` IODs (or pixels × IOD in pixels).
    Near { offset: [i16; 3], scale: u8 },
    /// Raw values, whatever they are.
    Raw([f32; 3]),
    /// Exactly another landmark's true position (duplicates).
    Same(u8),
}

#[derive(Debug, Arbitrary)]
struct Input {
    points3d: bool,
    landmarks: [Where; 6],
    refined: bool,
    outermost: bool,
    /// Cylinder axis depth × IOD: 0.25 + n / 64 (the tuning range an editor could offer).
    axis_depth: u8,
    iterations: u8,
}

fn prepared() -> &'static Prepared {
    static PREPARED: OnceLock<Prepared> = OnceLock::new();
    PREPARED.get_or_init(|| Prepared::new(fit::generic(), &fit::scene().scan, true))
}

fuzz_target!(|input: Input| {
    let scene = fit::scene();
    // Pixel distances: the true IOD measured on the image.
    let iod_px = scene.pixels[0].distance(scene.pixels[3]).max(1.0) * 0.7;
    let mut pixels = [Vec2::ZERO; 6];
    let mut points = [Vec3::ZERO; 6];
    for (i, w) in input.landmarks.iter().enumerate() {
        match *w {
            Where::Near { offset, scale } => {
                let f = 2f32.powi(i32::from(scale % 24) - 12) / 32768.0;
                let d = Vec3::new(offset[0].into(), offset[1].into(), offset[2].into()) * f;
                pixels[i] = scene.pixels[i] + d.truncate() * iod_px;
                points[i] = scene.points[i] + d * scene.iod;
            }
            Where::Raw(v) => {
                pixels[i] = Vec2::new(v[0], v[1]);
                points[i] = Vec3::from_array(v);
            }
            Where::Same(j) => {
                pixels[i] = scene.pixels[usize::from(j) % 6];
                points[i] = scene.points[usize::from(j) % 6];
            }
        }
    }
    let target = if input.points3d {
        TargetLandmarks::Points3d(points)
    } else {
        fit::pixel_target(pixels)
    };
    let options = AdaptOptions {
        method: if input.refined {
            Method::Refined
        } else {
            Method::Paper
        },
        axis_depth_iod: 0.25 + f32::from(input.axis_depth) / 64.0,
        layer_rule: if input.outermost {
            LayerRule::Outermost
        } else {
            LayerRule::Nearest
        },
        refine: RefineOptions {
            // Few iterations: each costs a closest-point pass, and the instrumented build is slow.
            iterations: usize::from(input.iterations % 3),
            ..RefineOptions::default()
        },
    };
    let result = facefit::adapt::pipeline::run_prepared(
        prepared(),
        fit::generic(),
        &scene.scan,
        &target,
        None,
        &options,
        &facefit::adapt::Control::none(),
    );
    match result {
        Ok(adapted) => fit::check_finite(&adapted),
        Err(e) => {
            let shown = e.to_string();
            assert!(!shown.is_empty() && !shown.contains('\n'), "{shown:?}");
        }
    }
});
