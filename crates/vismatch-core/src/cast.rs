//! The narrowing conversions the workspace makes, named so that each use says what it means
//! (the workspace warns on silent truncating casts).

/// f64 → f32 for pixel values: pixels are f32 by design, sums stay f64. Values beyond the f32
/// range become ±∞, as `as` defines; use [`to_f32_saturating`] where a finite value must stay
/// finite.
#[inline]
#[must_use]
#[allow(clippy::cast_possible_truncation, reason = "pixels are f32 by design")]
pub fn to_f32(v: f64) -> f32 {
    v as f32
}

/// f64 → f32, saturating at ±`f32::MAX` so a finite value stays finite (NaN stays NaN).
#[inline]
#[must_use]
#[allow(clippy::cast_possible_truncation, reason = "intended narrowing of a clamped value")]
pub fn to_f32_saturating(v: f64) -> f32 {
    v.clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32
}

/// A non-negative real to an index: the floor, saturating (NaN and negatives give 0, values
/// past `usize::MAX` give `usize::MAX`, as `as` defines). `as` truncates toward zero, which is
/// the floor for v ≥ 0 and gives 0 below, so no `floor()` call is needed.
#[inline]
#[must_use]
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    reason = "saturating float-to-index is intended"
)]
pub fn floor_index(v: f64) -> usize {
    v as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_saturate_as_documented() {
        assert_eq!(floor_index(2.9), 2, "floor");
        assert_eq!(floor_index(-0.5), 0, "negatives give 0");
        assert_eq!(floor_index(f64::NAN), 0, "NaN gives 0");
        assert_eq!(floor_index(1e300), usize::MAX, "saturates");
        assert_eq!(to_f32(1e300), f32::INFINITY, "plain narrowing overflows to infinity");
        assert_eq!(to_f32_saturating(1e300), f32::MAX, "saturating narrowing stays finite");
        assert_eq!(to_f32_saturating(-1e300), -f32::MAX, "both signs");
        assert!(to_f32_saturating(f64::NAN).is_nan(), "NaN is not a number to clamp");
    }

    /// The copies this replaced computed `v.floor() as usize`; truncation gives the same index
    /// for every f64 (NaN, ±∞, ±0, (−1, 0), values past `usize::MAX`), so no index changed.
    #[test]
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "the saturating cast is what is compared"
    )]
    fn truncation_is_the_floor_for_every_index() {
        let edges = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            -f64::MIN_POSITIVE,
            -0.5,
            -1.0,
            -1.5,
            1.0 - f64::EPSILON / 2.0,
            2f64.powi(52) + 0.5,
            2f64.powi(64),
            1e300,
        ];
        let mut v = f64::MIN_POSITIVE;
        let steps = std::iter::from_fn(|| {
            v *= -1.37;
            (v.abs() < 1e25).then_some(v)
        });
        for v in edges.into_iter().chain(steps) {
            assert_eq!(floor_index(v), v.floor() as usize, "{v}");
        }
    }
}
