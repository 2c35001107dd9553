//! `facefit bench`: per-stage timings of the pipeline on synthetic scans of given sizes (median of
//! repeated runs, release build), and the peak memory of the process after each size.

use std::time::Instant;

use anyhow::Context as _;
use serde::Serialize;

use crate::adapt::warm::{run_prepared_warm, WarmStart};
use crate::adapt::{AdaptOptions, Method, Prepared, TargetLandmarks};
use crate::synth::{GenericCharts, Pose, SynthOptions, SynthScan, Units};

/// Arguments of `facefit bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Scan sizes in triangles (repeat the flag for several).
    #[arg(long, default_values_t = [15_000usize, 60_000, 120_000, 480_000, 1_900_000])]
    pub triangles: Vec<usize>,
    /// Runs per stage; the median is reported.
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// The generic model folder ("bundled": the one built into facefit).
    #[arg(long, env = "FACEFIT_GENERIC", default_value = "bundled", value_parser = super::adapt::parse_generic)]
    pub generic: std::path::PathBuf,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Medians for one scan size, milliseconds.
#[derive(Debug, Default, Serialize)]
pub struct SizeTimings {
    /// Requested triangles.
    pub triangles_requested: usize,
    /// Triangles the scan has.
    pub triangles: usize,
    /// Loading the scan's OBJ file.
    pub scan_load: f64,
    /// Acceleration structures for the scan (its BVH in the refined mode); the generic's bindings are cached with the model.
    pub prepare_paper: f64,
    /// The same with the scan's BVH (refined mode).
    pub prepare_refined: f64,
    /// §3.1.
    pub landmarks: f64,
    /// §3.2.
    pub global: f64,
    /// §3.3.
    pub local: f64,
    /// §3.4.
    pub muscles: f64,
    /// Paper mode, everything from loaded meshes to the adapted model.
    pub paper_total: f64,
    /// The refined iterations.
    pub refine: f64,
    /// Refined mode, everything.
    pub refined_total: f64,
    /// The editor's live refined mode: a re-fit after one landmark moves by 1 mm, with the scan's
    /// structures kept and the previous fit's warm start (`adapt::warm`), everything from the
    /// landmarks to the adapted model.
    pub refine_warm: f64,
    /// The texture bake of the refined fit, `DEFAULT_TEXTURE_SIZE`² (PNG encoding excluded; all cores).
    pub bake: f64,
    /// One playback frame (1/60 s of substeps) of the generic, the mean over the first second of
    /// happiness from rest.
    pub sim_frame: f64,
    /// The same on the paper-mode fit of this scan.
    pub sim_frame_adapted: f64,
    /// Peak resident memory of the process after this size, MiB.
    pub peak_rss_mib: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Peak resident set size of this process (Linux `VmHWM`), MiB; 0 where unknown.
pub fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// Runs `facefit bench`.
pub fn run(args: &BenchArgs, quiet: bool) -> anyhow::Result<()> {
    let generic = crate::model::folder::load_model(&args.generic)
        .with_context(|| format!("cannot load the generic model {}", args.generic.display()))?;
    // The generic's own bindings belong to the loaded model, not to a scan's `prepare` (as in
    // `adapt::run`): fill the cache before anything is timed.
    generic.skin_bindings();
    let charts = GenericCharts::of_bundled_generic();
    let dir = tempfile_dir()?;
    let repeats = args.repeats.max(1);
    let bar = super::progress::bar(
        (args.triangles.len() * repeats) as u64,
        "bench",
        quiet || args.json,
    );
    let mut rows = Vec::new();
    for &triangles in &args.triangles {
        let synth = bench_scan(&charts, triangles);
        crate::synth::write_scan(&dir, &synth)?;
        let scan_path = dir.join("scan.obj");
        let target = super::adapt::target_landmarks(&synth.landmarks, &dir.join("landmarks.json"))?;
        let mut s = Samples::default();
        for _ in 0..repeats {
            let t = Instant::now();
            let loaded = crate::io::mesh::load_mesh(&scan_path)?;
            s.scan_load.push(ms(t));
            let scan = loaded.mesh;
            let texture = loaded
                .texture
                .as_ref()
                .map(crate::io::image::load_texture)
                .transpose()?;
            for method in [Method::Paper, Method::Refined] {
                let t = Instant::now();
                let prepared = Prepared::new(&generic, &scan, method == Method::Refined);
                let prepare = ms(t);
                let options = AdaptOptions {
                    method,
                    ..Default::default()
                };
                let adapted = crate::adapt::pipeline::run_prepared(
                    &prepared,
                    &generic,
                    &scan,
                    &target,
                    None,
                    &options,
                    &crate::adapt::Control::none(),
                )?;
                let tm = &adapted.timings;
                match method {
                    Method::Paper => {
                        s.prepare_paper.push(prepare);
                        s.landmarks.push(tm.landmarks);
                        s.global.push(tm.global);
                        s.local.push(tm.local);
                        s.muscles.push(tm.muscles);
                        s.paper_total.push(prepare + tm.total);
                        s.sim_frame_adapted.push(playback_frame_ms(&adapted.model)?);
                        s.sim_frame.push(playback_frame_ms(&generic)?);
                    }
                    Method::Refined => {
                        s.prepare_refined.push(prepare);
                        s.refine.push(tm.refine);
                        s.refined_total.push(prepare + tm.total);
                        s.refine_warm.push(warm_refit_ms(
                            &prepared, &generic, &scan, &adapted, &options,
                        )?);
                        if let (Some(bvh), Some(colour)) = (
                            &prepared.scan_bvh,
                            crate::adapt::texture::ScanColour::of(&scan, texture.as_ref()),
                        ) {
                            let iod = crate::adapt::keypoints::KeyPoints::from_landmarks(
                                &adapted.stages.target_points,
                            )
                            .iod();
                            let t = Instant::now();
                            crate::adapt::bake::bake_albedo(
                                &adapted.model.skin,
                                &scan,
                                bvh,
                                &colour,
                                crate::adapt::bake::DEFAULT_TEXTURE_SIZE,
                                crate::adapt::bake::BAKE_REACH_IOD * iod,
                                &crate::adapt::Control::none(),
                            )?;
                            s.bake.push(ms(t));
                        }
                    }
                }
            }
            s.triangles = scan.triangles.len();
            bar.inc(1);
        }
        rows.push(s.medians(triangles));
    }
    bar.finish_and_clear();
    let _ = std::fs::remove_dir_all(&dir);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{:>10} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8}",
            "triangles",
            "load",
            "prep",
            "landmk",
            "global",
            "local",
            "muscles",
            "paper",
            "prep-ref",
            "refine",
            "refined",
            "ref-warm",
            "bake",
            "sim",
            "sim-adp",
            "rss MiB"
        );
        for r in &rows {
            println!(
                "{:>10} {:>9.2} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>8.1} {:>8.3} {:>8.3} {:>8.0}",
                r.triangles, r.scan_load, r.prepare_paper, r.landmarks, r.global, r.local, r.muscles,
                r.paper_total, r.prepare_refined, r.refine, r.refined_total, r.refine_warm, r.bake, r.sim_frame,
                r.sim_frame_adapted, r.peak_rss_mib
            );
        }
        println!("(milliseconds, medians of {repeats} runs; paper mode on one thread, refined mode on two, the bake on every core)");
    }
    Ok(())
}

