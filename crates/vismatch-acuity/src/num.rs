//! The narrowing conversions the crate makes, named so each use says what it means (the
//! workspace warns on silent truncating casts).

/// f64 → f32 for pixel values: pixels are f32 by design; sums stay f64.
#[inline]
#[allow(clippy::cast_possible_truncation, reason = "pixels are f32 by design")]
pub(crate) fn to_f32(v: f64) -> f32 {
    v as f32
}

/// A real to an index: floor, saturating (NaN and negatives give 0, as `as` does by definition).
/// `as` truncates toward zero, which is the floor for v ≥ 0, and both give 0 below; skipping
/// `floor()` avoids a libm call per sample on targets without SSE4.1.
#[inline]
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    reason = "saturating float-to-index is intended"
)]
pub(crate) fn floor_index(v: f64) -> usize {
    v as usize
}

/// A pixel value as read for filtering: non-finite values count as 0 so that one bad pixel
/// cannot spread NaN or ∞ through a whole pyramid level.
#[inline]
pub(crate) fn finite_or_zero(v: f32) -> f64 {
    if v.is_finite() {
        f64::from(v)
    } else {
        0.0
    }
}
