//! vismatch: the visibility-matching tone reproduction operator of Ward
//! Larson, Rushmeier and Piatko (1997), the operator behind RADIANCE's
//! `pcond`, as a facade over its stage crates.
//!
//! # Where do I start
//!
//! [`pipeline::run`] maps a decoded picture in absolute units to display
//! values with every stage in the paper's order. Each stage is also a crate
//! of its own, usable alone: [`io`] (pictures), [`tvi`] (threshold vs
//! intensity), [`histogram`] (histogram adjustment), [`glare`] (veil),
//! [`acuity`], [`color`] (mesopic colour loss) and [`view`] (view geometry and the foveal
//! image); [`core`] holds the few types they share.
//!
//! ```
//! use vismatch::io::{read_picture, Limits};
//! use vismatch::pipeline::{run, Config, OperatorKind, RunOptions, Target};
//!
//! let pic = read_picture("tests/data/valid/sunny-office.hdr".as_ref(), &Limits::default())?;
//! let out = run(pic, &Config::default(), Target::Srgb, RunOptions::default())?;
//! // The sunny office needs compression, and its 1000:1 range calls for the veil.
//! assert_eq!(out.report.contrast.operator, OperatorKind::Histogram);
//! assert!(out.report.effects.veil.applied);
//! assert!(out.pixels.iter().all(|v| (0.0..=1.0).contains(v)));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use vismatch_acuity as acuity;
pub use vismatch_color as color;
pub use vismatch_core as core;
pub use vismatch_glare as glare;
pub use vismatch_histogram as histogram;
pub use vismatch_io as io;
pub use vismatch_pipeline as pipeline;
pub use vismatch_tvi as tvi;
pub use vismatch_view as view;
