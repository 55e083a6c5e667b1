//! The few things every vismatch stage shares, each defined once: the chromaticities of an
//! RGB space ([`Primaries`]), 3×3 colour matrices ([`Mat3`]), RADIANCE's shared-exponent pixel
//! ([`rgbe`]), the narrowing conversions the workspace makes ([`cast`]) and where a pixel falls
//! on the foveal grid ([`grid`]).
//!
//! # Where do I start
//!
//! This is a leaf crate: it depends on nothing, and the stage crates (`vismatch-io`,
//! `vismatch-color`, `vismatch-view`, …) depend on it instead of on each other, so that a type
//! such as [`Primaries`] means the same thing in the reader that finds it in a header and in
//! the colour stage that turns it into a matrix.
//!
//! ```
//! use vismatch_core::{mat3, rgbe, Primaries};
//!
//! // RGBE keeps 8 bits of mantissa under a shared exponent: what pcond's foveal image,
//! // read back from pfilt, has been through.
//! let q = rgbe::round_trip([1.0, 0.5, 0.001]);
//! assert_eq!(q[0], 1.003_906_3); // (128 + 0.5) / 128
//! // The smaller components share the largest one's exponent and keep fewer bits.
//! assert_eq!(q[1], 0.503_906_25);
//! assert_eq!(q[2], 0.003_906_25); // mantissa 0, decoded at the middle of its step
//! assert_eq!(mat3::mul(&mat3::IDENTITY, &mat3::IDENTITY), mat3::IDENTITY);
//! assert_ne!(Primaries::RADIANCE, Primaries::SRGB);
//! # Ok::<(), std::convert::Infallible>(())
//! ```

pub mod cast;
pub mod grid;
pub mod mat3;
mod primaries;
pub mod rgbe;

pub use mat3::Mat3;
pub use primaries::Primaries;

/// An error and every cause that adds something, on one line: how the command line and the
/// Python package word their errors (`picture.hdr: invalid picture: ...`).
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        src = c.source();
    }
    s.replace('\n', " ")
}
