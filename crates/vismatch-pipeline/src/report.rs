//! The run's report: what was read, what was decided and why, and how long
//! each stage took (the `--json` contract of DESIGN §3).

use crate::census::{Census, LuminanceStats};
use crate::config::{Compat, Config};
use crate::decision::EffectsPlan;
use crate::mapping::{Mapping, MappingChoice, OperatorKind};
use crate::plan::Plan;
use serde::Serialize;
use vismatch_histogram::LogHistogram;

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// What made it: vismatch's version and the command line (set by the front end).
    pub run: RunReport,
    /// The input picture.
    pub input: InputReport,
    /// Luminance statistics over every pixel, cd/m².
    pub luminance: LuminanceReport,
    /// Foveal grid size.
    pub fovea: FoveaReport,
    /// The contrast ceiling and how the adjustment went.
    pub contrast: ContrastReport,
    /// The display.
    pub display: DisplayReport,
    /// Each human-vision effect: requested, applied, and why.
    pub effects: EffectsPlan,
    /// `[world cd/m², display cd/m²]` at each histogram bin centre.
    pub mapping: Vec<[f64; 2]>,
    /// Milliseconds per stage; stages that did not run are absent.
    pub timings_ms: Timings,
    /// The decisions in plain words, in the order they were made.
    pub decisions: Vec<String>,
    /// The observer whose veil and thresholds the run used.
    pub observer: ObserverReport,
    /// The named targets' visibility (`--targets`), when asked for.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub targets: Vec<crate::visibility::TargetReport>,
    /// The fixations that shared the histogram (`--fixations`, pcond `-i`), when given; absent
    /// otherwise, so a report without them is the same as before they existed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixations: Option<FixationsReport>,
    /// How `auto` decided, in words ([`crate::rules::Rules::auto_rule`]).
    #[serde(skip)]
    pub auto_rule: String,
}

/// What made a report.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// vismatch's version.
    pub version: &'static str,
    /// The command line, when a front end ran it.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub command_line: String,
}

/// The observer (docs/visibility.md).
#[derive(Clone, Debug, Serialize)]
pub struct ObserverReport {
    /// Age, years; `None`: the paper's observer.
    pub age: Option<f64>,
    /// The glare spread model.
    pub veil_model: crate::config::VeilModel,
    /// The pigmentation the CIE model used (`None` for the paper's).
    pub pigment: Option<f64>,
    /// Share of the surround that becomes veil (eq 9's 0.087 for the paper's observer).
    pub veil_fraction: f64,
    /// How much the observer's thresholds exceed Table 1's (Adrian's age factor; 1 without an
    /// age).
    pub threshold_factor: f64,
}

/// The input picture.
#[derive(Clone, Debug, Serialize)]
pub struct InputReport {
    /// Path as given (filled in by the caller).
    pub path: String,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// File format.
    pub format: &'static str,
    /// The OpenEXR layer mapped and why, when the file has more than one unnamed layer
    /// (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layer: Option<LayerReport>,
    /// Projection used.
    pub projection: &'static str,
    /// Field of view used, degrees `[horizontal, vertical]`.
    pub fov_deg: [f64; 2],
    /// Where the view came from.
    pub view_source: crate::view::ViewSource,
    /// cd/m² per raw unit, EXPOSURE included.
    pub luminance_per_unit: f64,
}

/// The layer of a layered OpenEXR file that was mapped.
#[derive(Clone, Debug, Serialize)]
pub struct LayerReport {
    /// Its name (`ViewLayer.Combined`; empty for the unnamed layer).
    pub name: String,
    /// Why it: `asked` (by name), `unnamed`, `only` (the only picture layer) or `beauty`
    /// (the only one named like a beauty pass).
    pub rule: &'static str,
    /// The rule in words.
    pub reason: &'static str,
}

/// Luminance statistics plus the census of bad pixels.
#[derive(Clone, Debug, Serialize)]
pub struct LuminanceReport {
    /// Order statistics.
    #[serde(flatten)]
    pub stats: LuminanceStats,
    /// Pixels with a NaN or infinite channel (repaired; see `census`).
    pub nonfinite_pixels: u64,
    /// Pixels with a negative channel (set to 0).
    pub negative_pixels: u64,
}

/// The fixations that shared the histogram ([`crate::Fixations`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FixationsReport {
    /// Fixation points inside the picture (those outside were dropped before the run).
    pub points: usize,
    /// Foveal samples they cover, each point's and its eight neighbours', each once: what the
    /// histogram counts for them.
    pub cells: usize,
    /// The share of the histogram they make up (none when `cells` is 0).
    pub share: f64,
}

/// Foveal grid size.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FoveaReport {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// The histogram adjustment.
#[derive(Clone, Debug, Serialize)]
pub struct ContrastReport {
    /// The ceiling asked for.
    pub ceiling: &'static str,
    /// Which operator mapped the picture: "histogram", "linear", or "black" when no sample
    /// lies inside the histogram's range (an all-black picture; under pcond's rules also one
    /// entirely above its 10⁷ cd/m² top).
    pub operator: OperatorKind,
    /// True when the linear operator replaced the histogram adjustment
    /// because the scene fits the display or needed no compression.
    pub linear_fallback: bool,
    /// Trimming iterations of the histogram adjustment (0 if none ran).
    pub iterations: usize,
    /// Histogram bins.
    pub bins: usize,
    /// Histogram limits, cd/m² `[min, max]`.
    pub histogram_range: [f64; 2],
    /// The linear operator's Ld/Lw, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_scale: Option<f64>,
    /// Paper or pcond rules.
    pub compat: Compat,
}

