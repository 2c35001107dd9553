//! The generic skin's topology: a graded quad grid over the chart (`model::shape`), with concentric
//! edge loops around each eye opening and the mouth slit, built for the subject's left half (u ≥ 0),
//! mirrored and welded on the midline, then triangulated along each quad's shorter diagonal in 3D.
//!
//! Every vertex is a chart point, so the skin is exactly the generic `FaceShape` sampled there, and a
//! person's ground-truth correspondence is the same chart point on that person.

// Grid code indexes columns and rows by (i, j): the indices are the topology, not incidental.
#![allow(clippy::needless_range_loop)]

use glam::{Vec2, Vec3};

use crate::model::shape::{FaceShape, CHART_RADIUS_MM};

/// Concentric loops between the eye block's rectangle and the lid margin (the margin included).
const EYE_RINGS: usize = 4;
/// Concentric loops between the mouth block's rectangle and the slit (the slit included).
const MOUTH_RINGS: usize = 5;
/// Relaxation passes and step fraction (see `relax`).
const RELAX_ITERATIONS: usize = 12;
const RELAX_RATE: f32 = 0.5;
/// Half the mouth slit's opening at the midline, mm (the lips part by this much each side of stomion).
const SLIT_HALF_GAP_MM: f32 = 0.5;

/// The skin before it becomes a `TriMesh`: chart points, triangles and the loops the rig names.
#[derive(Clone, Debug)]
pub struct SkinLayout {
    /// Chart coordinate of each vertex.
    pub chart: Vec<Vec2>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// For each vertex, its mirror image (itself on the midline).
    pub mirror: Vec<u32>,
    /// Eye-opening loops of the subject's right and left eye, in order.
    pub eye_loop_right: Vec<u32>,
    /// See `eye_loop_right`.
    pub eye_loop_left: Vec<u32>,
    /// The mouth slit: upper lip edge from the right corner to the left, then the lower lip edge back.
    pub mouth_loop: Vec<u32>,
    /// Ring index of each vertex around the left or right eye (0 = lid margin), `None` elsewhere.
    pub eye_ring: Vec<Option<u8>>,
    /// Ring index around the mouth (0 = slit edge), `None` elsewhere.
    pub mouth_ring: Vec<Option<u8>>,
}

/// Half mesh under construction.
struct Half {
    chart: Vec<Vec2>,
    quads: Vec<[u32; 4]>,
    eye_ring: Vec<Option<u8>>,
    mouth_ring: Vec<Option<u8>>,
}

impl Half {
    fn add(&mut self, c: Vec2) -> u32 {
        self.chart.push(c);
        self.eye_ring.push(None);
        self.mouth_ring.push(None);
        (self.chart.len() - 1) as u32
    }
}

/// Splits `[a, b]` into equal steps no longer than `step`, returning the inner and end points
/// (not `a`).
fn subdivide(a: f32, b: f32, step: f32) -> Vec<f32> {
    let n = ((b - a) / step).ceil().max(1.0) as usize;
    (1..=n).map(|i| a + (b - a) * i as f32 / n as f32).collect()
}

