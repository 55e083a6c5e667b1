//! The operator in the order it runs (paper §6, DESIGN §1): one line per step. Each step is a
//! stage of its own module with typed inputs and outputs; the report is assembled from what
//! they return.

use crate::census::{Census, LuminanceStats};
use crate::config::Config;
use crate::context::EffectContext;
use crate::counting::Counted;
use crate::decision::EffectsPlan;
use crate::error::PipelineError;
use crate::fovea::{pixels_per_degree, FovealImage};
use crate::insight::{self, Insight};
use crate::mapping::Mapping;
use crate::picture::Picture;
use crate::plan::{Plan, Target};
use crate::report::{ContrastReport, Report, Timings};
use crate::rules::{Decider, Rules};
use crate::temporal::{FovealLevels, FrameState};
use crate::timing::ms_since;
use crate::view::{View, ViewSource};
use crate::visibility::{self, VisibilityMaps};
use crate::{acuity, census, colour, counting, map_pass, mapping, report, veil, Effect};
use ndarray::Array3;
use std::time::Instant;
use vismatch_io::{HdrPicture, Primaries};

/// The mapped picture and its report.
#[derive(Debug)]
pub struct Rendered {
    /// Display values, shape (rows, columns, 3), in the target's colour space.
    pub pixels: Array3<f32>,
    /// The primaries of `pixels`.
    pub primaries: Primaries,
    /// The view used (for output headers).
    pub view: View,
    /// The world-to-display luminance mapping the picture was mapped with.
    pub mapping: Mapping,
    /// What happened.
    pub report: Report,
    /// The per-pixel visibility maps, when the configuration asks for them.
    pub visibility: Option<VisibilityMaps>,
    /// What the report page draws: the histogram and its ceiling, the effects' maps.
    pub insight: Insight,
}

/// Options of a run that are not about the picture's look.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Refuse pictures with NaN, infinite or negative pixels.
    pub strict: bool,
}

/// Where a run's adaptation levels come from: the picture's own, or a sequence's state
/// ([`crate::temporal`], docs/sequences.md).
pub enum Adaptation<'a> {
    /// The picture's own foveal samples (with the veil): a single picture.
    Own,
    /// Called once with the frame's own levels (the foveal samples with the veil, eq 12);
    /// returns the frame's state, levels on the same grid, and a note for the report. The blur
    /// (eq 15) and the colour loss (eq 13) use the state's levels, the tone curve its histogram.
    Follow(&'a mut AdaptFn<'a>),
}

/// The function of [`Adaptation::Follow`].
pub type AdaptFn<'a> = dyn FnMut(&FovealLevels) -> Result<(FrameState, String), PipelineError> + 'a;

/// Run the operator on `pic`, consuming it (pixels are mapped in place).
pub fn run(
    pic: HdrPicture,
    config: &Config,
    target: Target,
    opts: RunOptions,
) -> Result<Rendered, PipelineError> {
    run_adapted(pic, config, target, opts, Adaptation::Own)
}

/// The adaptation levels a frame measures for a sequence (the foveal samples with the veil,
/// before any temporal step: what [`Adaptation::Follow`] is given), without mapping it: the
/// stages of [`run`] up to the veil. `vismatch histogram`'s work on a render farm.
pub fn measure_levels(pic: HdrPicture, config: &Config) -> Result<FovealLevels, PipelineError> {
    let mut measured = None;
    let mut keep = |levels: &FovealLevels| {
        measured = Some(levels.clone());
        Err(PipelineError::Sequence(String::new()))
    };
    let outcome = through_effects(
        pic,
        config,
        Target::Srgb,
        RunOptions::default(),
        Adaptation::Follow(&mut keep),
        |_, _| Ok(()),
    );
    match (outcome, measured) {
        (_, Some(levels)) => Ok(levels),
        (Err(e), None) => Err(e),
        (Ok(()), None) => Err(PipelineError::Sequence("no levels were measured".to_string())),
    }
}

