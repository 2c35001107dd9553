//! The Newton system's matrix: `∇²E(x)` as 3×3 blocks ([`Hessian`], built by
//! `Skin::build_hessian`), stored by block rows four abreast so that the product `H v` runs four
//! rows at once in AVX2 lanes, bit for bit the scalar product; and the block-Jacobi
//! preconditioner with its Levenberg–Marquardt shift. `cg` solves with it.

use glam::{DMat3, DVec3};

use super::forces::pull_vector;
use super::state::{Skin, Spring};

impl Skin {
    /// ∇²E(x) as 3×3 blocks.
    pub(super) fn build_hessian(&self, x: &[DVec3], h: &mut Hessian) {
        h.diag.iter_mut().for_each(|m| *m = DMat3::ZERO);
        for (n, (slots, s)) in h.slots.iter().zip(&self.springs).enumerate() {
            let (i, j) = (s.i as usize, s.j as usize);
            let d = x[j] - x[i];
            let l = d.length().max(1e-12);
            let u = d / l;
            let law = self.spring_law(n);
            let strain = (l - s.rest) * s.inv_rest;
            let axial = law.slope(strain) * s.inv_rest;
            // Exact, including the negative geometric stiffness of compressed springs (see the
            // Levenberg–Marquardt shift in `solve_equilibrium`).
            let geometric = law.tension(strain) / l;
            let uu = outer(u, u);
            let block = uu * axial + (DMat3::IDENTITY - uu) * geometric;
            for slot in slots {
                let lanes = &mut h.lanes[*slot as usize / 4];
                let l = *slot as usize % 4;
                lanes.ux[l] = u.x;
                lanes.uy[l] = u.y;
                lanes.uz[l] = u.z;
                lanes.axial_minus_geometric[l] = axial - geometric;
                lanes.geometric[l] = geometric;
            }
            h.diag[i] += block;
            h.diag[j] += block;
        }
        for k in 0..x.len() {
            let (kn, kt) = self.tissue_k[k];
            let n = self.tissue_normal[k];
            let nn = outer(n, n);
            h.diag[k] += nn * kn + (DMat3::IDENTITY - nn) * kt;
        }
        for p in &self.pulls {
            let k = p.vertex as usize;
            let dir = pull_vector(p, x[k]);
            let len = dir.length().max(1e-6);
            let q = dir / len;
            let plane = match p.plane_normal {
                Some(n) => DMat3::IDENTITY - outer(n, n),
                None => DMat3::IDENTITY,
            };
            h.diag[k] += (plane - outer(q, q)) * (p.magnitude / len);
        }
        // A contact's curvature `k n nᵀ`.
        for c in &self.eye_contacts {
            if let Some((k, _, u)) = self.eye_contact(c, x) {
                h.diag[c.vertex as usize] += outer(u, u) * k;
            }
        }
        // The barrier's Gauss–Newton curvature `c g gᵀ` over the triangle's three corners.
        h.cross.clear();
        for (t, r) in self.triangles.iter().zip(&self.triangle_rest) {
            if let Some((_, g, _)) = self.barrier(t, r, x) {
                let curvature = self.barrier_curvature(r.unit);
                for a in 0..3 {
                    h.diag[t[a] as usize] += outer(g[a], g[a]) * curvature;
                    for b in a + 1..3 {
                        h.cross.push((t[a], t[b], outer(g[a], g[b]) * curvature));
                    }
                }
            }
        }
        h.index_cross();
    }
}

#[inline]
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The spring blocks of four consecutive rows of the Hessian, one from each (a lane per row): the
/// block `−(axial · u uᵀ + geometric · (I − u uᵀ))` applied to the vector at vertex `at / 3`, kept
/// as its axis and two scalars (5 numbers instead of 9, half the flops). Lanes whose row has
/// fewer spring blocks than the longest of the four are padding (`active` 0).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
struct Lanes {
    ux: [f64; 4],
    uy: [f64; 4],
    uz: [f64; 4],
    axial_minus_geometric: [f64; 4],
    geometric: [f64; 4],
    /// Three times the column: the index of its x among the vector's `f64`s.
    at: [i32; 4],
    /// −1 where the lane holds a block, 0 where it is padding.
    active: [i32; 4],
}

