//! The adapted skin's own texture (DESIGN §4): the scan's colour baked into the generic's UV layout.
//!
//! Eq. 20 gives each adapted vertex the scan texture coordinate under it. Interpolated across a skin
//! triangle whose corners land in two islands of an atlas, those coordinates cross the gap between the
//! photos, and refinement moves vertices away from the place Eq. 20 read them at. The bake interpolates
//! no scan UVs: every texel of the generic's layout is a point on the adapted skin, its closest scan
//! point is found, and the scan's colour is read there through that scan triangle's own corner UVs (or
//! its vertex colours). The generic's layout is one island, so the result has no seam.
//!
//! Texels whose skin point has no scan within `BAKE_REACH_IOD` (holes, beyond the scan's border) are
//! filled smoothly from the baked ones (push–pull over a mip pyramid), and so is everything outside the
//! island, so mipmaps never bleed background into the skin.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::control::{Cancelled, Control};
use super::texture::ScanColour;
use crate::geom::bary::{closest_on_triangle, interpolate3};
use crate::geom::bvh::{ClosestPoint, MeshBvh};
use crate::geom::TriMesh;

/// The bake's default size in texels (width = height): `--texture-size`.
pub const DEFAULT_TEXTURE_SIZE: u32 = 2048;

/// Smallest and largest bake sizes accepted.
pub const TEXTURE_SIZE_RANGE: std::ops::RangeInclusive<u32> = 16..=8192;

/// A texel whose skin point has no scan within this many IODs is filled from its neighbours instead.
/// Well above the fit's own distance to the scan (under 0.02 × IOD where the scan is), well below a
/// hole's width.
pub const BAKE_REACH_IOD: f32 = 0.05;

/// A baked albedo.
#[derive(Clone, Debug)]
pub struct BakedTexture {
    /// `size × size`, rows top to bottom (v up, as OBJ texture coordinates).
    pub image: image::RgbImage,
    /// Texels the skin's UV layout covers.
    pub island_texels: usize,
    /// The share of those whose colour was filled rather than read off the scan.
    pub filled_fraction: f64,
}

/// Why a bake could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BakeError {
    /// The skin has no texture coordinates to bake into.
    #[error("the skin has no texture coordinates to bake into")]
    NoUvs,
    /// The size is outside `TEXTURE_SIZE_RANGE`.
    #[error("texture size {0} is outside {min}..={max}", min = TEXTURE_SIZE_RANGE.start(), max = TEXTURE_SIZE_RANGE.end())]
    Size(u32),
    /// The caller's cancel flag stopped it.
    #[error("cancelled")]
    Cancelled,
}

impl From<Cancelled> for BakeError {
    fn from(_: Cancelled) -> Self {
        BakeError::Cancelled
    }
}