#[derive(Default)]
struct Samples {
    triangles: usize,
    scan_load: Vec<f64>,
    prepare_paper: Vec<f64>,
    prepare_refined: Vec<f64>,
    landmarks: Vec<f64>,
    global: Vec<f64>,
    local: Vec<f64>,
    muscles: Vec<f64>,
    paper_total: Vec<f64>,
    refine: Vec<f64>,
    refined_total: Vec<f64>,
    refine_warm: Vec<f64>,
    bake: Vec<f64>,
    sim_frame: Vec<f64>,
    sim_frame_adapted: Vec<f64>,
}

impl Samples {
    fn medians(self, requested: usize) -> SizeTimings {
        SizeTimings {
            triangles_requested: requested,
            triangles: self.triangles,
            scan_load: median(self.scan_load),
            prepare_paper: median(self.prepare_paper),
            prepare_refined: median(self.prepare_refined),
            landmarks: median(self.landmarks),
            global: median(self.global),
            local: median(self.local),
            muscles: median(self.muscles),
            paper_total: median(self.paper_total),
            refine: median(self.refine),
            refined_total: median(self.refined_total),
            refine_warm: median(self.refine_warm),
            bake: median(self.bake),
            sim_frame: median(self.sim_frame),
            sim_frame_adapted: median(self.sim_frame_adapted),
            peak_rss_mib: peak_rss_mib(),
        }
    }
}

