//! What a run's report page draws (docs/report.md): the adaptation histogram before and after
//! the ceiling trimmed it, with the ceiling itself, and each effect as a map on the foveal grid.
//! Small: a hundred bins and one value a foveal sample.

use crate::config::Contrast;
use crate::mapping::Mapping;
use crate::rules::Rules;
use vismatch_histogram::{human_ceiling, linear_ceiling, DisplayRange, LogHistogram};

/// The adaptation histogram of a run and its ceiling.
#[derive(Clone, Debug, PartialEq)]
pub struct HistogramChart {
    /// Each bin's centre, cd/m².
    pub centres: Vec<f64>,
    /// The counts as the samples gave them.
    pub counts: Vec<f64>,
    /// The counts the tone curve was made from (after trimming; the same without it).
    pub trimmed: Vec<f64>,
    /// The ceiling on each bin's count for the run's contrast ceiling (eq 5c or 7c) at the
    /// final total; `None` without a ceiling.
    pub ceiling: Option<Vec<f64>>,
    /// The log-average adaptation luminance, cd/m².
    pub log_average: Option<f64>,
}

/// The effects' maps on the foveal grid, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct EffectMaps {
    /// Grid columns.
    pub width: usize,
    /// Grid rows.
    pub height: usize,
    /// The adaptation luminance (veil included), cd/m².
    pub adaptation: Vec<f64>,
    /// The veil's luminance, cd/m², when it applies.
    pub veil: Option<Vec<f64>>,
    /// The eye's acuity at the adaptation, cycles/° (eq 15).
    pub acuity: Vec<f64>,
    /// The share of colour kept at the adaptation (the mesopic ramp of §5.2: 1 photopic, 0
    /// scotopic).
    pub colour: Vec<f64>,
}

/// What the report page draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Insight {
    /// The histogram, when there was one.
    pub histogram: Option<HistogramChart>,
    /// The maps.
    pub maps: EffectMaps,
}

/// The histogram chart of `hist` as `mapping` used it under `rules` and `contrast`.
pub(crate) fn histogram_chart(
    hist: &LogHistogram,
    mapping: &Mapping,
    rules: &Rules,
    contrast: Contrast,
    display: &DisplayRange,
) -> HistogramChart {
    let n = hist.bins();
    let centres: Vec<f64> = (0..n).map(|i| hist.bin_center(i).exp()).collect();
    let counts = hist.counts().to_vec();
    let trimmed = match mapping {
        Mapping::Histogram(c) if c.bins() == n => c.counts().to_vec(),
        _ => counts.clone(),
    };
    let total: f64 = trimmed.iter().sum();
    let linear = linear_ceiling(total, hist.bin_width(), display);
    let ceiling = match contrast {
        Contrast::None => None,
        Contrast::Linear => Some(vec![linear; n]),
        Contrast::Human => Some(
            centres
                .iter()
                .map(|&lw| {
                    let ld = mapping.display_luminance(lw);
                    let ratio = rules.threshold.ceiling_ratio(ld, lw);
                    let c = human_ceiling(linear, ratio, lw, ld);
                    if c.is_finite() {
                        c
                    } else {
                        0.0
                    }
                })
                .collect(),
        ),
    };
    HistogramChart { centres, counts, trimmed, ceiling, log_average: hist.log_average() }
}

/// The maps of a run's foveal grid: `la` the adaptation, `veil` the veil's luminance.
pub(crate) fn effect_maps(
    (width, height): (usize, usize),
    la: &[f64],
    veil: Option<&[f64]>,
    rules: &Rules,
) -> EffectMaps {
    let m = rules.mesopic_rgb;
    EffectMaps {
        width,
        height,
        adaptation: la.to_vec(),
        veil: veil.map(<[f64]>::to_vec),
        acuity: la.iter().map(|&l| vismatch_acuity::acuity(l).get()).collect(),
        colour: la.iter().map(|&l| vismatch_color::color_fraction(l, m.bottom, m.top)).collect(),
    }
}
