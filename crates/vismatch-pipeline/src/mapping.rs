//! The world-to-display luminance mapping (paper §4, DESIGN §1.8-1.11): the histogram
//! adjustment under the run's ceiling, or the linear operator where it is asked for or the
//! scene needs no compression, chosen by [`choose`], which returns the mapping with its facts
//! and the decision in words.

use crate::config::{Config, Contrast};
use crate::counting::{build_histogram, Counted};
use crate::error::PipelineError;
use crate::plan::Plan;
use crate::rules::Fallback;
use crate::rules::Rules;
use crate::timing::ms_since;
use serde::Serialize;
use std::time::Instant;
use vismatch_histogram::{
    self as hist, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalStep, JndPreserving,
    LinearOperator, LogHistogram, ToneCurve,
};

/// The world-to-display luminance mapping that was chosen.
#[derive(Clone, Debug)]
pub enum Mapping {
    /// The histogram-adjusted curve (eq 4 under a ceiling).
    Histogram(ToneCurve),
    /// The linear operator (DESIGN §1.11).
    Linear(LinearOperator),
    /// The curve that keeps every level's JND count, for a scene that needs no compression
    /// under the human ceiling ([`crate::rules::Fallback::JndPreserving`]).
    Jnd(Box<JndPreserving>),
    /// Nothing in the picture is above the visibility floor.
    Black,
}

impl Mapping {
    /// Display luminance for the mapping table: clamped to the display.
    pub fn display_luminance(&self, lw: f64) -> f64 {
        match self {
            Mapping::Histogram(c) => c.display_luminance(lw),
            Mapping::Linear(l) => l.display_luminance(lw),
            Mapping::Jnd(c) => c.display_luminance(lw),
            Mapping::Black => 0.0,
        }
    }

    /// Display-relative value of a pixel of world luminance `lw` (DESIGN §1.10).
    #[inline]
    pub fn display_value(&self, lw: f64, ld_min: f64, ld_max: f64) -> f64 {
        match self {
            // pcond's display model: the black level Ldmin adds to every value.
            Mapping::Histogram(c) => (c.display_luminance(lw) - ld_min) / (ld_max - ld_min),
            // The same display model: the curve's Ld is what the display shows, black level
            // included, so the ceiling it keeps is the one the viewer sees.
            Mapping::Jnd(c) => (c.display_luminance(lw) - ld_min) / (ld_max - ld_min),
            // pcond's linear operator scales without offset or clamp; the
            // display encoding clips what does not fit.
            Mapping::Linear(l) => l.display_luminance_unclamped(lw) / ld_max,
            Mapping::Black => 0.0,
        }
    }

    /// dLd/dLw at `lw` cd/m² of [`Mapping::display_luminance`] (0 where it is clamped, outside
    /// its range, and for non-finite or non-positive `lw`): what the ceilings bound.
    pub fn slope(&self, lw: f64) -> f64 {
        if !(lw > 0.0 && lw.is_finite()) {
            return 0.0;
        }
        match self {
            Mapping::Histogram(c) => c.slope(lw),
            Mapping::Jnd(c) => c.slope(lw),
            Mapping::Linear(l) => {
                let (d, ld) = (l.display(), l.scale() * lw);
                if ld > d.ld_min() && ld < d.ld_max() {
                    l.scale()
                } else {
                    0.0
                }
            }
            Mapping::Black => 0.0,
        }
    }

    /// Which operator this is.
    pub fn kind(&self) -> OperatorKind {
        match self {
            Mapping::Histogram(_) => OperatorKind::Histogram,
            Mapping::Linear(_) => OperatorKind::Linear,
            Mapping::Jnd(_) => OperatorKind::Jnd,
            Mapping::Black => OperatorKind::Black,
        }
    }

    /// `[world cd/m², display cd/m²]` at each bin centre of `histogram` (pcond `-x`).
    pub fn table(&self, histogram: &LogHistogram) -> Vec<[f64; 2]> {
        let table = histogram.mapping_table(|lw| self.display_luminance(lw));
        table.into_iter().map(|(lw, ld)| [lw, ld]).collect()
    }
}

