//! Histogram adjustment: naive equalisation and the linear and human ceilings (paper eq 2-7,
//! DESIGN §1.8).

use crate::ceiling::checked_ratio;
use crate::curve::{cumulative, Convergence, ToneCurve};
use crate::enforce::{enforce, Geometry};
use crate::{human_ceiling, linear_ceiling, Ceiling, DisplayRange, HistogramError, LogHistogram};

/// The paper's and `pcond`'s convergence tolerance (`CVRATIO`, pcond3.c): trimming stops when a
/// pass trims at most this fraction, and no compression is needed once the histogram has shrunk
/// to it.
pub const DEFAULT_TOLERANCE: f64 = 0.025;

/// Default pass limit; with the default tolerance the loop provably ends in at most 41 passes
/// under [`StopRule::OriginalTotal`] and 148 under [`StopRule::CurrentTotal`] (every pass but the
/// last trims more than 2.5 %, and the loop ends once the total is below 2.5 % of the original).
pub const DEFAULT_MAX_ITERATIONS: usize = 1000;

/// When the trimming loop stops (DESIGN §1.8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StopRule {
    /// The paper: when a pass trims at most `tolerance` of the original total.
    #[default]
    OriginalTotal,
    /// `pcond` since 2021 (`mkbrmap`, pcond3.c): at most `tolerance` of the total at the start of
    /// the pass.
    CurrentTotal,
}

/// Which histogram the final mapping's cumulative distribution comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FinalCumulative {
    /// The histogram after the last pass's trimming: the paper's reading.
    #[default]
    Trimmed,
    /// The histogram before the last pass's trimming: `pcond`'s `mkbrmap` recomputes its
    /// cumulative function only at the top of each pass, so its mapping lags one pass behind.
    BeforeLastPass,
}

/// What follows the trimming loop once its stopping rule holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FinalStep {
    /// The paper's and `pcond`'s: the curve of the last pass. Its ceilings were computed before
    /// that pass trimmed, so the curve can be steeper than its ceiling by about what the pass
    /// trimmed (see [`Convergence`]).
    #[default]
    None,
    /// Rebuild the curve so that its slope is under the ceiling at every world luminance, not
    /// only at the bin centres of the last pass: dLd/dLw ≤ Ld/Lw for the linear ceiling, and
    /// dLd/dLw ≤ ΔLt(Ld)/ΔLt(Lw) for the human one with a threshold model whose Weber fraction
    /// ΔLt(L)/L does not grow with L (Table 1 and `pcond`'s; see [`crate::CEILING_MARGIN`]), up
    /// to float rounding.
    ///
    /// The curve is the fixed point the trimming converges to, built rather than approached: for
    /// a level μ every bin's slope is min(f(b)/μ, its cap), the cap bounding eq 5c or eq 7c over
    /// the whole bin from where the curve enters it, and μ is searched for the curve that just
    /// spans [Ldmin, Ldmax] (at most [`crate::MAX_SWEEPS`] sweeps over the bins; the curve kept
    /// is under the ceiling whenever the search stops). For the linear ceiling that is eq 5c's
    /// exact fixed point. When no curve under the ceiling spans the display the result is
    /// [`Adjustment::NoCompressionNeeded`]. It starts from the histogram the loop's curve would
    /// use ([`FinalCumulative`]); [`Ceiling::None`] ignores it.
    Enforce,
}

/// Options for [`adjust`]. `Default` is the paper with the linear ceiling.
#[derive(Debug, Clone, Copy)]
pub struct AdjustOptions<'a> {
    /// The slope bound.
    pub ceiling: Ceiling<'a>,
    /// Fraction of the total that ends the loop (0.025), in (0, 1).
    pub tolerance: f64,
    /// Which total the tolerance is a fraction of.
    pub stop_rule: StopRule,
    /// Pass limit, ≥ 1; see [`DEFAULT_MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Which histogram the returned curve is built from.
    pub final_cumulative: FinalCumulative,
    /// What follows the loop: nothing for the paper and `pcond`.
    pub final_step: FinalStep,
}

impl Default for AdjustOptions<'_> {
    fn default() -> Self {
        Self::paper(Ceiling::Linear)
    }
}