/// Builds the whole skin layout of the generic.
pub fn layout() -> SkinLayout {
    let levels = |name: &str| FaceShape::landmark_chart(name).map(|c| c.y).unwrap_or(0.0);
    let stomion = levels("stomion");
    let gnathion = levels("gnathion");
    let (_, hi) = FaceShape::chart_bounds();
    let u_max = hi.x;
    let en = FaceShape::landmark_chart("left_eye_inner").unwrap_or_default();
    let ex = FaceShape::landmark_chart("left_eye_outer").unwrap_or_default();
    let ch = FaceShape::landmark_chart("mouth_left").unwrap_or_default();

    // Column positions (u ≥ 0): finer across the eye and mouth, coarser toward the ear.
    let u_eye_lo = FaceShape::generic_chart_of(10.0, 0.0).x;
    let u_eye_hi = FaceShape::generic_chart_of(52.0, 0.0).x;
    let u_mouth_hi = FaceShape::generic_chart_of(34.0, stomion).x;
    let mut cols = vec![0.0];
    cols.extend(subdivide(0.0, u_eye_lo, 4.3));
    let i_eye_lo = cols.len() - 1;
    cols.extend(subdivide(u_eye_lo, u_mouth_hi, 3.4));
    let i_mouth_hi = cols.len() - 1;
    cols.extend(subdivide(u_mouth_hi, u_eye_hi, 3.4));
    let i_eye_hi = cols.len() - 1;
    let side_mid = u_eye_hi + 0.45 * (u_max - u_eye_hi);
    cols.extend(subdivide(u_eye_hi, side_mid, 6.2));
    cols.extend(subdivide(side_mid, u_max - 8.0, 6.5));
    cols.extend(subdivide(u_max - 8.0, u_max, 4.0));

    // Row positions: the lowest rows bend to follow the jaw line (see `row_v`).
    let v_split = gnathion + 20.0;
    let v_mouth_lo = stomion - 12.0;
    let v_mouth_hi = stomion + 11.0;
    let v_eye_lo = -9.0;
    let v_eye_hi = 13.5;
    let mut rows = vec![v_split];
    rows.extend(subdivide(v_split, v_mouth_lo, 4.2));
    let j_mouth_lo = rows.len() - 1;
    rows.extend(subdivide(v_mouth_lo, stomion, 3.0));
    let j_stomion = rows.len() - 1;
    rows.extend(subdivide(stomion, v_mouth_hi, 3.0));
    let j_mouth_hi = rows.len() - 1;
    let subnasale = levels("subnasale");
    let pronasale = levels("pronasale");
    rows.extend(subdivide(v_mouth_hi, subnasale, 3.3));
    rows.extend(subdivide(subnasale, pronasale, 2.6));
    rows.extend(subdivide(pronasale, v_eye_lo, 4.7));
    let j_eye_lo = rows.len() - 1;
    rows.extend(subdivide(v_eye_lo, 0.0, 3.2));
    let j_eye_mid = rows.len() - 1;
    rows.extend(subdivide(0.0, v_eye_hi, 3.2));
    let j_eye_hi = rows.len() - 1;
    rows.extend(subdivide(v_eye_hi, 32.0, 4.6));
    rows.extend(subdivide(32.0, hi.y, 6.5));
    // Rows below the split, from the mesh's lower border up to `v_split`.
    let n_bottom = 6usize;
    let nb = n_bottom;
    let bottom_v = |u: f32| {
        let phi = u / CHART_RADIUS_MM;
        let beyond = 24.0 - 6.0 * (phi / 1.3).clamp(0.0, 1.0);
        (FaceShape::jaw_line_chart(u) - beyond).min(v_split - 20.0)
    };
    let row_v = |j: usize, u: f32| -> f32 {
        if j < nb {
            let t = j as f32 / nb as f32;
            bottom_v(u) + (v_split - bottom_v(u)) * t
        } else {
            rows[j - nb]
        }
    };
    let n_rows = rows.len() + nb;
    let j_mouth_lo = j_mouth_lo + nb;
    let j_stomion = j_stomion + nb;
    let j_mouth_hi = j_mouth_hi + nb;
    let j_eye_lo = j_eye_lo + nb;
    let j_eye_mid = j_eye_mid + nb;
    let j_eye_hi = j_eye_hi + nb;

    let in_eye_block =
        |i: usize, j: usize| i > i_eye_lo && i < i_eye_hi && j > j_eye_lo && j < j_eye_hi;
    let in_mouth_block = |i: usize, j: usize| i < i_mouth_hi && j > j_mouth_lo && j < j_mouth_hi;

    let mut half = Half {
        chart: Vec::new(),
        quads: Vec::new(),
        eye_ring: Vec::new(),
        mouth_ring: Vec::new(),
    };
    let mut grid = vec![vec![u32::MAX; n_rows]; cols.len()];
    for j in 0..n_rows {
        for (i, &u) in cols.iter().enumerate() {
            if in_eye_block(i, j) || in_mouth_block(i, j) {
                continue;
            }
            grid[i][j] = half.add(Vec2::new(u, row_v(j, u)));
        }
    }
    for j in 0..n_rows - 1 {
        for i in 0..cols.len() - 1 {
            let cell_in_eye = i >= i_eye_lo && i < i_eye_hi && j >= j_eye_lo && j < j_eye_hi;
            let cell_in_mouth = i < i_mouth_hi && j >= j_mouth_lo && j < j_mouth_hi;
            if cell_in_eye || cell_in_mouth {
                continue;
            }
            half.quads.push([
                grid[i][j],
                grid[i + 1][j],
                grid[i + 1][j + 1],
                grid[i][j + 1],
            ]);
        }
    }

    // The eye block's rectangle, counter-clockwise from its medial side at the eye-corner row:
    // down, along the bottom, up the lateral side, along the top and back down.
    let mut rect = Vec::new();
    for j in (j_eye_lo..=j_eye_mid).rev() {
        rect.push(grid[i_eye_lo][j]);
    }
    for i in i_eye_lo + 1..=i_eye_hi {
        rect.push(grid[i][j_eye_lo]);
    }
    let lower_count = rect.len() + j_eye_mid - j_eye_lo - 1; // segments up to the lateral corner row
    for j in j_eye_lo + 1..=j_eye_hi {
        rect.push(grid[i_eye_hi][j]);
    }
    for i in (i_eye_lo..i_eye_hi).rev() {
        rect.push(grid[i][j_eye_hi]);
    }
    for j in (j_eye_mid + 1..j_eye_hi).rev() {
        rect.push(grid[i_eye_lo][j]);
    }
    // rect[0] is the medial corner row; rect[lower_count] the lateral one.
    let margin = eye_margin_points(&half.chart, &rect, lower_count, en, ex);
    let eye_loops = fill_rings(
        &mut half,
        &rect,
        &margin,
        EYE_RINGS,
        1.25,
        true,
        |h, v, k| h.eye_ring[v as usize] = Some(k as u8),
    );
    let eye_loop_left = eye_loops.last().cloned().unwrap_or_default();

    // The mouth block's half rectangle, counter-clockwise round the mouth: from the midline at the
    // bottom, along the bottom, up the lateral side, and back along the top to the midline.
    let mut path = Vec::new();
    for i in 0..=i_mouth_hi {
        path.push(grid[i][j_mouth_lo]);
    }
    for j in j_mouth_lo + 1..=j_mouth_hi {
        path.push(grid[i_mouth_hi][j]);
    }
    let corner_at = i_mouth_hi + (j_stomion - j_mouth_lo);
    for i in (0..i_mouth_hi).rev() {
        path.push(grid[i][j_mouth_hi]);
    }
    let slit = slit_points(&half.chart, &path, corner_at, ch, stomion);
    let mouth_paths = fill_rings(
        &mut half,
        &path,
        &slit,
        MOUTH_RINGS,
        1.0,
        false,
        |h, v, k| h.mouth_ring[v as usize] = Some(k as u8),
    );
    let slit_half = mouth_paths.last().cloned().unwrap_or_default();

    relax(&mut half);
    mirror_and_triangulate(half, &eye_loop_left, &slit_half, corner_at)
}