/// [`run`] with its adaptation levels from `adaptation`: a frame of a sequence.
pub fn run_adapted(
    pic: HdrPicture,
    config: &Config,
    target: Target,
    opts: RunOptions,
    adaptation: Adaptation<'_>,
) -> Result<Rendered, PipelineError> {
    through_effects(pic, config, target, opts, adaptation, |e, picture| {
        // Histogram of the adaptation (veil included) and the mapping (§4).
        let veiled = e.effects.veil.applied || e.relevelled;
        let la = &e.fovea.luminance;
        // The analysis's own curve of these samples, when it made one (never built twice).
        let known = e.counted.after_veil.is_none().then(|| e.ctx.known_curve(la)).flatten();
        // A sequence's frame maps with its state's histogram (made here if no analysis did).
        let known = match known {
            None if e.ctx.sequence.is_some() => Some(e.ctx.curve_for(la)?),
            k => k,
        };
        let (plan, pixels) = (e.plan, e.ctx.pixels);
        let known = known.as_deref().map(|m| &m.curve);
        let m = mapping::stage(config, e.rules, plan, la, e.counted, veiled, pixels, known)?;
        // The visibility analysis (docs/visibility.md), before the map pass takes the picture.
        let analysis = e.lum.as_deref().map(|lum| visibility::Inputs {
            lum,
            width: plan.width,
            height: plan.height,
            la,
            veil: e.veil_luminance.as_deref(),
            ppd: &e.ctx.ppd,
            fw: e.fovea.width,
            fh: e.fovea.height,
            direct: e.rules.veil.direct_fraction,
            directs: e.veil_direct.as_deref(),
            age_factor: report::threshold_factor(config),
            mapping: &m.choice.mapping,
        });
        // The map pass, with the blur and the colour loss fused in (DESIGN §1.10-1.12).
        let written = picture.written_ms;
        let (pixels, map_ms) =
            map_pass::stage(picture, e.plan, &m.choice.mapping, config.map_exact)?;
        let (primaries, view) = (e.plan.output.primaries, e.plan.view.clone());
        let mapping = m.choice.mapping.clone();
        let (visibility, targets) = match &analysis {
            Some(a) => {
                let maps = config.visibility.maps.then(|| a.maps());
                (maps, a.targets(&config.visibility.targets))
            }
            None => (None, Vec::new()),
        };
        let histogram = m.histogram.as_ref().map(|h| {
            let d = &e.plan.display;
            insight::histogram_chart(h, &m.choice.mapping, e.rules, config.contrast, d)
        });
        let (fw, fh) = (e.fovea.width, e.fovea.height);
        let maps = insight::effect_maps((fw, fh), la, e.veil_luminance.as_deref(), e.rules);
        let insight = Insight { histogram, maps };
        let mut report = assemble(e, config, m, written, map_ms);
        report.targets = targets;
        Ok(Rendered { pixels, primaries, view, mapping, report, visibility, insight })
    })
}

/// What `auto` decides for `pic`, and why, without mapping it: the stages of [`run`] up to
/// the effects (census, foveal image, counting, and each effect's analysis or pcond's rules).
/// For tools that only want the decisions, and for benchmarking the analysis on its own.
pub fn decide_effects(pic: HdrPicture, config: &Config) -> Result<EffectsPlan, PipelineError> {
    let (own, target, opts) = (Adaptation::Own, Target::Srgb, RunOptions::default());
    through_effects(pic, config, target, opts, own, |e, _| Ok(e.effects))
}

/// What the stages up to the effects made, for the stages after them.
struct Effected<'a> {
    rules: &'a Rules,
    /// What the effects used, with the analysis's tone curves.
    ctx: &'a EffectContext<'a>,
    plan: &'a Plan,
    census: Census,
    stats: LuminanceStats,
    fovea: &'a FovealImage,
    counted: &'a Counted,
    /// Each pixel's luminance as read, cd/m², kept when the visibility analysis needs it.
    lum: Option<Vec<f32>>,
    /// The foveal veil's luminance, cd/m², when the veil applies.
    veil_luminance: Option<Vec<f64>>,
    /// Each foveal sample's direct share (eq 11, 12), when the veil ran.
    veil_direct: Option<Vec<f64>>,
    /// True when a sequence's state replaced the foveal samples' levels.
    relevelled: bool,
    /// The sequence's note on the levels, for the report.
    adaptation_note: Option<String>,
    effects: EffectsPlan,
    /// Census, foveal image, analysis; and each effect's own time.
    ms: [f64; 3],
    effect_ms: [Option<f64>; 3],
}

