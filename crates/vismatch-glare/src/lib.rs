//! Veiling glare: steps 3 and 4 of the visibility-matching operator (G. Ward Larson,
//! H. Rushmeier, C. Piatko, IEEE TVCG 3(4), 1997, §5.1), the algorithm of RADIANCE's `pcond`.
//!
//! Light scattered in the eye lays a veil over the retinal image that lowers contrast near bright
//! sources. The paper models the veil at each foveal sample as a fixed fraction of the weighted
//! mean of all other samples, weighted by Holladay's glare spread cos θ/θ² (eq 9, or eq 10's
//! approximation), and adds it to the picture and to the adaptation luminance (eq 11, 12).
//!
//! # Where do I start
//!
//! 1. Give each foveal sample (about one per degree) its view direction — `None` where the
//!    projection has no direction — and its colour, then call [`veil`] with
//!    [`VeilParams::PAPER`] (or [`VeilParams::PCOND`] to match `pcond`).
//! 2. [`adapt`] gives the adaptation colours of the foveal samples for the histogram (eq 12).
//! 3. [`apply_to_picture`] adds the veil to the full-resolution picture (eq 11).
//! 4. For large grids (a 180° fisheye has 32 400 samples, a 360° panorama 64 800), [`veil_with`]
//!    and [`VeilSum::Tree`] group distant sources: O(n log n) instead of O(n²), with a stated
//!    error bound; [`veil`] is the direct sum, the reference.
//! 5. [`veil_estimate`] estimates the veil within [`ESTIMATE_ERROR`] at a fraction of the cost of
//!    [`veil`], for deciding whether a scene's veil is visible before paying for it.
//!
//! ```
//! use glam::DVec3;
//! use vismatch_glare::{adapt, apply_to_picture, veil, VeilParams};
//!
//! // A 3x1 strip, 10° apart: a bright lamp on the left of two dark samples.
//! let dirs: Vec<Option<DVec3>> = [-10.0f64, 0.0, 10.0]
//!     .iter()
//!     .map(|a| Some(DVec3::new(a.to_radians().sin(), 0.0, a.to_radians().cos())))
//!     .collect();
//! let colors = [[1000.0f32; 3], [1.0; 3], [1.0; 3]];
//! let params = VeilParams::PAPER;
//! let lv = veil(&dirs, &colors, &params)?;
//! // The centre sample sees the lamp at 10° and the right sample at 10°: equal weights.
//! assert!((lv[1][0] - 0.087 * (1000.0 + 1.0) / 2.0).abs() < 1e-3);
//! let la = adapt(&colors, &lv, &params)?;
//! assert!(la[1][0] > 40.0); // the veil, not the sample, dominates its adaptation
//!
//! let mut picture = ndarray::Array3::<f32>::ones((2, 6, 3));
//! apply_to_picture(&mut picture, &lv, 3, 1, &params)?;
//! // Left end: direct 0.913 plus the veil of the all-dark surround of sample 0.
//! assert!((picture[[0, 0, 0]] - 1.0).abs() < 1e-5);
//! assert!(picture[[0, 5, 0]] > 10.0); // the right end sees the lamp at 20°
//! # Ok::<(), vismatch_glare::GlareError>(())
//! ```
//!
//! # Paper and `pcond`
//!
//! `pcond` (`compveil`, pcond4.c) uses the eq-10 weight, divides by the sum of the weights as
//! eq 9 does, and takes 0.08 / 0.92 for the veil and direct fractions; [`VeilParams::PCOND`]
//! selects all three. It skips sources with cos θ ≤ 10⁻⁶ (here: ≤ 0, a difference of weights
//! below 10⁻⁶) and does not guard coincident directions ([`MIN_SEPARATION`] here). Its
//! `addveil` extrapolates linearly beyond the outermost foveal centres; here the edge values
//! hold, which never makes a veil negative.
//!
//! # Non-finite input
//!
//! Non-finite directions and colours are errors naming the sample; negative colour channels
//! count as 0 in the veil sum; nothing here returns NaN from finite input or panics.

mod apply;
mod error;
mod estimate;
mod norm;
mod params;
mod sum;
mod tree;

pub use apply::{apply_to_picture, apply_to_picture_with, apply_veil_to_picture, VeilEdges};
pub use error::GlareError;
pub use estimate::{veil_estimate, ESTIMATE_ERROR, NEAR_BLOCKS};
pub use norm::{grid_solid_angles, veil_normalised, Veil, VeilNorm};
pub use params::{
    stiles_holladay_age_factor, uniform_field_veil, CieGlare, VeilParams, VeilWeight,
    FOVEA_RADIUS_DEG, MIN_SEPARATION,
};
pub use sum::{adapt, veil};
pub use tree::{error_bound, veil_with, VeilSum};
