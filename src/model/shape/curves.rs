//! The one-dimensional curves the face is drawn with: interpolation through knots, easing and bumps.
//! Imports nothing.

/// Piecewise-linear interpolation through increasing knots `xs`, extrapolated with slope 1 beyond.
pub(super) fn piecewise_linear<const N: usize>(xs: &[f32; N], ys: &[f32; N], x: f32) -> f32 {
    if x <= xs[0] {
        return ys[0] + (x - xs[0]);
    }
    for i in 1..N {
        if x <= xs[i] {
            let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + t * (ys[i] - ys[i - 1]);
        }
    }
    ys[N - 1] + (x - xs[N - 1])
}

/// Interpolation through knots with smoothstep easing between them (C1, flat at the knots), constant
/// beyond the ends.
pub(super) fn smooth_interp(xs: &[f32], ys: &[f32], x: f32) -> f32 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            let t = t * t * (3.0 - 2.0 * t);
            return ys[i - 1] + t * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

/// Hermite smoothstep from `e0` to `e1` (either order).
pub(super) fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// exp(−r²).
pub(super) fn gauss(r: f32) -> f32 {
    (-r * r).exp()
}

/// A compact C1 bump: (1 − r²)² for |r| < 1, else 0.
pub(super) fn bell(r: f32) -> f32 {
    let q = 1.0 - r * r;
    if q > 0.0 {
        q * q
    } else {
        0.0
    }
}
