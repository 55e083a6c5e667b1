//! Veil parameters: the glare spread weight and the split between direct light and veil.

use crate::GlareError;

/// Pairs of samples closer than this (radians, ≈ 0.0057°) are weighted as if exactly this far
/// apart. The glare spread cos θ/θ² is infinite at θ = 0, so coincident directions (duplicate
/// samples, the pole row of an equirectangular grid) would otherwise give ∞/∞ = NaN; the floor
/// keeps the weight finite and continuous in θ, and lies far below the ≈ 1° foveal spacing, so
/// it never changes an ordinary grid.
pub const MIN_SEPARATION: f64 = 1e-4;

/// Floor on sin²(θ/2) = (1 − cos θ)/2 matching [`MIN_SEPARATION`].
const MIN_HALF_CHORD2: f64 = 2.5e-9; // sin²(1e-4 / 2) to 9 digits

/// asin²(√h)/h on h ∈ [0, ½] (θ ≤ 90°), as a degree-8 polynomial in h: the interpolant at the
/// nine Chebyshev nodes of [0, ½], converted to monomial coefficients (lowest first). Its largest
/// relative error is 7.1·10⁻⁹ (tested against `acos` below). The Taylor series (1, ⅓, 8/45, …)
/// would need 20 terms for 5·10⁻⁸.
const THETA2_FACTOR: [f64; 9] = [
    1.000_000_004_798_818_2,
    0.333_331_782_799_737_63,
    0.177_859_317_327_676_38,
    0.112_655_791_676_123_36,
    0.097_328_909_879_100_46,
    -0.025_296_411_176_896_16,
    0.314_703_269_072_601_43,
    -0.402_600_567_878_430_96,
    0.364_384_326_152_503_5,
];

/// The glare spread function of eq 9: how much a source at angle θ from the line of sight adds to
/// the veil there (Holladay's formula, up to a constant that the normalisation removes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VeilWeight {
    /// w = cos θ / θ², θ in radians (eq 9 as written). θ² = 4 asin²(√h), h = (1 − cos θ)/2,
    /// comes from a polynomial accurate to 7.1·10⁻⁹ relative up to 90°, which keeps the O(n²)
    /// sum free of `acos` calls and lets it vectorise.
    #[default]
    Exact,
    /// w = cos θ / (2 − 2 cos θ) (eq 10, 2 − 2 cos θ ≈ θ²), the paper's and `pcond`'s
    /// approximation. Since 2 − 2 cos θ < θ² it weighs more than [`VeilWeight::Exact`], by the
    /// factor (θ/2 / sin(θ/2))²: under 1 % up to 19.7°, 23.4 % at 90° (π²/8).
    Paper,
}

impl VeilWeight {
    /// The weight of a source at angle θ, given cos θ. Zero at and beyond 90° (cos θ ≤ 0), and
    /// for NaN; angles below [`MIN_SEPARATION`] are weighted as [`MIN_SEPARATION`].
    #[must_use]
    #[inline(always)]
    pub fn weight(self, cos_theta: f64) -> f64 {
        // sin²(θ/2), floored so the division below is finite; a plain comparison (not f64::max)
        // keeps this branch-free in the vectorised sum, and sends NaN to the floor.
        let h = (1.0 - cos_theta) * 0.5;
        let h = if h > MIN_HALF_CHORD2 { h } else { MIN_HALF_CHORD2 };
        let theta2 = match self {
            // θ² = 4 asin²(√h) = 4h · P(h).
            Self::Exact => 4.0 * h * THETA2_FACTOR.iter().rev().fold(0.0, |s, &c| s * h + c),
            // 2 − 2 cos θ = 4h.
            Self::Paper => 4.0 * h,
        };
        if cos_theta > 0.0 {
            cos_theta / theta2
        } else {
            0.0
        }
    }
}