/// The sparse Hessian as block rows: per-vertex diagonal blocks; per row, the blocks of the
/// springs at that vertex in spring order, stored four rows abreast (`Lanes`) so the product runs
/// four rows at once in SIMD lanes; then the barriers' general blocks. Each row is gathered and
/// written once, adding the same terms in the same order as a per-spring scatter would, so the
/// product is bit for bit the per-spring one (the Newton path is sensitive to rounding, see
/// `newton`), only faster.
pub(super) struct Hessian {
    /// Rows `4g..4g + 4` have their spring blocks in `lanes[group_start[g]..group_start[g + 1]]`.
    group_start: Vec<u32>,
    lanes: Vec<Lanes>,
    /// Per spring, where its block lies in row i and in row j: `4 · (index in lanes) + lane`.
    slots: Vec<[u32; 2]>,
    /// General off-diagonal blocks `(i, j, M)`: row i gets `M v_j`, row j gets `Mᵀ v_i`.
    cross: Vec<(u32, u32, DMat3)>,
    /// `cross` by row (row `k`'s are `cross_rows[cross_start[k]..cross_start[k + 1]]`, in the order
    /// of `cross`), `(column, block)`; `cross_start` is empty when `cross` is.
    cross_start: Vec<u32>,
    cross_rows: Vec<(u32, DMat3)>,
    diag: Vec<DMat3>,
    /// Per-vertex Levenberg–Marquardt shift `μ · trace(diag) / 3`.
    shift: Vec<f64>,
    pub(super) diag_inv: Vec<DMat3>,
    /// The CPU runs AVX2 (`Hessian::apply_dot_avx2`).
    avx2: bool,
}

impl Hessian {
    pub(super) fn new(n: usize, springs: &[Spring]) -> Self {
        assert!(
            3 * n < i32::MAX as usize,
            "too many vertices for the Hessian's indices"
        );
        let mut len = vec![0u32; n];
        for s in springs {
            len[s.i as usize] += 1;
            len[s.j as usize] += 1;
        }
        let mut group_start = vec![0u32];
        for rows in len.chunks(4) {
            let longest = rows.iter().copied().max().unwrap_or(0);
            group_start.push(group_start[group_start.len() - 1] + longest);
        }
        let mut lanes = vec![Lanes::default(); group_start[group_start.len() - 1] as usize];
        let mut cursor = vec![0u32; n];
        let mut place = |row: u32, col: u32| {
            let r = row as usize;
            let index = group_start[r / 4] + cursor[r];
            cursor[r] += 1;
            let l = &mut lanes[index as usize];
            l.at[r % 4] = 3 * col as i32;
            l.active[r % 4] = -1;
            4 * index + (r % 4) as u32
        };
        let slots = springs
            .iter()
            .map(|s| [place(s.i, s.j), place(s.j, s.i)])
            .collect();
        Self {
            group_start,
            lanes,
            slots,
            cross: Vec::new(),
            cross_start: Vec::new(),
            cross_rows: Vec::new(),
            diag: vec![DMat3::ZERO; n],
            shift: vec![0.0; n],
            diag_inv: vec![DMat3::IDENTITY; n],
            avx2: avx2(),
        }
    }

    /// Sorts `cross` into rows (a counting sort that keeps the order of `cross` within a row).
    fn index_cross(&mut self) {
        self.cross_rows.clear();
        self.cross_start.clear();
        if self.cross.is_empty() {
            return;
        }
        let n = self.diag.len();
        self.cross_start.resize(n + 1, 0);
        for &(i, j, _) in &self.cross {
            self.cross_start[i as usize + 1] += 1;
            self.cross_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.cross_start[k + 1] += self.cross_start[k];
        }
        let mut cursor = self.cross_start.clone();
        self.cross_rows
            .resize(2 * self.cross.len(), (0, DMat3::ZERO));
        for &(i, j, m) in &self.cross {
            let a = &mut cursor[i as usize];
            self.cross_rows[*a as usize] = (j, m);
            *a += 1;
            let b = &mut cursor[j as usize];
            self.cross_rows[*b as usize] = (i, m.transpose());
            *b += 1;
        }
    }

