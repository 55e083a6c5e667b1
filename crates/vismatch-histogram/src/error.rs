//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong building a histogram or a tone curve. Messages are one line and
/// name the offending value and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum HistogramError {
    /// The number of bins is zero, too large, or too small for the rule.
    #[error("invalid bin count {bins} (expected {min}..={max})")]
    InvalidBins {
        /// The rejected bin count.
        bins: usize,
        /// Smallest count allowed (2 for the pcond rule, which prepends a bin).
        min: usize,
        /// Largest count allowed, [`crate::MAX_BINS`].
        max: usize,
    },
    /// Histogram bounds (in ln cd/m²) that are not finite or not increasing.
    #[error(
        "invalid histogram bounds [{bw_min}, {bw_max}] (expected finite ln luminances, min < max)"
    )]
    InvalidBounds {
        /// Lower bound, ln cd/m².
        bw_min: f64,
        /// Upper bound, ln cd/m².
        bw_max: f64,
    },
    /// The luminance floor Lmin is not a positive finite number.
    #[error("invalid luminance floor {floor} cd/m² (expected finite > 0)")]
    InvalidFloor {
        /// The rejected floor.
        floor: f64,
    },
    /// No sample lies within the luminances the rule keeps.
    #[error("no visible sample: {samples} samples, none within [{floor}, {top}] cd/m²")]
    NoVisibleSamples {
        /// How many samples were offered.
        samples: usize,
        /// Lowest luminance kept (the floor).
        floor: f64,
        /// Highest luminance kept (+inf for the paper's rule).
        top: f64,
    },
    /// A precomputed histogram (pcond `-I`) that cannot be used.
    #[error("invalid precomputed histogram at row {row}: {reason}")]
    InvalidPrecomputed {
        /// Zero-based row index.
        row: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The display's maximum luminance Ldmax is out of range.
    #[error("invalid display maximum {ld_max} cd/m² (expected finite > 1e-6)")]
    InvalidDisplayMax {
        /// The rejected Ldmax.
        ld_max: f64,
    },
    /// The display's dynamic range Ldmax/Ldmin is out of range.
    #[error("invalid display range {range} (expected > 1 and <= 1e12)")]
    InvalidDisplayRange {
        /// The rejected range.
        range: f64,
    },
    /// The histogram to adjust has no weight in it.
    #[error("histogram total {total} (expected > 0)")]
    EmptyHistogram {
        /// The histogram's total.
        total: f64,
    },
    /// The convergence tolerance is out of range.
    #[error("invalid tolerance {tolerance} (expected 0 < tolerance < 1)")]
    InvalidTolerance {
        /// The rejected tolerance.
        tolerance: f64,
    },
    /// The iteration limit is zero.
    #[error("invalid iteration limit {max_iterations} (expected >= 1)")]
    InvalidIterationLimit {
        /// The rejected limit.
        max_iterations: usize,
    },
    /// The trimming loop reached its iteration limit before the stopping rule held.
    #[error("histogram adjustment did not converge in {iterations} iterations (trimmed {trimmed_fraction} of the total)")]
    NotConverged {
        /// Passes made.
        iterations: usize,
        /// Fraction of the original total trimmed so far.
        trimmed_fraction: f64,
    },
    /// The slope bound ΔLt(Ld)/ΔLt(Lw) given to [`crate::Ceiling::Human`] returned a value that
    /// is not a positive number.
    #[error(
        "ceiling ratio ΔLt(Ld)/ΔLt(Lw) is {value} at Ld {ld} cd/m², Lw {lw} cd/m² (expected > 0, not NaN)"
    )]
    InvalidCeilingRatio {
        /// Display luminance it was evaluated at, cd/m².
        ld: f64,
        /// World luminance it was evaluated at, cd/m².
        lw: f64,
        /// What it returned.
        value: f64,
    },
    /// A world luminance used to set the linear operator is not a positive finite number.
    #[error("invalid log-average luminance {value} cd/m² (expected finite > 0)")]
    InvalidLogAverage {
        /// The rejected value.
        value: f64,
    },
    /// The world luminance range given to [`crate::JndPreserving`] is not finite, positive and
    /// increasing.
    #[error("invalid world range [{lw_min}, {lw_max}] cd/m² (expected finite, 0 < min <= max)")]
    InvalidWorldRange {
        /// Lower end, cd/m².
        lw_min: f64,
        /// Upper end, cd/m².
        lw_max: f64,
    },
    /// A linear scale factor or multiplier is not a positive finite number.
    #[error("invalid {what} {value} (expected finite > 0)")]
    InvalidScale {
        /// Which parameter.
        what: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The share of the histogram given to fixation samples is outside (0, 1].
    #[error("invalid fixation share {share} (expected 0 < share < 1, or 1 on an empty histogram)")]
    InvalidFixationShare {
        /// The rejected share.
        share: f64,
    },
}
