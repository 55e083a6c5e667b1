//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong computing or applying a veil. Messages are one line and name the
/// offending value and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GlareError {
    /// A fraction of [`crate::VeilParams`] is not a finite number in [0, 1].
    #[error("invalid {what} {value} (expected finite, 0 <= value <= 1)")]
    InvalidFraction {
        /// Which field: `veil_fraction` or `direct_fraction`.
        what: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// Two per-sample slices that must pair up have different lengths.
    #[error("{what}: {left} against {right} samples (expected equal lengths)")]
    LengthMismatch {
        /// Which pair of slices.
        what: &'static str,
        /// Length of the first slice.
        left: usize,
        /// Length of the second slice.
        right: usize,
    },
    /// A view direction that is not finite or has (nearly) zero length, so it names no direction.
    #[error("invalid direction at sample {index}: length {length} (expected finite, > 1e-12)")]
    InvalidDirection {
        /// Zero-based sample index.
        index: usize,
        /// The direction's length (NaN when a component is not finite).
        length: f64,
    },
    /// The opening ratio of [`crate::VeilSum::Tree`] is not in (0, 1).
    #[error("invalid veil tree opening ratio {value} (expected 0 < opening < 1)")]
    InvalidOpening {
        /// The rejected value.
        value: f64,
    },
    /// A sample colour channel that is NaN or infinite.
    #[error("invalid colour at sample {index}, channel {channel}: {value} (expected finite)")]
    InvalidColor {
        /// Zero-based sample index.
        index: usize,
        /// Channel 0, 1 or 2.
        channel: usize,
        /// The rejected value.
        value: f32,
    },
    /// The foveal grid is empty or does not match the number of veil samples.
    #[error(
        "veil grid {fw}x{fh} for {samples} samples (expected fw, fh >= 1 and fw*fh = samples)"
    )]
    GridMismatch {
        /// Grid width.
        fw: usize,
        /// Grid height.
        fh: usize,
        /// Number of veil samples given.
        samples: usize,
    },
    /// The picture is not an array of RGB pixels.
    #[error("picture has {channels} channels (expected 3)")]
    ChannelCount {
        /// Size of the picture's last axis.
        channels: usize,
    },
}
