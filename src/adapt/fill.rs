//! Harmonic fill: displacements for vertices the scan did not reach (holes, beyond its border), so no
//! vertex is left at NaN, at the origin, or at its merely global position with a crease around it.
//!
//! Solves the graph Laplace equation Δd = 0 on the unknown vertices with the known displacements as
//! Dirichlet boundary values (uniform weights), by conjugate gradients on the reduced SPD system.

use glam::Vec3;

/// Fills `displacement[i]` for every `i` with `known[i] == false`. Vertices in a component with no known
/// vertex keep the displacement they came with. Returns how many were filled.
pub fn harmonic_fill(neighbours: &[Vec<u32>], known: &[bool], displacement: &mut [Vec3]) -> usize {
    let n = known.len();
    // Unknowns are numbered densely.
    let mut index = vec![usize::MAX; n];
    let mut unknowns = Vec::new();
    for i in 0..n {
        if !known[i] {
            index[i] = unknowns.len();
            unknowns.push(i);
        }
    }
    if unknowns.is_empty() {
        return 0;
    }
    // Reduced system A x = b with A = D - W over unknowns, b = Σ known neighbours. A vertex of a fully
    // unknown component gets a tiny diagonal tie to its current value so A stays definite.
    let reaches_known = components_reaching_known(neighbours, known);
    let degree: Vec<f64> = unknowns
        .iter()
        .map(|&i| neighbours[i].len() as f64 + if reaches_known[i] { 0.0 } else { 1.0 })
        .collect();
    let mut b = vec![[0.0f64; 3]; unknowns.len()];
    for (k, &i) in unknowns.iter().enumerate() {
        for &j in &neighbours[i] {
            if known[j as usize] {
                let d = displacement[j as usize];
                b[k][0] += d.x as f64;
                b[k][1] += d.y as f64;
                b[k][2] += d.z as f64;
            }
        }
        if !reaches_known[i] {
            let d = displacement[i];
            b[k] = [d.x as f64, d.y as f64, d.z as f64];
        }
    }
    let apply = |x: &[[f64; 3]], out: &mut [[f64; 3]]| {
        for (k, &i) in unknowns.iter().enumerate() {
            let mut v = [
                x[k][0] * degree[k],
                x[k][1] * degree[k],
                x[k][2] * degree[k],
            ];
            for &j in &neighbours[i] {
                let m = index[j as usize];
                if m != usize::MAX {
                    for c in 0..3 {
                        v[c] -= x[m][c];
                    }
                }
            }
            out[k] = v;
        }
    };
    let x = conjugate_gradient(apply, &b, 1e-10, 4 * unknowns.len() + 50);
    for (k, &i) in unknowns.iter().enumerate() {
        displacement[i] = Vec3::new(x[k][0] as f32, x[k][1] as f32, x[k][2] as f32);
    }
    unknowns.len()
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
}