/// Bakes `colour` of `scan` into a `size × size` texture in `skin`'s UV layout. `skin` is the adapted
/// skin with the generic's UVs (one per vertex); `reach` is the farthest a texel's skin point may be
/// from the scan to be read off it (scan units: `BAKE_REACH_IOD × IOD`).
pub fn bake_albedo(
    skin: &TriMesh,
    scan: &TriMesh,
    scan_bvh: &MeshBvh,
    colour: &ScanColour<'_>,
    size: u32,
    reach: f32,
    control: &Control<'_>,
) -> Result<BakedTexture, BakeError> {
    if !TEXTURE_SIZE_RANGE.contains(&size) {
        return Err(BakeError::Size(size));
    }
    let uvs = skin.uvs.as_deref().ok_or(BakeError::NoUvs)?;
    control.check()?;
    let points = rasterise(skin, uvs, size);
    let island_texels = points.iter().filter(|p| p.is_finite()).count();
    let (w, n) = (size as usize, size as usize * size as usize);
    let closest = |batch: &[Vec3]| scan_bvh.closest_points_within(batch, |_| reach);
    // First the texels with both coordinates even, a quarter of them, looked up row by row.
    let coarse_w = w.div_ceil(2);
    let coarse: Vec<Option<ClosestPoint>> = (0..w.div_ceil(2))
        .into_par_iter()
        .map(|cy| -> Result<Vec<Option<ClosestPoint>>, Cancelled> {
            control.check()?;
            let row = &points[cy * 2 * w..(cy * 2 + 1) * w];
            let queries: Vec<Vec3> = row.iter().step_by(2).copied().collect();
            Ok(closest(&queries))
        })
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .flatten()
        .collect();
    // Then every other texel. Where the even texels around it (two or four, all on the island) found
    // the same scan triangle, its closest point is taken on that triangle; where they all found none,
    // it finds none; the rest are looked up like the first quarter.
    let on_triangle = |p: Vec3, t: u32| -> Option<ClosestPoint> {
        let [a, b, c] = scan.triangles[t as usize].map(|v| scan.positions[v as usize]);
        let bary = closest_on_triangle(p, a, b, c);
        let point = interpolate3(bary, a, b, c);
        let distance = point.distance(p);
        (distance <= reach).then_some(ClosestPoint {
            triangle: t,
            bary,
            point,
            distance,
        })
    };
    let around = |i: usize| {
        if i.is_multiple_of(2) || i + 1 >= w {
            [i / 2, i / 2]
        } else {
            [i / 2, i / 2 + 1]
        }
    };
    let mut rgb = vec![Vec3::ZERO; n];
    let mut weight = vec![0.0f32; n];
    let read: usize = rgb
        .par_chunks_mut(w)
        .zip(weight.par_chunks_mut(w))
        .enumerate()
        .map(|(y, (rgb, weight))| -> Result<usize, Cancelled> {
            control.check()?;
            let mut found: Vec<Option<ClosestPoint>> = vec![None; w];
            let mut deferred = Vec::new();
            for x in 0..w {
                let p = points[y * w + x];
                if !p.is_finite() {
                    continue;
                }
                if x.is_multiple_of(2) && y.is_multiple_of(2) {
                    found[x] = coarse[(y / 2) * coarse_w + x / 2];
                    continue;
                }
                let mut shared: Option<Option<u32>> = None;
                let mut agree = true;
                for cy in around(y) {
                    for cx in around(x) {
                        agree &= points[cy * 2 * w + cx * 2].is_finite();
                        let here = coarse[cy * coarse_w + cx].map(|c| c.triangle);
                        agree &= *shared.get_or_insert(here) == here;
                    }
                }
                match (agree, shared) {
                    (true, Some(Some(t))) => found[x] = on_triangle(p, t),
                    (true, _) => {}
                    (false, _) => deferred.push(x),
                }
            }
            let queries: Vec<Vec3> = deferred.iter().map(|&x| points[y * w + x]).collect();
            for (x, c) in deferred.into_iter().zip(closest(&queries)) {
                found[x] = c;
            }
            let mut read = 0;
            for (x, c) in found.iter().enumerate() {
                if let Some(c) = c {
                    rgb[x] = colour.at(scan.triangles[c.triangle as usize], c.bary);
                    weight[x] = 1.0;
                    read += 1;
                }
            }
            Ok(read)
        })
        .try_reduce(|| 0, |a, b| Ok(a + b))?;
    control.check()?;
    push_pull_fill(&mut rgb, &mut weight, size as usize, size as usize);
    let mut bytes = vec![0u8; 3 * n];
    bytes
        .par_chunks_mut(3)
        .zip(rgb.par_iter())
        .for_each(|(out, c)| {
            for (o, v) in out.iter_mut().zip(c.to_array()) {
                *o = v.round().clamp(0.0, 255.0) as u8;
            }
        });
    let image =
        image::RgbImage::from_raw(size, size, bytes).expect("a size × size buffer of RGB bytes");
    Ok(BakedTexture {
        image,
        island_texels,
        filled_fraction: if island_texels == 0 {
            0.0
        } else {
            (island_texels - read) as f64 / island_texels as f64
        },
    })
}

