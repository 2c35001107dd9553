//! Speed of the geometry queries (issue 2 items 5–6), on one core, release build:
//! `cargo bench --bench geom` (add `--no-default-features` to skip building the GUI).
//!
//! Targets: BVH build ≤ 30 ms for 120k triangles, 10k closest-point queries ≤ 10 ms, Chart2d build
//! ≤ 20 ms for 120k triangles, 3k chart queries ≤ 1 ms. Prints the median of repeated runs.
//!
//! This machine's speed drifts by up to 1.5× between runs, so judge a change by running the old and
//! the new bench binary (copied aside from `target/release/deps`) one after the other, several times,
//! and comparing minima: `python3 scripts/bench_compare.py 3 OLD NEW` does that.
//! The repeated builds also measure glibc's heap: a change in when a large buffer is allocated can make
//! it trim and refault the heap on every build (`perf stat -e page-faults` shows it);
//! `MALLOC_TRIM_THRESHOLD_=1000000000 MALLOC_MMAP_THRESHOLD_=1000000000` takes that out of a
//! comparison.

use std::hint::black_box;
use std::time::{Duration, Instant};

use facefit::geom::bvh::MeshBvh;
use facefit::geom::chart2d::Chart2d;
use glam::{Vec2, Vec3};

mod common;
use common::thread_cpu_time;

/// Rings and segments of the test sphere: 2 × 200 × 300 = 120k triangles.
const RINGS: usize = 200;
const SEGMENTS: usize = 300;

/// A deterministic xorshift generator, so every run measures the same queries.
struct Rng(u64);

impl Rng {
    fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A bumpy sphere of radius about 100 mm (a head-sized closed surface with curvature everywhere), as
/// a `(RINGS + 1) × SEGMENTS` vertex grid; also returns each vertex's (u, v) in the grid's chart.
fn bumpy_sphere() -> (Vec<Vec3>, Vec<Vec2>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    let mut chart = Vec::new();
    for r in 0..=RINGS {
        let polar = std::f32::consts::PI * r as f32 / RINGS as f32;
        for s in 0..SEGMENTS {
            let azimuth = std::f32::consts::TAU * s as f32 / SEGMENTS as f32;
            let radius = 100.0 * (1.0 + 0.05 * (8.0 * polar).sin() * (6.0 * azimuth).sin());
            positions.push(
                Vec3::new(
                    polar.sin() * azimuth.cos(),
                    polar.cos(),
                    polar.sin() * azimuth.sin(),
                ) * radius,
            );
            chart.push(Vec2::new(
                s as f32 / SEGMENTS as f32,
                r as f32 / RINGS as f32,
            ));
        }
    }
    let mut triangles = Vec::with_capacity(2 * RINGS * SEGMENTS);
    for r in 0..RINGS {
        for s in 0..SEGMENTS {
            let (s1, row, next) = ((s + 1) % SEGMENTS, r * SEGMENTS, (r + 1) * SEGMENTS);
            let (a, b, c, d) = (row + s, row + s1, next + s1, next + s);
            triangles.push([a as u32, c as u32, b as u32]);
            triangles.push([a as u32, d as u32, c as u32]);
        }
    }
    (positions, chart, triangles)
}

/// A planar chart of 120k triangles: the sphere's grid opened flat (the seam column duplicated, as a UV
/// layout would), its interior vertices jittered.
fn flat_chart() -> (Vec<Vec2>, Vec<[u32; 3]>) {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (cols, rows) = (SEGMENTS + 1, RINGS + 1);
    let mut points = Vec::with_capacity(cols * rows);
    for r in 0..rows {
        for c in 0..cols {
            let interior = r > 0 && r < rows - 1 && c > 0 && c < cols - 1;
            let jitter = if interior {
                Vec2::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5) * 0.4
            } else {
                Vec2::ZERO
            };
            points.push(
                (Vec2::new(c as f32, r as f32) + jitter) / Vec2::new(SEGMENTS as f32, RINGS as f32),
            );
        }
    }
    let mut triangles = Vec::with_capacity(2 * RINGS * SEGMENTS);
    for r in 0..rows - 1 {
        for c in 0..cols - 1 {
            let (a, b) = (r * cols + c, r * cols + c + 1);
            let (d, e) = (a + cols, b + cols);
            triangles.push([a as u32, b as u32, e as u32]);
            triangles.push([a as u32, e as u32, d as u32]);
        }
    }
    (points, triangles)
}

