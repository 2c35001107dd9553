//! Deterministic pseudo-random numbers for synthetic scans: a SplitMix64 stream, plus stateless
//! per-index hashing so that parallel or reordered work (noise per vertex) draws the same numbers.
//!
//! The standard library has no generator and the core must be deterministic across platforms, so a
//! few lines of well-known integer mixing are used rather than a dependency.

/// The SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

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

/// A sequential SplitMix64 stream for the few choices made once per scan (pose, hole placement).
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A stream for `seed`; different `stream` values give independent sequences for one seed.
    pub fn new(seed: u64, stream: u64) -> Self {
        Self {
            state: mix64(seed ^ mix64(stream)),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.state)
    }

    /// A uniform number in [0, 1).
    pub fn unit(&mut self) -> f32 {
        ((self.next_u64() >> 40) as f32) / (1u32 << 24) as f32
    }

    /// A uniform number in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniform number in [-1, 1).
    pub fn signed(&mut self) -> f32 {
        self.range(-1.0, 1.0)
    }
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
    fn streams_and_seeds_differ_and_repeat() {
        let a: Vec<u64> = {
            let mut r = Rng::new(1, 0);
            (0..4).map(|_| r.next_u64()).collect()
        };
        let b: Vec<u64> = {
            let mut r = Rng::new(1, 0);
            (0..4).map(|_| r.next_u64()).collect()
        };
        let c: Vec<u64> = {
            let mut r = Rng::new(2, 0);
            (0..4).map(|_| r.next_u64()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(hash_unit(1, 0, 5), hash_unit(1, 1, 5));
        let mut r = Rng::new(3, 3);
        assert!((0..1000).map(|_| r.unit()).all(|u| (0.0..1.0).contains(&u)));
    }
}
