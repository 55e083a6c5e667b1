//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong building a pyramid or filtering a picture. Messages are one line
/// and name the offending value and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AcuityError {
    /// The picture is empty or does not have three channels.
    #[error(
        "invalid picture shape {height}x{width}x{channels} (expected height, width >= 1 and 3 channels)"
    )]
    InvalidShape {
        /// Rows.
        height: usize,
        /// Columns.
        width: usize,
        /// Channels per pixel.
        channels: usize,
    },
    /// The foveal grid has a zero side.
    #[error("invalid foveal grid {fw}x{fh} (expected both >= 1)")]
    InvalidGrid {
        /// Grid columns.
        fw: usize,
        /// Grid rows.
        fh: usize,
    },
    /// A per-sample slice does not hold one value per foveal sample.
    #[error("{what} has {len} values (expected fw*fh = {expected})")]
    GridLength {
        /// Which slice (`"adaptation luminance"` or `"pixels per degree"`).
        what: &'static str,
        /// Its length.
        len: usize,
        /// fw·fh.
        expected: usize,
    },
    /// A pixels-per-degree value is not a positive finite number.
    #[error("invalid pixels per degree {value} at foveal sample {index} (expected finite > 0)")]
    InvalidPixelsPerDegree {
        /// Row-major index in the foveal grid.
        index: usize,
        /// The rejected value.
        value: f64,
    },
}
