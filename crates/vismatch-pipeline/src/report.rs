//! The run's report: what was read, what was decided and why, and how long
//! each stage took (the `--json` contract of DESIGN §3).

use crate::census::LuminanceStats;
use crate::config::{Compat, Contrast};
use serde::Serialize;

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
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
    pub effects: crate::effects::EffectsPlan,
    /// `[world cd/m², display cd/m²]` at each histogram bin centre.
    pub mapping: Vec<[f64; 2]>,
    /// Milliseconds per stage; stages that did not run are absent.
    pub timings_ms: Timings,
    /// The decisions in plain words, in the order they were made.
    pub decisions: Vec<String>,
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
    /// Projection used.
    pub projection: &'static str,
    /// Field of view used, degrees `[horizontal, vertical]`.
    pub fov_deg: [f64; 2],
    /// Where the view came from.
    pub view_source: crate::view::ViewSource,
    /// cd/m² per raw unit, EXPOSURE included.
    pub luminance_per_unit: f64,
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
    pub operator: &'static str,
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
    pub(crate) fn new(contrast: Contrast, compat: Compat, bins: usize) -> Self {
        ContrastReport {
            ceiling: contrast.name(),
            operator: "histogram",
            linear_fallback: false,
            iterations: 0,
            bins,
            histogram_range: [0.0, 0.0],
            linear_scale: None,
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

/// Milliseconds since `t`.
pub fn ms_since(t: std::time::Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