/// Tangential relaxation in the chart: each free vertex moves toward the 3D centroid of its quad
/// neighbours, the step mapped back to the chart through the surface's Jacobian, so cells that the
/// nose's slopes or the head's curvature stretch in 3D even out while every vertex stays on the
/// surface. Border, ring and midline vertices stay.
fn relax(half: &mut Half) {
    let shape = FaceShape::new(crate::model::shape::FaceParams::generic());
    let n = half.chart.len();
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut edge_uses: std::collections::BTreeMap<(u32, u32), u32> =
        std::collections::BTreeMap::new();
    for q in &half.quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            if !neighbours[a as usize].contains(&b) {
                neighbours[a as usize].push(b);
                neighbours[b as usize].push(a);
            }
            *edge_uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut fixed = vec![false; n];
    // The rings keep their concentric shape and the midline its anatomical levels.
    for i in 0..n {
        fixed[i] =
            half.eye_ring[i].is_some() || half.mouth_ring[i].is_some() || half.chart[i].x == 0.0;
    }
    for (&(a, b), &uses) in &edge_uses {
        let on_midline = half.chart[a as usize].x == 0.0 && half.chart[b as usize].x == 0.0;
        if uses == 1 && !on_midline {
            fixed[a as usize] = true;
            fixed[b as usize] = true;
        }
    }
    for _ in 0..RELAX_ITERATIONS {
        let positions: Vec<Vec3> = half.chart.iter().map(|&c| shape.point(c)).collect();
        let mut next = half.chart.clone();
        for i in 0..n {
            if fixed[i] || neighbours[i].is_empty() {
                continue;
            }
            let c = half.chart[i];
            let centroid = neighbours[i]
                .iter()
                .map(|&j| positions[j as usize])
                .sum::<Vec3>()
                / neighbours[i].len() as f32;
            let d = centroid - positions[i];
            let h = 0.05;
            let ju = (shape.point(c + Vec2::new(h, 0.0)) - shape.point(c - Vec2::new(h, 0.0)))
                / (2.0 * h);
            let jv = (shape.point(c + Vec2::new(0.0, h)) - shape.point(c - Vec2::new(0.0, h)))
                / (2.0 * h);
            let midline = c.x == 0.0;
            let step = if midline {
                Vec2::new(0.0, d.dot(jv) / jv.length_squared().max(1e-6))
            } else {
                let (a, b, cc) = (ju.dot(ju), ju.dot(jv), jv.dot(jv));
                let det = a * cc - b * b;
                if det.abs() < 1e-8 {
                    continue;
                }
                let (ru, rv) = (ju.dot(d), jv.dot(d));
                Vec2::new((cc * ru - b * rv) / det, (a * rv - b * ru) / det)
            };
            // Never more than a third of the way to the nearest neighbour, so no cell folds.
            let nearest = neighbours[i]
                .iter()
                .map(|&j| half.chart[j as usize].distance(c))
                .fold(f32::INFINITY, f32::min);
            let step = (step * RELAX_RATE).clamp_length_max(nearest / 3.0);
            let mut moved = c + step;
            if !midline {
                moved.x = moved.x.max(0.05);
            }
            next[i] = moved;
        }
        half.chart = next;
    }
}