/// The operator's steps up to the human-vision effects (paper §6 steps 1-6), then `then` with
/// what they made and the picture with the effects pending.
fn through_effects<T>(
    pic: HdrPicture,
    config: &Config,
    target: Target,
    opts: RunOptions,
    adaptation: Adaptation<'_>,
    then: impl FnOnce(Effected<'_>, Picture<'_>) -> Result<T, PipelineError>,
) -> Result<T, PipelineError> {
    let rules = Rules::new(config)?;
    let plan = Plan::new(&pic.info, (pic.width(), pic.height()), config, &rules, target)?;
    // Census: bad pixels repaired, luminance and its statistics, the auto veil's cell figures.
    let auto_veil = rules.decider == Decider::VisibleChange && config.veil == Effect::Auto;
    let census = census::stage(pic.pixels, &plan, auto_veil, opts.strict)?;
    // Foveal image (eq 1).
    let (filter, size) = (rules.fovea_filter, plan.fovea_size);
    let (mut fovea, fovea_ms) = timed(|| {
        FovealImage::with_filter(census.pixels.view(), &plan.view, size, plan.coef, filter)
    });
    // What the histogram counts, and pcond's up-front decisions.
    let counted = counting::stage(config, &rules, &plan, &census.lum, &fovea)?;
    let pixels = mapping::luminance_span(&census.lum, census.stats.min, census.stats.max);
    // The map pass computes each pixel's own luminance; the visibility analysis needs them.
    let lum = if config.visibility.any() {
        Some(census.lum)
    } else {
        drop(census.lum);
        None
    };
    let ppd = pixels_per_degree(&plan.view, plan.width, plan.height, size.0, size.1);
    let inputs = &counted.inputs;
    let mut ctx = EffectContext {
        config,
        rules: &rules,
        plan: &plan,
        inputs,
        ppd,
        pixels,
        curves: Default::default(),
        sequence: None,
    };
    let up = counted.upfront.as_ref();
    // Veil (eq 9-12): on the adaptation samples now, on every pixel before the map pass.
    let veil =
        veil::stage(&ctx, &mut fovea, &census.pixels, census.cells.as_ref(), up.map(|p| &p.veil))?;
    drop(census.cells);
    // Each sample's direct share where the normalisation made them differ (else the rules').
    let veil_direct =
        veil.veil.as_ref().filter(|v| v.uniform_direct().is_none()).map(|v| v.direct.clone());
    let veil_luminance = veil.veil.as_ref().map(|v| {
        let k = plan.coef;
        v.light
            .iter()
            .map(|c| k[0] * f64::from(c[0]) + k[1] * f64::from(c[1]) + k[2] * f64::from(c[2]))
            .collect()
    });
    // A sequence's adaptation state, which follows the eye's time course (crate::temporal).
    let (mut relevelled, mut adaptation_note) = (false, None);
    if let Adaptation::Follow(follow) = adaptation {
        let (fw, fh) = (fovea.width, fovea.height);
        let own = FovealLevels { width: fw, height: fh, luminance: fovea.luminance.clone() };
        let (state, note) = follow(&own)?;
        let FrameState { levels, histogram } = state;
        levels.validate().map_err(PipelineError::Sequence)?;
        histogram.validate().map_err(PipelineError::Sequence)?;
        if (levels.width, levels.height) != (fw, fh) {
            return Err(PipelineError::Sequence(format!(
                "the state's foveal grid is {}x{}, the picture's {fw}x{fh} (measured with other \
                 options or another view?)",
                levels.width, levels.height
            )));
        }
        relevelled = true;
        fovea.luminance = levels.luminance;
        ctx.sequence = Some((fovea.luminance.clone(), histogram.to_log_histogram()?));
        adaptation_note = Some(note);
    }
    let fovea = fovea;
    let mut picture = Picture::new(census.pixels);
    if let Some(v) = &veil.veil {
        picture.defer_veil(ctx.veil_pending(v, &fovea));
    }
    // Acuity (eq 15), from the adaptation (veil included), never the pixel.
    let (acuity, acuity_t) = acuity::stage(&ctx, &fovea, &mut picture, up.map(|p| &p.acuity))?;
    // Mesopic colour loss (eq 13).
    let (color, color_t) = colour::stage(&ctx, &fovea, &mut picture, up.map(|p| &p.color))?;
    picture.write_veil()?;
    let analysis_ms =
        counted.ms + veil.time.analysis_ms + acuity_t.analysis_ms + color_t.analysis_ms;
    then(
        Effected {
            rules: &rules,
            ctx: &ctx,
            plan: &plan,
            census: census.census,
            stats: census.stats,
            fovea: &fovea,
            counted: &counted,
            lum,
            veil_luminance,
            veil_direct,
            relevelled,
            adaptation_note,
            effects: EffectsPlan { veil: veil.decision, acuity, color },
            ms: [census.ms, fovea_ms, analysis_ms],
            effect_ms: [veil.time.effect_ms, acuity_t.effect_ms, color_t.effect_ms],
        },
        picture,
    )
}

