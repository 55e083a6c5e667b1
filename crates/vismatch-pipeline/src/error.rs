//! Why a run failed: one enum for the pipeline, each stage crate's error kept as the source.

use crate::config::ConfigError;
use crate::display::ColorError;
use crate::view::ViewError;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// A bad setting.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A bad view (header or options).
    #[error("view: {0}")]
    View(#[from] ViewError),
    /// Unusable primaries.
    #[error(transparent)]
    Color(#[from] ColorError),
    /// Strict mode found pixels that are not finite and non-negative.
    #[error("{nonfinite} non-finite and {negative} negative pixels (refused by --strict)")]
    BadPixels {
        /// Count of NaN/infinite pixels.
        nonfinite: u64,
        /// Count of negative pixels.
        negative: u64,
    },
    /// The histogram stage refused its input.
    #[error("histogram: {0}")]
    Histogram(#[from] vismatch_histogram::HistogramError),
    /// The veil stage refused its input.
    #[error("veil: {0}")]
    Glare(#[from] vismatch_glare::GlareError),
    /// The acuity stage refused its input.
    #[error("acuity: {0}")]
    Acuity(#[from] vismatch_acuity::AcuityError),
    /// The colour stage refused its input.
    #[error("colour: {0}")]
    Mesopic(#[from] vismatch_color::ColorError),
    /// A sequence's adaptation state that does not fit the frame, or a sequence with nothing
    /// to adapt to.
    #[error("adaptation: {0}")]
    Sequence(String),
}