    /// Sets the Levenberg–Marquardt factor μ and rebuilds the block-Jacobi preconditioner.
    pub(super) fn set_shift(&mut self, mu: f64) {
        for ((inv, m), shift) in self
            .diag_inv
            .iter_mut()
            .zip(&self.diag)
            .zip(&mut self.shift)
        {
            *shift = mu * (m.x_axis.x + m.y_axis.y + m.z_axis.z).abs() / 3.0;
            let m = *m + DMat3::from_diagonal(DVec3::splat(*shift));
            let det = m.determinant();
            *inv = if det.abs() > 1e-300 {
                m.inverse()
            } else {
                DMat3::IDENTITY
            };
        }
    }

    /// `out = H v`; returns `v · H v`. `v` may be one longer than `out` (then the last element
    /// is padding that the SIMD path reads past its last vertex).
    pub(super) fn apply_dot(&self, v: &[DVec3], out: &mut [DVec3]) -> f64 {
        // (`avx2` is false off x86-64.)
        if self.avx2 && v.len() > out.len() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX2 (checked at `Hessian::new`).
            return unsafe { self.apply_dot_avx2(v, out) };
        }
        let n = out.len();
        let v = &v[..n];
        let mut vhv = -0.0;
        for (g, group) in self.group_start.windows(2).enumerate() {
            let blocks = &self.lanes[group[0] as usize..group[1] as usize];
            for l in 0..4 {
                let k = 4 * g + l;
                if k >= n {
                    break;
                }
                let mut o = self.row_start(k, v);
                for b in blocks.iter().filter(|b| b.active[l] != 0) {
                    let vj = v[b.at[l] as usize / 3];
                    let u = DVec3::new(b.ux[l], b.uy[l], b.uz[l]);
                    o -= vj * b.geometric[l] + u * (b.axial_minus_geometric[l] * u.dot(vj));
                }
                vhv = self.row_end(k, v, o, out, vhv);
            }
        }
        vhv
    }

    /// A row's diagonal term, before its spring blocks.
    #[inline(always)]
    fn row_start(&self, k: usize, v: &[DVec3]) -> DVec3 {
        let x = v[k];
        self.diag[k] * x + x * self.shift[k]
    }

    /// A row's barrier blocks after its spring blocks; writes the row and adds it to `v · H v`
    /// (−0.0 to start with, the neutral element `Iterator::sum` starts from, so the sum is the
    /// same to the bit).
    #[inline(always)]
    fn row_end(&self, k: usize, v: &[DVec3], mut o: DVec3, out: &mut [DVec3], vhv: f64) -> f64 {
        if !self.cross_start.is_empty() {
            let (a, b) = (self.cross_start[k], self.cross_start[k + 1]);
            for &(j, m) in &self.cross_rows[a as usize..b as usize] {
                o += m * v[j as usize];
            }
        }
        out[k] = o;
        vhv + v[k].dot(o)
    }

    /// `apply_dot` four rows at a time in AVX2 lanes, each lane doing the scalar path's operations
    /// in its order (no fused multiply–add), so the result is the same to the bit.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn apply_dot_avx2(&self, v: &[DVec3], out: &mut [DVec3]) -> f64 {
        use std::arch::x86_64::*;
        let n = out.len();
        assert!(v.len() > n);
        // Every `at` is 3 · (a column < n), so the four f64 read from `base + at` lie within `v`
        // (the last vertex's are followed by the padding element).
        let base = v.as_ptr() as *const f64;
        let v = &v[..n];
        let mut vhv = -0.0;
        for (g, group) in self.group_start.windows(2).enumerate() {
            let rows = 4 * g..(4 * g + 4).min(n);
            let mut o = [DVec3::ZERO; 4];
            for (o, k) in o.iter_mut().zip(rows.clone()) {
                *o = self.row_start(k, v);
            }
            let mut ox = _mm256_setr_pd(o[0].x, o[1].x, o[2].x, o[3].x);
            let mut oy = _mm256_setr_pd(o[0].y, o[1].y, o[2].y, o[3].y);
            let mut oz = _mm256_setr_pd(o[0].z, o[1].z, o[2].z, o[3].z);
            for b in &self.lanes[group[0] as usize..group[1] as usize] {
                // SAFETY: `Lanes` is 32-byte aligned and its arrays are 32 (f64) or 16 (i32)
                // bytes at 32- or 16-byte offsets; the column loads read within `v` (above).
                let (r0, r1, r2, r3, ux, uy, uz, amg, geo, active) = unsafe {
                    (
                        _mm256_loadu_pd(base.add(b.at[0] as usize)),
                        _mm256_loadu_pd(base.add(b.at[1] as usize)),
                        _mm256_loadu_pd(base.add(b.at[2] as usize)),
                        _mm256_loadu_pd(base.add(b.at[3] as usize)),
                        _mm256_load_pd(b.ux.as_ptr()),
                        _mm256_load_pd(b.uy.as_ptr()),
                        _mm256_load_pd(b.uz.as_ptr()),
                        _mm256_load_pd(b.axial_minus_geometric.as_ptr()),
                        _mm256_load_pd(b.geometric.as_ptr()),
                        _mm_load_si128(b.active.as_ptr() as *const __m128i),
                    )
                };
                // The four columns (x, y, z, junk each) transposed into x, y and z lanes.
                let (t0, t1) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (t2, t3) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                let vx = _mm256_permute2f128_pd::<0x20>(t0, t2);
                let vy = _mm256_permute2f128_pd::<0x20>(t1, t3);
                let vz = _mm256_permute2f128_pd::<0x31>(t0, t2);
                let active = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(active));
                // u · v_j = (ux vx + uy vy) + uz vz, as `DVec3::dot`.
                let dot = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(ux, vx), _mm256_mul_pd(uy, vy)),
                    _mm256_mul_pd(uz, vz),
                );
                let t = _mm256_mul_pd(amg, dot);
                let wx = _mm256_add_pd(_mm256_mul_pd(vx, geo), _mm256_mul_pd(ux, t));
                let wy = _mm256_add_pd(_mm256_mul_pd(vy, geo), _mm256_mul_pd(uy, t));
                let wz = _mm256_add_pd(_mm256_mul_pd(vz, geo), _mm256_mul_pd(uz, t));
                ox = _mm256_blendv_pd(ox, _mm256_sub_pd(ox, wx), active);
                oy = _mm256_blendv_pd(oy, _mm256_sub_pd(oy, wy), active);
                oz = _mm256_blendv_pd(oz, _mm256_sub_pd(oz, wz), active);
            }
            let (mut xs, mut ys, mut zs) = ([0.0; 4], [0.0; 4], [0.0; 4]);
            // SAFETY: unaligned stores into local arrays of four f64.
            unsafe {
                _mm256_storeu_pd(xs.as_mut_ptr(), ox);
                _mm256_storeu_pd(ys.as_mut_ptr(), oy);
                _mm256_storeu_pd(zs.as_mut_ptr(), oz);
            }
            for (l, k) in rows.enumerate() {
                vhv = self.row_end(k, v, DVec3::new(xs[l], ys[l], zs[l]), out, vhv);
            }
        }
        vhv
    }
}

