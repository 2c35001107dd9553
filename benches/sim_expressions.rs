//! Equilibrium from rest for every built-in expression on the bundled generic model (release, one
//! core): Newton and CG iterations, median CPU ms, and the energy reached. `solve_equilibrium`'s
//! path is sensitive to rounding, so a solver change is judged on all of them (issue 5).
//! Arguments: runs per expression (default 5), then optionally the expressions to run.

use std::time::Instant;

use facefit::sim::expression::{require, EXPRESSION_NAMES};
use facefit::sim::Animator;

mod common;
use common::{median_ms, thread_cpu_time};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(5);
    let only: Vec<&String> = args
        .iter()
        // `cargo bench` passes `--bench`: flags are not expression names.
        .filter(|a| a.parse::<usize>().is_err() && !a.starts_with("--"))
        .collect();
    let generic = facefit::model::build::build_generic().model;
    let mut total = 0.0;
    for name in EXPRESSION_NAMES.iter().filter(|n| **n != "neutral") {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let expression = match require(name) {
            Ok(e) => e,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        let mut anim = match Animator::new(&generic) {
            Ok(a) => a,
            Err(e) => {
                eprintln!("cannot run the benchmark: {e}");
                std::process::exit(1);
            }
        };
        if let Err(e) = anim.set_expression(&expression) {
            eprintln!("cannot run the benchmark: {e}");
            std::process::exit(1);
        }
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            anim.skin_mut().reset();
            let (c0, w0) = (thread_cpu_time(), Instant::now());
            let report = anim.solve_equilibrium();
            let w = w0.elapsed();
            let t = match (c0, thread_cpu_time()) {
                (Some(a), Some(b)) => b.saturating_sub(a),
                _ => w,
            };
            times.push(t.as_secs_f64() * 1e3);
            last = Some(report);
        }
        let Some(report) = last else { continue };
        let energy = anim.skin().current_energy();
        let min = times.iter().copied().fold(f64::INFINITY, f64::min);
        let ms = median_ms(times);
        total += ms;
        println!(
            "{name:>9}: {:3} Newton {:5} CG  median {ms:8.2} ms  min {min:8.2} ms  E {energy:.15e}  converged {}",
            report.iterations, report.cg_iterations, report.converged
        );
    }
    println!("    total: {total:.2} ms");
}
