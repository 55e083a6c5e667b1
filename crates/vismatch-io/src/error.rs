//! The crate's error type.

use std::fmt;

/// Everything that can go wrong reading or writing a picture.
///
/// Variants are split by what a caller can do about them: fix or replace the file
/// ([`IoError::Invalid`]), convert it to a supported layout ([`IoError::Unsupported`]), raise
/// the [`Limits`](crate::Limits) ([`IoError::Limits`]), fix the environment ([`IoError::Io`]),
/// or fix the call ([`IoError::InvalidArgument`]). Messages are one line and never contain the
/// file name: the caller knows it and prefixes it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// Corrupt, truncated or garbage data, or a file that is not a picture at all.
    #[error("invalid picture: {0}")]
    Invalid(String),
    /// A well-formed file whose layout this crate does not handle (an unknown RADIANCE
    /// `FORMAT=`, an EXR without RGB or Y channels, an LDR input, ...).
    #[error("unsupported picture: {0}")]
    Unsupported(String),
    /// The declared size is larger than the configured [`Limits`](crate::Limits); nothing was
    /// allocated for it.
    #[error("{width}x{height} picture needs {requested} {kind}, over the limit of {limit}")]
    Limits {
        /// Declared width in pixels.
        width: u64,
        /// Declared height in pixels.
        height: u64,
        /// Which limit was exceeded.
        kind: LimitKind,
        /// What the picture would need.
        requested: u64,
        /// The configured limit.
        limit: u64,
    },
    /// A stream (standard input) holds more bytes than
    /// [`Limits::max_alloc_bytes`](crate::Limits::max_alloc_bytes) allow; reading stopped there.
    #[error("input larger than the limit of {limit} bytes")]
    InputTooLarge {
        /// The configured limit.
        limit: u64,
    },
    /// The operating system refused a read or write.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The caller passed something a writer cannot honour (a bit depth, a JPEG quality, a
    /// header line, an array that is not `(height, width, 3)`).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}

/// Which of the [`Limits`](crate::Limits) a picture exceeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LimitKind {
    /// [`Limits::max_pixels`](crate::Limits::max_pixels).
    Pixels,
    /// [`Limits::max_alloc_bytes`](crate::Limits::max_alloc_bytes).
    AllocBytes,
}

impl fmt::Display for LimitKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Pixels => "pixels",
            Self::AllocBytes => "bytes",
        })
    }
}

/// Shorthand for building an [`IoError::Invalid`].
pub(crate) fn invalid(detail: impl Into<String>) -> IoError {
    IoError::Invalid(detail.into())
}

/// Shorthand for building an [`IoError::Unsupported`].
pub(crate) fn unsupported(detail: impl Into<String>) -> IoError {
    IoError::Unsupported(detail.into())
}

/// Shorthand for building an [`IoError::InvalidArgument`].
pub(crate) fn invalid_argument(detail: impl Into<String>) -> IoError {
    IoError::InvalidArgument(detail.into())
}

/// Converts a reader's I/O error, turning a premature end of file into
/// [`IoError::Invalid`] with `what` saying where the data stopped.
pub(crate) fn read_error(err: std::io::Error, what: impl FnOnce() -> String) -> IoError {
    if err.kind() == std::io::ErrorKind::UnexpectedEof {
        IoError::Invalid(format!("truncated {}", what()))
    } else {
        IoError::Io(err)
    }
}