/// The scan every benchmark fits: person 1 at `triangles`, 0.05 mm noise, holes, a random pose, in
/// millimetres (the benchmark scan of docs/PERFORMANCE.md), so `facefit bench` and `cargo bench` time the same work.
pub fn bench_scan(charts: &GenericCharts, triangles: usize) -> SynthScan {
    crate::synth::generate_with(
        charts,
        &SynthOptions {
            seed: 1,
            triangles,
            noise_mm: 0.05,
            holes: true,
            pose: Pose::Random,
            units: Units::Mm,
            ..Default::default()
        },
    )
}

/// Milliseconds of the editor's re-fit in refined mode after a landmark drag: the fit of `cold`'s
/// located landmarks as 3D points (as the editor holds them) records a warm start on `prepared`, then
/// the right mouth corner moves 1 mm along the scan and the warm re-fit is timed.
fn warm_refit_ms(
    prepared: &Prepared,
    generic: &crate::model::FaceModel,
    scan: &crate::geom::TriMesh,
    cold: &crate::adapt::Adapted,
    options: &AdaptOptions,
) -> anyhow::Result<f64> {
    let bvh = prepared
        .scan_bvh
        .as_ref()
        .context("the refined mode's prepare builds the scan's BVH")?;
    let points = cold.stages.target_points;
    let fit = |targets: [glam::Vec3; 6], warm: Option<&WarmStart>| {
        run_prepared_warm(
            prepared,
            generic,
            scan,
            &TargetLandmarks::Points3d(targets),
            None,
            options,
            &crate::adapt::Control::none(),
            warm,
        )
    };
    let (_, start) = fit(points, None)?;
    let dragged = drag_landmark(bvh, scan, points, 4, 5, 1.0);
    let t = Instant::now();
    fit(dragged, start.as_ref())?;
    Ok(ms(t))
}

/// `points` with landmark `moved` dragged `distance` along the scan's surface, away from landmark
/// `from` (unchanged where the scan has no surface near it).
pub fn drag_landmark(
    bvh: &crate::geom::bvh::MeshBvh,
    scan: &crate::geom::TriMesh,
    points: [glam::Vec3; 6],
    moved: usize,
    from: usize,
    distance: f32,
) -> [glam::Vec3; 6] {
    let Some(hit) = bvh.closest_point(points[moved]) else {
        return points;
    };
    let normal = scan
        .triangle_normal_scaled(hit.triangle as usize)
        .normalize_or_zero();
    let away = points[moved] - points[from];
    let along = (away - normal * away.dot(normal)).normalize_or_zero();
    let mut dragged = points;
    dragged[moved] += along * distance;
    dragged
}

/// Playback frames per timing: the first second of happiness from rest, where the skin moves most.
const PLAYBACK_FRAMES: usize = 60;

/// Mean milliseconds per 60 Hz playback frame of `model` over `PLAYBACK_FRAMES` of happiness.
fn playback_frame_ms(model: &crate::model::FaceModel) -> anyhow::Result<f64> {
    let mut animator = crate::sim::animator::Animator::new(model)?;
    animator.set_expression(&crate::sim::expression::require("happiness")?)?;
    let t = Instant::now();
    for _ in 0..PLAYBACK_FRAMES {
        animator.step(1.0 / 60.0);
    }
    Ok(ms(t) / PLAYBACK_FRAMES as f64)
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// A scratch folder for the scans.
fn tempfile_dir() -> anyhow::Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("facefit-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    Ok(dir)
}
