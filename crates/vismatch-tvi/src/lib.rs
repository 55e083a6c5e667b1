//! Threshold-versus-intensity (TVI) models: the just-noticeable luminance difference ΔLt(La).
//!
//! The visibility-matching operator of Ward Larson, Rushmeier & Piatko (1997) bounds the slope of
//! its tone curve by the ratio of the viewer's detection thresholds on the display and in the
//! scene, ΔLt(Ld)/ΔLt(Lw) (the JND ceiling, eq 7 of the paper). The thresholds come from
//! Ferwerda, Pattanaik, Shirley & Greenberg, "A Model of Visual Adaptation for Realistic Image
//! Synthesis" (SIGGRAPH 96), reproduced as Table 1 of the 1997 paper: a piecewise fit to rod and
//! cone threshold data, in log10 units.
//!
//! # Where do I start
//!
//! [`threshold`] gives ΔLt in cd/m² for an adaptation luminance in cd/m²; [`ceiling_ratio`] is
//! the JND ceiling's slope bound. To plug another TVI model into code that is generic over the
//! model, implement [`ThresholdModel`]; [`Ferwerda1996`] is Table 1 and [`PcondThreshold`] is the
//! same table with the constants RADIANCE's `pcond` uses.
//!
//! ```
//! use vismatch_tvi::{ceiling_ratio, threshold, Ferwerda1996, ThresholdModel};
//!
//! // Photopic Weber regime: ΔLt = La · 10^-1.255, about 5.6 % contrast.
//! let dl = threshold(100.0);
//! assert!((dl / 100.0 - 10f64.powf(-1.255)).abs() < 1e-12);
//! // Deep scotopic floor: a constant threshold of 10^-2.86 cd/m².
//! assert_eq!(threshold(1e-6), 10f64.powf(-2.86));
//! // A display at 10 cd/m² showing a scene at 1000 cd/m² may steepen contrast at most this much.
//! let bound = ceiling_ratio(10.0, 1000.0);
//! assert!(bound > 0.0 && bound < 1.0);
//! assert_eq!(Ferwerda1996.threshold(100.0), dl);
//! # Ok::<(), std::convert::Infallible>(())
//! ```
//!
//! # Non-finite and out-of-domain input
//!
//! No function here returns NaN. Adaptation luminances that are zero, negative, subnormal or NaN
//! are treated as total darkness and get the scotopic floor; `+∞` gives `+∞`.

/// log10 of the scotopic floor threshold: Table 1's first branch (log10 La < −3.94).
pub const LOG10_SCOTOPIC_FLOOR: f64 = -2.86;

/// The Table 1 breakpoints in log10 cd/m², lowest first. Each branch holds from its breakpoint
/// (inclusive) up to the next (exclusive), as in `pcond`'s `htcontrs` (pcond3.c).
pub const BREAKPOINTS: [f64; 4] = [-3.94, -1.44, -0.0184, 1.9];

/// log10 ΔLt(La) from log10 La: Table 1 of the paper (Ferwerda et al. 1996), exactly its five
/// branches.
///
/// * below −3.94: −2.86 (rods at absolute threshold);
/// * [−3.94, −1.44): (0.405·x + 1.6)^2.18 − 2.86 (rods);
/// * [−1.44, −0.0184): x − 0.395 (rods, Weber);
/// * [−0.0184, 1.9): (0.249·x + 0.65)^2.7 − 0.72 (cones);
/// * 1.9 and above: x − 1.255 (cones, Weber).
///
/// The branches do not quite meet: the function steps down by 0.0120 at −1.44 and by 0.0031 at
/// 1.9 (and up by 7·10⁻⁶ at −3.94, 4·10⁻⁷ at −0.0184), so it is monotonic only within a branch.
/// NaN and −∞ give the floor, +∞ gives +∞.
#[must_use]
pub fn log10_threshold(log10_la: f64) -> f64 {
    let x = log10_la;
    if x.is_nan() || x < BREAKPOINTS[0] {
        LOG10_SCOTOPIC_FLOOR
    } else {
        log10_threshold_above_floor(x)
    }
}

/// Table 1's four upper branches, for log10 La at or above the rod branch's start.
fn log10_threshold_above_floor(x: f64) -> f64 {
    if x < BREAKPOINTS[1] {
        (0.405 * x + 1.6).powf(2.18) - 2.86
    } else if x < BREAKPOINTS[2] {
        x - 0.395
    } else if x < BREAKPOINTS[3] {
        (0.249 * x + 0.65).powf(2.7) - 0.72
    } else {
        x - 1.255
    }
}

