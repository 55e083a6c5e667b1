//! How the crate reads a pixel for filtering. (Its narrowing conversions are the workspace's
//! own, `vismatch_core::cast`.)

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
