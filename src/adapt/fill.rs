//! Harmonic fill: displacements for vertices the scan did not reach (holes, beyond its border), so no
//! vertex is left at NaN, at the origin, or at its merely global position with a crease around it.
//!
//! Solves the graph Laplace equation Δd = 0 on the unknown vertices with the known displacements as
//! Dirichlet boundary values (uniform weights). The reduced system is small (a few hundred to a thousand
//! vertices) and banded once its vertices are numbered by reverse Cuthill–McKee, so it is factored
//! directly: an envelope Cholesky factor costs about as much as forty conjugate-gradient iterations,
//! where CG to 1e-10 took hundreds, and one factor serves every right-hand side (the displacement and
//! the texture coordinates of Eq. 20). Conjugate gradients remain the fallback for an envelope too large
//! to store.
use glam::Vec3;

/// Fills `displacement[i]` for every `i` with `known[i] == false`. Vertices in a component with no known
/// vertex keep the displacement they came with. Returns how many were filled.
pub fn harmonic_fill(neighbours: &[Vec<u32>], known: &[bool], displacement: &mut [Vec3]) -> usize {
    let fill = HarmonicFill::new(neighbours, known);
    fill.apply(neighbours, displacement);
    fill.unknown_count()
}

/// The fill's system for one set of known vertices, factored once for any number of value sets.
pub struct HarmonicFill {
    known: Vec<bool>,
    /// The unknown vertices in solve order (reverse Cuthill–McKee).
    unknowns: Vec<usize>,
    /// For each vertex, its position in `unknowns` (`u32::MAX` for a known vertex).
    index: Vec<u32>,
    /// Per unknown: whether its component holds a known vertex.
    reaches_known: Vec<bool>,
    solver: Solver,
}

enum Solver {
    /// Nothing to solve.
    Empty,
    /// The Cholesky factor of the reduced system.
    Direct(EnvelopeCholesky),
    /// The diagonal of the reduced system, for conjugate gradients.
    Iterative(Vec<f64>),
}

/// Above this many stored entries (48 MB) the factor is not built and CG runs instead.
const MAX_ENVELOPE: usize = 6_000_000;

impl HarmonicFill {
    /// Sets up (and, where small enough, factors) the reduced system `A x = b` with `A = D - W` over the
    /// unknowns. A vertex of a fully unknown component gets a unit diagonal tie to its current value so
    /// `A` stays definite.
    pub fn new(neighbours: &[Vec<u32>], known: &[bool]) -> Self {
        let n = known.len();
        let reach = components_reaching_known(neighbours, known);
        let unknowns = rcm_order(neighbours, known);
        let mut index = vec![u32::MAX; n];
        for (k, &i) in unknowns.iter().enumerate() {
            index[i] = k as u32;
        }
        let reaches_known: Vec<bool> = unknowns.iter().map(|&i| reach[i]).collect();
        let degree: Vec<f64> = unknowns
            .iter()
            .zip(&reaches_known)
            .map(|(&i, &r)| neighbours[i].len() as f64 + if r { 0.0 } else { 1.0 })
            .collect();
        let solver = if unknowns.is_empty() {
            Solver::Empty
        } else {
            EnvelopeCholesky::factor(neighbours, &unknowns, &index, &degree)
                .map_or(Solver::Iterative(degree), Solver::Direct)
        };
        Self {
            known: known.to_vec(),
            unknowns,
            index,
            reaches_known,
            solver,
        }
    }

    /// How many vertices the fill sets.
    pub fn unknown_count(&self) -> usize {
        self.unknowns.len()
    }

