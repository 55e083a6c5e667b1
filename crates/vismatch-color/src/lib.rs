//! Mesopic colour loss: step 6 of the visibility-matching operator (G. Ward Larson,
//! H. Rushmeier, C. Piatko, IEEE TVCG 3(4), 1997, §5.2 and eq 13), as RADIANCE's `pcond -c`
//! does it. In dim light the cones give way to the rods, which see no colour: below
//! [`BOTTOM_MESOPIC`] (0.0056 cd/m²) a pixel becomes grey at its scotopic luminance, above
//! [`TOP_MESOPIC`] (5.6 cd/m²) it keeps its colour, and in between the two colours are mixed
//! linearly in luminance.
//!
//! # Where do I start
//!
//! 1. Get the picture's RGB→XYZ matrix with [`rgb_to_xyz`] from its [`Primaries`]
//!    (RADIANCE's by default), and its luminance coefficients in cd/m² per raw unit (the Y row
//!    times 179 / EXPOSURE for a RADIANCE picture).
//! 2. Pick the rule: [`Mesopic::paper`] (the default) or [`Mesopic::pcond`].
//! 3. Call [`apply_mesopic`] on the (height, width, 3) pixels, with the foveal adaptation grid
//!    La (DESIGN §1.4) for the paper's rule.
//!
//! The pieces are usable alone: [`scotopic_from_xyz`] (eq 13), [`scotopic_from_rgb_pcond`]
//! and [`color_fraction`] (the ramp).
//!
//! ```
//! use ndarray::Array3;
//! use vismatch_color::{apply_mesopic, rgb_to_xyz, Mesopic, Primaries};
//!
//! let m = rgb_to_xyz(&Primaries::RADIANCE)?;
//! let lum_coef = m[1].map(|y| 179.0 * y); // cd/m² per unit at EXPOSURE = 1
//! // A saturated red in two places: the left pixel in starlight, the right one in daylight.
//! let mut px = Array3::<f32>::zeros((1, 2, 3));
//! px[[0, 0, 0]] = 1e-5;
//! px[[0, 1, 0]] = 10.0;
//! // The eye is adapted to 1e-3 cd/m² on the left half and 100 cd/m² on the right.
//! let la = [1e-3, 100.0];
//! apply_mesopic(&mut px, lum_coef, &m, Some((&la, 2, 1)), &Mesopic::paper())?;
//! // Scotopic on the left: grey, R = G = B.
//! assert_eq!(px[[0, 0, 0]], px[[0, 0, 1]]);
//! assert_eq!(px[[0, 0, 1]], px[[0, 0, 2]]);
//! // Photopic on the right: untouched.
//! assert_eq!([px[[0, 1, 0]], px[[0, 1, 1]]], [10.0, 0.0]);
//! # Ok::<(), vismatch_color::ColorError>(())
//! ```
//!
//! # Which luminance drives the ramp: the paper or `pcond`
//!
//! The paper says colour sensitivity follows the eye's state, the adaptation luminance La, so
//! it evaluates the ramp at La interpolated from the foveal samples ([`RampOn::Adaptation`]).
//! `pcond`'s `scotscan` evaluates it at the pixel's own luminance ([`RampOn::Pixel`]). The
//! paper's rule is the default here, following DESIGN: it is what the paper describes, and it
//! matches what an adapted observer sees. The two differ where a pixel's luminance is far
//! from its surround's:
//!
//! - a dark object in a bright surround (a navy coat in sunlight, a shadowed flower) keeps its
//!   colour under the paper's rule, since the cones are active, and turns grey under `pcond`'s;
//! - a small bright light in a dark scene (a red tail light at night, smaller than a foveal
//!   sample) keeps its colour under `pcond`'s rule and loses part of it under the paper's,
//!   because the dark surround sets La there. Choose [`RampOn::Pixel`] when coloured lamps in
//!   night scenes matter most.
//!
//! # Grey level and the scotopic models
//!
//! The grey a pixel turns into has its scotopic luminance, normalised so that white
//! (R = G = B = 1) has equal scotopic and photopic values. With eq 13 ([`ScotopicModel::Xyz`])
//! the normaliser is the picture white's own eq 13 value: 2.31 for RADIANCE's equal-energy
//! white. `pcond` divides by [`SCOTOPIC_WHITE_RATIO`] (2.26) instead
//! ([`ScotopicModel::XyzPcond`], [`ScotopicModel::PcondRgb`]). Its RGB weights
//! (0.062, 0.608, 0.330) sum to 1, so white gives exactly 2.26 and keeps its value. Its XYZ
//! greys come out 2.2 % brighter than the paper's.
//!
//! `pcond`'s RGB weights and eq 13 agree on RADIANCE white within 2.2 % (2.26 vs 2.31) but not
//! on saturated colours: on RADIANCE's primaries the weights give 1.33× (red), 0.71× (green)
//! and 1.60× (blue) eq 13's value. Eq 13 depends on chromaticity, not linearly on RGB, so no
//! three weights can match it everywhere.
//!
//! `pcond` also treats t within 10⁻⁶ of 0 or 1 (`FTINY`) as 0 or 1; here only t exactly at 0
//! or 1 is, which changes values by at most that fraction.
//!
//! # Non-finite input
//!
//! Nothing panics and nothing returns NaN. Bad options, a bad matrix or a bad adaptation grid
//! are a [`ColorError`] naming the value. [`scotopic_from_xyz`] gives 0 without light and a
//! neutral value for X ≤ 0. Every pixel [`apply_mesopic`] changes comes out finite.

mod error;
mod matrix;
mod mesopic;
mod scotopic;

pub use error::ColorError;
pub use matrix::{invert, rgb_to_xyz, xyz_to_rgb};
pub use mesopic::{apply_mesopic, color_fraction, Mesopic, MesopicPass, MesopicRow, RampOn};
pub use scotopic::{
    scotopic_from_rgb_pcond, scotopic_from_xyz, ScotopicModel, BOTTOM_MESOPIC,
    EQUAL_ENERGY_SCOTOPIC_RATIO, PCOND_BOTTOM_MESOPIC, PCOND_SCOTOPIC_WEIGHTS, PCOND_TOP_MESOPIC,
    SCOTOPIC_WHITE_RATIO, TOP_MESOPIC,
};

// The workspace's one chromaticity and matrix types (`vismatch-core`), re-exported because this
// crate's functions take and return them.
pub use vismatch_core::{Mat3, Primaries};
