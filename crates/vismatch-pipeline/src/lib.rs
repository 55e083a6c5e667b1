//! The visibility-matching tone reproduction operator, composed from the
//! stage crates in the order of the paper's §6.
//!
//! # Where do I start
//!
//! [`run`] maps a decoded picture ([`vismatch_io::HdrPicture`]) with a
//! [`Config`] and returns display values plus a [`Report`] of every
//! decision. The stages are also public for reuse: [`view`] (directions of
//! each point of the picture, for every RADIANCE projection and
//! equirectangular panoramas), [`fovea`] (the 1° foveal image of eq 1),
//! [`census`] (bad-pixel repair and luminance statistics) and [`display`]
//! (colour conversion and gamut clipping). [`analysis`] holds the thresholds by
//! which `auto` decides each human-vision effect from the change it would make
//! to the 8-bit output (docs/auto-effects.md); [`decision`] the decisions' shape,
//! and [`pcond_rules`] pcond's own rules.
//!
//! Sequences (docs/sequences.md): [`run_adapted`] maps a frame with its adaptation state from
//! [`temporal`] (the eye's time course, or ran2tiff's moving histogram under pcond's rules);
//! [`measure_levels`] is what a frame contributes to that state.
//!
//! ```
//! use ndarray::Array3;
//! use vismatch_io::{HdrPicture, PictureFormat, PictureInfo};
//! use vismatch_pipeline::{run, Config, OperatorKind, RunOptions, Target};
//!
//! // A log ramp from 1 to 10 000 cd/m² across the picture, in RADIANCE units.
//! let pixels = Array3::<f32>::from_shape_fn((60, 200, 3), |(_, x, _)| {
//!     10f32.powf(4.0 * x as f32 / 199.0) / 179.0
//! });
//! let info = PictureInfo::new(PictureFormat::RadianceRgbe);
//! let out = run(HdrPicture { pixels, info }, &Config::default(), Target::Srgb, RunOptions::default())?;
//! // 10⁴:1 does not fit a 100:1 display: the histogram adjustment compresses it.
//! assert_eq!(out.report.contrast.operator, OperatorKind::Histogram);
//! // Brighter in the world is brighter on the display, and nothing goes black.
//! let (dark, bright) = (out.pixels[[30, 10, 1]], out.pixels[[30, 190, 1]]);
//! assert!(bright > dark && dark > 0.0);
//! # Ok::<(), vismatch_pipeline::PipelineError>(())
//! ```

mod acuity;
pub mod analysis;
pub mod census;
mod colour;
pub mod config;
mod context;
mod counting;
pub mod decision;
pub mod display;
mod error;
pub mod falsecolor;
pub mod insight;
pub mod lut;
pub mod map_pass;
pub mod mapping;
pub mod pcond_rules;
mod picture;
pub mod plan;
pub mod points;
pub mod report;
pub mod rules;
mod run;
pub mod temporal;
mod timing;
mod veil;
pub mod visibility;

pub use config::{
    CeilingRule, Compat, Config, ConfigError, Contrast, Effect, FixationError, Fixations,
    VeilModel, VeilNormRule, CIE_DEFAULT_AGE, DEFAULT_VEIL_OPENING, PCOND_VEIL_OPENING,
};
pub use error::PipelineError;
pub use map_pass::{map_picture, Pending};
pub use mapping::{Mapping, OperatorKind};
pub use plan::{
    luminance_coefficients, output_space, GamutClip, OutputSpace, Plan, Target, WHITE_EFFICACY,
};
pub use report::Report;
pub use rules::Rules;
pub use run::{
    decide_effects, measure_levels, run, run_adapted, AdaptFn, Adaptation, Rendered, RunOptions,
};
pub use vismatch_view::{fovea, view};
pub use vismatch_view::{Projection, View, ViewOptions};