    /// Sets `values[i]` for every unknown `i` from the known values (`values.len()` = the vertex count
    /// the fill was made for).
    pub fn apply(&self, neighbours: &[Vec<u32>], values: &mut [Vec3]) {
        if self.unknowns.is_empty() || values.len() != self.known.len() {
            return;
        }
        let mut b = vec![[0.0f64; 3]; self.unknowns.len()];
        for (k, &i) in self.unknowns.iter().enumerate() {
            if !self.reaches_known[k] {
                let d = values[i];
                b[k] = [d.x as f64, d.y as f64, d.z as f64];
                continue;
            }
            for &j in &neighbours[i] {
                if self.known[j as usize] {
                    let d = values[j as usize];
                    b[k][0] += d.x as f64;
                    b[k][1] += d.y as f64;
                    b[k][2] += d.z as f64;
                }
            }
        }
        let x = match &self.solver {
            Solver::Empty => return,
            Solver::Direct(factor) => {
                factor.solve(&mut b);
                b
            }
            Solver::Iterative(degree) => {
                let apply = |x: &[[f64; 3]], out: &mut [[f64; 3]]| {
                    for (k, &i) in self.unknowns.iter().enumerate() {
                        let mut v = x[k].map(|c| c * degree[k]);
                        for &j in &neighbours[i] {
                            let m = self.index[j as usize];
                            if m != u32::MAX {
                                for c in 0..3 {
                                    v[c] -= x[m as usize][c];
                                }
                            }
                        }
                        out[k] = v;
                    }
                };
                conjugate_gradient(apply, &b, 1e-10, 4 * self.unknowns.len() + 50)
            }
        };
        for (k, &i) in self.unknowns.iter().enumerate() {
            values[i] = Vec3::new(x[k][0] as f32, x[k][1] as f32, x[k][2] as f32);
        }
    }
}

/// The unknown vertices numbered by reverse Cuthill–McKee (breadth first from a far-out vertex of each
/// component, lower-degree neighbours first, then reversed), which keeps each row's nonzeros close to
/// the diagonal and so the Cholesky envelope small.
fn rcm_order(neighbours: &[Vec<u32>], known: &[bool]) -> Vec<usize> {
    let n = known.len();
    let unknown = |j: usize| j < n && !known[j];
    let degree = |i: usize| {
        neighbours[i]
            .iter()
            .filter(|&&j| unknown(j as usize))
            .count()
    };
    let mut visited = vec![false; n];
    let mut order = Vec::new();
    let mut level = vec![0u32; n];
    let mut scratch: Vec<usize> = Vec::new();
    // Breadth-first search from `start` over unvisited unknowns; returns the vertices in visit order.
    let bfs = |start: usize, visited: &mut [bool], level: &mut [u32], out: &mut Vec<usize>| {
        let first = out.len();
        visited[start] = true;
        level[start] = 0;
        out.push(start);
        let mut head = first;
        let mut next: Vec<usize> = Vec::new();
        while head < out.len() {
            let i = out[head];
            head += 1;
            next.clear();
            next.extend(
                neighbours[i]
                    .iter()
                    .map(|&j| j as usize)
                    .filter(|&j| unknown(j) && !visited[j]),
            );
            next.sort_by_key(|&j| (degree(j), j));
            for &j in &next {
                if !visited[j] {
                    visited[j] = true;
                    level[j] = level[i] + 1;
                    out.push(j);
                }
            }
        }
    };
    for seed in 0..n {
        if !unknown(seed) || visited[seed] {
            continue;
        }
        // A pseudo-peripheral start: the last vertex reached from the seed, then from that one.
        let mut start = seed;
        for _ in 0..2 {
            scratch.clear();
            let mut seen = visited.clone();
            bfs(start, &mut seen, &mut level, &mut scratch);
            let far = level[*scratch.last().unwrap_or(&start)];
            start = scratch
                .iter()
                .copied()
                .filter(|&i| level[i] == far)
                .min_by_key(|&i| (degree(i), i))
                .unwrap_or(start);
        }
        bfs(start, &mut visited, &mut level, &mut order);
    }
    order.reverse();
    order
}

/// For each vertex: whether its connected component holds a known vertex.
fn components_reaching_known(neighbours: &[Vec<u32>], known: &[bool]) -> Vec<bool> {
    let mut reach = known.to_vec();
    let mut stack: Vec<usize> = (0..known.len()).filter(|&i| known[i]).collect();
    while let Some(i) = stack.pop() {
        for &j in &neighbours[i] {
            if !reach[j as usize] {
                reach[j as usize] = true;
                stack.push(j as usize);
            }
        }
    }
    reach
}

/// The Cholesky factor `L` (A = L Lᵀ) of a symmetric positive definite matrix stored by its lower
/// envelope: row `i` holds columns `first[i]..=i`, and Cholesky fills nothing outside that.
struct EnvelopeCholesky {
    first: Vec<usize>,
    /// Row `i` occupies `values[start[i]..start[i + 1]]`.
    start: Vec<usize>,
    values: Vec<f64>,
}

