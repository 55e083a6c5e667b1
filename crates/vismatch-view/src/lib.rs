//! Where each point of a picture looks, and the picture as the fovea samples it: the geometry
//! the vision models need to work on a real picture rather than on a list of samples.
//!
//! # Where do I start
//!
//! A [`View`] comes from a RADIANCE `VIEW=` line ([`ViewOptions::parse`], then
//! [`View::resolve`]) or from a field of view and a [`Projection`] (every RADIANCE projection
//! and the equirectangular 360°×180° panorama); [`View::direction`] gives the unit direction of
//! any point of the picture. The [`fovea`] module box-filters a picture to about one sample
//! per degree (paper §4.1, eq 1) with each sample's direction and solid angle — the adaptation
//! luminances the histogram counts and the veil's sources (eq 9) — and gives the pixels per
//! degree at each sample, which the acuity filter (eq 15) compares with the eye's resolution.
//!
//! ```
//! use ndarray::Array3;
//! use vismatch_view::fovea::{foveal_size, FoveaRule, FovealImage};
//! use vismatch_view::{Projection, View, ViewOptions};
//!
//! // A 60°×40° perspective view of a 300×200 picture of 100 cd/m² (RADIANCE units: /179).
//! let opts = ViewOptions::parse("-vtv -vh 60 -vv 40")?;
//! let view = View::resolve(&opts, None, None, 300, 200, 1.0)?.expect("a view");
//! assert_eq!(view.projection, Projection::Perspective);
//! let (fw, fh) = foveal_size(&view, 300, 200, FoveaRule::Paper);
//! let pixels = Array3::from_elem((200, 300, 3), 100.0f32 / 179.0);
//! let coef = [0.265 * 179.0, 0.670 * 179.0, 0.065 * 179.0];
//! let fovea = FovealImage::new(pixels.view(), &view, (fw, fh), coef);
//! // About one sample per degree at the centre of a perspective view: 2·tan(30°)/1° ≈ 66.
//! assert_eq!((fovea.width, fovea.height), (fw, fh));
//! assert!((60..=70).contains(&fw));
//! assert!(fovea.luminance.iter().all(|l| (l - 100.0).abs() < 1e-3));
//! # Ok::<(), vismatch_view::ViewError>(())
//! ```
//!
//! # Non-finite input
//!
//! [`View::validate`] refuses views RADIANCE could not render (zero direction, angles out of
//! range); points outside a projection's image (the corners of a fisheye) have no direction
//! (`None`), and the foveal samples there none either. The foveal filter reads pixels as they
//! are: repair non-finite pixels first (the pipeline's census does).

//! # Feature flags
//!
//! - `serde`: `Serialize` for [`Projection`] and [`view::ViewSource`] (off by default).

pub mod fovea;
pub mod view;

pub use fovea::FovealImage;
pub use view::{Projection, View, ViewError, ViewOptions};
