//! The ceilings on a bin's count: linear (paper eq 5c) and human (eq 7c), and the eq 7 slope
//! bound the human one is built on (DESIGN §1.8).

use std::fmt;

use crate::{DisplayRange, HistogramError};

/// The bound on the mapping's slope that the histogram is trimmed to.
#[derive(Clone, Copy, Default)]
pub enum Ceiling<'a> {
    /// Naive histogram equalisation (eq 3-4): no ceiling, no trimming.
    None,
    /// Never exaggerate contrast beyond the linear operator: dLd/dLw ≤ Ld/Lw, i.e. the count
    /// bound of [`linear_ceiling`] (eq 5c); `pcond` without `-s`.
    #[default]
    Linear,
    /// Never make visible what the viewer could not see: dLd/dLw ≤ ΔLt(Ld)/ΔLt(Lw) (eq 7), i.e.
    /// the count bound of [`human_ceiling`] (eq 7c); `pcond -s`.
    ///
    /// Carries the threshold model's slope bound ΔLt(Ld)/ΔLt(Lw) as a function of (Ld, Lw) in
    /// cd/m², so that the ratio, and its rule where both thresholds are infinite, is the model's
    /// own: pass `&vismatch_tvi::ceiling_ratio` for Table 1, or
    /// `&|ld, lw| model.ceiling_ratio(ld, lw)` for any `vismatch_tvi::ThresholdModel` (such as
    /// `PcondThreshold` to reproduce `pcond -s`). A bound that is NaN or not positive is an
    /// error ([`HistogramError::InvalidCeilingRatio`]).
    Human(&'a (dyn Fn(f64, f64) -> f64 + Sync)),
}

impl fmt::Debug for Ceiling<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::None => "None",
            Self::Linear => "Linear",
            Self::Human(_) => "Human(..)",
        })
    }
}

/// The linear ceiling (eq 5c): the largest count bin b may hold, f(b) ≤ T·Δb/(ln Ldmax −
/// ln Ldmin), so that the mapping is nowhere steeper than the linear operator (dLd/dLw ≤ Ld/Lw,
/// eq 5).
///
/// `total` is the histogram's current total T and `bin_width` its Δb in ln cd/m². It is also the
/// factor eq 7c scales ([`human_ceiling`]).
#[must_use]
pub fn linear_ceiling(total: f64, bin_width: f64, display: &DisplayRange) -> f64 {
    total * bin_width / display.log_range()
}

/// The human ceiling (eq 7c): f(b) ≤ ΔLt(Ld)/ΔLt(Lw) · T·Δb·Lw/((ln Ldmax − ln Ldmin)·Ld), so
/// that a contrast at the viewer's threshold in the scene is at most at threshold on the
/// display (dLd/dLw ≤ ΔLt(Ld)/ΔLt(Lw), eq 7).
///
/// Written as the paper derives it, the linear ceiling (eq 5c, [`linear_ceiling`]) times
/// `ratio`·Lw/Ld, where `ratio` is ΔLt(Ld)/ΔLt(Lw) (the [`Ceiling::Human`] bound) at the bin's
/// world luminance `lw` and its display luminance `ld` (cd/m²).
#[must_use]
pub fn human_ceiling(linear_ceiling: f64, ratio: f64, lw: f64, ld: f64) -> f64 {
    linear_ceiling * ratio * lw / ld
}

/// The eq 7 bound `ratio(ld, lw)`, rejected unless it is a positive number (+∞ allowed: no
/// bound at all).
pub(crate) fn checked_ratio(
    ratio: &(dyn Fn(f64, f64) -> f64 + Sync),
    ld: f64,
    lw: f64,
) -> Result<f64, HistogramError> {
    let value = ratio(ld, lw);
    if value > 0.0 {
        Ok(value)
    } else {
        Err(HistogramError::InvalidCeilingRatio { ld, lw, value })
    }
}
