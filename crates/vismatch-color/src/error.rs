//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong building a colour matrix or applying the mesopic ramp. Messages
/// are one line and name the offending value and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ColorError {
    /// A chromaticity coordinate is not finite.
    #[error("invalid {which} chromaticity ({x}, {y}) (expected finite CIE x, y)")]
    InvalidChromaticity {
        /// Which one: "red", "green", "blue" or "white".
        which: &'static str,
        /// CIE x.
        x: f64,
        /// CIE y.
        y: f64,
    },
    /// The primaries are collinear or the white point has y = 0, so no RGB↔XYZ matrix exists.
    #[error("degenerate chromaticities: {reason}")]
    DegenerateChromaticities {
        /// What is wrong with them.
        reason: &'static str,
    },
    /// The mesopic range is not `0 <= bottom < top < inf`.
    #[error("invalid mesopic range [{bottom}, {top}] cd/m² (expected finite, 0 <= bottom < top)")]
    InvalidRamp {
        /// Bottom of the mesopic range (cd/m²).
        bottom: f64,
        /// Top of the mesopic range (cd/m²).
        top: f64,
    },
    /// The luminance coefficients are not finite.
    #[error("invalid luminance coefficients {coef:?} cd/m² per unit (expected finite)")]
    InvalidLuminanceCoefficients {
        /// The rejected coefficients for R, G, B.
        coef: [f64; 3],
    },
    /// The RGB→XYZ matrix has a non-finite entry.
    #[error("invalid RGB to XYZ matrix {matrix:?} (expected finite entries)")]
    InvalidMatrix {
        /// The rejected matrix, row-major.
        matrix: vismatch_core::Mat3,
    },
    /// The picture's white (R = G = B = 1) has no positive scotopic luminance under the chosen
    /// model, so greys cannot be normalised to it.
    #[error("white has scotopic luminance {scotopic} (expected finite > 0)")]
    DegenerateWhite {
        /// Scotopic luminance of RGB (1, 1, 1).
        scotopic: f64,
    },
    /// The pixel array's last axis is not three channels.
    #[error("invalid pixel array with {channels} channels (expected 3: R, G, B)")]
    InvalidChannels {
        /// Length of the last axis.
        channels: usize,
    },
    /// [`crate::RampOn::Adaptation`] was asked for without a foveal adaptation grid.
    #[error("the adaptation ramp needs the foveal adaptation grid (none given)")]
    MissingAdaptation,
    /// The adaptation grid's size does not match its stated dimensions, or is empty.
    #[error(
        "invalid adaptation grid: {len} values for {width}×{height} (expected width·height >= 1)"
    )]
    InvalidAdaptationGrid {
        /// Number of values given.
        len: usize,
        /// Stated width.
        width: usize,
        /// Stated height.
        height: usize,
    },
    /// An adaptation luminance is negative or not finite.
    #[error("invalid adaptation luminance {value} cd/m² at sample {index} (expected finite >= 0)")]
    InvalidAdaptation {
        /// Index into the grid, row-major from the top row.
        index: usize,
        /// The rejected value.
        value: f64,
    },
}