/// ΔLt(La) in cd/m²: the smallest luminance step visible against an adaptation luminance `la`
/// (cd/m²), from Table 1 ([`log10_threshold`]).
///
/// `la` ≤ 0, subnormal or NaN returns the scotopic floor 10^−2.86 ≈ 1.38·10⁻³ cd/m² (darkness is
/// the limit of small La); `+∞` returns `+∞`. The result is always > 0 and never NaN.
///
/// ```
/// use vismatch_tvi::threshold;
///
/// // An office at 100 cd/m²: cones, Weber's law, a 5.6 % step is just visible.
/// assert!((threshold(100.0) / 100.0 - 10f64.powf(-1.255)).abs() < 1e-12);
/// // Moonlight, 0.01 cd/m²: the rods' branch, (0.405 · (−2) + 1.6)^2.18 − 2.86 in log10.
/// assert!((threshold(0.01).log10() - (0.79f64.powf(2.18) - 2.86)).abs() < 1e-12);
/// // Darkness gets the rods' absolute threshold, and nothing gives NaN.
/// assert_eq!(threshold(0.0), 10f64.powf(-2.86));
/// assert_eq!(threshold(f64::NAN), threshold(0.0));
/// ```
#[must_use]
pub fn threshold(la: f64) -> f64 {
    if la.is_nan() || la < f64::MIN_POSITIVE {
        return 10f64.powf(LOG10_SCOTOPIC_FLOOR);
    }
    10f64.powf(log10_threshold(la.log10()))
}

/// How much an observer of `age` years raises the threshold luminance difference above a young
/// one's: Adrian's age factor (Adrian 1989, the basis of CIE 19/2 and of road lighting's
/// visibility level), `AF = (A − 19)²/2160 + 0.99` for 23-64 years and
/// `(A − 56.6)²/116.3 + 1.43` for 64-75. Ages outside 23-75 take the nearer end's value (the
/// data's range). Multiplies [`threshold`] for the observer's visibility; in the JND ceiling it
/// cancels, since the same factor raises ΔLt(Ld) and ΔLt(Lw).
///
/// ```
/// use vismatch_tvi::adrian_age_factor;
/// assert!((adrian_age_factor(25.0) - 1.0067).abs() < 1e-4);
/// assert!((adrian_age_factor(70.0) - 2.974).abs() < 1e-3);
/// ```
#[must_use]
pub fn adrian_age_factor(age: f64) -> f64 {
    let a = if age.is_nan() { 23.0 } else { age.clamp(23.0, 75.0) };
    if a < 64.0 {
        (a - 19.0).powi(2) / 2160.0 + 0.99
    } else {
        (a - 56.6).powi(2) / 116.3 + 1.43
    }
}

/// ΔLt(Ld)/ΔLt(Lw): the JND ceiling's bound on the tone curve's slope dLd/dLw (eq 7 of the
/// paper), so that a world contrast just at threshold is at most just at threshold on the
/// display.
///
/// Both arguments are luminances in cd/m² and are handled as in [`threshold`]. When both are
/// `+∞` the ratio is taken as 1 (the Weber limit); otherwise the result is finite or `+∞`
/// (`ld` = +∞) and never NaN.
#[must_use]
pub fn ceiling_ratio(ld: f64, lw: f64) -> f64 {
    ratio_of(threshold(ld), threshold(lw))
}

/// Division of two positive thresholds with ∞/∞ = 1, so no NaN escapes.
fn ratio_of(num: f64, den: f64) -> f64 {
    if num.is_infinite() && den.is_infinite() {
        1.0
    } else {
        num / den
    }
}

/// A threshold-versus-intensity model, so that other TVI data can replace Table 1.
///
/// Implementations must return a positive, non-NaN threshold in cd/m² for every input, including
/// zero, negative and non-finite adaptation luminances.
pub trait ThresholdModel: Send + Sync {
    /// ΔLt(La) in cd/m² for an adaptation luminance `la` in cd/m².
    fn threshold(&self, la: f64) -> f64;

    /// ΔLt(Ld)/ΔLt(Lw), the JND ceiling's slope bound (eq 7); ∞/∞ is taken as 1.
    fn ceiling_ratio(&self, ld: f64, lw: f64) -> f64 {
        ratio_of(self.threshold(ld), self.threshold(lw))
    }
}

/// Table 1 of the paper, after Ferwerda et al. (SIGGRAPH 96): see [`threshold`].
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Ferwerda1996;

impl ThresholdModel for Ferwerda1996 {
    fn threshold(&self, la: f64) -> f64 {
        threshold(la)
    }
}

/// The floor luminance below which `pcond`'s `htcontrs` (pcond3.c) returns its constant threshold;
/// Table 1 puts the break at 10^−3.94 ≈ 1.14815·10⁻⁴.
pub const PCOND_FLOOR_LUMINANCE: f64 = 1.148e-4;

/// `pcond`'s constant scotopic threshold in cd/m² (`htcontrs`, pcond3.c); Table 1 gives
/// 10^−2.86 ≈ 1.38038·10⁻³.
pub const PCOND_FLOOR_THRESHOLD: f64 = 1.38e-3;

/// Table 1 as RADIANCE's `pcond` evaluates it (`htcontrs` in pcond3.c): the floor is tested on
/// La < 1.148·10⁻⁴ cd/m² rather than log10 La < −3.94 (so the rod branch also covers the sliver
/// [1.148·10⁻⁴, 10^−3.94)), and written as 1.38·10⁻³ cd/m² instead of 10^−2.86, a relative
/// difference of 2.8·10⁻⁴. Use it to reproduce `pcond -s` to the last digit.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct PcondThreshold;

impl ThresholdModel for PcondThreshold {
    fn threshold(&self, la: f64) -> f64 {
        if la.is_nan() || la < PCOND_FLOOR_LUMINANCE {
            return PCOND_FLOOR_THRESHOLD;
        }
        10f64.powf(log10_threshold_above_floor(la.log10()))
    }
}
