//! Animation benchmarks (release, one core): one 60 Hz frame of playback (all its substeps) and one
//! expression's equilibrium from rest, on a skin of the paper's size (2,809 vertices; the generic
//! model when it is built in, see below). Prints medians; targets: frame ≤ 2 ms, equilibrium ≤ 50 ms.

#[path = "../tests/sim_fixture/mod.rs"]
mod sim_fixture;

use std::time::Instant;

use facefit::sim::expression::Expression;
use facefit::sim::Animator;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let model = sim_fixture::face_n(sim_fixture::BENCH_N);
    let mut anim = match Animator::new(&model) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("cannot set up the benchmark face: {e}");
            std::process::exit(1);
        }
    };
    let skin = anim.skin();
    println!(
        "skin: {} vertices, {} springs; substep {:.3} ms (stability limit 2/ω_max = {:.3} ms), {} substeps per 60 Hz frame",
        skin.vertex_count(),
        skin.spring_count(),
        skin.substep_s() * 1e3,
        skin.stability_limit_s() * 1e3,
        ((1.0 / 60.0) / skin.substep_s()).ceil()
    );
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
    if let Err(e) = anim.set_expression(&expression) {
        eprintln!("{e}");
        std::process::exit(1);
    }

    let mut frames = Vec::new();
    for _ in 0..200 {
        let t = Instant::now();
        anim.step(1.0 / 60.0);
        frames.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "frame (1/60 s of substeps): median {:.3} ms over {} frames",
        median(frames.clone()),
        frames.len()
    );

    let mut solves = Vec::new();
    let mut iterations = 0;
    let mut cg = 0;
    for _ in 0..15 {
        anim.skin_mut().reset();
        let t = Instant::now();
        let report = anim.solve_equilibrium();
        solves.push(t.elapsed().as_secs_f64() * 1e3);
        iterations = report.iterations;
        cg = report.cg_iterations;
    }
    println!(
        "equilibrium from rest: median {:.2} ms over {} runs ({iterations} Newton, {cg} CG iterations)",
        median(solves.clone()),
        solves.len()
    );
}
