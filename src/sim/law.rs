//! The biphasic stress–strain law of the skin's springs (paper §2: "springs have a nonlinear
//! stress–strain relationship … to mimic the nonlinear elastic properties of skin").
//!
//! Skin is soft while its collagen fibres are still wavy and several times stiffer once they are
//! straightened (Fung's biphasic curve, used by Lee, Terzopoulos & Waters 1995 and Zhang et al. 2003).
//! We use the piecewise-linear form of that curve: tension grows with slope `stiffness` up to the
//! strain `threshold` and with slope `stiffness * stiff_ratio` beyond it. Compression keeps the soft
//! `stiffness * compression_ratio` (< 1): skin under compression gives way (it wrinkles rather than
//! pushes back), and a soft compressive response keeps the sheet from crumpling at the scale of
//! the mesh where a muscle bunches it up. Past `compression_limit` (a negative strain) the slope
//! becomes the stiff phase's again: tissue bunched that far is packed, and the hard limit keeps
//! every triangle from collapsing or turning over however hard the muscles pull. Tension is per unit strain, so the law is
//! independent of the model's size and unit (DESIGN §2).

/// A biphasic spring law: tension as a function of strain `ε = (l − l₀) / l₀`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biphasic {
    /// Slope of tension over strain below `threshold` (force per unit strain).
    pub stiffness: f64,
    /// Strain at which the stiff phase begins (≥ 0).
    pub threshold: f64,
    /// Stiff-phase slope as a multiple of `stiffness` (≥ 1; 1 makes the law linear).
    pub stiff_ratio: f64,
    /// Compressive slope as a multiple of `stiffness` (in (0, 1]; 1 makes it symmetric).
    pub compression_ratio: f64,
    /// Strain (< 0) below which compression takes the stiff slope.
    pub compression_limit: f64,
}

impl Biphasic {
    /// A linear law (no stiff phase).
    pub fn linear(stiffness: f64) -> Self {
        Self {
            stiffness,
            threshold: f64::INFINITY,
            stiff_ratio: 1.0,
            compression_ratio: 1.0,
            compression_limit: f64::NEG_INFINITY,
        }
    }

    /// Tension (positive when stretched) at `strain`.
    #[inline]
    pub fn tension(&self, strain: f64) -> f64 {
        if strain < self.compression_limit {
            let c = self.compression_limit;
            self.stiffness * (self.compression_ratio * c + self.stiff_ratio * (strain - c))
        } else if strain < 0.0 {
            self.stiffness * self.compression_ratio * strain
        } else if strain <= self.threshold {
            self.stiffness * strain
        } else {
            self.stiffness * (self.threshold + self.stiff_ratio * (strain - self.threshold))
        }
    }

    /// d tension / d strain at `strain`.
    #[inline]
    pub fn slope(&self, strain: f64) -> f64 {
        if strain < self.compression_limit {
            self.stiffness * self.stiff_ratio
        } else if strain < 0.0 {
            self.stiffness * self.compression_ratio
        } else if strain <= self.threshold {
            self.stiffness
        } else {
            self.stiffness * self.stiff_ratio
        }
    }

    /// The slope between `compression_limit` and `threshold` (the soft phase and soft
    /// compression), where skin at rest and in ordinary motion stays.
    pub fn soft_slope(&self) -> f64 {
        self.stiffness * self.compression_ratio.max(1.0)
    }

    /// The largest slope the law can take (for stability bounds).
    pub fn max_slope(&self) -> f64 {
        self.stiffness * self.stiff_ratio.max(1.0).max(self.compression_ratio)
    }

    /// Energy per unit rest length stored at `strain`: ∫₀^ε tension dε.
    #[inline]
    pub fn energy_density(&self, strain: f64) -> f64 {
        if strain < self.compression_limit {
            let c = self.compression_limit;
            let d = strain - c;
            self.stiffness
                * (0.5 * self.compression_ratio * c * c
                    + self.compression_ratio * c * d
                    + 0.5 * self.stiff_ratio * d * d)
        } else if strain < 0.0 {
            0.5 * self.stiffness * self.compression_ratio * strain * strain
        } else if strain <= self.threshold {
            0.5 * self.stiffness * strain * strain
        } else {
            let t = self.threshold;
            let d = strain - t;
            self.stiffness * (0.5 * t * t + t * d + 0.5 * self.stiff_ratio * d * d)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffens_past_the_threshold_and_is_continuous() {
        let law = Biphasic {
            stiffness: 2.0,
            threshold: 0.1,
            stiff_ratio: 5.0,
            compression_ratio: 0.5,
            compression_limit: -0.3,
        };
        let below = law.tension(0.1 - 1e-9);
        let above = law.tension(0.1 + 1e-9);
        assert!(
            (below - above).abs() < 1e-6,
            "tension jumps at the threshold"
        );
        assert!(
            (law.tension(0.2) - law.tension(0.1)) > 4.0 * (law.tension(0.1) - law.tension(0.0))
        );
        assert!((law.tension(-0.1) + 0.1).abs() < 1e-12);
    }

    #[test]
    fn energy_is_the_integral_of_tension() {
        let law = Biphasic {
            stiffness: 1.5,
            threshold: 0.05,
            stiff_ratio: 4.0,
            compression_ratio: 0.3,
            compression_limit: -0.15,
        };
        for &e in &[-0.4, -0.2, -0.01, 0.0, 0.03, 0.05, 0.08, 0.3] {
            let h = 1e-6;
            let numeric = (law.energy_density(e + h) - law.energy_density(e - h)) / (2.0 * h);
            assert!((numeric - law.tension(e)).abs() < 1e-5, "strain {e}");
        }
    }
}
