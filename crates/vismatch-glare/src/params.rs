//! Veil parameters: the glare spread weight and the split between direct light and veil.

use wide::{f32x8, f64x4};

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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
    /// w = cos θ · f(θ), f the CIE general disability glare equation of an observer
    /// ([`CieGlare::spread`], CIE 146:2002). Summed directly (its steep 10/θ³ term has no
    /// grouped sum here); one `acos` per pair.
    Cie(CieGlare),
}

/// An observer of the CIE general disability glare equation (CIE 146:2002, as summarised by
/// Vos 2003): `Lv/E = 10/θ³ + (5/θ² + 0.1·p/θ)·(1 + (A/62.5)⁴) + 0.0025·p` sr⁻¹, θ in
/// degrees (valid 0.1°-100°), A the age in years, p the eye's pigmentation (0 black eyes, 0.5
/// brown, 1.0 light, 1.2 very light blue).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CieGlare {
    /// Age, years.
    pub age: f64,
    /// Pigmentation factor.
    pub pigment: f64,
}

/// The fovea's radius, degrees: the veil comes from outside it (eq 9's uniform-field integral
/// runs from here to 90°).
pub const FOVEA_RADIUS_DEG: f64 = 0.5;

impl CieGlare {
    /// The age factor of the equation's 1/θ² and 1/θ terms, 1 + (A/62.5)⁴.
    pub fn age_factor(&self) -> f64 {
        1.0 + (self.age / 62.5).powi(4)
    }

    /// Lv/E at `theta_deg` degrees, sr⁻¹ (θ floored at the equation's 0.1°).
    pub fn spread(&self, theta_deg: f64) -> f64 {
        let t = theta_deg.max(0.1);
        10.0 / (t * t * t)
            + (5.0 / (t * t) + 0.1 * self.pigment / t) * self.age_factor()
            + 0.0025 * self.pigment
    }

    /// The veil of a uniform field of unit luminance outside the fovea, ∫ f(θ) cos θ dω from
    /// [`FOVEA_RADIUS_DEG`] to 90°: the share of the surround that becomes veil, this
    /// observer's replacement for eq 9's 0.087 (which is the same integral of the
    /// Stiles-Holladay 10/θ²). Simpson's rule on ln θ, 4 000 steps.
    pub fn veil_fraction(&self) -> f64 {
        uniform_field_veil(|t| self.spread(t))
    }
}

/// ∫ f(θ) cos θ · 2π sin θ dθ from [`FOVEA_RADIUS_DEG`] to 90° (θ in radians in the measure, f
/// taking degrees): the veil a uniform field of unit luminance casts on the fovea.
pub fn uniform_field_veil(f: impl Fn(f64) -> f64) -> f64 {
    let (a, b) = (FOVEA_RADIUS_DEG.to_radians().ln(), std::f64::consts::FRAC_PI_2.ln());
    let n = 4000;
    let h = (b - a) / f64::from(n);
    let g = |u: f64| {
        let t = u.exp();
        f(t.to_degrees()) * t.cos() * std::f64::consts::TAU * t.sin() * t
    };
    let mut sum = g(a) + g(b);
    for i in 1..n {
        sum += g(a + h * f64::from(i)) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// The age factor of the age-adjusted Stiles-Holladay law (CIE 146:2002),
/// `Lv/E = 10·(1 + (A/70)⁴)/θ²`: what ages eq 9's 0.087 exactly, since 0.087 is that law's
/// uniform-field integral.
pub fn stiles_holladay_age_factor(age: f64) -> f64 {
    1.0 + (age / 70.0).powi(4)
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
            Self::Cie(g) => {
                // θ from the floored half chord, so coincident samples stay finite.
                let theta = 2.0 * h.sqrt().min(1.0).asin();
                return if cos_theta > 0.0 {
                    cos_theta * g.spread(theta.to_degrees())
                } else {
                    0.0
                };
            }
        };
        if cos_theta > 0.0 {
            cos_theta / theta2
        } else {
            0.0
        }
    }
}

