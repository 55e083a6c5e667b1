//! The log-luminance histogram, its adjustment and the resulting tone curve: steps 7, 8, 10 and
//! 11 of the visibility-matching operator (G. Ward Larson, H. Rushmeier, C. Piatko, IEEE TVCG
//! 3(4), 1997), the algorithm of RADIANCE's `pcond`.
//!
//! # Where do I start
//!
//! 1. Bin the adaptation luminances (cd/m²) of the foveal samples with
//!    [`LogHistogram::from_samples`] (or a [`HistogramBuilder`] for weighted samples).
//! 2. Describe the display with [`DisplayRange`]. If [`fits_display`] holds, the scene's range
//!    fits and the [`LinearOperator`] is the answer.
//! 3. Otherwise [`adjust`] the histogram with a [`Ceiling`]: none (naive equalisation, eq 3-4),
//!    linear or human. Each pass cuts every bin to [`linear_ceiling`] (eq 5c) or to
//!    [`human_ceiling`] (eq 7c), whose eq 7 bound ΔLt(Ld)/ΔLt(Lw) comes from the threshold
//!    model: give [`Ceiling::Human`] a function of (Ld, Lw) such as
//!    `vismatch_tvi::ceiling_ratio`. It returns a [`ToneCurve`], or says no compression is
//!    needed — use the linear operator then too.
//! 4. Map each pixel with [`ToneCurve::display_luminance`] and encode with [`display_relative`].
//!
//! The paper's loop stops at a tolerance, so its curve can run a few per cent above its ceiling.
//! For a curve that never does, set [`AdjustOptions::final_step`] to [`FinalStep::Enforce`];
//! and where the human ceiling falls back to a linear operator, [`JndPreserving`] is the mapping
//! that keeps the JND count at every level instead of only at the log-average (Ward's factor).
//!
//! ```
//! use vismatch_histogram::{
//!     adjust, display_relative, AdjustOptions, Adjustment, Ceiling, DisplayRange, HistogramSpec,
//!     LinearOperator, LogHistogram,
//! };
//!
//! // A dim interior (0.5-50 cd/m²) with a window view (2000-20000 cd/m²).
//! let mut samples: Vec<f64> = (0..200).map(|i| 0.5 * 1.023f64.powi(i)).collect();
//! samples.extend((0..40).map(|i| 2000.0 * 1.06f64.powi(i)));
//! let hist = LogHistogram::from_samples(&samples, &HistogramSpec::default())?;
//! let display = DisplayRange::new(100.0, 100.0)?;
//! let opts = AdjustOptions::paper(Ceiling::Linear);
//! match adjust(&hist, &display, &opts)? {
//!     Adjustment::Compressed { curve, .. } => {
//!         let ld = curve.display_luminance(5.0);
//!         assert!(ld > display.ld_min() && ld < display.ld_max());
//!         // Never steeper than the linear operator (eq 5), within the stopping tolerance.
//!         assert!(curve.slope(5.0) <= 1.03 * ld / 5.0);
//!         assert!(display_relative(ld, &display) < 1.0);
//!     }
//!     Adjustment::NoCompressionNeeded { .. } => {
//!         let avg = hist.log_average().unwrap_or(1.0);
//!         let _linear = LinearOperator::from_log_average(avg, &display, &Ceiling::Linear)?;
//!     }
//! }
//! # Ok::<(), vismatch_histogram::HistogramError>(())
//! ```
//!
//! # Paper and `pcond`
//!
//! Every place `pcond` departs from the paper is a choice here, documented where it is coded:
//! [`BinRule::Pcond`] (floor 10⁻⁷, top widened 1 % and capped at 10⁷, a bin prepended below the
//! minimum and half the lowest bin moved into it), [`StopRule::CurrentTotal`] (the 2021
//! stopping rule), [`FinalCumulative::BeforeLastPass`] (pcond's mapping lags the last trimming
//! pass), [`HistogramBuilder::add_point_samples`] (its random point samples), and
//! [`LogHistogram::fits_display`] (its linear test on the histogram bounds).
//! [`AdjustOptions::pcond`] and [`HistogramSpec::pcond`] select them together. Neither the paper
//! nor `pcond` has [`FinalStep::Enforce`] or [`JndPreserving`]: both are off unless asked for.
//!
//! `pcond -x` with the linear operator writes `scalef·EXPOSURE·Lw` (`putmapping`, pcond3.c),
//! where `scalef` is a pixel multiplier that already contains 179/(EXPOSURE·Ldmax); its values are
//! therefore the display luminance times 179/Ldmax (1.79 at the default Ldmax). The linear
//! tables here are in cd/m².
//!
//! # Non-finite input
//!
//! Nothing here panics on bad numbers or returns NaN: bad configuration is an error naming the
//! value, bad samples are skipped and tallied ([`Rejected`]), and the mappings ([`ToneCurve`],
//! [`LinearOperator`], [`JndPreserving`]) map NaN, zero and negative luminances to Ldmin.

mod adjust;
mod ceiling;
mod curve;
mod display;
mod enforce;
mod error;
mod histogram;
mod jnd;
mod linear;
mod spec;

pub use adjust::{
    adjust, AdjustOptions, Adjustment, FinalCumulative, FinalStep, StopRule,
    DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE,
};
pub use ceiling::{human_ceiling, linear_ceiling, Ceiling};
pub use curve::{Convergence, ToneCurve};
pub use display::{
    display_relative, fits_display, DisplayRange, MAX_DISPLAY_RANGE, MIN_DISPLAY_MAX,
};
pub use enforce::{CEILING_MARGIN, MAX_SWEEPS, PIECE_DEPTH};
pub use error::HistogramError;
pub use histogram::{HistogramBuilder, LogHistogram, Rejected};
pub use jnd::{JndPreserving, JND_TOLERANCE};
pub use linear::LinearOperator;
pub use spec::{
    BinRule, HistogramSpec, MAX_BINS, PAPER_FLOOR, PCOND_FLOOR, PCOND_TOP, PCOND_TOP_WIDENING,
};