/// The lid margin sampled to match the rectangle: `rect[0..=lower_count]` pairs with the lower lid
/// from en to ex, the rest with the upper lid from ex back to en, by arc-length fraction.
fn eye_margin_points(
    chart: &[Vec2],
    rect: &[u32],
    lower_count: usize,
    en: Vec2,
    ex: Vec2,
) -> Vec<Vec2> {
    let pts: Vec<Vec2> = rect.iter().map(|&i| chart[i as usize]).collect();
    let n = pts.len();
    let fractions = |range: std::ops::Range<usize>| -> Vec<f32> {
        let mut acc = vec![0.0];
        for k in range.clone().skip(1) {
            let a = pts[(k - 1) % n];
            let b = pts[k % n];
            acc.push(acc.last().copied().unwrap_or(0.0) + a.distance(b));
        }
        let total = acc.last().copied().unwrap_or(1.0).max(1e-6);
        acc.iter().map(|a| a / total).collect()
    };
    let lower = fractions(0..lower_count + 1);
    let upper = fractions(lower_count..n + 1);
    let mut out = Vec::with_capacity(n);
    for (k, f) in lower.iter().enumerate() {
        let _ = k;
        // Lower lid en → ex: boundary parameter from 1 (en) down to 0.5 (ex).
        out.push(margin_chart(1.0 - 0.5 * f, en, ex));
    }
    for f in upper.iter().skip(1).take(n - lower_count - 1) {
        // Upper lid ex → en: parameter 0.5 → 0.
        out.push(margin_chart(0.5 - 0.5 * f, en, ex));
    }
    out
}

