//! Fit quality: the adapted skin coloured by each vertex's distance to the scan, with the
//! legend's scale in scan units and in % of the IOD, the distance histogram, the face areas that fit
//! worst, and the unmatched vertices (grey) and flipped triangles (magenta) drawn over the colours.

use glam::Vec3;

use crate::geom::bvh::MeshBvh;

/// Bins of the distance histogram.
pub const HISTOGRAM_BINS: usize = 24;

/// Each adapted skin vertex's distance to the scan and what the legend and the histogram show.
#[derive(Clone, Debug, PartialEq)]
pub struct FitHeat {
    /// Distance of each skin vertex to the nearest scan surface point, scan units.
    pub distances: Vec<f32>,
    /// The adapted model's inter-ocular distance, scan units (for the % IOD scale).
    pub iod: f32,
    /// The distance the colour scale tops out at (red), scan units: 5% of the IOD (the 95th
    /// percentile without one), so the far skin beyond the scan's border does not wash the face out.
    pub scale: f32,
    /// Vertex counts per bin of `scale / HISTOGRAM_BINS` (the last bin holds everything beyond).
    pub histogram: [u32; HISTOGRAM_BINS],
    /// Mean and largest distance, scan units.
    pub mean: f32,
    /// Largest distance, scan units.
    pub max: f32,
    /// What else the legend lists and the colours mark (empty for the global stage).
    pub issues: FitIssues,
}

/// Where a fit went wrong beyond its distance: from the adaptation's stages.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FitIssues {
    /// Skin vertices with no scan under them (§3.3), filled from their neighbours.
    pub unmatched: Vec<u32>,
    /// Triangles whose normal turned more than 90° from the global stage (DESIGN §5).
    pub flipped: Vec<u32>,
    /// The face areas by mean distance to the scan, worst first: (area, mean distance in scan units,
    /// unmatched vertices in it). Matched vertices lie on the scan by Eq. 19, so in paper mode an area
    /// is far where the scan does not cover it.
    pub worst_areas: Vec<(&'static str, f32, usize)>,
}

/// Grey: a vertex the scan does not cover.
const UNMATCHED_COLOR: Vec3 = Vec3::new(0.45, 0.45, 0.45);
/// Magenta: a corner of a flipped triangle.
const FLIPPED_COLOR: Vec3 = Vec3::new(0.95, 0.10, 0.85);

/// The face area of a generic skin vertex at `p` (the generic's own frame: millimetres, Y up, face
/// toward +Z, eye centres at `eyes_mid`, `iod` apart). The bands follow the generic's features in IOD
/// units: the eyes' row within 0.25 IOD below and 0.4 above the eye centres, the mouth 0.73–1.3 below.
pub fn face_area(p: Vec3, eyes_mid: Vec3, iod: f32) -> &'static str {
    let q = (p - eyes_mid) / iod.max(f32::MIN_POSITIVE);
    if q.x.abs() > 0.73 || q.z < -0.33 {
        return "side of the head";
    }
    match q.y {
        y if y > 0.4 => "forehead",
        y if y > -0.25 => "eyes",
        y if y > -0.73 && q.x.abs() < 0.25 => "nose",
        y if y > -0.73 => "cheeks",
        y if y > -1.3 => "mouth",
        _ => "chin and jaw",
    }
}

