//! Per-stage speed of the adaptation pipeline (issue 10 item 1), release build, one core:
//! `cargo bench --no-default-features --bench adapt` — the same measurement as `facefit bench`
//! (scan load, acceleration structures, landmarks, global, local, muscles, refined iterations, one
//! simulation frame; medians of repeated runs; peak memory), at 15k, 60k, 120k, 480k and 1.9M triangles.
//! Pass sizes to measure fewer: `cargo bench --no-default-features --bench adapt -- 15000 120000`.
//!
//! `-- --warm 120000 [--repeats N]`: the editor's live modes on one prepared scan, alternating: a paper
//! fit, a cold refined fit and the warm refined re-fit after a 1 mm landmark drag (`adapt::warm`), with
//! medians, minima and CPU times, for an A/B comparison on a shared machine.
//!
//! `-- --paper 120000 [--repeats N]`: the paper mode alone, `adapt::run` called the way `facefit adapt`
//! calls it (prepare included) on the loaded scan, many times, with per-stage medians and minima.
//! The machine this runs on is usually shared, so the wall-clock minimum and the `cpu` column (this
//! thread's CPU time for the whole call, `CLOCK_THREAD_CPUTIME_ID`, which other processes' load does not
//! inflate) are the steadier figures for an A/B comparison.

mod common;
use std::time::Instant;

use facefit::adapt::{AdaptOptions, Control};
use facefit::cli::bench::{bench_scan, run, BenchArgs};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // `cargo bench` passes `--bench`; every other bare argument is a scan size in triangles.
    let value_of = |flag: &str| -> Option<usize> {
        let i = args.iter().position(|a| a == flag)?;
        args.get(i + 1)?.parse().ok()
    };
    let sizes: Vec<usize> = args
        .iter()
        .enumerate()
        .filter(|(i, _)| *i == 0 || args[i - 1] != "--repeats")
        .filter_map(|(_, a)| a.parse().ok())
        .collect();
    if args.iter().any(|a| a == "--warm") {
        let repeats = value_of("--repeats").unwrap_or(21).max(1);
        let sizes = if sizes.is_empty() {
            vec![120_000]
        } else {
            sizes
        };
        return warm_and_cold(&sizes, repeats);
    }
    if args.iter().any(|a| a == "--paper") {
        let repeats = value_of("--repeats").unwrap_or(41).max(1);
        let sizes = if sizes.is_empty() {
            vec![120_000]
        } else {
            sizes
        };
        return paper_only(&sizes, repeats);
    }
    let mut bench = BenchArgs {
        triangles: vec![15_000, 60_000, 120_000, 480_000, 1_900_000],
        repeats: 7,
        generic: facefit::cli::adapt::default_generic(),
        json: false,
    };
    if !sizes.is_empty() {
        bench.triangles = sizes;
    }
    run(&bench, true)
}