/// Chart point of the lid margin at boundary parameter t (0 = en, 0.5 = ex), snapping the corners to
/// the landmarks' chart points exactly.
fn margin_chart(t: f32, en: Vec2, ex: Vec2) -> Vec2 {
    let t = t.rem_euclid(1.0);
    if t.abs() < 1e-6 || (t - 1.0).abs() < 1e-6 {
        return en;
    }
    if (t - 0.5).abs() < 1e-6 {
        return ex;
    }
    FaceShape::eye_opening_chart(t)
}

/// The half slit matching `path`: lower lip edge from the midline to the corner (`path[..=corner]`),
/// then the upper lip edge back to the midline, by arc-length fraction.
fn slit_points(chart: &[Vec2], path: &[u32], corner: usize, ch: Vec2, stomion: f32) -> Vec<Vec2> {
    let pts: Vec<Vec2> = path.iter().map(|&i| chart[i as usize]).collect();
    let fractions = |range: std::ops::RangeInclusive<usize>| -> Vec<f32> {
        let idx: Vec<usize> = range.collect();
        let mut acc = vec![0.0];
        for w in idx.windows(2) {
            acc.push(acc.last().copied().unwrap_or(0.0) + pts[w[0]].distance(pts[w[1]]));
        }
        let total = acc.last().copied().unwrap_or(1.0).max(1e-6);
        acc.iter().map(|a| a / total).collect()
    };
    let gap = |u: f32| {
        let q = (1.0 - (u / ch.x).powi(2)).max(0.0);
        SLIT_HALF_GAP_MM * q.sqrt()
    };
    let mut out = Vec::new();
    for f in fractions(0..=corner) {
        let u = ch.x * f;
        out.push(Vec2::new(u, stomion - gap(u)));
    }
    for f in fractions(corner..=pts.len() - 1).iter().skip(1) {
        let u = ch.x * (1.0 - f);
        out.push(Vec2::new(u, stomion + gap(u)));
    }
    if let Some(last) = out.last_mut() {
        last.x = 0.0;
    }
    if let Some(first) = out.first_mut() {
        first.x = 0.0;
    }
    out[corner] = ch;
    out
}

/// Adds the loops between `outer` (existing vertices) and `inner` (new points, one per outer vertex),
/// `rings` of them with the innermost on `inner` (spaced by `grading`: above 1 they crowd toward
/// `inner`), and the quads between consecutive loops. `closed`
/// loops wrap around. Returns the loops from outer to inner (the outer one first).
fn fill_rings(
    half: &mut Half,
    outer: &[u32],
    inner: &[Vec2],
    rings: usize,
    grading: f32,
    closed: bool,
    mut tag: impl FnMut(&mut Half, u32, usize),
) -> Vec<Vec<u32>> {
    let start: Vec<Vec2> = outer.iter().map(|&i| half.chart[i as usize]).collect();
    let mut loops = vec![outer.to_vec()];
    for k in 1..=rings {
        // Rings crowd toward the opening, as the orbicularis rings of animation topology do.
        let s = 1.0 - (1.0 - k as f32 / rings as f32).powf(grading);
        let ring: Vec<u32> = start
            .iter()
            .zip(inner)
            .map(|(a, b)| half.add(*a + (*b - *a) * s))
            .collect();
        for &v in &ring {
            tag(half, v, rings - k);
        }
        loops.push(ring);
    }
    for w in loops.windows(2) {
        let (o, n) = (&w[0], &w[1]);
        let count = if closed { o.len() } else { o.len() - 1 };
        for i in 0..count {
            let i1 = (i + 1) % o.len();
            half.quads.push([o[i], o[i1], n[i1], n[i]]);
        }
    }
    loops
}

