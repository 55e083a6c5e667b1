//! What the adaptation histogram counts (paper §4.2): the foveal samples, weighted (pcond's
//! centre weighting), pcond's full-resolution point samples and the fixations that share it;
//! and the histogram of a set of adaptation luminances built from them.

use crate::config::Config;
use crate::decision::EffectsPlan;
use crate::error::PipelineError;
use crate::fovea::FovealImage;
use crate::pcond_rules;
use crate::plan::Plan;
use crate::points::{PcondPointSampler, PCOND_POINTS_PER_FOVEAL_SAMPLE};
use crate::rules::{Decider, Rules};
use crate::timing::ms_since;
use std::time::Instant;
use vismatch_core::cast::floor_index;
use vismatch_histogram::{self as hist, HistogramBuilder, HistogramSpec, LogHistogram};
use vismatch_io::ScanOrder;

/// What the histogram counts besides the foveal samples.
#[derive(Clone)]
pub(crate) struct HistogramInputs {
    /// Weight of each foveal sample (1, or pcond's centre weighting).
    weights: Vec<f64>,
    /// pcond's full-resolution point samples, cd/m².
    points: Vec<f64>,
    /// Fixations: share of the histogram and the foveal cells they cover.
    fixation_cells: Option<(f64, Vec<usize>)>,
}

impl HistogramInputs {
    /// What the histogram counts for a `fw` × `fh` foveal grid over a `width` × `height`
    /// picture of per-pixel luminances `lum` (the picture as read): the sample weights, the
    /// fixation cells and, under pcond's rules, the first draw of `sampler`'s point samples.
    #[allow(clippy::too_many_arguments, reason = "the picture's facts, each a different kind")]
    pub(crate) fn new(
        config: &Config,
        point_samples: bool,
        lum: &[f32],
        (width, height): (usize, usize),
        scan_order: ScanOrder,
        (fw, fh): (usize, usize),
        sampler: &mut PcondPointSampler,
    ) -> Self {
        let points = if point_samples {
            sampler.draw(lum, width, height, scan_order, PCOND_POINTS_PER_FOVEAL_SAMPLE * fw * fh)
        } else {
            Vec::new()
        };
        HistogramInputs {
            weights: sample_weights(fw, fh, config.center_weighted),
            points,
            fixation_cells: config
                .fixations
                .as_ref()
                .map(|f| (f.share, fixation_cells(&f.points, width, height, fw, fh))),
        }
    }

    /// How many foveal cells the fixations cover, as counted (the report's `"fixations"`);
    /// `None` without fixations.
    pub(crate) fn fixation_cell_count(&self) -> Option<usize> {
        self.fixation_cells.as_ref().map(|(_, cells)| cells.len())
    }

    /// The same inputs with fresh point samples from `sampler` (its stream continued), as
    /// pcond counts its histogram again after the veil (`compveil` → `comphist`); the same
    /// inputs when there are no point samples.
    pub(crate) fn redrawn(
        &self,
        lum: &[f32],
        (width, height): (usize, usize),
        scan_order: ScanOrder,
        sampler: &mut PcondPointSampler,
    ) -> Self {
        if self.points.is_empty() {
            return self.clone();
        }
        let n = PCOND_POINTS_PER_FOVEAL_SAMPLE * self.weights.len();
        HistogramInputs { points: sampler.draw(lum, width, height, scan_order, n), ..self.clone() }
    }
}

/// What the counting stage gives the stages after it.
pub(crate) struct Counted {
    /// What the histogram counts.
    pub(crate) inputs: HistogramInputs,
    /// pcond's inputs after the veil: fresh point samples (drawn now, while the luminances as
    /// read are at hand), when its rules apply the veil.
    pub(crate) after_veil: Option<HistogramInputs>,
    /// The histogram of the foveal samples before any effect.
    pub(crate) before_effects: Option<LogHistogram>,
    /// pcond's decisions of the three effects, made from that histogram before the veil (its
    /// order: `comphist`, then `check2do`); `None` when each effect decides as it runs.
    pub(crate) upfront: Option<EffectsPlan>,
    /// Milliseconds (charged to the analysis).
    pub(crate) ms: f64,
}

