//! The linear operator (DESIGN §1.11): used when the scene fits the display, when the histogram
//! needs no compression, or on request.

use crate::ceiling::checked_ratio;
use crate::{Ceiling, DisplayRange, HistogramError, LogHistogram};

/// Ld = scale · Lw, clamped to the display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOperator {
    scale: f64,
    display: DisplayRange,
}

fn positive(what: &'static str, value: f64) -> Result<f64, HistogramError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(HistogramError::InvalidScale { what, value })
    }
}

impl LinearOperator {
    /// The scale that maps the log-average world luminance `log_avg_lw` (cd/m²;
    /// [`LogHistogram::log_average`]) to the display's log-middle √(Ldmin·Ldmax) — or, with
    /// [`Ceiling::Human`], Ward's contrast-based factor ΔLt(√(Ldmin·Ldmax))/ΔLt(Lw,avg), which
    /// maps a threshold step at the world adaptation to a threshold step on the display. That
    /// factor is the eq 7 slope bound at (√(Ldmin·Ldmax), Lw,avg), so it is taken from the
    /// ceiling's own bound; it must be finite and positive.
    ///
    /// This is `pcond`'s automatic `scalef` (`mapimage`, pcond.c): `Lb(½(Bldmax+Bldmin)) /
    /// Lb(bwavg)`, or `htcontrs` of both with `-s`. pcond then folds in 179/(EXPOSURE·Ldmax) to
    /// turn it into a pixel multiplier; here the scale stays in cd/m² per cd/m².
    pub fn from_log_average(
        log_avg_lw: f64,
        display: &DisplayRange,
        ceiling: &Ceiling<'_>,
    ) -> Result<Self, HistogramError> {
        if !(log_avg_lw.is_finite() && log_avg_lw > 0.0) {
            return Err(HistogramError::InvalidLogAverage { value: log_avg_lw });
        }
        let mid = (display.ld_min() * display.ld_max()).sqrt();
        let scale = match ceiling {
            Ceiling::None | Ceiling::Linear => mid / log_avg_lw,
            Ceiling::Human(ratio) => checked_ratio(*ratio, mid, log_avg_lw)?,
        };
        Self::with_scale(scale, display)
    }

    /// A given scale (display cd/m² per world cd/m², finite > 0).
    pub fn with_scale(scale: f64, display: &DisplayRange) -> Result<Self, HistogramError> {
        Ok(Self { scale: positive("linear scale", scale)?, display: *display })
    }

    /// `pcond -e`: the exposure is a multiplier m on pixel values (`-e +N`/`-e -N` mean m = 2^N,
    /// a bare number is m itself), and an output pixel of 1 shows Ldmax. With
    /// `luminance_per_unit` the world cd/m² of an input pixel value of 1 (179/EXPOSURE for
    /// RADIANCE RGB), the scale is m · Ldmax / `luminance_per_unit`.
    pub fn from_pixel_multiplier(
        multiplier: f64,
        luminance_per_unit: f64,
        display: &DisplayRange,
    ) -> Result<Self, HistogramError> {
        let m = positive("exposure multiplier", multiplier)?;
        let k = positive("luminance per unit", luminance_per_unit)?;
        Self::with_scale(m * display.ld_max() / k, display)
    }

    /// Display cd/m² per world cd/m².
    #[must_use]
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The display it maps to.
    #[must_use]
    pub fn display(&self) -> DisplayRange {
        self.display
    }

    /// Ld = scale · Lw clamped to [Ldmin, Ldmax], as `pcond -x` reports the linear mapping
    /// (`putmapping`). Zero, negative and NaN give Ldmin; +∞ gives Ldmax.
    ///
    /// `pcond`'s picture output is not clamped: its pixels are scaled by the multiplier alone, so
    /// a pixel's display-relative value is scale·Lw/Ldmax with no black offset and no upper
    /// limit; see [`LinearOperator::display_luminance_unclamped`].
    #[must_use]
    pub fn display_luminance(&self, lw: f64) -> f64 {
        let (lo, hi) = (self.display.ld_min(), self.display.ld_max());
        if lw.is_nan() {
            return lo;
        }
        (self.scale * lw).clamp(lo, hi)
    }

    /// scale · Lw, unclamped; NaN and negative luminances give 0, +∞ gives +∞.
    #[must_use]
    pub fn display_luminance_unclamped(&self, lw: f64) -> f64 {
        if lw > 0.0 {
            self.scale * lw
        } else {
            0.0
        }
    }

    /// (Lw, Ld) at each of `hist`'s bin centres, clamped: the table `pcond -x` writes for the
    /// linear operator (its values, not its scaling; see the crate docs on `pcond -x`).
    #[must_use]
    pub fn table(&self, hist: &LogHistogram) -> Vec<(f64, f64)> {
        hist.mapping_table(|lw| self.display_luminance(lw))
    }
}
