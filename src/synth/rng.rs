//! Deterministic pseudo-random numbers for synthetic scans: the model's SplitMix64 stream (re-exported
//! from `model::rng`, for the few choices made once per scan: pose, hole placement), plus stateless
//! per-index hashing so that parallel or reordered work (noise per vertex) draws the same numbers.

pub use crate::model::rng::{mix64, Rng};

/// A stateless draw: a uniform number in [0, 1) for `(seed, stream, index)`.
#[inline]
pub fn hash_unit(seed: u64, stream: u64, index: u64) -> f64 {
    let h = mix64(seed ^ mix64(stream.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ mix64(index)));
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// A stateless standard-normal draw for `(seed, stream, index)` (Box–Muller on two hashed uniforms).
#[inline]
pub fn hash_gaussian(seed: u64, stream: u64, index: u64) -> f64 {
    let u1 = hash_unit(seed, stream, index.wrapping_mul(2));
    let u2 = hash_unit(seed, stream, index.wrapping_mul(2).wrapping_add(1));
    // 1 - u1 lies in (0, 1], so the logarithm is finite.
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashed_gaussians_have_unit_variance_and_zero_mean() {
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|i| hash_gaussian(7, 1, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
    }

    #[test]
    fn hash_streams_differ_and_repeat() {
        assert_eq!(hash_unit(1, 0, 5), hash_unit(1, 0, 5));
        assert_ne!(hash_unit(1, 0, 5), hash_unit(1, 1, 5));
        assert_ne!(hash_unit(1, 0, 5), hash_unit(2, 0, 5));
    }
}
