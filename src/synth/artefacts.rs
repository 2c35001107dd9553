//! Scanner artefacts: Gaussian noise along the normal, and holes where structured-light and laser
//! scanners lose the surface — the nostrils and under the chin (no line of sight), a few random
//! drop-outs (specular spots, occlusion), and a ragged border where the scan's field of view ends.
//!
//! Holes are decided per triangle from chart positions and millimetre radii, so the same person has the
//! same holes at every sampling density.

use glam::{Vec2, Vec3};

use super::rng::{hash_gaussian, Rng};

/// A triangle is dropped as "under the chin" when its unit normal's y is below this (facing down)…
const CHIN_NORMAL_Y: f32 = -0.45;
/// …and its centroid lies this far below the mouth corners, millimetres.
const CHIN_BELOW_MOUTH_MM: f32 = 18.0;
/// A nostril hole covers the chart where the face's nostril feature exceeds this.
const NOSTRIL_LEVEL: f32 = 0.5;
/// Random holes keep this clearance (millimetres, beyond their radius) from the points that must stay
/// visible (the landmarks), so a person can still click them.
const CLEARANCE_MM: f32 = 10.0;

/// One random drop-out: a disc in the chart, its radius measured on the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// Centre, chart coordinates.
    pub centre: Vec2,
    /// Radius, millimetres.
    pub radius_mm: f32,
}

/// How deep the ragged border eats into one edge of the chart, as a function of the position along it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EdgeProfile {
    /// Depth everywhere, millimetres.
    base_mm: f32,
    /// Amplitudes (mm), wavelengths (mm) and phases of three sines.
    waves: [(f32, f32, f32); 3],
}

impl EdgeProfile {
    fn random(rng: &mut Rng) -> Self {
        let mut wave = |amplitude: f32, wavelength: f32| {
            (
                amplitude * rng.range(0.6, 1.0),
                wavelength * rng.range(0.7, 1.3),
                rng.range(0.0, std::f32::consts::TAU),
            )
        };
        let waves = [wave(4.0, 70.0), wave(2.0, 23.0), wave(1.0, 8.0)];
        Self {
            base_mm: 7.5,
            waves,
        }
    }

    fn depth_mm(&self, along_mm: f32) -> f32 {
        self.base_mm
            + self
                .waves
                .iter()
                .map(|&(a, l, phase)| a * (std::f32::consts::TAU * along_mm / l + phase).sin())
                .sum::<f32>()
    }
}

/// Which triangles of a sampled chart a simulated scanner loses. Built once per person and seed.
#[derive(Clone, Debug, PartialEq)]
pub struct HolePlan {
    lo: Vec2,
    hi: Vec2,
    metric: Vec2,
    /// The random drop-outs.
    pub discs: Vec<Disc>,
    /// Left, right, bottom, top edge profiles of the ragged border.
    edges: [EdgeProfile; 4],
    /// Height (person frame, mm) below which downward-facing skin is lost.
    chin_y_mm: f32,
}

impl HolePlan {
    /// Plans the holes of a chart `[lo, hi]` with `metric` millimetres per chart unit: 3 to 5 random discs
    /// of 2.5–6 mm radius away from `keep_visible` (chart points), a ragged border, and the under-chin cut
    /// below `mouth_y_mm` (the mouth corners' height in the person's frame).
    pub fn new(
        lo: Vec2,
        hi: Vec2,
        metric: Vec2,
        seed: u64,
        keep_visible: &[Vec2],
        mouth_y_mm: f32,
    ) -> Self {
        let mut rng = Rng::new(seed, 0x686f_6c65);
        let edges = [
            EdgeProfile::random(&mut rng),
            EdgeProfile::random(&mut rng),
            EdgeProfile::random(&mut rng),
            EdgeProfile::random(&mut rng),
        ];
        let count = 3 + (rng.next_u64() % 3) as usize;
        let mut discs = Vec::with_capacity(count);
        let size = hi - lo;
        for _ in 0..200 {
            if discs.len() == count {
                break;
            }
            let centre = lo + size * Vec2::new(rng.range(0.2, 0.8), rng.range(0.2, 0.8));
            let radius_mm = rng.range(2.5, 6.0);
            let clear = keep_visible
                .iter()
                .all(|&k| ((k - centre) * metric).length() > radius_mm + CLEARANCE_MM);
            if clear {
                discs.push(Disc { centre, radius_mm });
            }
        }
        Self {
            lo,
            hi,
            metric,
            discs,
            edges,
            chin_y_mm: mouth_y_mm - CHIN_BELOW_MOUTH_MM,
        }
    }

    /// Whether a scanner keeps the triangle with chart centroid `chart`, person-frame centroid
    /// `centroid_mm` and unit normal `normal`, where the face's nostril feature is `nostril`.
    pub fn keeps(&self, chart: Vec2, centroid_mm: Vec3, normal: Vec3, nostril: f32) -> bool {
        if nostril > NOSTRIL_LEVEL {
            return false;
        }
        if normal.y < CHIN_NORMAL_Y && centroid_mm.y < self.chin_y_mm {
            return false;
        }
        if self
            .discs
            .iter()
            .any(|d| ((chart - d.centre) * self.metric).length() < d.radius_mm)
        {
            return false;
        }
        let from_lo = (chart - self.lo) * self.metric;
        let from_hi = (self.hi - chart) * self.metric;
        let [left, right, bottom, top] = &self.edges;
        from_lo.x > left.depth_mm(from_lo.y)
            && from_hi.x > right.depth_mm(from_lo.y)
            && from_lo.y > bottom.depth_mm(from_lo.x)
            && from_hi.y > top.depth_mm(from_lo.x)
    }
}