/// Median (CPU time, wall time) of `runs` calls of `f`; CPU time falls back to wall time.
fn median(runs: usize, mut f: impl FnMut()) -> (Duration, Duration) {
    f();
    let mut cpu = Vec::with_capacity(runs);
    let mut wall = Vec::with_capacity(runs);
    for _ in 0..runs {
        let (c0, w0) = (thread_cpu_time(), Instant::now());
        f();
        let w = w0.elapsed();
        wall.push(w);
        cpu.push(match (c0, thread_cpu_time()) {
            (Some(a), Some(b)) => b.saturating_sub(a),
            _ => w,
        });
    }
    cpu.sort();
    wall.sort();
    (cpu[runs / 2], wall[runs / 2])
}

fn report(what: &str, (cpu, wall): (Duration, Duration), target_ms: Option<f64>) {
    let ms = cpu.as_secs_f64() * 1e3;
    let wall_ms = wall.as_secs_f64() * 1e3;
    let verdict = match target_ms {
        Some(target) if ms <= target => format!("target ≤ {target} ms: ok"),
        Some(target) => format!("target ≤ {target} ms: OVER"),
        None => String::new(),
    };
    println!("{what:<62} {ms:>9.3} ms cpu {wall_ms:>9.3} ms wall   {verdict}");
}