impl ContrastReport {
    /// The contrast facts of `choice` for `histogram` (`None`: nothing visible, black).
    pub(crate) fn new(
        config: &Config,
        compat: Compat,
        histogram: Option<&LogHistogram>,
        choice: &MappingChoice,
    ) -> Self {
        ContrastReport {
            ceiling: config.contrast.name(),
            operator: choice.mapping.kind(),
            linear_fallback: choice.linear_fallback,
            iterations: choice.iterations,
            bins: config.bins,
            histogram_range: histogram.map_or([0.0, 0.0], |h| [h.bw_min().exp(), h.bw_max().exp()]),
            linear_scale: match &choice.mapping {
                Mapping::Linear(op) => Some(op.scale()),
                _ => None,
            },
            compat,
        }
    }
}

/// The display.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DisplayReport {
    /// Ldmax, cd/m².
    pub max: f64,
    /// Ldmax/Ldmin.
    pub range: f64,
}

/// Milliseconds per stage.
#[derive(Clone, Debug, Default, Serialize)]
#[allow(missing_docs, reason = "field names are the stage names")]
pub struct Timings {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub read: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub census: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fovea: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analysis: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub veil: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acuity: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub color: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub histogram: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub write: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total: Option<f64>,
}

impl Report {
    /// The report of a run from what its stages returned.
    #[allow(clippy::too_many_arguments, reason = "one argument per stage that reports")]
    pub(crate) fn assemble(
        plan: &Plan,
        config: &Config,
        census: &Census,
        stats: LuminanceStats,
        effects: EffectsPlan,
        contrast: ContrastReport,
        mapping: Vec<[f64; 2]>,
        timings_ms: Timings,
        decisions: Vec<String>,
        auto_rule: String,
        veil_fraction: f64,
    ) -> Self {
        Report {
            run: RunReport { version: env!("CARGO_PKG_VERSION"), command_line: String::new() },
            input: InputReport {
                path: String::new(),
                width: plan.width,
                height: plan.height,
                format: plan.format,
                layer: plan.layer.as_ref().map(|l| LayerReport {
                    name: l.name.clone(),
                    rule: l.rule.name(),
                    reason: l.rule.describe(),
                }),
                projection: plan.view.projection.name(),
                fov_deg: [plan.view.horiz, plan.view.vert],
                view_source: plan.view_source,
                luminance_per_unit: plan.white_luminance(),
            },
            luminance: LuminanceReport {
                stats,
                nonfinite_pixels: census.nonfinite_pixels,
                negative_pixels: census.negative_pixels,
            },
            fovea: FoveaReport { width: plan.fovea_size.0, height: plan.fovea_size.1 },
            contrast,
            display: DisplayReport { max: plan.display.ld_max(), range: config.display_range },
            effects,
            mapping,
            timings_ms,
            decisions,
            observer: ObserverReport {
                age: config.age,
                veil_model: config.veil_model,
                pigment: (config.veil_model == crate::config::VeilModel::Cie)
                    .then_some(config.pigment),
                veil_fraction,
                threshold_factor: threshold_factor(config),
            },
            targets: Vec::new(),
            fixations: None,
            auto_rule,
        }
    }

    /// What `--explain` prints, one line each: the input and its view, the plan of effects with
    /// the rule `auto` followed, then every decision in the order it was made.
    pub fn explain(&self) -> Vec<String> {
        let i = &self.input;
        let mut lines = vec![format!(
            "{}{} {}x{} ({}), {} view {:.1}°x{:.1}°, fovea {}x{}",
            i.path,
            i.layer.as_ref().map_or(String::new(), |l| format!(" layer {} ({})", l.name, l.reason)),
            i.width,
            i.height,
            i.format,
            i.projection,
            i.fov_deg[0],
            i.fov_deg[1],
            self.fovea.width,
            self.fovea.height
        )];
        let rule = &self.auto_rule;
        let analysis =
            self.timings_ms.analysis.map_or(String::new(), |t| format!("; analysis {t:.1} ms"));
        lines.push(format!("plan: {} ({rule}{analysis})", self.effects.summary()));
        if let Some(f) = &self.fixations {
            lines.push(if f.cells == 0 {
                "fixations: none inside the picture: its histogram alone".to_string()
            } else {
                format!(
                    "fixations: {} points in the picture ({} foveal samples with their \
                     neighbours), share {} of the histogram",
                    f.points, f.cells, f.share
                )
            });
        }
        lines.extend(self.decisions.iter().cloned());
        for t in &self.targets {
            let yes = |v: bool| if v { "visible" } else { "not visible" };
            lines.push(format!(
                "target {}: {:.3e} cd/m² on {:.3e}, {:.2} JND in the scene ({}), {:.2} on the \
                 display ({})",
                t.name,
                t.luminance,
                t.surround,
                t.contrast_jnd,
                yes(t.visible.scene),
                t.display.contrast_jnd,
                yes(t.visible.display)
            ));
        }
        lines
    }
}

/// The observer's threshold factor: Adrian's age factor, or 1 for the paper's observer.
pub fn threshold_factor(config: &Config) -> f64 {
    config.age.map_or(1.0, vismatch_tvi::adrian_age_factor)
}

pub use crate::timing::ms_since;
