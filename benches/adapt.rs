//! Per-stage speed of the adaptation pipeline (issue 10 item 1), release build, one core:
//! `cargo bench --no-default-features --bench adapt` — the same measurement as `facefit bench`
//! (scan load, acceleration structures, landmarks, global, local, muscles, refined iterations, one
//! simulation frame; medians of repeated runs; peak memory), at 15k, 60k, 120k, 480k and 1.9M triangles.
//! Pass sizes to measure fewer: `cargo bench --no-default-features --bench adapt -- 15000 120000`.

use facefit::cli::bench::{run, BenchArgs};

fn main() -> anyhow::Result<()> {
    // `cargo bench` passes `--bench`; every other argument is a scan size in triangles.
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let mut args = BenchArgs {
        triangles: vec![15_000, 60_000, 120_000, 480_000, 1_900_000],
        repeats: 7,
        generic: facefit::cli::adapt::default_generic(),
        json: false,
    };
    if !sizes.is_empty() {
        args.triangles = sizes;
    }
    run(&args, true)
}