/// The two ways of asking for 10k closest points, both against the ≤ 10 ms target: the batch call
/// (what callers with many points use) and one `closest_point` call per point (what a caller with one
/// point at a time gets). A third row measures the floor the batch call approaches: 10k queries that
/// find everything they read in the cache (1,250 of the points, each asked 8 times in a row), so what
/// is left is the walk's own work.
fn closest_point_rows(bvh: &MeshBvh, what: &str, points: &[Vec3]) {
    let t = median(21, || {
        black_box(bvh.closest_points(black_box(points)));
    });
    report(
        &format!("10k closest_points (batch), {what}"),
        t,
        Some(10.0),
    );
    let t = median(21, || {
        for &p in points {
            black_box(bvh.closest_point(black_box(p)));
        }
    });
    report(
        &format!("10k closest_point (one by one), {what}"),
        t,
        Some(10.0),
    );
    let hot: Vec<Vec3> = points.iter().take(1_250).flat_map(|&p| [p; 8]).collect();
    let t = median(21, || {
        for &p in &hot {
            black_box(bvh.closest_point(black_box(p)));
        }
    });
    report(
        "  cache-hot floor (1,250 points, each 8× in a row)",
        t,
        None,
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument is not supported, everything runs.
    let (positions, _, triangles) = bumpy_sphere();
    println!(
        "bumpy sphere: {} vertices, {} triangles; medians of repeated runs, one thread",
        positions.len(),
        triangles.len()
    );

    let build = median(15, || {
        black_box(MeshBvh::build(black_box(&positions), black_box(&triangles)));
    });
    report("MeshBvh::build, 120k triangles", build, Some(30.0));

    let bvh = MeshBvh::build(&positions, &triangles);
    let mut rng = Rng(12345);
    // Points within ±5 mm (±1 mm) of the surface, the case of fitting a generic model to a scan, in
    // random order over the whole surface (the cache rarely helps). Triangles are about 2 mm across, so a
    // point 5 mm off has to look at every triangle within 5 mm.
    let mut near_surface = |half_offset_mm: f32| -> Vec<Vec3> {
        (0..10_000)
            .map(|_| {
                let i = (rng.next_f32() * positions.len() as f32) as usize % positions.len();
                let p = positions[i];
                p + p.normalize() * (rng.next_f32() - 0.5) * 2.0 * half_offset_mm
            })
            .collect()
    };
    let near = near_surface(5.0);
    let near_1mm = near_surface(1.0);
    let on_surface = near_surface(0.0);
    // Points anywhere in a box twice the sphere's size, inside and out.
    let anywhere: Vec<Vec3> = (0..10_000)
        .map(|_| {
            Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 400.0 - Vec3::splat(200.0)
        })
        .collect();

    // The coherent set: the same kind of points in the order of the mesh's vertices, as when fitting a
    // generic model's vertices one after another (neighbouring queries reuse the cache).
    let coherent: Vec<Vec3> = positions
        .iter()
        .step_by(6)
        .take(10_000)
        .map(|&p| p * (1.0 + (rng.next_f32() - 0.5) * 0.1))
        .collect();
    for (what, points) in [
        ("within 5 mm, random order", &near),
        ("within 1 mm, random order", &near_1mm),
        ("on the surface, random order", &on_surface),
        ("within 5 mm, mesh order", &coherent),
    ] {
        closest_point_rows(&bvh, what, points);
    }
    let t = median(21, || {
        for &p in &anywhere {
            black_box(bvh.closest_point(black_box(p)));
        }
    });
    report("10k closest_point, anywhere in a 400 mm box", t, None);
    let t = median(21, || {
        for &p in &near {
            black_box(bvh.closest_point_within(black_box(p), 2.0));
        }
    });
    report("10k closest_point_within 2 mm", t, None);

    // The real case: a 120k-triangle synthetic face scan (near-uniform triangles, holes, a border),
    // points within ±5 mm and on the surface, random order.
    let scan = facefit::synth::generate(&facefit::synth::SynthOptions {
        seed: 1,
        triangles: 120_000,
        holes: true,
        ..Default::default()
    })
    .scan;
    let normals = scan.compute_vertex_normals();
    let face = MeshBvh::from_mesh(&scan);
    let mut off_face = |half_offset_mm: f32| -> Vec<Vec3> {
        (0..10_000)
            .map(|_| {
                let n = scan.positions.len();
                let i = (rng.next_f32() * n as f32) as usize % n;
                scan.positions[i] + normals[i] * (rng.next_f32() - 0.5) * 2.0 * half_offset_mm
            })
            .collect()
    };
    let (face_near, face_on) = (off_face(5.0), off_face(0.0));
    println!("synthetic face scan: {} triangles", scan.triangles.len());
    for (what, points) in [
        ("face, within 5 mm, random", &face_near),
        ("face, on the surface, random", &face_on),
    ] {
        closest_point_rows(&face, what, points);
    }

    // Rays from outside toward the centre, as when projecting onto a scan along normals.
    let rays: Vec<(Vec3, Vec3)> = near
        .iter()
        .map(|p| {
            let dir = p.normalize();
            (dir * 300.0, -dir)
        })
        .collect();
    let t = median(21, || {
        for &(o, d) in &rays {
            black_box(bvh.ray_hit(black_box(o), d, f32::INFINITY));
        }
    });
    report("10k ray_hit (closest)", t, None);
    let t = median(21, || {
        for &(o, d) in &rays {
            black_box(bvh.ray_hits(black_box(o), d, f32::INFINITY));
        }
    });
    report("10k ray_hits (all, two per ray)", t, None);

    let (points, chart_triangles) = flat_chart();
    println!(
        "flat chart: {} points, {} triangles",
        points.len(),
        chart_triangles.len()
    );
    let build = median(15, || {
        black_box(Chart2d::build(
            black_box(&points),
            black_box(&chart_triangles),
        ));
    });
    report("Chart2d::build, 120k triangles", build, Some(20.0));

    let chart = Chart2d::build(&points, &chart_triangles);
    let queries: Vec<Vec2> = (0..3_000)
        .map(|_| Vec2::new(rng.next_f32(), rng.next_f32()))
        .collect();
    let mut found = 0usize;
    let t = median(51, || {
        for &q in &queries {
            chart.for_each_hit(black_box(q), |h| {
                black_box(h);
                found += 1;
            });
        }
    });
    report("3k Chart2d::for_each_hit", t, Some(1.0));
    let t = median(51, || {
        for &q in &queries {
            black_box(chart.locate_all(black_box(q)));
        }
    });
    report("3k Chart2d::locate_all", t, None);
    let t = median(51, || {
        for &q in &queries {
            black_box(chart.locate(black_box(q)));
        }
    });
    report("3k Chart2d::locate", t, None);
    black_box(found);
}
