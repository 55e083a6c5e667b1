//! The display's luminance range and the display-relative encoding (DESIGN §1.8, §1.10).

use crate::HistogramError;

/// Largest display dynamic range accepted: twelve decades keeps Ldmin a normal number for every
/// accepted Ldmax, and no real display comes near it.
pub const MAX_DISPLAY_RANGE: f64 = 1e12;

/// Smallest Ldmax accepted, `pcond`'s `-u` limit (`FTINY`, pcond.c).
pub const MIN_DISPLAY_MAX: f64 = 1e-6;

/// The display's luminance range [Ldmin, Ldmax] in cd/m², Ldmin = Ldmax / range.
///
/// `Default` is `pcond`'s 100 cd/m² white with a 100:1 range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayRange {
    ld_max: f64,
    range: f64,
}

impl Default for DisplayRange {
    fn default() -> Self {
        Self { ld_max: 100.0, range: 100.0 }
    }
}

impl DisplayRange {
    /// A display with white `ld_max` cd/m² (finite, > 10⁻⁶) and dynamic range `range` = Ldmax/Ldmin
    /// (finite, > 1 and ≤ 10¹²).
    pub fn new(ld_max: f64, range: f64) -> Result<Self, HistogramError> {
        if !(ld_max.is_finite() && ld_max > MIN_DISPLAY_MAX) {
            return Err(HistogramError::InvalidDisplayMax { ld_max });
        }
        if !(range > 1.0 && range <= MAX_DISPLAY_RANGE) {
            return Err(HistogramError::InvalidDisplayRange { range });
        }
        Ok(Self { ld_max, range })
    }

    /// Display white Ldmax, cd/m².
    #[must_use]
    pub fn ld_max(&self) -> f64 {
        self.ld_max
    }

    /// Display black Ldmin = Ldmax / range, cd/m².
    #[must_use]
    pub fn ld_min(&self) -> f64 {
        self.ld_max / self.range
    }

    /// Dynamic range Ldmax/Ldmin.
    #[must_use]
    pub fn range(&self) -> f64 {
        self.range
    }

    /// ln Ldmax − ln Ldmin, the display's brightness span in eq 4, 5c and 7c (> 0).
    #[must_use]
    pub fn log_range(&self) -> f64 {
        self.ld_max.ln() - self.ld_min().ln()
    }
}

/// The test DESIGN §1.8 says to make before adjusting: `ln(Lwmax/Lwmin) ≤ ln(Ldmax/Ldmin)`, in
/// which case the linear operator reproduces the scene's contrasts exactly and is used instead.
///
/// Luminances in cd/m². Returns `false` for extrema that are not finite and positive with
/// `lw_min ≤ lw_max`. `pcond` makes the same test on its histogram's bounds, which are wider than
/// the extrema; for that, use [`crate::LogHistogram::fits_display`].
#[must_use]
pub fn fits_display(lw_min: f64, lw_max: f64, display: &DisplayRange) -> bool {
    let valid = lw_min.is_finite() && lw_max.is_finite() && lw_min > 0.0 && lw_min <= lw_max;
    valid && lw_max.ln() - lw_min.ln() <= display.log_range()
}

/// The display-relative value of DESIGN §1.10: (Ld − Ldmin)/(Ldmax − Ldmin), clamped to [0, 1]
/// (NaN gives 0), so display black encodes as 0 and white as 1 — the factor `pcond`'s `mapscan`
/// (pcond3.c) applies to a pixel's colour, divided by its Lw.
#[must_use]
pub fn display_relative(ld: f64, display: &DisplayRange) -> f64 {
    let v = (ld - display.ld_min()) / (display.ld_max - display.ld_min());
    if v.is_nan() {
        0.0
    } else {
        v.clamp(0.0, 1.0)
    }
}
