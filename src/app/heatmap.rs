//! Fit quality (issue 7): the adapted skin coloured by each vertex's distance to the scan, with the
//! legend's scale in scan units and in % of the IOD, and the distance histogram.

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
        }
    }

    /// The vertex colours (linear RGB) of the heatmap.
    pub fn colors(&self) -> Vec<Vec3> {
        self.distances
            .iter()
            .map(|d| heat_color(d / self.scale))
            .collect()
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
        let colors = heat.colors();
        assert!(colors[0].z > colors[0].x, "on the scan: blue");
        assert!(colors[20].x > colors[20].z, "far: red");
    }
}
