//! Animation benchmarks (release, one core): one 60 Hz frame of playback (all its substeps) and one
//! expression's equilibrium from rest, on the bundled generic control model (3,420 skin vertices, the
//! paper's size) and on the 2,809-vertex stand-in sheet of the tests. Prints medians; targets:
//! frame ≤ 2 ms, equilibrium ≤ 50 ms.

#[path = "../tests/sim_fixture/mod.rs"]
mod sim_fixture;

use std::time::Instant;

use facefit::model::FaceModel;
use facefit::sim::expression::Expression;
use facefit::sim::Animator;

mod common;
use common::{median_ms, thread_cpu_time};

/// Runs `f` and returns what it gave and the CPU time it took in ms (wall time where the OS has no
/// thread clock).
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let (c0, w0) = (thread_cpu_time(), Instant::now());
    let out = f();
    let w = w0.elapsed();
    let t = match (c0, thread_cpu_time()) {
        (Some(a), Some(b)) => b.saturating_sub(a),
        _ => w,
    };
    (out, t.as_secs_f64() * 1e3)
}

fn bench(name: &str, model: &FaceModel, expression: &Expression) -> Result<(), String> {
    let mut anim = Animator::new(model).map_err(|e| format!("{name}: {e}"))?;
    let skin = anim.skin();
    println!(
        "{name}: {} vertices, {} springs; substep {:.3} ms (stability limit 2/ω_max = {:.3} ms), {} substeps per 60 Hz frame",
        skin.vertex_count(),
        skin.spring_count(),
        skin.substep_s() * 1e3,
        skin.stability_limit_s() * 1e3,
        ((1.0 / 60.0) / skin.substep_s()).ceil()
    );
    anim.set_expression(expression)
        .map_err(|e| format!("{name}: {e}"))?;

    let mut frames = Vec::new();
    for _ in 0..200 {
        let ((), ms) = timed(|| anim.step(1.0 / 60.0));
        frames.push(ms);
    }
    println!(
        "{name}: frame (1/60 s of substeps): median {:.3} ms CPU over {} frames",
        median_ms(frames.clone()),
        frames.len()
    );

    let mut solves = Vec::new();
    let mut iterations = 0;
    let mut cg = 0;
    for _ in 0..15 {
        anim.skin_mut().reset();
        let (report, ms) = timed(|| anim.solve_equilibrium());
        solves.push(ms);
        iterations = report.iterations;
        cg = report.cg_iterations;
    }
    println!(
        "{name}: equilibrium from rest: median {:.2} ms CPU over {} runs ({iterations} Newton, {cg} CG iterations)",
        median_ms(solves.clone()),
        solves.len()
    );
    Ok(())
}

fn main() {
    let expression = Expression {
        muscles: [
            ("zygomaticus_major".to_string(), 0.9),
            ("frontalis_inner".to_string(), 0.6),
            ("orbicularis_oris".to_string(), 0.3),
        ]
        .into_iter()
        .collect(),
        jaw_deg: 8.0,
        eyelids: 0.3,
    };
    let generic = facefit::model::build::build_generic().model;
    let happiness = match facefit::sim::expression::require("happiness") {
        Ok(e) => e,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let runs = [
        ("generic (happiness)", generic, happiness),
        (
            "stand-in sheet",
            sim_fixture::face_n(sim_fixture::BENCH_N),
            expression,
        ),
    ];
    for (name, model, e) in &runs {
        if let Err(e) = bench(name, model, e) {
            eprintln!("cannot run the benchmark: {e}");
            std::process::exit(1);
        }
    }
}