impl<'a> AdjustOptions<'a> {
    /// The paper's algorithm with `ceiling`.
    #[must_use]
    pub fn paper(ceiling: Ceiling<'a>) -> Self {
        Self {
            ceiling,
            tolerance: DEFAULT_TOLERANCE,
            stop_rule: StopRule::OriginalTotal,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            final_cumulative: FinalCumulative::Trimmed,
            final_step: FinalStep::None,
        }
    }

    /// `pcond`'s `mkbrmap` with `ceiling`: current-total stopping and the lagging cumulative.
    #[must_use]
    pub fn pcond(ceiling: Ceiling<'a>) -> Self {
        Self {
            stop_rule: StopRule::CurrentTotal,
            final_cumulative: FinalCumulative::BeforeLastPass,
            ..Self::paper(ceiling)
        }
    }

    /// Checks the tolerance and the pass limit.
    pub fn validate(&self) -> Result<(), HistogramError> {
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(HistogramError::InvalidTolerance { tolerance: self.tolerance });
        }
        if self.max_iterations == 0 {
            return Err(HistogramError::InvalidIterationLimit { max_iterations: 0 });
        }
        Ok(())
    }
}

/// What [`adjust`] found.
#[derive(Debug, Clone)]
pub enum Adjustment {
    /// The trimmed histogram's mapping.
    Compressed {
        /// The mapping (eq 4 with the trimmed histogram).
        curve: ToneCurve,
        /// Trimming passes made (0 for [`Ceiling::None`]).
        iterations: usize,
        /// Fraction of the original total trimmed away in all passes.
        trimmed_fraction: f64,
    },
    /// The ceiling trimmed the histogram to below `tolerance` of its original total: the scene's
    /// range is small enough that the linear operator should be used (`mkbrmap` returning −1).
    NoCompressionNeeded {
        /// Passes made before the histogram vanished.
        iterations: usize,
    },
}

