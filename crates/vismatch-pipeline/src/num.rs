//! The two narrowing conversions the pipeline makes, named so that each use
//! says what it means (the workspace denies silent truncating casts).

/// f64 → f32 for pixel values: pixels are f32 by design; sums stay f64.
#[inline]
#[allow(clippy::cast_possible_truncation, reason = "pixels are f32 by design")]
pub(crate) fn to_f32(v: f64) -> f32 {
    v as f32
}

/// A non-negative real to an index: floor, saturating (NaN and negatives
/// give 0, values past `usize::MAX` saturate, as `as` does by definition).
#[inline]
#[allow(clippy::cast_possible_truncation, reason = "saturating float-to-index is intended")]
pub(crate) fn floor_index(v: f64) -> usize {
    v.floor() as usize
}