/// The counting stage: what the histogram counts (pcond's point samples drawn from the picture
/// as read, centre weights, fixation cells), the histogram before any effect, and pcond's
/// up-front decisions when its rules decide.
pub(crate) fn stage(
    config: &Config,
    rules: &Rules,
    plan: &Plan,
    lum: &[f32],
    fovea: &FovealImage,
) -> Result<Counted, PipelineError> {
    let t = Instant::now();
    let dims = (plan.width, plan.height);
    let mut sampler = PcondPointSampler::new();
    let fsize = (fovea.width, fovea.height);
    let inputs = HistogramInputs::new(
        config,
        rules.point_samples,
        lum,
        dims,
        plan.scan_order,
        fsize,
        &mut sampler,
    );
    let before_effects = build_histogram(&fovea.luminance, &inputs, &rules.histogram)?;
    let upfront = (rules.decider == Decider::PcondRules).then(|| {
        let facts = pcond_rules::scene_facts(
            before_effects.as_ref(),
            &plan.view,
            plan.width,
            plan.height,
            rules.top_mesopic,
        );
        pcond_rules::plan(config.veil, config.acuity, config.color, &facts)
    });
    let after_veil = upfront
        .as_ref()
        .filter(|p| p.veil.applied)
        .map(|_| inputs.redrawn(lum, dims, plan.scan_order, &mut sampler));
    Ok(Counted { inputs, after_veil, before_effects, upfront, ms: ms_since(t) })
}

/// Build the histogram of adaptation luminances `la` (§4.2), or `None` when
/// nothing is above the floor. Bounds come from every sample (foveal and
/// point samples, as pcond's `comphist`); point samples weigh as much as the
/// foveal samples together; fixations make up their share.
pub(crate) fn build_histogram(
    la: &[f64],
    inputs: &HistogramInputs,
    spec: &HistogramSpec,
) -> Result<Option<LogHistogram>, PipelineError> {
    let (lo, hi) = la
        .iter()
        .chain(inputs.points.iter())
        .filter(|l| l.is_finite() && **l >= 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    let mut b = match HistogramBuilder::new(lo, hi, spec) {
        Ok(b) => b,
        Err(hist::HistogramError::NoVisibleSamples { .. }) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    let only_fixations =
        matches!(&inputs.fixation_cells, Some((s, c)) if *s >= 1.0 && !c.is_empty());
    if !only_fixations {
        for (&l, &wt) in la.iter().zip(&inputs.weights) {
            if wt > 0.0 {
                b.add(l, wt);
            }
        }
        b.add_point_samples(&inputs.points);
    }
    if let Some((share, cells)) = &inputs.fixation_cells {
        let fix: Vec<f64> = cells.iter().filter_map(|&i| la.get(i).copied()).collect();
        if !fix.is_empty() {
            b.add_fixation_samples(&fix, share.min(1.0))?;
        }
    }
    let h = b.build();
    Ok((h.total() > 0.0).then_some(h))
}

/// pcond's centre weighting (`-w`, `centprob`): a paraboloid over the
/// foveal grid, 1 at the centre and 0 at 90 samples (≈ 90°) from it.
fn sample_weights(fw: usize, fh: usize, center_weighted: bool) -> Vec<f64> {
    (0..fw * fh)
        .map(|k| {
            if !center_weighted {
                return 1.0;
            }
            let xr = ((k % fw) as f64 - 0.5 * (fw as f64 - 1.0)) / 90.0;
            let yr = ((k / fw) as f64 - 0.5 * (fh as f64 - 1.0)) / 90.0;
            (1.0 - xr * xr - yr * yr).max(0.0)
        })
        .collect()
}

/// The foveal cells a list of fixation points covers: each point's own cell
/// and its eight neighbours (pcond's `getfixations`), each cell once, in a
/// fixed order.
fn fixation_cells(
    points: &[(usize, usize)],
    w: usize,
    h: usize,
    fw: usize,
    fh: usize,
) -> Vec<usize> {
    let mut cells = std::collections::BTreeSet::new();
    for &(col, row) in points {
        if col >= w || row >= h {
            continue;
        }
        let fx = floor_index((col as f64 + 0.5) * fw as f64 / w as f64).min(fw - 1);
        let fy = floor_index((row as f64 + 0.5) * fh as f64 / h as f64).min(fh - 1);
        for y in fy.saturating_sub(1)..=(fy + 1).min(fh - 1) {
            for x in fx.saturating_sub(1)..=(fx + 1).min(fw - 1) {
                cells.insert(y * fw + x);
            }
        }
    }
    cells.into_iter().collect()
}
