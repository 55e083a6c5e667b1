//! The colour stage (paper §5.2, eq 13): colour fades to grey at the scotopic luminance
//! across the mesopic range, one pixel at a time in the map pass; and the paper mode's `auto`
//! decision, which measures the change first.

use crate::analysis::{self, VISIBLE_STEP_CODES};
use crate::context::{decide, EffectContext, StageTime};
use crate::decision::{EffectDecision, Prediction};
use crate::error::PipelineError;
use crate::fovea::FovealImage;
use crate::picture::Picture;
use crate::timing::ms_since;
use std::time::Instant;

/// The colour stage: as `upfront` decided (pcond's rules, made before the veil), else as
/// requested or by the visible change (`color_paper`). Returns the decision and its timings.
pub(crate) fn stage<'p>(
    ctx: &'p EffectContext<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
    upfront: Option<&EffectDecision>,
) -> Result<(EffectDecision, StageTime), PipelineError> {
    decide(upfront, picture, |p| color_on(ctx, fovea, p), |p, t| color_paper(ctx, fovea, p, t))
}

/// Mesopic colour loss as asked (`on`, or pcond's plan): kept for the map pass, which applies
/// it after the veil and the blur.
fn color_on<'p>(
    ctx: &EffectContext<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
) -> Result<f64, PipelineError> {
    let t = Instant::now();
    let (h, w, _) = picture.dim();
    picture.keep_color(ctx.mesopic(fovea, h, w)?);
    Ok(ms_since(t))
}

/// Colour in the paper mode: `auto` runs the mesopic ramp only if some adaptation sample is
/// below the top of the mesopic range (§5.2), measures its change and keeps it when visible.
fn color_paper<'p>(
    ctx: &EffectContext<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
    time: &mut StageTime,
) -> Result<EffectDecision, PipelineError> {
    if let Some(d) = EffectDecision::forced(ctx.config.color) {
        if d.applied {
            time.effect_ms = Some(color_on(ctx, fovea, picture)?);
        }
        return Ok(d);
    }
    let t = Instant::now();
    let top = vismatch_color::TOP_MESOPIC;
    let darkest = fovea.luminance.iter().copied().fold(f64::INFINITY, f64::min);
    let below = fovea.luminance.iter().filter(|&&l| l < top).count();
    if below == 0 {
        time.analysis_ms += ms_since(t);
        let reason = format!(
            "skipped: every adaptation sample is photopic (the darkest is {darkest:.3e} cd/m², \
             at least {top} cd/m², the top of the mesopic range): no colour would change"
        );
        return Ok(EffectDecision::auto(false, reason, Prediction::new(0.0, 0.0)));
    }
    let written_before = picture.written_ms;
    let pixels = picture.written()?;
    let tc = Instant::now();
    let (h, w, _) = pixels.dim();
    let pass = ctx.mesopic(fovea, h, w)?;
    let color_ms = ms_since(tc);
    let made = ctx.curve_for(&fovea.luminance)?;
    let by_ref = &pass;
    let (change, sampled): (analysis::Change, bool) = analysis::measure(
        pixels,
        |y| {
            let row = by_ref.row(y);
            move |x, px| by_ref.pixel(row, x, px)
        },
        || ctx.srgb_of(&made),
        ctx.coef_f32(),
    );
    let applied = change.max_codes > VISIBLE_STEP_CODES;
    let (view_share, visible) = (
        analysis::percent(below, fovea.luminance.len()),
        analysis::percent(change.over, pixels.len() / 3),
    );
    let jnd = analysis::display_jnd_codes(change.at_value, &ctx.plan.display);
    let reason = format!(
        "{}: {view_share:.1}% of the adaptation samples are below the photopic {top} cd/m² \
         (down to {darkest:.3e} cd/m²); the colour loss changes the picture by up to {:.2} \
         code values, {} the visibility threshold of {VISIBLE_STEP_CODES} (on {visible:.2}% \
         of the pixels{}; the display's JND there is {jnd:.1} codes)",
        if applied { "applied" } else { "skipped" },
        change.max_codes,
        if applied { "over" } else { "within" },
        analysis::sampled_note(sampled),
    );
    if applied {
        picture.keep_color(pass);
    }
    // Writing the veil and the blur is their time, not the analysis's.
    let written =
        (picture.written_ms.0 - written_before.0) + (picture.written_ms.1 - written_before.1);
    let total_ms = ms_since(t) - written;
    if applied {
        time.analysis_ms += total_ms - color_ms;
        time.effect_ms = Some(color_ms);
    } else {
        time.analysis_ms += total_ms;
    }
    Ok(EffectDecision::auto(applied, reason, Prediction::new(change.max_codes, visible)))
}