impl EnvelopeCholesky {
    /// Factors `A = diag(degree) - W` over `unknowns` (numbered by `index`); `None` when the envelope
    /// would be too large or `A` is not numerically definite.
    fn factor(
        neighbours: &[Vec<u32>],
        unknowns: &[usize],
        index: &[u32],
        degree: &[f64],
    ) -> Option<Self> {
        let n = unknowns.len();
        let first: Vec<usize> = unknowns
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                neighbours[i]
                    .iter()
                    .map(|&j| index[j as usize] as usize)
                    .filter(|&m| m < k)
                    .min()
                    .unwrap_or(k)
            })
            .collect();
        let mut start = Vec::with_capacity(n + 1);
        let mut total = 0usize;
        for (k, &f) in first.iter().enumerate() {
            start.push(total);
            total += k - f + 1;
            if total > MAX_ENVELOPE {
                return None;
            }
        }
        start.push(total);
        let mut values = vec![0.0f64; total];
        for (k, &i) in unknowns.iter().enumerate() {
            values[start[k] + (k - first[k])] = degree[k];
            for &j in &neighbours[i] {
                let m = index[j as usize] as usize;
                if m < k {
                    values[start[k] + (m - first[k])] -= 1.0;
                }
            }
        }
        // Row by row: L[k][m] = (A[k][m] - Σ_p L[k][p] L[m][p]) / L[m][m] over the shared envelope.
        for k in 0..n {
            // Rows before k are final; split them off to read them while row k is written.
            let (done, rest) = values.split_at_mut(start[k]);
            let row_k = &mut rest[..k - first[k] + 1];
            for m in first[k]..=k {
                let p0 = first[k].max(first[m]);
                let (head, tail) = row_k.split_at_mut(m - first[k]);
                let mine = &head[p0 - first[k]..];
                let theirs: &[f64] = if m < k {
                    &done[start[m] + (p0 - first[m])..start[m] + (m - first[m])]
                } else {
                    mine
                };
                let sum = tail[0] - mine.iter().zip(theirs).map(|(a, b)| a * b).sum::<f64>();
                if m < k {
                    tail[0] = sum / done[start[m + 1] - 1];
                } else {
                    if !(sum > 0.0 && sum.is_finite()) {
                        return None;
                    }
                    tail[0] = sum.sqrt();
                }
            }
        }
        Some(Self {
            first,
            start,
            values,
        })
    }

    /// Solves `A x = b` in place for three right-hand sides.
    fn solve(&self, b: &mut [[f64; 3]]) {
        let n = self.first.len();
        // Row k of L: columns first[k]..k, then the diagonal.
        let row = |k: usize| {
            let r = &self.values[self.start[k]..self.start[k + 1]];
            r.split_at(r.len() - 1)
        };
        for k in 0..n {
            let (off, diag) = row(k);
            let (done, rest) = b.split_at_mut(k);
            let mut v = rest[0];
            for (l, y) in off.iter().zip(&done[self.first[k]..]) {
                for c in 0..3 {
                    v[c] -= l * y[c];
                }
            }
            rest[0] = v.map(|x| x / diag[0]);
        }
        for k in (0..n).rev() {
            let (off, diag) = row(k);
            let (before, rest) = b.split_at_mut(k);
            let x = rest[0].map(|v| v / diag[0]);
            rest[0] = x;
            for (l, y) in off.iter().zip(&mut before[self.first[k]..]) {
                for c in 0..3 {
                    y[c] -= l * x[c];
                }
            }
        }
    }
}