/// Which operator mapped the picture (the report's `contrast.operator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OperatorKind {
    /// The histogram adjustment.
    #[default]
    Histogram,
    /// The linear operator.
    Linear,
    /// The JND-preserving curve ([`Mapping::Jnd`]).
    Jnd,
    /// Nothing visible: an all-black picture (under pcond's rules also one entirely above its
    /// 10⁷ cd/m² top).
    Black,
}

impl OperatorKind {
    /// The name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Histogram => "histogram",
            Self::Linear => "linear",
            Self::Jnd => "jnd",
            Self::Black => "black",
        }
    }
}

/// The world luminances the JND-preserving fallback is built over, cd/m² (widened to hold the
/// histogram's): from far below the eye's absolute threshold (where ΔLt is constant, so the
/// curve is flat to f32 precision) to far above any display white it could reach. Pixels
/// outside it keep the curve's end values.
pub const JND_WORLD_RANGE: [f64; 2] = [1e-9, 1e10];

/// How far beyond the luminances of the histogram and of the pixels (either way, a factor) the
/// JND-preserving fallback is built: room for what the effects do to a pixel's luminance (the
/// veil adds to it, the blur and the colour loss mix it with its neighbours' and its scotopic
/// grey). Beyond it the curve is flat, as beyond [`JND_WORLD_RANGE`]; within it, it is the
/// curve over the whole [`JND_WORLD_RANGE`] ([`JndPreserving::within`]).
pub const JND_MARGIN: f64 = 1e4;

/// The smallest positive and the largest luminance of `lum` (cd/m²), `stats_min` its smallest
/// when known (a pass over `lum` only finds the smallest positive when that is 0); `None` when
/// no luminance is positive.
pub(crate) fn luminance_span(lum: &[f32], stats_min: f64, stats_max: f64) -> Option<[f64; 2]> {
    use rayon::prelude::*;
    if stats_max.is_nan() || stats_max <= 0.0 {
        return None;
    }
    let lo = if stats_min > 0.0 {
        stats_min
    } else {
        let m = lum.par_iter().copied().filter(|&l| l > 0.0).reduce(|| f32::INFINITY, f32::min);
        f64::from(m)
    };
    (lo.is_finite() && lo > 0.0 && stats_max.is_finite()).then_some([lo, stats_max])
}

/// What [`choose`] chose, with its facts and its reason.
#[derive(Clone, Debug)]
pub struct MappingChoice {
    /// The mapping.
    pub mapping: Mapping,
    /// True when a fallback (the linear operator, or under the human ceiling the JND-preserving
    /// curve) replaced the histogram adjustment because the scene fits the display or needed no
    /// compression.
    pub linear_fallback: bool,
    /// Trimming passes of the histogram adjustment (0 if none ran).
    pub iterations: usize,
    /// The decision in plain words.
    pub decision: String,
}