/// Whether the CPU runs AVX2 (for `Hessian::apply_dot_avx2`).
fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::super::fixture::skin;
    use super::super::state::Skin;
    use super::Hessian;

    /// blocks `build_hessian` stored.
    fn scatter_product(skin: &Skin, h: &Hessian, v: &[DVec3]) -> Vec<DVec3> {
        let mut out: Vec<DVec3> = (0..v.len())
            .map(|k| h.diag[k] * v[k] + v[k] * h.shift[k])
            .collect();
        for (s, slots) in skin.springs.iter().zip(&h.slots) {
            let (b, l) = (&h.lanes[slots[0] as usize / 4], slots[0] as usize % 4);
            let u = DVec3::new(b.ux[l], b.uy[l], b.uz[l]);
            let (amg, g) = (b.axial_minus_geometric[l], b.geometric[l]);
            let (i, j) = (s.i as usize, s.j as usize);
            let (vi, vj) = (v[i], v[j]);
            out[i] -= vj * g + u * (amg * u.dot(vj));
            out[j] -= vi * g + u * (amg * u.dot(vi));
        }
        for &(i, j, m) in &h.cross {
            let (i, j) = (i as usize, j as usize);
            out[i] += m * v[j];
            out[j] += m.transpose() * v[i];
        }
        out
    }

    /// A deterministic vector with entries of both signs and varied magnitudes.
    fn probe(n: usize) -> Vec<DVec3> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..=n)
            .map(|_| DVec3::new(next(), next(), next()))
            .collect()
    }

    /// The row-gathered product, scalar and SIMD, is the per-spring scatter to the bit, with
    /// compressed springs, a shift and active barriers (whose blocks go by rows too).
    #[test]
    fn the_hessian_product_is_the_per_spring_scatter_to_the_bit() {
        let mut a = skin();
        for (x, r) in a.x.iter_mut().zip(&a.rest) {
            if r.x < 0.0 {
                *x = DVec3::new(r.x * 0.4, r.y * 0.4, r.z);
            }
        }
        let mut h = Hessian::new(a.x.len(), &a.springs);
        a.build_hessian(&a.x, &mut h);
        assert!(!h.cross.is_empty(), "no barrier is active");
        h.set_shift(0.3);
        let n = a.x.len();
        let v = probe(n);
        let reference = scatter_product(&a, &h, &v[..n]);
        let dot: f64 = v[..n].iter().zip(&reference).map(|(v, o)| v.dot(*o)).sum();
        for avx2 in [false, h.avx2] {
            h.avx2 = avx2;
            let mut out = vec![DVec3::ZERO; n];
            let vhv = h.apply_dot(&v, &mut out);
            assert_eq!(vhv.to_bits(), dot.to_bits(), "avx2 {avx2}");
            for (o, r) in out.iter().zip(&reference) {
                assert_eq!(
                    o.to_array().map(f64::to_bits),
                    r.to_array().map(f64::to_bits)
                );
            }
        }
    }

    /// Times the Hessian product on the generic (`cargo test --release --lib -- --ignored
    /// hessian_product_cost --nocapture`): per-spring scatter, row gather, row gather in SIMD.
    #[test]
    #[ignore = "a timing, not a test"]
    fn hessian_product_cost() {
        let model = crate::model::build::build_generic().model;
        let mut anim = crate::sim::Animator::new(&model).unwrap();
        let e = crate::sim::expression::require("happiness").unwrap();
        anim.set_expression(&e).unwrap();
        let skin = anim.skin();
        let n = skin.x.len();
        let mut h = Hessian::new(n, &skin.springs);
        skin.build_hessian(&skin.x, &mut h);
        h.set_shift(0.0);
        let v = probe(n);
        let mut out = vec![DVec3::ZERO; n];
        let avx2 = h.avx2;
        let mut best = [f64::INFINITY; 3];
        for _ in 0..20 {
            for (variant, best) in best.iter_mut().enumerate() {
                let t = std::time::Instant::now();
                for _ in 0..100 {
                    match variant {
                        0 => out = scatter_product(skin, &h, &v[..n]),
                        1 => {
                            h.avx2 = false;
                            h.apply_dot(&v, &mut out);
                        }
                        _ => {
                            h.avx2 = avx2;
                            h.apply_dot(&v, &mut out);
                        }
                    }
                    std::hint::black_box(&out);
                }
                *best = best.min(t.elapsed().as_secs_f64() * 1e4);
            }
        }
        println!(
            "H v on the generic ({n} vertices, {} springs), best of 20 × 100, µs: scatter {:.1}, \
             row gather {:.1}, row gather SIMD {:.1} (AVX2 {avx2})",
            skin.springs.len(),
            best[0],
            best[1],
            best[2]
        );
    }
}
