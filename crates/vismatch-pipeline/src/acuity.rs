//! The acuity stage (paper §5.3, eq 15): each pixel blurred to what the eye resolves at the
//! adaptation around it, through a mip-map pyramid whose per-pixel part runs in the map pass;
//! and the paper mode's `auto` decision, which measures the blur's visible change first.

use crate::analysis::{self, VISIBLE_STEP_CODES};
use crate::context::{decide, EffectContext, StageTime};
use crate::decision::{EffectDecision, Prediction};
use crate::error::PipelineError;
use crate::fovea::FovealImage;
use crate::picture::Picture;
use crate::timing::ms_since;
use std::time::Instant;

/// The acuity stage: as `upfront` decided (pcond's rules, made before the veil), else as
/// requested or by the visible change (`acuity_paper`). Returns the decision and its timings.
pub(crate) fn stage<'p>(
    ctx: &'p EffectContext<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
    upfront: Option<&EffectDecision>,
) -> Result<(EffectDecision, StageTime), PipelineError> {
    decide(upfront, picture, |p| acuity_on(ctx, fovea, p), |p, t| acuity_paper(ctx, fovea, p, t))
}

/// The acuity filter as asked (`on`, or pcond's plan): made from the picture with the veil
/// written, kept for the map pass.
fn acuity_on<'p>(
    ctx: &'p EffectContext<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
) -> Result<f64, PipelineError> {
    let pixels = picture.written()?;
    let t = Instant::now();
    let b = ctx.blur(fovea, pixels)?;
    picture.keep_blur(b);
    Ok(ms_since(t))
}

/// Acuity in the paper mode: `on` and `off` as asked; `auto` runs the blur only if the eye's
/// acuity falls below the picture's Nyquist limit somewhere (eq 15 against ppd/2), measures what
/// it changes in the output, and keeps it when that is visible. The effect's time is that of
/// preparing the filter (the pyramid); its per-pixel part runs in the map pass.
fn acuity_paper<'p>(
    ctx: &'p EffectContext<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
    time: &mut StageTime,
) -> Result<EffectDecision, PipelineError> {
    if let Some(d) = EffectDecision::forced(ctx.config.acuity) {
        if d.applied {
            time.effect_ms = Some(acuity_on(ctx, fovea, picture)?);
        }
        return Ok(d);
    }
    let t = Instant::now();
    let sizes = vismatch_acuity::blur_sizes(&fovea.luminance, &ctx.ppd, fovea.width, fovea.height)?;
    let (k, size) =
        sizes
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0f64), |a, (k, s)| if s > a.1 { (k, s) } else { a });
    let la = fovea.luminance[k];
    let (r, nyquist) = (vismatch_acuity::acuity(la).get(), ctx.ppd[k] / 2.0);
    let needing = sizes.iter().filter(|&&s| s > 1.0).count();
    if size <= 1.0 {
        time.analysis_ms += ms_since(t);
        let reason = format!(
            "skipped: even at the darkest adaptation, {la:.3e} cd/m², the eye resolves \
             {r:.1} cycles/° (eq 15), at least the picture's Nyquist limit of {nyquist:.1} \
             cycles/° (half its {:.1} pixels/°): no pixel would be blurred",
            ctx.ppd[k]
        );
        return Ok(EffectDecision::auto(false, reason, Prediction::new(0.0, 0.0)));
    }
    let written_before = picture.written_ms.0;
    let pixels = picture.written()?;
    let tb = Instant::now();
    let blur = ctx.blur(fovea, pixels)?;
    let blur_ms = ms_since(tb);
    let made = ctx.curve_for(&fovea.luminance)?;
    let (change, sampled) =
        analysis::measure(pixels, |y| blur.row(y), || ctx.srgb_of(&made), ctx.coef_f32());
    let total_ms = ms_since(t);
    let applied = change.max_codes > VISIBLE_STEP_CODES;
    let (view_share, visible) =
        (analysis::percent(needing, sizes.len()), analysis::percent(change.over, pixels.len() / 3));
    let jnd = analysis::display_jnd_codes(change.at_value, &ctx.plan.display);
    let reason = format!(
        "{}: the eye resolves only {r:.1} cycles/° at {la:.3e} cd/m² (eq 15), under the \
         picture's Nyquist limit of {nyquist:.1} cycles/°, on {view_share:.1}% of the view; \
         the blur changes the picture by up to {:.2} code values, {} the visibility threshold \
         of {VISIBLE_STEP_CODES} (on {visible:.2}% of the pixels{}; the display's JND there is \
         {jnd:.1} codes)",
        if applied { "applied" } else { "skipped" },
        change.max_codes,
        if applied { "over" } else { "within" },
        analysis::sampled_note(sampled),
    );
    // Writing the veil is the veil's time, not the analysis's.
    let spent = total_ms - (picture.written_ms.0 - written_before);
    if applied {
        time.analysis_ms += spent - blur_ms;
        time.effect_ms = Some(blur_ms);
        picture.keep_blur(blur);
    } else {
        time.analysis_ms += spent;
    }
    Ok(EffectDecision::auto(applied, reason, Prediction::new(change.max_codes, visible)))
}