/// The histogram adjustment, or the linear operator where it is asked for or the scene needs
/// no compression (DESIGN §1.8, §1.11). `white` is the luminance of raw white, cd/m² (for
/// `--exposure`); `pixels` the smallest positive and the largest luminance of the pixels to be
/// mapped, cd/m², when known: the JND-preserving fallback is built over them and the
/// histogram's, [`JND_MARGIN`] wider, rather than over all of [`JND_WORLD_RANGE`].
pub fn choose(
    histogram: &LogHistogram,
    config: &Config,
    rules: &Rules,
    display: &DisplayRange,
    white: f64,
    pixels: Option<[f64; 2]>,
) -> Result<MappingChoice, PipelineError> {
    let display = *display;
    let log_average = histogram.log_average().unwrap_or(1.0);
    let ratio = |ld: f64, lw: f64| rules.threshold.ceiling_ratio(ld, lw);
    let ceiling = match config.contrast {
        Contrast::Human => Ceiling::Human(&ratio),
        Contrast::Linear => Ceiling::Linear,
        Contrast::None => Ceiling::None,
    };
    let (lw_lo, lw_hi) = (histogram.bw_min().exp(), histogram.bw_max().exp());
    let linear = |decision: String,
                  linear_fallback: bool,
                  iterations: usize|
     -> Result<MappingChoice, PipelineError> {
        let op = match config.exposure_ev {
            // display value = raw × 2^EV, Ld = value × Ldmax, Lw = raw × k.
            Some(ev) => {
                LinearOperator::with_scale(2f64.powf(ev) * display.ld_max() / white, &display)?
            }
            None => {
                let op = LinearOperator::from_log_average(log_average, &display, &ceiling)?;
                let top = display.ld_max() / log_average;
                if rules.cap_ward_factor && op.scale() > top {
                    let decision = format!(
                        "{decision} (Ward's factor would show the log-average {log_average:.3e} \
                         cd/m² at {:.3e} times display white: capped to show it at white; \
                         docs/robustness.md)",
                        op.scale() / top
                    );
                    let op = LinearOperator::with_scale(top, &display)?;
                    return Ok(MappingChoice {
                        mapping: Mapping::Linear(op),
                        linear_fallback,
                        iterations,
                        decision,
                    });
                }
                op
            }
        };
        Ok(MappingChoice { mapping: Mapping::Linear(op), linear_fallback, iterations, decision })
    };
    // The fallback of a scene that needs no compression: under the human ceiling and the strict
    // rule, the curve that keeps every level's JND count instead of Ward's factor.
    let fallback = |decision: String, iterations: usize| -> Result<MappingChoice, PipelineError> {
        if !(config.contrast == Contrast::Human && rules.fallback == Fallback::JndPreserving) {
            return linear(decision + ": linear operator", true, iterations);
        }
        let range = [JND_WORLD_RANGE[0].min(lw_lo), JND_WORLD_RANGE[1].max(lw_hi)];
        let needed = match pixels {
            Some([lo, hi]) => [lo.min(lw_lo) / JND_MARGIN, hi.max(lw_hi) * JND_MARGIN],
            None => range,
        };
        let curve = JndPreserving::within(log_average, range, needed, &display, &ratio)?;
        let decision = decision
            + ": the curve that keeps every level's JND count (dLd/ΔLt(Ld) = dLw/ΔLt(Lw)), \
               anchored where Ward's factor maps the log-average";
        Ok(MappingChoice {
            mapping: Mapping::Jnd(Box::new(curve)),
            linear_fallback: true,
            iterations,
            decision,
        })
    };
    if config.linear || config.exposure_ev.is_some() {
        return linear("linear operator requested".to_string(), false, 0);
    }
    if histogram.fits_display(&display) {
        let why = format!(
            "scene range {lw_lo:.3e}..{lw_hi:.3e} cd/m² ({:.1}:1) fits the display's {:.0}:1",
            lw_hi / lw_lo,
            config.display_range
        );
        return fallback(why, 0);
    }
    let aopts = AdjustOptions {
        ceiling,
        tolerance: config.tolerance,
        stop_rule: rules.stop_rule,
        final_cumulative: rules.final_cumulative,
        final_step: rules.final_step,
        ..AdjustOptions::paper(ceiling)
    };
    match hist::adjust(histogram, &display, &aopts)? {
        Adjustment::Compressed { curve, iterations, trimmed_fraction } => Ok(MappingChoice {
            mapping: Mapping::Histogram(curve),
            linear_fallback: false,
            iterations,
            decision: format!(
                "histogram adjustment under the {} ceiling: {iterations} iterations, {:.1}% of \
                 the samples trimmed",
                config.contrast.name(),
                100.0 * trimmed_fraction
            ),
        }),
        Adjustment::NoCompressionNeeded { iterations } => fallback(
            match rules.final_step {
                FinalStep::None => format!(
                    "the {} ceiling trimmed the histogram below {:.1}% of its total after \
                     {iterations} iterations: no compression needed",
                    config.contrast.name(),
                    100.0 * config.tolerance
                ),
                // Enforce also ends here when no curve under the ceiling at every level spans
                // the display (a scene of a few isolated levels).
                FinalStep::Enforce => format!(
                    "after {iterations} trimming passes no curve under the {} ceiling at every \
                     level spans the display: no compression needed",
                    config.contrast.name()
                ),
            },
            iterations,
        ),
    }
}