/// Smallest interior angle of a 3D triangle, degrees.
pub fn min_angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let angle = |p: Vec3, q: Vec3, r: Vec3| (q - p).angle_between(r - p).to_degrees();
    angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b))
}

/// Mirrors the left half about u = 0 (welding the midline), triangulates every quad along its
/// shorter 3D diagonal (mirrored quads mirrored, so the triangulation is symmetric too).
fn mirror_and_triangulate(
    half: Half,
    eye_loop_left: &[u32],
    slit_half: &[u32],
    corner: usize,
) -> SkinLayout {
    let generic = FaceShape::new(crate::model::shape::FaceParams::generic());
    let n = half.chart.len();
    let mut chart = half.chart.clone();
    let mut mirror = vec![0u32; n];
    let mut eye_ring = half.eye_ring.clone();
    let mut mouth_ring = half.mouth_ring.clone();
    for i in 0..n {
        let c = half.chart[i];
        if c.x == 0.0 {
            mirror[i] = i as u32;
        } else {
            mirror[i] = chart.len() as u32;
            chart.push(Vec2::new(-c.x, c.y));
            eye_ring.push(half.eye_ring[i]);
            mouth_ring.push(half.mouth_ring[i]);
        }
    }
    let mut full_mirror = mirror.clone();
    full_mirror.resize(chart.len(), 0);
    for i in 0..n {
        full_mirror[mirror[i] as usize] = i as u32;
    }
    let positions: Vec<Vec3> = chart.iter().map(|&c| generic.point(c)).collect();
    let mut left_tris = Vec::new();
    for q in &half.quads {
        let [a, b, c, d] = *q;
        let p = |i: u32| positions[i as usize];
        // The diagonal whose two triangles have the larger smallest angle.
        let split_ac = min_angle(p(a), p(b), p(c)).min(min_angle(p(a), p(c), p(d)));
        let split_bd = min_angle(p(a), p(b), p(d)).min(min_angle(p(b), p(c), p(d)));
        if split_ac >= split_bd {
            left_tris.push([a, b, c]);
            left_tris.push([a, c, d]);
        } else {
            left_tris.push([a, b, d]);
            left_tris.push([b, c, d]);
        }
    }
    let mut triangles = left_tris.clone();
    for t in &left_tris {
        let m = |i: u32| mirror[i as usize];
        triangles.push([m(t[0]), m(t[2]), m(t[1])]);
    }
    let eye_loop_right: Vec<u32> = eye_loop_left
        .iter()
        .rev()
        .map(|&i| mirror[i as usize])
        .collect();
    // Mouth loop: upper lip edge from the right corner to the left one, then the lower lip edge back.
    // `slit_half` runs from the lower midline to the left corner (index `corner`) to the upper midline.
    let m = |i: u32| mirror[i as usize];
    let upper_left: Vec<u32> = slit_half[corner..].iter().rev().copied().collect(); // midline → corner
    let lower_left: Vec<u32> = slit_half[..=corner].to_vec(); // midline → corner
    let mut mouth_loop: Vec<u32> = upper_left.iter().rev().map(|&i| m(i)).collect(); // right corner → midline
    mouth_loop.extend(upper_left.iter().skip(1)); // → left corner
    mouth_loop.extend(lower_left.iter().rev().skip(1)); // → lower midline
    let lower_right: Vec<u32> = lower_left.iter().map(|&i| m(i)).collect();
    mouth_loop.extend(
        lower_right
            .iter()
            .skip(1)
            .take(lower_right.len().saturating_sub(2)),
    ); // → before right corner
    SkinLayout {
        chart,
        triangles,
        mirror: full_mirror,
        eye_loop_right,
        eye_loop_left: eye_loop_left.to_vec(),
        mouth_loop,
        eye_ring,
        mouth_ring,
    }
}