impl FitIssues {
    /// The issues of a fitted skin: `matched` per vertex, `flipped` triangle ids, and `distances` per
    /// vertex grouped by the face areas of the generic's positions.
    pub fn of(
        matched: &[bool],
        flipped: Vec<u32>,
        distances: &[f32],
        generic: &[Vec3],
        eyes: (Vec3, Vec3),
    ) -> Self {
        let unmatched: Vec<u32> = (0..matched.len() as u32)
            .filter(|&i| !matched[i as usize])
            .collect();
        let (mid, iod) = ((eyes.0 + eyes.1) * 0.5, eyes.0.distance(eyes.1));
        // (area, sum of distances, vertices, unmatched vertices)
        let mut sums: Vec<(&'static str, f64, usize, usize)> = Vec::new();
        for (i, (&d, &p)) in distances.iter().zip(generic).enumerate() {
            if !d.is_finite() {
                continue;
            }
            let area = face_area(p, mid, iod);
            let unmatched = usize::from(!matched.get(i).copied().unwrap_or(true));
            match sums.iter_mut().find(|s| s.0 == area) {
                Some(s) => {
                    s.1 += f64::from(d);
                    s.2 += 1;
                    s.3 += unmatched;
                }
                None => sums.push((area, f64::from(d), 1, unmatched)),
            }
        }
        let mut worst_areas: Vec<(&'static str, f32, usize)> = sums
            .into_iter()
            .map(|(a, sum, n, u)| (a, (sum / n as f64) as f32, u))
            .collect();
        worst_areas.sort_by(|a, b| b.1.total_cmp(&a.1));
        Self {
            unmatched,
            flipped,
            worst_areas,
        }
    }
}

impl FitHeat {
    /// Measures `skin` (positions in scan coordinates) against the scan's `bvh`.
    pub fn measure(skin: &[Vec3], bvh: &MeshBvh, iod: f32) -> Self {
        let distances: Vec<f32> = bvh
            .closest_points(skin)
            .into_iter()
            .map(|c| c.map_or(f32::INFINITY, |c| c.distance))
            .collect();
        let mut finite: Vec<f32> = distances
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        finite.sort_by(f32::total_cmp);
        let pick = |q: f32| {
            finite
                .get(((finite.len() as f32 - 1.0) * q).round().max(0.0) as usize)
                .copied()
                .unwrap_or(0.0)
        };
        // 5% of the IOD (about 3 mm on an adult) spans what a fit gets right or wrong on the face; the
        // skin beyond the scan's border (back of the head, neck) is far off and saturates red instead of
        // stretching the scale. Without an IOD, the 95th percentile; never zero (a perfect fit).
        let scale = if iod > 0.0 { 0.05 * iod } else { pick(0.95) }.max(f32::MIN_POSITIVE);
        let mut histogram = [0u32; HISTOGRAM_BINS];
        for d in &finite {
            let bin = ((d / scale) * HISTOGRAM_BINS as f32) as usize;
            histogram[bin.min(HISTOGRAM_BINS - 1)] += 1;
        }
        let mean = if finite.is_empty() {
            0.0
        } else {
            finite.iter().sum::<f32>() / finite.len() as f32
        };
        Self {
            max: finite.last().copied().unwrap_or(0.0),
            mean,
            distances,
            iod,
            scale,
            histogram,
            issues: FitIssues::default(),
        }
    }

    /// The vertex colours (linear RGB) of the heatmap: by distance, unmatched vertices grey, the
    /// corners of flipped triangles magenta.
    pub fn colors(&self, triangles: &[[u32; 3]]) -> Vec<Vec3> {
        let mut colors: Vec<Vec3> = self
            .distances
            .iter()
            .map(|d| heat_color(d / self.scale))
            .collect();
        for &v in &self.issues.unmatched {
            if let Some(c) = colors.get_mut(v as usize) {
                *c = UNMATCHED_COLOR;
            }
        }
        for &t in &self.issues.flipped {
            for &v in triangles.get(t as usize).into_iter().flatten() {
                if let Some(c) = colors.get_mut(v as usize) {
                    *c = FLIPPED_COLOR;
                }
            }
        }
        colors
    }

    /// `d` scan units as a percentage of the IOD.
    pub fn percent_iod(&self, d: f32) -> f32 {
        if self.iod > 0.0 {
            100.0 * d / self.iod
        } else {
            0.0
        }
    }
}

/// The colour of `t` in [0, 1] of the scale: blue (on the scan), cyan, green, yellow, red (at the
/// scale and beyond).
pub fn heat_color(t: f32) -> Vec3 {
    const STOPS: [Vec3; 5] = [
        Vec3::new(0.10, 0.25, 0.90),
        Vec3::new(0.10, 0.80, 0.90),
        Vec3::new(0.20, 0.85, 0.25),
        Vec3::new(0.95, 0.85, 0.15),
        Vec3::new(0.90, 0.15, 0.10),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let x = t * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    STOPS[i].lerp(STOPS[i + 1], x - i as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::TriMesh;

    #[test]
    fn distances_to_a_plane_are_the_heights_and_colour_runs_blue_to_red() {
        let plane = TriMesh::new(
            vec![
                Vec3::new(-10.0, -10.0, 0.0),
                Vec3::new(10.0, -10.0, 0.0),
                Vec3::new(10.0, 10.0, 0.0),
                Vec3::new(-10.0, 10.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let bvh = MeshBvh::from_mesh(&plane);
        let skin: Vec<Vec3> = (0..=20)
            .map(|i| Vec3::new(0.0, 0.0, i as f32 * 0.1))
            .collect();
        let heat = FitHeat::measure(&skin, &bvh, 60.0);
        assert!((heat.distances[7] - 0.7).abs() < 1e-5);
        assert!((heat.max - 2.0).abs() < 1e-5);
        assert!(
            (heat.scale - 3.0).abs() < 1e-5,
            "5% of the IOD: {}",
            heat.scale
        );
        let no_iod = FitHeat::measure(&skin, &bvh, 0.0);
        assert!(
            (no_iod.scale - 1.9).abs() < 1e-5,
            "95th percentile: {}",
            no_iod.scale
        );
        assert_eq!(heat.histogram.iter().sum::<u32>(), 21);
        assert!((heat.percent_iod(0.6) - 1.0).abs() < 1e-5);
        let colors = heat.colors(&[]);
        assert!(colors[0].z > colors[0].x, "on the scan: blue");
        assert!(colors[20].x > colors[20].z, "far: red");
    }

    #[test]
    fn the_issues_list_the_worst_area_first_and_mark_unmatched_and_flipped_vertices() {
        let eyes = (Vec3::new(-30.0, 0.0, 0.0), Vec3::new(30.0, 0.0, 0.0));
        // A forehead vertex, a nose vertex, a chin vertex (unmatched) and a cheek vertex.
        let generic = [
            Vec3::new(0.0, 40.0, 10.0),
            Vec3::new(0.0, -30.0, 30.0),
            Vec3::new(0.0, -100.0, 10.0),
            Vec3::new(30.0, -30.0, 10.0),
        ];
        assert_eq!(face_area(generic[0], Vec3::ZERO, 60.0), "forehead");
        assert_eq!(face_area(generic[1], Vec3::ZERO, 60.0), "nose");
        assert_eq!(face_area(generic[2], Vec3::ZERO, 60.0), "chin and jaw");
        assert_eq!(face_area(generic[3], Vec3::ZERO, 60.0), "cheeks");
        assert_eq!(
            face_area(Vec3::new(70.0, 0.0, -40.0), Vec3::ZERO, 60.0),
            "side of the head"
        );
        let matched = [true, true, false, true];
        let distances = [0.1, 2.0, 9.0, 0.5];
        let issues = FitIssues::of(&matched, vec![0], &distances, &generic, eyes);
        assert_eq!(issues.unmatched, [2]);
        let names: Vec<(&str, usize)> = issues
            .worst_areas
            .iter()
            .map(|(a, _, u)| (*a, *u))
            .collect();
        assert_eq!(
            names,
            [
                ("chin and jaw", 1),
                ("nose", 0),
                ("cheeks", 0),
                ("forehead", 0)
            ]
        );
        let heat = FitHeat {
            distances: distances.to_vec(),
            iod: 60.0,
            scale: 3.0,
            histogram: [0; HISTOGRAM_BINS],
            mean: 0.0,
            max: 9.0,
            issues,
        };
        let colors = heat.colors(&[[0, 1, 3]]);
        assert_eq!(colors[2], UNMATCHED_COLOR);
        assert_eq!(colors[0], FLIPPED_COLOR);
        assert_eq!(colors[3], FLIPPED_COLOR);
    }
}