/// The skin point each texel shows (row-major, rows top to bottom): the point of the first skin UV
/// triangle that covers the texel's centre, NaN for texels outside the island.
fn rasterise(skin: &TriMesh, uvs: &[Vec2], size: u32) -> Vec<Vec3> {
    let s = size as f32;
    let w = size as usize;
    let mut points = vec![Vec3::NAN; w * w];
    // Texel space: x = u·size − 0.5, y = (1 − v)·size − 0.5, so texel (i, j)'s centre is (i, j).
    let to_texel = |uv: Vec2| Vec2::new(uv.x * s - 0.5, (1.0 - uv.y) * s - 0.5);
    let triangles: Vec<(usize, [Vec2; 3], f32)> = skin
        .triangles
        .iter()
        .enumerate()
        .filter_map(|(t, tri)| {
            let [a, b, c] = tri.map(|v| to_texel(uvs[v as usize]));
            let det = (b - a).perp_dot(c - a);
            (a.is_finite() && b.is_finite() && c.is_finite() && det.abs() >= 1e-12).then_some((
                t,
                [a, b, c],
                det,
            ))
        })
        .collect();
    // Bands of rows rasterised in parallel, each over every triangle in order.
    const BAND: usize = 64;
    points
        .par_chunks_mut(BAND * w)
        .enumerate()
        .for_each(|(band, points)| {
            let (top, bottom) = (
                (band * BAND) as f32,
                ((band + 1) * BAND).min(w) as f32 - 1.0,
            );
            for &(t, [a, b, c], det) in &triangles {
                let lo = a.min(b).min(c).ceil().max(Vec2::new(0.0, top));
                let hi = a.max(b).max(c).floor().min(Vec2::new(s - 1.0, bottom));
                if lo.x > hi.x || lo.y > hi.y {
                    continue;
                }
                let [pa, pb, pc] = skin.corners(t);
                // A texel centre on a shared edge belongs to the first triangle that reaches it.
                const EDGE: f32 = -1e-5;
                for y in lo.y as usize..=hi.y as usize {
                    for x in lo.x as usize..=hi.x as usize {
                        let p = Vec2::new(x as f32, y as f32);
                        let l1 = (p - a).perp_dot(c - a) / det;
                        let l2 = (b - a).perp_dot(p - a) / det;
                        let l0 = 1.0 - l1 - l2;
                        if l0 < EDGE || l1 < EDGE || l2 < EDGE {
                            continue;
                        }
                        let i = (y - band * BAND) * w + x;
                        if points[i].is_nan() {
                            points[i] = pa * l0 + pb * l1 + pc * l2;
                        }
                    }
                }
            }
        });
    points
}