/// What the histogram stage gives the map pass and the report.
pub(crate) struct MappingStage {
    /// The adaptation histogram (`None`: nothing inside its range).
    pub(crate) histogram: Option<LogHistogram>,
    /// The mapping chosen.
    pub(crate) choice: MappingChoice,
    /// The decisions in words, in order.
    pub(crate) decisions: Vec<String>,
    /// Milliseconds.
    pub(crate) ms: f64,
}

/// The histogram stage (§4): the histogram of the adaptation luminances `la` (veil included)
/// — precomputed when given, the counting stage's when no veil changed them — and the mapping
/// [`choose`] makes of it; or `known`, what the `auto` analysis already made of the same
/// luminances and inputs ([`crate::context::EffectContext::known_curve`]): never built twice.
/// `pixels` as [`choose`] takes it.
#[allow(clippy::too_many_arguments, reason = "the stage's inputs, each a different kind")]
pub(crate) fn stage(
    config: &Config,
    rules: &Rules,
    plan: &Plan,
    la: &[f64],
    counted: &Counted,
    veiled: bool,
    pixels: Option<[f64; 2]>,
    known: Option<&Curve>,
) -> Result<MappingStage, PipelineError> {
    let t = Instant::now();
    let mut decisions = Vec::new();
    if config.precomputed_histogram.as_ref().is_some() {
        let n = config.precomputed_histogram.as_ref().map_or(0, Vec::len);
        decisions.push(format!("histogram: {n} precomputed bins given"));
    }
    let curve = match known {
        Some(c) => c.clone(),
        None => {
            // pcond counts fresh point samples after the veil.
            let inputs = counted.after_veil.as_ref().unwrap_or(&counted.inputs);
            let histogram = if let Some(rows) = &config.precomputed_histogram {
                Some(LogHistogram::from_precomputed(rows, &rules.histogram)?)
            } else if veiled {
                build_histogram(la, inputs, &rules.histogram)?
            } else {
                counted.before_effects.clone()
            };
            Curve::of(histogram, config, rules, plan, pixels)?
        }
    };
    decisions.push(curve.choice.decision.clone());
    let Curve { histogram, choice } = curve;
    Ok(MappingStage { histogram, choice, decisions, ms: ms_since(t) })
}

/// An adaptation histogram and the mapping [`choose`] makes of it.
#[derive(Clone)]
pub(crate) struct Curve {
    /// The histogram (`None`: nothing inside its range).
    pub(crate) histogram: Option<LogHistogram>,
    /// The mapping chosen.
    pub(crate) choice: MappingChoice,
}

impl Curve {
    /// The mapping of `histogram` for the run (black without one); `pixels` as [`choose`]
    /// takes it.
    pub(crate) fn of(
        histogram: Option<LogHistogram>,
        config: &Config,
        rules: &Rules,
        plan: &Plan,
        pixels: Option<[f64; 2]>,
    ) -> Result<Self, PipelineError> {
        let choice = match &histogram {
            Some(hg) => choose(hg, config, rules, &plan.display, plan.white_luminance(), pixels)?,
            // Below the visibility floor, or (pcond's rules) all above its 10⁷ cd/m² top.
            None => MappingChoice {
                mapping: Mapping::Black,
                linear_fallback: false,
                iterations: 0,
                decision: "no sample lies inside the histogram's range (above its visibility \
                           floor and, under pcond's rules, below its 1e7 cd/m² top): the picture \
                           is black"
                    .to_string(),
            },
        };
        Ok(Curve { histogram, choice })
    }
}