/// Adjusts `hist` for `display`: naive equalisation ([`Ceiling::None`]), or repeated trimming to
/// the linear ([`linear_ceiling`], eq 5c) or human ([`human_ceiling`], eq 7c) ceiling with Ld
/// from the current P, until the stopping rule holds (DESIGN §1.8, paper §4.4-4.5).
///
/// Each pass computes T and P from the current histogram; if T ≤ `tolerance` × the original total
/// the result is [`Adjustment::NoCompressionNeeded`]; otherwise every bin above its ceiling, taken
/// at the bin centre, is cut to it, and the loop stops when the trimmings are at most `tolerance`
/// of the total chosen by the [`StopRule`].
///
/// ```
/// use vismatch_histogram::{
///     adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, HistogramSpec, LogHistogram,
/// };
///
/// // 300 samples of a room (1 – 10 cd/m²), 60 of the view outside (10 – 10⁴ cd/m²), spread
/// // evenly in log luminance, for a 1 – 100 cd/m² display.
/// let mut samples: Vec<f64> = (0..300).map(|i| 10f64.powf(f64::from(i) / 300.0)).collect();
/// samples.extend((0..60).map(|i| 10f64.powf(1.0 + 3.0 * f64::from(i) / 59.0)));
/// let hist = LogHistogram::from_samples(&samples, &HistogramSpec::paper())?;
/// let display = DisplayRange::new(100.0, 100.0)?;
/// let curve = |ceiling| match adjust(&hist, &display, &AdjustOptions::paper(ceiling)) {
///     Ok(Adjustment::Compressed { curve, .. }) => Ok(curve),
///     Ok(Adjustment::NoCompressionNeeded { .. }) => panic!("four decades into two: compressed"),
///     Err(e) => Err(e),
/// };
/// let (naive, linear) = (curve(Ceiling::None)?, curve(Ceiling::Linear)?);
/// // Naive equalisation (eq 4) stretches the crowded room beyond its real contrast (dLd/dLw >
/// // Ld/Lw); the linear ceiling (eq 5c) stops at it, but for what the last pass trimmed.
/// let lw = 5.0;
/// assert!(naive.slope(lw) > 1.2 * naive.display_luminance(lw) / lw);
/// let c = linear.convergence();
/// let overshoot = c.pass_total / (c.pass_total - c.last_trimmings);
/// assert!(linear.slope(lw) <= overshoot * linear.display_luminance(lw) / lw * (1.0 + 1e-12));
/// # Ok::<(), vismatch_histogram::HistogramError>(())
/// ```
pub fn adjust(
    hist: &LogHistogram,
    display: &DisplayRange,
    opts: &AdjustOptions<'_>,
) -> Result<Adjustment, HistogramError> {
    opts.validate()?;
    let original = hist.total();
    if !(original > 0.0 && original.is_finite()) {
        return Err(HistogramError::EmptyHistogram { total: original });
    }
    let db = hist.bin_width();
    let span = display.log_range();
    let bd_min = display.ld_min().ln();
    let mut counts = hist.counts().to_vec();
    let make_curve = |counts: Vec<f64>, total: f64, convergence: Convergence| {
        let cum = cumulative(&counts, total);
        ToneCurve::new(hist.bw_min(), hist.bw_max(), cum, counts, *display, convergence)
    };
    let ratio = match opts.ceiling {
        Ceiling::None => {
            let convergence = Convergence {
                original_total: original,
                pass_total: original,
                last_trimmings: 0.0,
                final_sweeps: 0,
            };
            let curve = make_curve(counts, original, convergence);
            return Ok(Adjustment::Compressed { curve, iterations: 0, trimmed_fraction: 0.0 });
        }
        Ceiling::Linear => None,
        Ceiling::Human(ratio) => Some(ratio),
    };
    let floor = opts.tolerance * original;
    let mut iterations = 0;
    loop {
        let total: f64 = counts.iter().sum();
        if total <= floor {
            return Ok(Adjustment::NoCompressionNeeded { iterations });
        }
        if iterations == opts.max_iterations {
            let trimmed_fraction = (1.0 - total / original).clamp(0.0, 1.0);
            return Err(HistogramError::NotConverged { iterations, trimmed_fraction });
        }
        iterations += 1;
        let cum = cumulative(&counts, total);
        let before = counts.clone();
        let linear = linear_ceiling(total, db, display);
        let mut trimmings = 0.0;
        for (i, count) in counts.iter_mut().enumerate() {
            let ceiling = match ratio {
                None => linear,
                Some(ratio) => {
                    let bw = hist.bin_center(i);
                    let lw = bw.exp();
                    // Ld at the bin centre from the current P (eq 4), P halfway between edges.
                    // Ld lies within [Ldmin, Ldmax] and Lw is a bin centre, both finite, so the
                    // model's rule for two infinite thresholds (∞/∞) never applies here: the
                    // bound is the plain quotient ΔLt(Ld)/ΔLt(Lw), as in pcond's `mkbrmap`.
                    let ld = (bd_min + 0.5 * (cum[i] + cum[i + 1]) * span).exp();
                    human_ceiling(linear, checked_ratio(ratio, ld, lw)?, lw, ld)
                }
            };
            if *count > ceiling {
                trimmings += *count - ceiling;
                *count = ceiling;
            }
        }
        let limit = match opts.stop_rule {
            StopRule::OriginalTotal => floor,
            StopRule::CurrentTotal => opts.tolerance * total,
        };
        if trimmings <= limit {
            let trimmed: f64 = counts.iter().sum();
            let trimmed_fraction = (1.0 - trimmed / original).clamp(0.0, 1.0);
            let convergence = Convergence {
                original_total: original,
                pass_total: total,
                last_trimmings: trimmings,
                final_sweeps: 0,
            };
            let (counts, counts_total) = match opts.final_cumulative {
                FinalCumulative::BeforeLastPass => (before, total),
                FinalCumulative::Trimmed if trimmed <= floor => {
                    return Ok(Adjustment::NoCompressionNeeded { iterations });
                }
                FinalCumulative::Trimmed => (counts, trimmed),
            };
            if opts.final_step == FinalStep::None {
                let curve = make_curve(counts, counts_total, convergence);
                return Ok(Adjustment::Compressed { curve, iterations, trimmed_fraction });
            }
            let geometry =
                Geometry { bw_min: hist.bw_min(), bin_width: db, display: *display, ratio };
            let Some(enforced) = enforce(&counts, &geometry)? else {
                return Ok(Adjustment::NoCompressionNeeded { iterations });
            };
            let total: f64 = enforced.counts.iter().sum();
            let trimmed_fraction =
                if enforced.level > 0.0 { (1.0 - total / original).clamp(0.0, 1.0) } else { 1.0 };
            let convergence = Convergence {
                pass_total: total,
                last_trimmings: 0.0,
                final_sweeps: enforced.sweeps,
                ..convergence
            };
            let curve = make_curve(enforced.counts, total, convergence);
            return Ok(Adjustment::Compressed { curve, iterations, trimmed_fraction });
        }
    }
}
