//! Loss of acuity: step 5 of the visibility-matching operator (G. Ward Larson, H. Rushmeier,
//! C. Piatko, IEEE TVCG 3(4), 1997, §5.3), the part of RADIANCE's `pcond -a` that blurs what a
//! dark-adapted eye could not resolve.
//!
//! # Where do I start
//!
//! 1. [`acuity`] gives the finest grating the eye resolves, in [`CyclesPerDegree`], at an
//!    adaptation luminance (eq 15, Shaler's data), floored at [`ACUITY_FLOOR`];
//!    [`acuity_unclamped`] is eq 15 as printed.
//! 2. [`blur_to_acuity`] filters a picture: adaptation luminances and pixels per degree on the
//!    foveal grid in, the blurred picture out. [`blur_to_acuity_with`] takes a [`LevelRule`]
//!    for `pcond`'s sample-size rule.
//! 3. [`Pyramid`] is the mip-map it samples, usable on its own.
//! 4. [`blur_to_acuity_exact`] is the slow, obviously correct reference beside the mip-map: a
//!    spatially varying Gaussian (σ = s/√12 for the rule's box of s pixels) summed directly,
//!    O(N·σ²). [`blur_to_acuity_using`] picks either by an [`AcuityFilter`].
//!
//! ```
//! use ndarray::Array3;
//! use vismatch_acuity::{acuity, blur_to_acuity};
//!
//! // Eq 15: about 46 cycles/degree in an office, about 9 at dusk.
//! assert!((acuity(25.0).get() - 45.76).abs() < 0.01);
//! assert!((acuity(0.05).get() - 8.92).abs() < 0.01);
//!
//! // A one-pixel checkerboard seen at 60 pixels/degree on a 2×2 foveal grid.
//! let board = Array3::from_shape_fn((8, 8, 3), |(y, x, _)| if (x + y) % 2 == 0 { 2.0 } else { 0.0 });
//! let ppd = [60.0; 4];
//! // Bright (1000 cd/m²): 2R ≈ 99 cycles/degree ≥ 60, nothing changes.
//! let bright = blur_to_acuity(board.view(), &[1000.0; 4], &ppd, 2, 2)?;
//! assert_eq!(bright, board);
//! // Dim (0.05 cd/m²): R ≈ 8.9, the blur spans 60/(2R) ≈ 3.4 pixels; the checks merge.
//! let dim = blur_to_acuity(board.view(), &[0.05; 4], &ppd, 2, 2)?;
//! assert!(dim.iter().all(|&v| (v - 1.0).abs() < 1e-6));
//! # Ok::<(), vismatch_acuity::AcuityError>(())
//! ```
//!
//! # Paper and `pcond`
//!
//! The paper's rule ([`LevelRule::Paper`], the default) blurs to a box of ppd/(2R) pixels, the
//! Nyquist limit of the eye's resolution, and interpolates La from the foveal grid. `pcond`
//! ([`LevelRule::Pcond`]) uses a sample size of √2·ppd/R, interpolates that size instead of La,
//! blends levels linearly in size rather than in level, and lets a negative acuity through.
//! Its pyramid drops an odd last row or column at every level and extrapolates near the
//! borders; the default pyramid here keeps every pixel at equal weight and clamps
//! ([`PyramidEdges::Clamp`]), and [`PyramidEdges::Pcond`] (through [`AcuityBlur::with_edges`]
//! or [`Pyramid::with_edges`]) does as `pcond` does.
//!
//! # Non-finite input
//!
//! Nothing panics on bad numbers: bad shapes and grids are errors naming the value; NaN or
//! negative luminances give the acuity floor (the most blur); non-finite pixels count as 0 in
//! the coarser pyramid levels, so they never spread, and pass through where no blur is needed.

mod acuity;
mod error;
mod exact;
mod filter;
mod num;
mod pyramid;

pub use acuity::{acuity, acuity_unclamped, CyclesPerDegree, ACUITY_FLOOR, ACUITY_FLOOR_LUMINANCE};
pub use error::AcuityError;
pub use exact::{
    blur_to_acuity_exact, blur_to_acuity_using, gaussian_sigma, AcuityFilter,
    EXACT_TRUNCATION_SIGMAS,
};
pub use filter::{
    blur_sizes, blur_to_acuity, blur_to_acuity_in_place, blur_to_acuity_with, AcuityBlur, BlurRow,
    LevelRule,
};
pub use pyramid::{Pyramid, PyramidEdges};
