//! Deterministic pseudo-random numbers: a SplitMix64 stream (Steele, Lea & Flood 2014), the one
//! generator of the core. Here, in the lowest layer that draws numbers (`FaceParams::person`), so that
//! `synth` uses the same one. Imports nothing.
//!
//! The standard library has no generator and the core must be deterministic across platforms, so a
//! few lines of well-known integer mixing are used rather than a dependency.

/// The SplitMix64 finaliser: a bijective 64-bit mix.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A sequential SplitMix64 stream.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A stream for `seed`; different `stream` values give independent sequences for one seed.
    pub fn new(seed: u64, stream: u64) -> Self {
        Self::from_state(mix64(seed ^ mix64(stream)))
    }

    /// The stream whose state is `state` as given (plain SplitMix64 seeded with `state`).
    pub fn from_state(state: u64) -> Self {
        Self { state }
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
    fn from_state_is_the_reference_splitmix64() {
        // The published SplitMix64 sequence for seed 0.
        let mut r = Rng::from_state(0);
        let got: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [
                0xe220_a839_7b1d_cdaf,
                0x6e78_9e6a_a1b9_65f4,
                0x06c4_5d18_8009_454f
            ]
        );
    }

    #[test]
    fn streams_and_seeds_differ_and_repeat() {
        let draw = |seed, stream| -> Vec<u64> {
            let mut r = Rng::new(seed, stream);
            (0..4).map(|_| r.next_u64()).collect()
        };
        assert_eq!(draw(1, 0), draw(1, 0));
        assert_ne!(draw(1, 0), draw(2, 0));
        let mut r = Rng::new(3, 3);
        assert!((0..1000).map(|_| r.unit()).all(|u| (0.0..1.0).contains(&u)));
    }
}