/// `f`'s result and its time in milliseconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, ms_since(t))
}

/// `ms` plus the milliseconds spent writing the effect into the picture for a later stage.
fn plus(ms: Option<f64>, written: f64) -> Option<f64> {
    if written > 0.0 {
        Some(ms.unwrap_or(0.0) + written)
    } else {
        ms
    }
}

/// The report from what the stages returned; the decisions in the order they were made.
/// `written` is the time spent writing the veil and the blur into the picture for a later
/// stage, charged to each.
fn assemble(
    e: Effected<'_>,
    config: &Config,
    m: mapping::MappingStage,
    written: (f64, f64),
    map_ms: f64,
) -> Report {
    let timings = Timings {
        census: Some(e.ms[0]),
        fovea: Some(e.ms[1]),
        analysis: Some(e.ms[2]),
        veil: plus(e.effect_ms[0], written.0),
        acuity: plus(e.effect_ms[1], written.1),
        color: e.effect_ms[2],
        histogram: Some(m.ms),
        map: Some(map_ms),
        ..Timings::default()
    };
    let mut decisions: Vec<String> = e.census.repair_note().into_iter().collect();
    decisions.extend(default_view_note(e.plan));
    decisions.extend(e.adaptation_note.iter().map(|n| format!("adaptation: {n}")));
    let ef = &e.effects;
    for (name, d) in [("veil", &ef.veil), ("acuity", &ef.acuity), ("colour", &ef.color)] {
        decisions.push(format!("{name}: {}", d.reason));
    }
    decisions.extend(m.decisions);
    let contrast = ContrastReport::new(config, e.rules.compat, m.histogram.as_ref(), &m.choice);
    let table = m.histogram.as_ref().map_or_else(Vec::new, |hg| m.choice.mapping.table(hg));
    let rule = e.rules.auto_rule();
    let (plan, census) = (e.plan, &e.census);
    let veil_fraction = e.rules.veil.veil_fraction;
    let mut report = Report::assemble(
        plan,
        config,
        census,
        e.stats,
        e.effects,
        contrast,
        table,
        timings,
        decisions,
        rule,
        veil_fraction,
    );
    // The fixation cells the histogram counted, not counted again.
    let cells = e.counted.inputs.fixation_cell_count();
    report.fixations = config.fixations.as_ref().zip(cells).map(|(f, cells)| {
        report::FixationsReport { points: f.points.len(), cells, share: f.share }
    });
    report
}

/// The note on a view that was not given.
fn default_view_note(plan: &Plan) -> Option<String> {
    (plan.view_source == ViewSource::Default40).then(|| {
        format!(
            "no usable view in the picture or options: pcond's rule, {:.1}°x{:.1}° perspective",
            plan.view.horiz, plan.view.vert
        )
    })
}