/// Fills every texel of weight 0 smoothly from the weighted ones (Gortler et al.'s push–pull): average
/// down a pyramid of half sizes, then blend each level's gaps from the coarser level, bilinearly.
fn push_pull_fill(rgb: &mut [Vec3], weight: &mut [f32], w: usize, h: usize) {
    if w <= 1 && h <= 1 {
        if weight[0] > 0.0 {
            weight[0] = 1.0;
        }
        return;
    }
    let (cw, ch) = (w.div_ceil(2), h.div_ceil(2));
    let mut coarse_rgb = vec![Vec3::ZERO; cw * ch];
    let mut coarse_w = vec![0.0f32; cw * ch];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let j = (y / 2) * cw + x / 2;
            coarse_rgb[j] += rgb[i] * weight[i];
            coarse_w[j] += weight[i];
        }
    }
    for (c, wt) in coarse_rgb.iter_mut().zip(coarse_w.iter_mut()) {
        if *wt > 0.0 {
            *c /= *wt;
            *wt = wt.min(1.0);
        }
    }
    push_pull_fill(&mut coarse_rgb, &mut coarse_w, cw, ch);
    let at = |x: isize, y: isize| {
        let x = x.clamp(0, cw as isize - 1) as usize;
        let y = y.clamp(0, ch as isize - 1) as usize;
        coarse_rgb[y * cw + x]
    };
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if weight[i] >= 1.0 {
                continue;
            }
            // This texel's centre in the coarse level's texel space.
            let (cx, cy) = ((x as f32 + 0.5) * 0.5 - 0.5, (y as f32 + 0.5) * 0.5 - 0.5);
            let (x0, y0) = (cx.floor(), cy.floor());
            let (fx, fy) = (cx - x0, cy - y0);
            let (x0, y0) = (x0 as isize, y0 as isize);
            let up = at(x0, y0)
                .lerp(at(x0 + 1, y0), fx)
                .lerp(at(x0, y0 + 1).lerp(at(x0 + 1, y0 + 1), fx), fy);
            rgb[i] = rgb[i] * weight[i] + up * (1.0 - weight[i]);
            weight[i] = 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::texture::Texels;

    /// A unit square in the z = 0 plane, two triangles, UVs equal to (x, y).
    fn square() -> TriMesh {
        let mut m = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        m.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
        m
    }

    #[test]
    fn a_skin_on_its_own_scan_bakes_the_scan_texture_back() {
        let scan = square();
        let bvh = MeshBvh::from_mesh(&scan);
        let texture = image::RgbaImage::from_fn(32, 32, |x, y| {
            image::Rgba([(x * 8) as u8, (y * 8) as u8, 100, 255])
        });
        let colour = ScanColour::of(&scan, Some(&texture)).unwrap();
        let baked = bake_albedo(&scan, &scan, &bvh, &colour, 32, 0.01, &Control::none()).unwrap();
        assert_eq!(baked.island_texels, 32 * 32);
        assert_eq!(baked.filled_fraction, 0.0);
        for (a, b) in baked.image.pixels().zip(texture.pixels()) {
            for k in 0..3 {
                assert!((a[k] as i32 - b[k] as i32).abs() <= 1, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn texels_beyond_the_scan_are_filled_from_their_neighbours_not_left_black() {
        // The skin is twice as wide as the scan, which covers its left half only.
        let mut skin = square();
        skin.positions = skin
            .positions
            .iter()
            .map(|p| *p * Vec3::new(2.0, 1.0, 1.0))
            .collect();
        let mut scan = square();
        scan.colors = Some(vec![Vec3::new(0.8, 0.5, 0.4); 4]);
        scan.uvs = None;
        let bvh = MeshBvh::from_mesh(&scan);
        let colour = ScanColour::of(&scan, None).unwrap();
        let baked = bake_albedo(&skin, &scan, &bvh, &colour, 64, 0.05, &Control::none()).unwrap();
        assert!(
            (baked.filled_fraction - 0.5).abs() < 0.05,
            "{}",
            baked.filled_fraction
        );
        let t = Texels::rgb(&baked.image);
        for u in [0.1, 0.4, 0.6, 0.95] {
            let c = t.sample(Vec2::new(u, 0.5));
            assert!(
                (c - Vec3::new(204.0, 127.5, 102.0)).length() < 2.0,
                "u {u}: {c}"
            );
        }
    }

    #[test]
    fn fill_is_smooth_between_two_known_colours() {
        let (w, h) = (16, 1);
        let mut rgb = vec![Vec3::ZERO; w * h];
        let mut weight = vec![0.0; w * h];
        rgb[0] = Vec3::ZERO;
        weight[0] = 1.0;
        rgb[15] = Vec3::splat(100.0);
        weight[15] = 1.0;
        push_pull_fill(&mut rgb, &mut weight, w, h);
        assert_eq!(rgb[0], Vec3::ZERO);
        assert_eq!(rgb[15], Vec3::splat(100.0));
        for pair in rgb.windows(2) {
            assert!(pair[1].x + 1e-3 >= pair[0].x, "monotone: {rgb:?}");
            assert!(pair[1].x - pair[0].x < 25.0, "no jump: {rgb:?}");
        }
    }

    #[test]
    fn bad_sizes_and_missing_uvs_are_errors_and_cancel_stops_it() {
        let scan = square();
        let bvh = MeshBvh::from_mesh(&scan);
        let colour = ScanColour::Vertex(&[Vec3::ONE; 4]);
        let none = Control::none();
        assert_eq!(
            bake_albedo(&scan, &scan, &bvh, &colour, 4, 1.0, &none).unwrap_err(),
            BakeError::Size(4)
        );
        let mut bare = scan.clone();
        bare.uvs = None;
        assert_eq!(
            bake_albedo(&bare, &scan, &bvh, &colour, 64, 1.0, &none).unwrap_err(),
            BakeError::NoUvs
        );
        let flag = std::sync::atomic::AtomicBool::new(true);
        let progress = |_| {};
        assert_eq!(
            bake_albedo(
                &scan,
                &scan,
                &bvh,
                &colour,
                64,
                1.0,
                &Control::new(&flag, &progress)
            )
            .unwrap_err(),
            BakeError::Cancelled
        );
    }
}