impl VeilWeight {
    /// The weight and its first two derivatives in cos θ, `[w, dw/dc, d²w/dc²]` at `c = cos θ`,
    /// for the receiver-side Taylor expansion of the dual-tree sum. Valid for 0 < c < 1 −
    /// 2·[`MIN_SEPARATION`]²-ish (the floor is ignored: the expansion is only used for far
    /// groups); 0 at and beyond 90°.
    #[must_use]
    #[inline(always)]
    pub(crate) fn taylor(self, c: f64) -> [f64; 3] {
        // Also NaN: no weight.
        if c.is_nan() || c <= 0.0 {
            return [0.0; 3];
        }
        let h = ((1.0 - c) * 0.5).max(MIN_HALF_CHORD2);
        // θ² = q(h) and its derivatives in h; dh/dc = −½.
        let (q, qh, qhh) = match self {
            Self::Paper => {
                // w = c/(2 − 2c): w′ = 2/(2 − 2c)², w″ = 8/(2 − 2c)³, with 2 − 2c = 4h.
                let inv = 0.25 / h;
                return [c * inv, 2.0 * inv * inv, 8.0 * inv * inv * inv];
            }
            Self::Exact => {
                // P, P′, P″ by Horner, then q = 4hP, q′ = 4P + 4hP′, q″ = 8P′ + 4hP″.
                let (mut p, mut p1, mut p2) = (0.0, 0.0, 0.0);
                for &a in THETA2_FACTOR.iter().rev() {
                    p2 = p2 * h + 2.0 * p1;
                    p1 = p1 * h + p;
                    p = p * h + a;
                }
                (4.0 * h * p, 4.0 * p + 4.0 * h * p1, 8.0 * p1 + 4.0 * h * p2)
            }
        };
        let (qc, qcc) = (-0.5 * qh, 0.25 * qhh);
        let inv = 1.0 / q;
        let w = c * inv;
        let w1 = inv - c * qc * inv * inv;
        let w2 = (-2.0 * qc + 2.0 * c * qc * qc * inv - c * qcc) * inv * inv;
        [w, w1, w2]
    }
}

/// How a picture's light splits between direct (foveal) light and veil (eq 11, 12). The two
/// fractions need not sum to one, but both the paper and `pcond` choose them so they do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VeilParams {
    /// The glare spread function.
    pub weight: VeilWeight,
    /// Share of the weighted mean of the surround that becomes veil: 0.087 in eq 9, `VADAPT` =
    /// 0.08 in `pcond` (pcond4.c).
    pub veil_fraction: f64,
    /// Share of a sample's own light that reaches the eye unscattered: 0.913 in eq 11-12,
    /// 1 − `VADAPT` = 0.92 in `pcond`.
    pub direct_fraction: f64,
}

impl VeilParams {
    /// The paper's model: exact cos θ/θ² weights, 0.087 veil, 0.913 direct (eq 9, 11, 12).
    pub const PAPER: VeilParams =
        VeilParams { weight: VeilWeight::Exact, veil_fraction: 0.087, direct_fraction: 0.913 };

    /// `pcond`'s model (`compveil`, pcond4.c): the eq-10 weight, 0.08 veil, 0.92 direct. Like
    /// eq 9, `pcond` divides the weighted sum by the sum of the weights.
    pub const PCOND: VeilParams =
        VeilParams { weight: VeilWeight::Paper, veil_fraction: 0.08, direct_fraction: 0.92 };

    /// Checks that both fractions are finite numbers in [0, 1].
    ///
    /// # Errors
    /// [`GlareError::InvalidFraction`] naming the first bad field.
    pub fn validate(&self) -> Result<(), GlareError> {
        for (what, value) in
            [("veil_fraction", self.veil_fraction), ("direct_fraction", self.direct_fraction)]
        {
            if !(0.0..=1.0).contains(&value) {
                return Err(GlareError::InvalidFraction { what, value });
            }
        }
        Ok(())
    }
}

impl Default for VeilParams {
    fn default() -> Self {
        Self::PAPER
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_matches_acos() {
        for k in 1..=900 {
            let theta = f64::from(k) * 0.1_f64.to_radians();
            let w = VeilWeight::Exact.weight(theta.cos());
            let want = theta.cos() / (theta * theta);
            assert!(((w - want) / want).abs() < 7.5e-9, "θ = {theta}: {w} vs {want}");
        }
    }

    #[test]
    fn taylor_matches_the_weight_and_its_finite_differences() {
        for weight in [VeilWeight::Exact, VeilWeight::Paper] {
            for k in 1..=89 {
                let c = f64::from(k).to_radians().cos();
                let [w, w1, w2] = weight.taylor(c);
                assert!((w - weight.weight(c)).abs() <= 1e-12 * w, "{weight:?} at {k}°");
                let e = 1e-5 * (1.0 - c);
                let f = |x: f64| weight.weight(x);
                let d1 = (f(c + e) - f(c - e)) / (2.0 * e);
                let d2 = (f(c + e) - 2.0 * w + f(c - e)) / (e * e);
                assert!(((w1 - d1) / d1).abs() < 1e-6, "{weight:?} w′ at {k}°: {w1} vs {d1}");
                assert!(((w2 - d2) / d2).abs() < 1e-3, "{weight:?} w″ at {k}°: {w2} vs {d2}");
            }
            assert_eq!(weight.taylor(0.0), [0.0; 3]);
            assert_eq!(weight.taylor(-0.5), [0.0; 3]);
        }
    }

    #[test]
    fn floor_matches_min_separation() {
        let h = (MIN_SEPARATION * 0.5).sin().powi(2);
        assert!((h - MIN_HALF_CHORD2).abs() < 1e-17, "sin²(θmin/2) = {h}");
    }
}
