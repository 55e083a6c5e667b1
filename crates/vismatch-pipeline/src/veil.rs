//! The veil stage (paper §5.1, eq 9-12): the veiling luminance of the foveal samples, added to
//! the adaptation samples now (eq 12) and to every pixel before the map pass (eq 11); and the
//! paper mode's `auto` decision, which predicts the veil's visible change first.

use crate::analysis::{self, VeilCurves, VISIBLE_STEP_CODES};
use crate::census::{luminances_with_cells, CellGrid, CellStats};
use crate::config::VeilNormRule;
use crate::context::{EffectContext, StageTime};
use crate::decision::EffectDecision;
use crate::error::PipelineError;
use crate::fovea::FovealImage;
use crate::picture::FovealVeil;
use crate::timing::ms_since;
use ndarray::Array3;
use std::time::Instant;
use vismatch_glare::VeilSum;

/// What the veil stage decided and computed.
pub(crate) struct VeilStage {
    /// The decision.
    pub(crate) decision: EffectDecision,
    /// The foveal veil, when the veil runs: the picture pass interpolates it (eq 11).
    pub(crate) veil: Option<FovealVeil>,
    /// Deciding, and the foveal veil with its addition to the adaptation samples.
    pub(crate) time: StageTime,
}

/// The veil stage: decided by `upfront` (pcond's rules, made before the stage) or, without it,
/// as requested or by [`decide_veil`] from the census pass's cell statistics (gathered here
/// from `pixels` if the census pass did not); when applied, the foveal veil is added to the
/// adaptation samples of `fovea` (eq 12).
pub(crate) fn stage(
    ctx: &EffectContext<'_>,
    fovea: &mut FovealImage,
    pixels: &Array3<f32>,
    cells: Option<&CellStats>,
    upfront: Option<&EffectDecision>,
) -> Result<VeilStage, PipelineError> {
    let mut time = StageTime::default();
    let (decision, computed) =
        match upfront.cloned().or_else(|| EffectDecision::forced(ctx.config.veil)) {
            Some(d) => (d, None),
            None => {
                let t = Instant::now();
                let gathered;
                let stats = match cells {
                    Some(stats) => stats,
                    None => {
                        let grid = CellGrid::of(ctx.plan);
                        gathered = luminances_with_cells(pixels, ctx.plan.coef, &grid).1;
                        &gathered
                    }
                };
                let decided = decide_veil(ctx, fovea, stats)?;
                time.analysis_ms = ms_since(t);
                decided
            }
        };
    let veil = if decision.applied {
        let t = Instant::now();
        let v = ctx.apply_veil(fovea, computed)?;
        time.effect_ms = Some(ms_since(t));
        Some(v)
    } else {
        None
    };
    Ok(VeilStage { decision, veil, time })
}

/// Foveal grids with at least this many samples (128×128: views wider than about 128°, such
/// as fisheyes and panoramas) decide the veil from [`vismatch_glare::veil_estimate`] first, and
/// compute the exact sum only when the estimate cannot decide. Below this size the estimate
/// costs a large share of the exact sum and its ±5% allowance would send borderline scenes to
/// the exact sum anyway, so it would mostly add its cost; above it, a skip saves seconds
/// (docs/auto-effects.md has the measurements behind the size).
pub(crate) const ESTIMATE_MIN_SAMPLES: usize = 16_384;

/// The paper mode's `auto` veil decision ([`crate::analysis::predict_veil`]), and the exact
/// foveal veil when it was computed, for the veil stage to reuse. On large grids the estimate
/// decides when it can: a skip when even the veil 5% larger is invisible, an apply when even
/// 5% smaller it is visible. `stats` are the picture's cell statistics, gathered by the
/// census pass ([`crate::analysis::luminances_with_cells`] with [`cell_grid`]).
pub(crate) fn decide_veil(
    ctx: &EffectContext<'_>,
    fovea: &FovealImage,
    stats: &CellStats,
) -> Result<(EffectDecision, Option<FovealVeil>), PipelineError> {
    let params = ctx.rules.veil;
    let colors = fovea.colors();
    let off = ctx.curve_for(&fovea.luminance)?;
    let predict = |veil: &FovealVeil, spread: f64| -> Result<_, PipelineError> {
        let adapted = veil.adapt(&colors)?;
        let mut veiled = fovea.clone();
        veiled.set_colors(&adapted, ctx.plan.coef);
        let on = ctx.curve_for(&veiled.luminance)?;
        let d = &ctx.plan.display;
        let (off, on) = (&off.curve.choice.mapping, &on.curve.choice.mapping);
        let curves = VeilCurves { off, on, ld: (d.ld_min(), d.ld_max()) };
        Ok(analysis::predict_veil(
            fovea,
            stats,
            veil,
            spread,
            ctx.plan.coef,
            &curves,
            &ctx.plan.display,
        ))
    };
    // The estimate pays off only against the O(n²) sum: the grouped sum (the default) is as
    // fast as the estimate on large grids, within its own stated error, and is kept for the
    // veil stage, so it decides directly.
    // The estimate is of eq 9's own normalisation; under the centre's it would be of another
    // veil, so it decides only for eq 9.
    if fovea.luminance.len() >= ESTIMATE_MIN_SAMPLES
        && ctx.rules.veil_sum == VeilSum::Direct
        && ctx.rules.veil_norm == VeilNormRule::Eq9
    {
        let est = vismatch_glare::veil_estimate(
            &fovea.direction,
            &colors,
            fovea.width,
            fovea.height,
            &params,
        )?;
        let est = FovealVeil::uniform(est, params.direct_fraction);
        let p = predict(&est, vismatch_glare::ESTIMATE_ERROR)?;
        if p.high <= VISIBLE_STEP_CODES {
            return Ok((analysis::veil_decision(&p, false, true), None));
        }
        if p.low.is_some_and(|low| low > VISIBLE_STEP_CODES) {
            return Ok((analysis::veil_decision(&p, true, true), None));
        }
    }
    let veil = ctx.foveal_veil(fovea, &colors)?;
    let p = predict(&veil, 0.0)?;
    let applied = p.high > VISIBLE_STEP_CODES;
    Ok((analysis::veil_decision(&p, applied, false), Some(veil)))
}