/// Conjugate gradients for an SPD operator on three right-hand sides at once, starting from zero.
pub fn conjugate_gradient(
    apply: impl Fn(&[[f64; 3]], &mut [[f64; 3]]),
    b: &[[f64; 3]],
    tolerance: f64,
    max_iterations: usize,
) -> Vec<[f64; 3]> {
    let n = b.len();
    let mut x = vec![[0.0; 3]; n];
    let mut r = b.to_vec();
    let mut p = r.clone();
    let mut ap = vec![[0.0; 3]; n];
    let dot = |a: &[[f64; 3]], b: &[[f64; 3]], c: usize| -> f64 {
        a.iter().zip(b).map(|(x, y)| x[c] * y[c]).sum()
    };
    let mut rr = [dot(&r, &r, 0), dot(&r, &r, 1), dot(&r, &r, 2)];
    let bb: f64 = rr.iter().sum::<f64>().max(1e-300);
    for _ in 0..max_iterations {
        if rr.iter().sum::<f64>() <= tolerance * tolerance * bb {
            break;
        }
        apply(&p, &mut ap);
        for c in 0..3 {
            let pap = dot(&p, &ap, c);
            if pap <= 0.0 || rr[c] == 0.0 {
                continue;
            }
            let alpha = rr[c] / pap;
            for k in 0..n {
                x[k][c] += alpha * p[k][c];
                r[k][c] -= alpha * ap[k][c];
            }
            let rr_new = dot(&r, &r, c);
            let beta = rr_new / rr[c];
            for k in 0..n {
                p[k][c] = r[k][c] + beta * p[k][c];
            }
            rr[c] = rr_new;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_with_known_ends_fills_linearly() {
        // 0 - 1 - 2 - 3 - 4 with ends known: the harmonic fill is the linear ramp.
        let nb: Vec<Vec<u32>> = vec![vec![1], vec![0, 2], vec![1, 3], vec![2, 4], vec![3]];
        let known = [true, false, false, false, true];
        let mut d = vec![
            Vec3::ZERO,
            Vec3::ZERO,
            Vec3::ZERO,
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, -8.0),
        ];
        assert_eq!(harmonic_fill(&nb, &known, &mut d), 3);
        for (i, di) in d.iter().enumerate() {
            let want = Vec3::new(i as f32, 0.0, -2.0 * i as f32);
            assert!(di.distance(want) < 1e-4, "{i}: {di}");
        }
    }

    #[test]
    fn an_isolated_unknown_component_keeps_its_value() {
        let nb: Vec<Vec<u32>> = vec![vec![], vec![2], vec![1]];
        let known = [true, false, false];
        let mut d = vec![Vec3::ONE, Vec3::X, Vec3::X];
        harmonic_fill(&nb, &known, &mut d);
        assert!(d[1].distance(Vec3::X) < 1e-4 && d[2].is_finite());
    }

    /// A w × h grid graph (4-neighbours).
    fn grid(w: usize, h: usize) -> Vec<Vec<u32>> {
        let mut nb = vec![Vec::new(); w * h];
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if x + 1 < w {
                    nb[i].push((i + 1) as u32);
                    nb[i + 1].push(i as u32);
                }
                if y + 1 < h {
                    nb[i].push((i + w) as u32);
                    nb[i + w].push(i as u32);
                }
            }
        }
        nb
    }

    #[test]
    fn the_factored_fill_solves_the_laplace_equation_on_an_irregular_region() {
        // A 40 × 30 grid known only on its border and a ring of scattered points; the unknown region is
        // irregular (several holes of one component).
        let (w, h) = (40, 30);
        let nb = grid(w, h);
        let known: Vec<bool> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                x == 0 || y == 0 || x == w - 1 || y == h - 1 || (x * 7 + y * 13) % 23 == 0
            })
            .collect();
        let value = |i: usize| {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            Vec3::new(x * 0.5 - y, (x * 0.3).sin() * 4.0, y * y * 0.01)
        };
        let mut d: Vec<Vec3> = (0..w * h)
            .map(|i| if known[i] { value(i) } else { Vec3::splat(1e6) })
            .collect();
        let filled = harmonic_fill(&nb, &known, &mut d);
        assert_eq!(filled, known.iter().filter(|k| !**k).count());
        // Δd = 0 at every unknown vertex: each is the mean of its neighbours.
        for i in (0..w * h).filter(|&i| !known[i]) {
            let mean = nb[i].iter().map(|&j| d[j as usize]).sum::<Vec3>() / nb[i].len() as f32;
            assert!(d[i].distance(mean) < 1e-4, "{i}: {} vs {mean}", d[i]);
        }
        // One factor fills a second set of values the same way as a fresh fill.
        let fill = HarmonicFill::new(&nb, &known);
        let mut e: Vec<Vec3> = (0..w * h)
            .map(|i| {
                let v = value(i);
                Vec3::new(v.z, v.x, -v.y)
            })
            .collect();
        let mut f = e.clone();
        fill.apply(&nb, &mut e);
        harmonic_fill(&nb, &known, &mut f);
        assert_eq!(e, f);
    }
}