/// asin²(√h)/h on [0, ½] as a degree-5 polynomial (the interpolant at the six Chebyshev nodes,
/// lowest coefficient first): largest relative error 2.4·10⁻⁶, in f64 and in f32 alike. The
/// grouped sum's weights use it (three fewer steps of Horner's scheme in its inner loops than
/// [`THETA2_FACTOR`]); 2.4·10⁻⁶ is three orders below the grouping's own error.
const THETA2_FACTOR_FAST: [f64; 6] = [
    0.999_998_306_596_355_8,
    0.333_575_748_075_968_07,
    0.172_293_398_584_985_8,
    0.158_193_285_902_547_14,
    -0.068_856_437_018_285_17,
    0.267_757_497_246_899_4,
];

/// [`THETA2_FACTOR_FAST`] in f32, for the grouped sum's near pairs.
const THETA2_FACTOR_FAST_F32: [f32; 6] = {
    let mut a = [0.0f32; 6];
    let mut i = 0;
    while i < a.len() {
        #[expect(clippy::cast_possible_truncation, reason = "the f32 copy is the point")]
        let c = THETA2_FACTOR_FAST[i] as f32;
        a[i] = c;
        i += 1;
    }
    a
};

impl VeilWeight {
    /// The weight of sources at chord half-squares h = |r − d|²/4 = sin²(θ/2) from a receiver,
    /// eight at a time in f32 with [`THETA2_FACTOR_FAST_F32`]: for the grouped sum's near
    /// pairs, where h from the chord keeps its relative precision at small angles (1 − cos θ in
    /// f32 would not). Zero at and beyond 90° (h ≥ ½); h is floored as [`VeilWeight::weight`]
    /// floors it.
    #[must_use]
    #[inline(always)]
    pub(crate) fn chord_lanes(self, h: f32x8) -> f32x8 {
        #[expect(clippy::cast_possible_truncation, reason = "2.5e-9 is well inside f32's range")]
        let floor = f32x8::splat(MIN_HALF_CHORD2 as f32);
        let h = h.simd_gt(floor).select(h, floor);
        let c = f32x8::ONE - f32x8::splat(2.0) * h;
        let theta2 = match self {
            Self::Exact => {
                let mut p = f32x8::ZERO;
                for &a in THETA2_FACTOR_FAST_F32.iter().rev() {
                    p = p * h + f32x8::splat(a);
                }
                f32x8::splat(4.0) * h * p
            }
            Self::Paper => f32x8::splat(4.0) * h,
            // Not on a fast path (the grouped sum sums this weight directly): lane by lane.
            Self::Cie(_) => {
                let w = h.to_array().map(|h| {
                    #[expect(clippy::cast_possible_truncation, reason = "the f32 lanes")]
                    let w = self.weight(1.0 - 2.0 * f64::from(h)) as f32;
                    w
                });
                return f32x8::from(w);
            }
        };
        c.simd_gt(f32x8::ZERO).select(c / theta2, f32x8::ZERO)
    }