/// Scanner noise: each vertex moved along its unit normal by a Gaussian of σ `sigma`, drawn per vertex
/// index so that the result does not depend on evaluation order.
pub fn add_normal_noise(positions: &mut [Vec3], normals: &[Vec3], sigma: f32, seed: u64) {
    if sigma <= 0.0 {
        return;
    }
    for (i, (p, n)) in positions.iter_mut().zip(normals).enumerate() {
        *p += *n * (sigma * hash_gaussian(seed, 0x6e6f_6973, i as u64) as f32);
    }
}

/// Keeps the triangles `keep` marks, drops pieces cut off from the main surface (fewer than 1 % of the
/// largest piece's triangles: a scanner's reconstruction discards such islands), and renumbers the used
/// vertices. Returns the kept triangles in the new numbering and, per new vertex, its old index.
pub fn compact(
    vertex_count: usize,
    triangles: &[[u32; 3]],
    keep: &[bool],
) -> (Vec<[u32; 3]>, Vec<u32>) {
    let kept: Vec<[u32; 3]> = triangles
        .iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(t, _)| *t)
        .collect();
    // Connected pieces by union–find over shared vertices.
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    fn find(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    for &[a, b, c] in &kept {
        for (x, y) in [(a, b), (b, c)] {
            let (rx, ry) = (find(&mut parent, x), find(&mut parent, y));
            if rx != ry {
                parent[rx.max(ry) as usize] = rx.min(ry);
            }
        }
    }
    let mut piece_size = vec![0usize; vertex_count];
    let roots: Vec<u32> = kept.iter().map(|t| find(&mut parent, t[0])).collect();
    for &r in &roots {
        piece_size[r as usize] += 1;
    }
    let largest = piece_size.iter().copied().max().unwrap_or(0);
    let mut new_index = vec![u32::MAX; vertex_count];
    let mut old_index = Vec::new();
    let mut out = Vec::with_capacity(kept.len());
    for (t, &r) in kept.iter().zip(&roots) {
        if piece_size[r as usize] * 100 < largest {
            continue;
        }
        let mut tri = [0u32; 3];
        for (slot, &v) in tri.iter_mut().zip(t) {
            if new_index[v as usize] == u32::MAX {
                new_index[v as usize] = old_index.len() as u32;
                old_index.push(v);
            }
            *slot = new_index[v as usize];
        }
        out.push(tri);
    }
    (out, old_index)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> HolePlan {
        HolePlan::new(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            Vec2::splat(100.0),
            9,
            &[Vec2::ZERO],
            0.0,
        )
    }

    #[test]
    fn the_border_is_ragged_and_the_middle_is_kept() {
        let plan = plan();
        assert!((3..=5).contains(&plan.discs.len()));
        let keeps = |c: Vec2| plan.keeps(c, Vec3::ZERO, Vec3::Z, 0.0);
        assert!(keeps(Vec2::ZERO));
        assert!(!keeps(Vec2::new(-0.999, 0.0)) && !keeps(Vec2::new(0.0, 0.999)));
        // Along the left edge the cut's depth varies by millimetres.
        let depths: Vec<f32> = (0..200)
            .map(|i| {
                let y = -0.9 + 1.8 * i as f32 / 199.0;
                (0..400)
                    .map(|k| -1.0 + k as f32 / 400.0 * 0.3)
                    .find(|&x| keeps(Vec2::new(x, y)))
                    .map_or(30.0, |x| (x + 1.0) * 100.0)
            })
            .collect();
        let (lo, hi) = depths
            .iter()
            .fold((f32::MAX, f32::MIN), |(l, h), &d| (l.min(d), h.max(d)));
        assert!(hi - lo > 4.0 && lo > 0.0, "border depth {lo}..{hi} mm");
    }

    #[test]
    fn nostrils_chin_and_discs_are_holes_away_from_landmarks() {
        let plan = plan();
        let c = Vec2::new(0.1, 0.1);
        assert!(!plan.keeps(c, Vec3::ZERO, Vec3::Z, 0.9));
        assert!(!plan.keeps(c, Vec3::new(0.0, -30.0, 0.0), -Vec3::Y, 0.0));
        assert!(plan.keeps(c, Vec3::new(0.0, 10.0, 0.0), -Vec3::Y, 0.0));
        for d in &plan.discs {
            assert!(!plan.keeps(d.centre, Vec3::ZERO, Vec3::Z, 0.0));
            assert!((d.centre * 100.0).length() > d.radius_mm + CLEARANCE_MM);
        }
    }

    #[test]
    fn compact_drops_islands_and_unused_vertices() {
        // A strip of 200 triangles plus one lone triangle elsewhere.
        let mut triangles: Vec<[u32; 3]> = (0..200u32).map(|i| [i, i + 1, i + 2]).collect();
        triangles.push([300, 301, 302]);
        let mut keep = vec![true; triangles.len()];
        keep[0] = false;
        let (tris, old) = compact(303, &triangles, &keep);
        assert_eq!(tris.len(), 199);
        assert_eq!(old.len(), 201);
        assert!(!old.contains(&0) && !old.contains(&300));
        assert_eq!(old[tris[0][0] as usize], 1);
    }

    #[test]
    fn noise_has_the_requested_sigma_along_the_normal() {
        let mut p = vec![Vec3::ZERO; 10_000];
        let n = vec![Vec3::Y; 10_000];
        add_normal_noise(&mut p, &n, 0.5, 3);
        let rms = (p.iter().map(|p| p.y * p.y).sum::<f32>() / p.len() as f32).sqrt();
        assert!((rms - 0.5).abs() < 0.02, "{rms}");
        assert!(p.iter().all(|p| p.x == 0.0 && p.z == 0.0));
    }
}