/// The paper mode alone on the issue 4 benchmark scan (seed 1, 0.05 mm noise, holes, random pose).
fn paper_only(sizes: &[usize], repeats: usize) -> anyhow::Result<()> {
    let generic = facefit::model::folder::load_model(&facefit::cli::adapt::default_generic())?;
    let charts = facefit::synth::GenericCharts::of_bundled_generic();
    println!(
        "{:>10} {:>17} {:>17} {:>17} {:>17} {:>17} {:>17} {:>17}",
        "triangles", "prepare", "landmarks", "global", "local", "muscles", "total", "cpu"
    );
    for &triangles in sizes {
        let synth = bench_scan(&charts, triangles);
        // Through the OBJ file, as `facefit adapt` and `facefit bench` see the scan.
        let dir = std::env::temp_dir().join(format!("facefit-bench-paper-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        facefit::synth::write_scan(&dir, &synth)?;
        let scan = facefit::io::mesh::load_mesh(&dir.join("scan.obj"))?.mesh;
        let target =
            facefit::cli::adapt::target_landmarks(&synth.landmarks, &dir.join("landmarks.json"))?;
        let _ = std::fs::remove_dir_all(&dir);
        let mut stages: [Vec<f64>; 7] = Default::default();
        for _ in 0..repeats {
            let cpu = thread_cpu_ms();
            let t = Instant::now();
            let adapted = facefit::adapt::run(
                &generic,
                &scan,
                &target,
                None,
                &AdaptOptions::default(),
                &Control::none(),
            )?;
            let wall = t.elapsed().as_secs_f64() * 1e3;
            let cpu = thread_cpu_ms() - cpu;
            let tm = &adapted.timings;
            for (s, v) in stages.iter_mut().zip([
                tm.prepare,
                tm.landmarks,
                tm.global,
                tm.local,
                tm.muscles,
                wall,
                cpu,
            ]) {
                s.push(v);
            }
            std::hint::black_box(adapted);
        }
        let cells: Vec<String> = stages
            .into_iter()
            .map(|mut v| {
                v.sort_by(f64::total_cmp);
                format!("{:>8.2} ({:>6.2})", v[v.len() / 2], v[0])
            })
            .collect();
        println!("{:>10} {}", scan.triangles.len(), cells.join(" "));
    }
    println!("(milliseconds: median (minimum) of {repeats} runs, one thread; total = the wall time of adapt::run, cpu its CPU time)");
    Ok(())
}

/// Paper, cold refined and warm refined fits of the same scan (seed 1), taken in turn on one `Prepared`
/// with 3D target landmarks, as the editor runs them.
fn warm_and_cold(sizes: &[usize], repeats: usize) -> anyhow::Result<()> {
    use facefit::adapt::pipeline::run_prepared;
    use facefit::adapt::warm::run_prepared_warm;
    use facefit::adapt::{Method, Prepared, TargetLandmarks};
    let generic = facefit::model::folder::load_model(&facefit::cli::adapt::default_generic())?;
    generic.skin_bindings();
    let charts = facefit::synth::GenericCharts::of_bundled_generic();
    println!(
        "{:>10} {:>17} {:>17} {:>17} {:>17} {:>17} {:>17}",
        "triangles", "paper", "paper cpu", "refined", "refined cpu", "warm", "warm cpu"
    );
    for &triangles in sizes {
        let synth = bench_scan(&charts, triangles);
        let dir = std::env::temp_dir().join(format!("facefit-bench-warm-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        facefit::synth::write_scan(&dir, &synth)?;
        let scan = facefit::io::mesh::load_mesh(&dir.join("scan.obj"))?.mesh;
        let pixels =
            facefit::cli::adapt::target_landmarks(&synth.landmarks, &dir.join("landmarks.json"))?;
        let _ = std::fs::remove_dir_all(&dir);
        let prepared = Prepared::new(&generic, &scan, true);
        let refined = AdaptOptions {
            method: Method::Refined,
            ..Default::default()
        };
        let none = Control::none();
        let located = run_prepared(&prepared, &generic, &scan, &pixels, None, &refined, &none)?;
        let points = located.stages.target_points;
        let bvh = prepared
            .scan_bvh
            .as_ref()
            .expect("built for the refined mode");
        let dragged = TargetLandmarks::Points3d(facefit::cli::bench::drag_landmark(
            bvh, &scan, points, 4, 5, 1.0,
        ));
        let (_, start) = run_prepared_warm(
            &prepared,
            &generic,
            &scan,
            &TargetLandmarks::Points3d(points),
            None,
            &refined,
            &none,
            None,
        )?;
        let mut samples: [Vec<f64>; 6] = Default::default();
        let mut time =
            |k: usize, f: &mut dyn FnMut() -> anyhow::Result<()>| -> anyhow::Result<()> {
                let cpu = thread_cpu_ms();
                let t = Instant::now();
                f()?;
                samples[k].push(t.elapsed().as_secs_f64() * 1e3);
                samples[k + 1].push(thread_cpu_ms() - cpu);
                Ok(())
            };
        for _ in 0..repeats {
            let paper = AdaptOptions::default();
            time(0, &mut || {
                run_prepared(&prepared, &generic, &scan, &dragged, None, &paper, &none)?;
                Ok(())
            })?;
            time(2, &mut || {
                run_prepared(&prepared, &generic, &scan, &dragged, None, &refined, &none)?;
                Ok(())
            })?;
            time(4, &mut || {
                run_prepared_warm(
                    &prepared,
                    &generic,
                    &scan,
                    &dragged,
                    None,
                    &refined,
                    &none,
                    start.as_ref(),
                )?;
                Ok(())
            })?;
        }
        let cells: Vec<String> = samples
            .into_iter()
            .map(|mut v| {
                v.sort_by(f64::total_cmp);
                format!("{:>8.2} ({:>6.2})", v[v.len() / 2], v[0])
            })
            .collect();
        println!("{:>10} {}", scan.triangles.len(), cells.join(" "));
    }
    println!("(milliseconds: median (minimum) of {repeats} runs, one thread, wall and CPU time; the refined fits on a kept Prepared, so the cold one reuses the normal equations' symbolic factorisation; warm = the re-fit after the right mouth corner moved 1 mm, from the fit before the move)");
    Ok(())
}

/// This thread's CPU time in milliseconds (NaN where the platform has no thread clock).
fn thread_cpu_ms() -> f64 {
    common::thread_cpu_time().map_or(f64::NAN, |t| t.as_secs_f64() * 1e3)
}