    /// The weight w and its first two derivatives w′, w″ in cos θ at four arguments c = cos θ at once
    /// (the four sums of a far group: the count and three channels), for the grouped sum's
    /// second-order Taylor term. Each step runs over the four lanes, so every line is one
    /// vector operation; branch-free. The exact weight uses [`THETA2_FACTOR_FAST`]. Zero at and
    /// beyond 90° (c ≤ 0) and for NaN; the floor on h is as in [`VeilWeight::weight`].
    #[must_use]
    #[inline(always)]
    pub(crate) fn taylor_lanes(self, c: f64x4) -> (f64x4, f64x4, f64x4) {
        let floor = f64x4::splat(MIN_HALF_CHORD2);
        let h = (f64x4::ONE - c) * f64x4::splat(0.5);
        let h = h.simd_gt(floor).select(h, floor);
        let (w, w1, w2) = match self {
            Self::Paper => {
                // w = c/(2 − 2c): w′ = 2/(2 − 2c)², w″ = 8/(2 − 2c)³, with 2 − 2c = 4h.
                let inv = f64x4::splat(0.25) / h;
                let inv2 = inv * inv;
                (c * inv, f64x4::splat(2.0) * inv2, f64x4::splat(8.0) * inv2 * inv)
            }
            Self::Exact => {
                // θ² = q(h) = 4h·P(h): P, P′, P″ by Horner, then q, q′, q″ in h (dh/dc = −½)
                // and w = c/q, w″ = (−2q_c + 2c q_c²/q − c q_cc)/q².
                let (mut p, mut p1, mut p2) = (f64x4::ZERO, f64x4::ZERO, f64x4::ZERO);
                let two = f64x4::splat(2.0);
                for &a in THETA2_FACTOR_FAST.iter().rev() {
                    p2 = p2 * h + two * p1;
                    p1 = p1 * h + p;
                    p = p * h + f64x4::splat(a);
                }
                let four = f64x4::splat(4.0);
                let q = four * h * p;
                let qc = f64x4::splat(-0.5) * (four * p + four * h * p1);
                let qcc = f64x4::splat(0.25) * (f64x4::splat(8.0) * p1 + four * h * p2);
                let inv = f64x4::ONE / q;
                let w1 = inv - c * qc * inv * inv;
                let w2 = (f64x4::splat(-2.0) * qc + two * c * qc * qc * inv - c * qcc) * inv * inv;
                (c * inv, w1, w2)
            }
            // Not on a fast path (the grouped sum sums this weight directly): lane by lane,
            // the derivatives by central differences.
            Self::Cie(_) => {
                let lanes = c.to_array().map(|c| {
                    let e = 1e-4 * (1.0 - c).max(1e-6);
                    let f = |x: f64| self.weight(x);
                    let (lo, mid, hi) = (f(c - e), f(c), f(c + e));
                    (mid, (hi - lo) / (2.0 * e), (hi - 2.0 * mid + lo) / (e * e))
                });
                (
                    f64x4::from(lanes.map(|l| l.0)),
                    f64x4::from(lanes.map(|l| l.1)),
                    f64x4::from(lanes.map(|l| l.2)),
                )
            }
        };
        // At and beyond 90°, and for NaN: no weight.
        let inside = c.simd_gt(f64x4::ZERO);
        let zero = f64x4::ZERO;
        (inside.select(w, zero), inside.select(w1, zero), inside.select(w2, zero))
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

    /// The paper's model for an observer of `age` years: the veil fraction aged by the
    /// Stiles-Holladay factor ([`stiles_holladay_age_factor`]), the direct fraction what is
    /// left (`None`: the paper's observer, 0.087).
    pub fn aged(self, age: Option<f64>) -> VeilParams {
        match age {
            Some(a) => {
                let veil_fraction = (self.veil_fraction * stiles_holladay_age_factor(a)).min(1.0);
                VeilParams { veil_fraction, direct_fraction: 1.0 - veil_fraction, ..self }
            }
            None => self,
        }
    }

    /// The CIE general equation's model for `observer`: its weights, its uniform-field veil
    /// fraction, the direct fraction what is left.
    pub fn cie(observer: CieGlare) -> VeilParams {
        let veil_fraction = observer.veil_fraction().min(1.0);
        VeilParams {
            weight: VeilWeight::Cie(observer),
            veil_fraction,
            direct_fraction: 1.0 - veil_fraction,
        }
    }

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
                let (w, w1, w2) = weight.taylor_lanes(f64x4::splat(c));
                let (w, w1, w2) = (w.to_array()[0], w1.to_array()[0], w2.to_array()[0]);
                // The fast polynomial: within its 2.4e-6 of the exact weight.
                assert!((w - weight.weight(c)).abs() <= 2.5e-6 * w, "{weight:?} at {k}°");
                let e = 1e-4 * (1.0 - c);
                let f = |x: f64| weight.weight(x);
                let d1 = (f(c + e) - f(c - e)) / (2.0 * e);
                let d2 = (f(c + e) - 2.0 * f(c) + f(c - e)) / (e * e);
                assert!(((w1 - d1) / d1).abs() < 1e-5, "{weight:?} w′ at {k}°: {w1} vs {d1}");
                assert!(((w2 - d2) / d2).abs() < 1e-3, "{weight:?} w″ at {k}°: {w2} vs {d2}");
            }
            let (w, w1, w2) = weight.taylor_lanes(f64x4::from_array([0.0, -0.5, f64::NAN, -1.0]));
            let all = [w, w1, w2].map(f64x4::to_array);
            assert_eq!(all, [[0.0; 4]; 3], "{weight:?}: no weight beyond 90°");
        }
    }

    #[test]
    fn chord_weight_matches_the_weight() {
        for weight in [VeilWeight::Exact, VeilWeight::Paper] {
            for k in 1..=899 {
                let theta = f64::from(k) * 0.1_f64.to_radians();
                let h = (theta * 0.5).sin().powi(2);
                #[expect(clippy::cast_possible_truncation, reason = "the f32 argument")]
                let got = f64::from(weight.chord_lanes(f32x8::splat(h as f32)).to_array()[0]);
                let want = weight.weight(theta.cos());
                // The fast polynomial and f32 rounding, relative; and cos θ = 1 − 2h rounded in
                // f32 (an absolute error of up to 2 units in the last place of 1, which near
                // 90°, where cos θ goes to 0, is what is left), over θ².
                let tolerance = 3e-6 * want + 2.4e-7 / (theta * theta);
                assert!((got - want).abs() <= tolerance, "{weight:?} at {theta}: {got} vs {want}");
            }
            assert_eq!(weight.chord_lanes(f32x8::splat(0.5)).to_array()[0], 0.0, "90°");
        }
    }

    #[test]
    fn the_observers_constants_match_the_cie_equations() {
        // research/observer.md: at 1°, age 25, pigment 0.5, the general equation gives 15.18
        // against 10.16 for the age-adjusted Stiles-Holladay law.
        let g = CieGlare { age: 25.0, pigment: 0.5 };
        assert!((g.spread(1.0) - 15.18).abs() < 0.005, "general at 1°: {}", g.spread(1.0));
        assert!((10.0 * stiles_holladay_age_factor(25.0) - 10.16).abs() < 0.005, "SH at 1°");
        // The ratio general / Stiles-Holladay at 25: 1.49 at 1°, 0.85 at 3°, 0.67 at 10°, 0.80 at
        // 30°.
        for (t, want) in [(1.0, 1.49), (3.0, 0.85), (10.0, 0.67), (30.0, 0.80)] {
            let r = g.spread(t) / (10.0 * stiles_holladay_age_factor(25.0) / (t * t));
            assert!((r - want).abs() < 0.01, "ratio at {t}°: {r}");
        }
        // The age factors at 70: 2.57 and 2.0.
        assert!((CieGlare { age: 70.0, pigment: 0.5 }.age_factor() - 2.57).abs() < 0.01, "CIE 70");
        assert!((stiles_holladay_age_factor(70.0) - 2.0).abs() < 1e-12, "SH 70");
        // The uniform-field integrals: 0.087 for 10/θ² (the paper's constant), about 0.092 at 25
        // and 0.167 at 70 for the general equation with p = 0.5.
        let sh = uniform_field_veil(|t| 10.0 / (t * t));
        assert!((sh - 0.087).abs() < 0.001, "Stiles-Holladay: {sh}");
        let f25 = g.veil_fraction();
        let f70 = CieGlare { age: 70.0, pigment: 0.5 }.veil_fraction();
        assert!((f25 - 0.092).abs() < 0.003 && (f70 - 0.167).abs() < 0.005, "{f25} {f70}");
        let aged = VeilParams::PAPER.aged(Some(70.0));
        assert!((aged.veil_fraction - 0.174).abs() < 1e-9, "{aged:?}");
        assert!((aged.veil_fraction + aged.direct_fraction - 1.0).abs() < 1e-12, "conserved");
        assert_eq!(VeilParams::PAPER.aged(None), VeilParams::PAPER, "the paper's observer");
    }

    #[test]
    fn floor_matches_min_separation() {
        let h = (MIN_SEPARATION * 0.5).sin().powi(2);
        assert!((h - MIN_HALF_CHORD2).abs() < 1e-17, "sin²(θmin/2) = {h}");
    }
}
