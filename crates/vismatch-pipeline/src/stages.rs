//! The three human-vision effects as the operator runs them (veil, acuity, colour, in the
//! paper's §6 order), and the paper mode's `auto` decisions, which need to run them where they
//! act to measure what they change.

use crate::analysis::{self, CellStats, Change, VeilCurves, VISIBLE_STEP_CODES};
use crate::census::coef_f32;
use crate::config::{Compat, Config, Contrast, DEFAULT_VEIL_OPENING};
use crate::display::IDENTITY;
use crate::effects::{EffectDecision, Prediction};
use crate::fovea::FovealImage;
use crate::operator::{
    build_histogram, choose_mapping, coef_norm, output_space, HistogramInputs, Mapping,
    PipelineError, PixelMap, Target,
};
use crate::report::{ms_since, ContrastReport};
use ndarray::Array3;
use std::time::Instant;
use vismatch_acuity::{AcuityBlur, AcuityFilter, LevelRule};
use vismatch_color::{Mesopic, MesopicPass, ScotopicModel};
use vismatch_glare::{VeilEdges, VeilParams, VeilSum, VeilWeight};
use vismatch_histogram::{DisplayRange, HistogramSpec, LogHistogram};
use vismatch_io::{ColorEncoding, Primaries};

/// What the effects need of the run, shared by the three.
pub(crate) struct EffectRun<'a> {
    pub(crate) config: &'a Config,
    pub(crate) coef: [f64; 3],
    pub(crate) display: DisplayRange,
    pub(crate) encoding: ColorEncoding,
    pub(crate) src_primaries: Primaries,
    pub(crate) inputs: &'a HistogramInputs,
    pub(crate) spec: &'a HistogramSpec,
    /// Pixels per degree on the foveal grid (for the blur).
    pub(crate) ppd: Vec<f64>,
}

impl EffectRun<'_> {
    /// The veil's constants for the mode.
    pub(crate) fn veil_params(&self) -> VeilParams {
        let mut params = match self.config.compat {
            Compat::Paper => VeilParams::PAPER,
            Compat::Pcond => VeilParams::PCOND,
        };
        params.weight = if self.config.veil_exact { VeilWeight::Exact } else { VeilWeight::Paper };
        params
    }

    /// How the veil sum is evaluated: grouped ([`DEFAULT_VEIL_OPENING`]) in the paper mode,
    /// every pair in the pcond mode, unless `veil_opening` says otherwise.
    pub(crate) fn veil_sum(&self) -> VeilSum {
        match (self.config.veil_opening, self.config.compat) {
            (Some(r), _) if r > 0.0 => VeilSum::Tree { opening: r },
            (Some(_), _) | (None, Compat::Pcond) => VeilSum::Direct,
            (None, Compat::Paper) => VeilSum::Tree { opening: DEFAULT_VEIL_OPENING },
        }
    }

    /// The foveal veil of `fovea` (eq 9).
    pub(crate) fn foveal_veil(
        &self,
        fovea: &FovealImage,
        colors: &[[f32; 3]],
    ) -> Result<FovealVeil, PipelineError> {
        let params = self.veil_params();
        Ok(vismatch_glare::veil_with(&fovea.direction, colors, &params, self.veil_sum())?)
    }

    /// The veil on the adaptation samples (eq 12), `veil` the foveal veil when the analysis
    /// has computed it already. Returns the foveal veil, which [`EffectRun::veil_pending`]
    /// interpolates to every pixel (eq 11).
    pub(crate) fn apply_veil(
        &self,
        fovea: &mut FovealImage,
        veil: Option<FovealVeil>,
    ) -> Result<FovealVeil, PipelineError> {
        let params = self.veil_params();
        let colors = fovea.colors();
        let veil = match veil {
            Some(v) => v,
            None => self.foveal_veil(fovea, &colors)?,
        };
        let adapted = vismatch_glare::adapt(&colors, &veil, &params)?;
        fovea.set_colors(&adapted, self.coef);
        Ok(veil)
    }

    /// The veil of eq 11 for every pixel, from the foveal `veil`, to be written into the
    /// picture ([`Picture::defer_veil`]).
    pub(crate) fn veil_pending<'v>(
        &self,
        veil: &'v [[f32; 3]],
        fovea: &FovealImage,
    ) -> PendingVeil<'v> {
        // pcond's `addveil` extrapolates beyond the outer samples; the paper mode holds them.
        let edges = match self.config.compat {
            Compat::Paper => VeilEdges::Clamp,
            Compat::Pcond => VeilEdges::Extrapolate,
        };
        PendingVeil { veil, fw: fovea.width, fh: fovea.height, params: self.veil_params(), edges }
    }

    /// The acuity filter (eq 15) from the adaptation (veil included), never the pixel: the
    /// mip-map as a per-pixel filter (it runs inside the map pass), or the exact Gaussian's
    /// output.
    pub(crate) fn blur<'p>(
        &'p self,
        fovea: &'p FovealImage,
        pixels: &Array3<f32>,
    ) -> Result<Blur<'p>, PipelineError> {
        let rule = match self.config.compat {
            Compat::Paper => LevelRule::Paper,
            Compat::Pcond => LevelRule::Pcond,
        };
        let (la, ppd, fw, fh) = (&fovea.luminance, &self.ppd, fovea.width, fovea.height);
        Ok(if self.config.acuity_exact {
            Blur::Exact(vismatch_acuity::blur_to_acuity_using(
                pixels.view(),
                la,
                ppd,
                fw,
                fh,
                rule,
                AcuityFilter::ExactGaussian,
            )?)
        } else {
            Blur::MipMap(AcuityBlur::new(pixels.view(), la, ppd, fw, fh, rule)?)
        })
    }

    /// Mesopic colour loss (eq 13) one pixel at a time, for a `rows` × `cols` picture.
    pub(crate) fn mesopic<'p>(
        &self,
        fovea: &'p FovealImage,
        rows: usize,
        cols: usize,
    ) -> Result<MesopicPass<'p>, PipelineError> {
        let (m, to_xyz) = match (self.config.compat, self.encoding) {
            (Compat::Paper, ColorEncoding::Xyz) => (Mesopic::paper(), IDENTITY),
            (Compat::Pcond, ColorEncoding::Xyz) => {
                (Mesopic { scotopic: ScotopicModel::XyzPcond, ..Mesopic::pcond() }, IDENTITY)
            }
            (compat, _) => {
                let m = if compat == Compat::Paper { Mesopic::paper() } else { Mesopic::pcond() };
                (m, vismatch_color::rgb_to_xyz(&self.src_primaries)?)
            }
        };
        Ok(MesopicPass::new(
            self.coef,
            &to_xyz,
            Some((&fovea.luminance, fovea.width, fovea.height)),
            &m,
            cols,
            rows,
        )?)
    }

    /// The tone curve the run would use with adaptation samples `la`: what the analysis maps
    /// its predictions through.
    fn mapping_for(&self, la: &[f64]) -> Result<Mapping, PipelineError> {
        let hg: Option<LogHistogram> = match &self.config.precomputed_histogram {
            Some(rows) => Some(LogHistogram::from_precomputed(rows, self.spec)?),
            None => build_histogram(la, self.inputs, self.spec)?,
        };
        let Some(hg) = hg else { return Ok(Mapping::Black) };
        let mut contrast = ContrastReport::new(Contrast::Human, self.config.compat, 0);
        let mut discard = Vec::new();
        choose_mapping(&hg, self.config, &self.display, self.coef, &mut contrast, &mut discard)
    }

    /// The output path to 8-bit sRGB for `mapping` (whatever the run's own target).
    fn srgb<'m>(&self, mapping: &'m Mapping) -> Result<PixelMap<'m>, PipelineError> {
        let (m, _, lum_out) = output_space(self.encoding, self.src_primaries, Target::Srgb)?;
        Ok(PixelMap::new(mapping, &self.display, self.coef, &m, lum_out, Target::Srgb))
    }

    /// The coefficients as the per-pixel luminance uses them.
    fn coef_f32(&self) -> [f32; 3] {
        coef_f32(self.coef)
    }
}

/// Foveal grids with at least this many samples (128×128: views wider than about 128°, such
/// as fisheyes and panoramas) decide the veil from [`vismatch_glare::veil_estimate`] first, and
/// compute the exact sum only when the estimate cannot decide. Measured in release builds on
/// the development machine (2 cores, loaded by other builds): the estimate took 57% of the
/// exact sum's time on a 42×31 grid, 31% on 83×62 and 15% on 180×180. Below this size the
/// exact sum is at most a few hundred milliseconds and the estimate's ±5% allowance would push
/// borderline scenes to the exact sum anyway (a 170×20 strip: estimate 1.09 codes, exact
/// 0.62), so it would mostly add its cost; above it, a skip saves seconds.
pub(crate) const ESTIMATE_MIN_SAMPLES: usize = 16_384;

/// What the census pass gathers for [`decide_veil`] on a `fw` × `fh` foveal grid.
pub(crate) fn cell_grid(
    encoding: ColorEncoding,
    src_primaries: Primaries,
    coef: [f64; 3],
    (fw, fh): (usize, usize),
) -> Result<analysis::CellGrid, PipelineError> {
    let (to_srgb, _, _) = output_space(encoding, src_primaries, Target::Srgb)?;
    Ok(analysis::CellGrid { fw, fh, to_srgb, k: coef_norm(coef) })
}

/// The paper mode's `auto` veil decision ([`crate::analysis::predict_veil`]), and the exact
/// foveal veil when it was computed, for the veil stage to reuse. On large grids the estimate
/// decides when it can: a skip when even the veil 5% larger is invisible, an apply when even
/// 5% smaller it is visible. `stats` are the picture's cell statistics, gathered by the
/// census pass ([`crate::analysis::luminances_with_cells`] with [`cell_grid`]).
pub(crate) fn decide_veil(
    run: &EffectRun<'_>,
    fovea: &FovealImage,
    stats: &CellStats,
) -> Result<(EffectDecision, Option<FovealVeil>), PipelineError> {
    let params = run.veil_params();
    let colors = fovea.colors();
    let off = run.mapping_for(&fovea.luminance)?;
    let predict = |veil: &[[f32; 3]], spread: f64| -> Result<_, PipelineError> {
        let adapted = vismatch_glare::adapt(&colors, veil, &params)?;
        let mut veiled = fovea.clone();
        veiled.set_colors(&adapted, run.coef);
        let on = run.mapping_for(&veiled.luminance)?;
        let curves = VeilCurves { off: run.srgb(&off)?, on: run.srgb(&on)? };
        Ok(analysis::predict_veil(
            fovea,
            stats,
            veil,
            spread,
            run.coef,
            params.direct_fraction,
            &curves,
            &run.display,
        ))
    };
    // The estimate pays off only against the O(n²) sum: the grouped sum (the default) is as
    // fast as the estimate on large grids, within its own stated error, and is kept for the
    // veil stage, so it decides directly.
    if fovea.luminance.len() >= ESTIMATE_MIN_SAMPLES && run.veil_sum() == VeilSum::Direct {
        let est = vismatch_glare::veil_estimate(
            &fovea.direction,
            &colors,
            fovea.width,
            fovea.height,
            &params,
        )?;
        let p = predict(&est, vismatch_glare::ESTIMATE_ERROR)?;
        if p.high <= VISIBLE_STEP_CODES {
            return Ok((analysis::veil_decision(&p, false, true), None));
        }
        if p.low > VISIBLE_STEP_CODES {
            return Ok((analysis::veil_decision(&p, true, true), None));
        }
    }
    let veil = run.foveal_veil(fovea, &colors)?;
    let p = predict(&veil, 0.0)?;
    let applied = p.high > VISIBLE_STEP_CODES;
    Ok((analysis::veil_decision(&p, applied, false), Some(veil)))
}

/// The veil of each foveal sample, row-major.
pub(crate) type FovealVeil = Vec<[f32; 3]>;

/// The acuity filter as [`EffectRun::blur`] gives it.
pub(crate) enum Blur<'p> {
    /// The mip-map, one pixel at a time: it runs inside the map pass (or is written into the
    /// picture when a later stage must read the blurred picture).
    MipMap(AcuityBlur<'p>),
    /// The exact Gaussian's output (the reference filter: a second picture).
    Exact(Array3<f32>),
}

impl Blur<'_> {
    /// The blur of row `y`: the blurred value of column `x` whose value is `px`.
    fn row(&self, y: usize) -> impl Fn(usize, [f32; 3]) -> [f32; 3] + '_ {
        let row = match self {
            Blur::MipMap(b) => Some(b.row(y)),
            Blur::Exact(_) => None,
        };
        move |x, px| match (self, row) {
            (Blur::MipMap(b), Some(r)) => b.pixel(r, x, px),
            (Blur::Exact(a), _) => [a[[y, x, 0]], a[[y, x, 1]], a[[y, x, 2]]],
            (Blur::MipMap(_), None) => px,
        }
    }
}

/// The picture between the census and the map pass, with the effects that have been decided
/// but not yet written into it. The mip-map blur (eq 15) and the colour loss (eq 13) are
/// per-pixel functions of the picture as it is, so the map pass applies them on its way
/// ([`crate::operator::map_fused`]) instead of each writing a full picture first; the veil
/// (eq 11) waits until a stage reads the picture (the blur reads the veiled picture) or the map
/// pass is about to run, and is written then in a pass of its own (faster than in the map
/// loop, measured: see `Pending` in the operator). A stage that must read the
/// picture with the effects in it asks for [`Picture::written`].
pub(crate) struct Picture<'p> {
    pixels: Array3<f32>,
    veil: Option<PendingVeil<'p>>,
    blur: Option<AcuityBlur<'p>>,
    color: Option<MesopicPass<'p>>,
    /// Milliseconds spent writing a pending veil and blur into the picture.
    pub(crate) written_ms: (f64, f64),
}

impl<'p> Picture<'p> {
    pub(crate) fn new(pixels: Array3<f32>) -> Self {
        Picture { pixels, veil: None, blur: None, color: None, written_ms: (0.0, 0.0) }
    }

    /// The veil, to be written when a stage reads the picture or before the map pass.
    pub(crate) fn defer_veil(&mut self, veil: PendingVeil<'p>) {
        self.veil = Some(veil);
    }

    /// Writes a pending veil into the picture (eq 11), timed under the veil.
    pub(crate) fn write_veil(&mut self) -> Result<(), PipelineError> {
        if let Some(v) = self.veil.take() {
            let t = Instant::now();
            vismatch_glare::apply_to_picture_with(
                &mut self.pixels,
                v.veil,
                v.fw,
                v.fh,
                &v.params,
                v.edges,
            )?;
            self.written_ms.0 += ms_since(t);
        }
        Ok(())
    }

    /// The picture with every decided effect written into it.
    pub(crate) fn written(&mut self) -> Result<&mut Array3<f32>, PipelineError> {
        self.write_veil()?;
        if let Some(blur) = self.blur.take() {
            let t = Instant::now();
            blur.apply_in_place(&mut self.pixels);
            self.written_ms.1 += ms_since(t);
        }
        // Colour is the last effect; no stage reads the picture after it but the map pass.
        debug_assert!(self.color.is_none(), "nothing reads the picture after the colour stage");
        Ok(&mut self.pixels)
    }

    /// Keeps the blur `b` (made from [`Picture::written`]'s pixels) for the map pass, or writes
    /// the exact filter's output.
    fn keep_blur(&mut self, b: Blur<'p>) {
        match b {
            Blur::MipMap(b) => self.blur = Some(b),
            Blur::Exact(a) => self.pixels = a,
        }
    }

    /// The pixels, with the veil written, and the effects the map pass still has to apply.
    pub(crate) fn into_parts(mut self) -> Result<(Array3<f32>, Deferred<'p>), PipelineError> {
        self.write_veil()?;
        Ok((self.pixels, Deferred { blur: self.blur, color: self.color }))
    }
}

/// The effects [`Picture::into_parts`] leaves for the map pass.
pub(crate) struct Deferred<'p> {
    pub(crate) blur: Option<AcuityBlur<'p>>,
    pub(crate) color: Option<MesopicPass<'p>>,
}

/// The veil decided for every pixel (eq 11), as [`vismatch_glare::apply_to_picture_with`]
/// takes it.
pub(crate) struct PendingVeil<'v> {
    veil: &'v [[f32; 3]],
    fw: usize,
    fh: usize,
    params: VeilParams,
    edges: VeilEdges,
}

/// Timings of a trial: time spent deciding, and time of the effect itself when it is kept.
#[derive(Default)]
pub(crate) struct TrialTime {
    pub(crate) analysis_ms: f64,
    pub(crate) effect_ms: Option<f64>,
}

/// Said of figures measured on some rows only.
fn sampled_note(sampled: bool) -> String {
    if sampled {
        format!(", measured on every {}th row", analysis::MEASURE_ROW_STRIDE)
    } else {
        String::new()
    }
}

fn percent(part: usize, whole: usize) -> f64 {
    100.0 * part as f64 / whole.max(1) as f64
}

/// The acuity filter as asked (`on`, or pcond's plan): made from the picture with the veil
/// written, kept for the map pass.
pub(crate) fn acuity_on<'p>(
    run: &'p EffectRun<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
) -> Result<f64, PipelineError> {
    let pixels = picture.written()?;
    let t = Instant::now();
    let b = run.blur(fovea, pixels)?;
    picture.keep_blur(b);
    Ok(ms_since(t))
}

/// Acuity in the paper mode: `on` and `off` as asked; `auto` runs the blur only if the eye's
/// acuity falls below the picture's Nyquist limit somewhere (eq 15 against ppd/2), measures what
/// it changes in the output, and keeps it when that is visible. The effect's time is that of
/// preparing the filter (the pyramid); its per-pixel part runs in the map pass.
pub(crate) fn acuity_paper<'p>(
    run: &'p EffectRun<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
    time: &mut TrialTime,
) -> Result<EffectDecision, PipelineError> {
    if let Some(d) = EffectDecision::forced(run.config.acuity) {
        if d.applied {
            time.effect_ms = Some(acuity_on(run, fovea, picture)?);
        }
        return Ok(d);
    }
    let t = Instant::now();
    let sizes = vismatch_acuity::blur_sizes(&fovea.luminance, &run.ppd, fovea.width, fovea.height)?;
    let (k, size) =
        sizes
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0f64), |a, (k, s)| if s > a.1 { (k, s) } else { a });
    let la = fovea.luminance[k];
    let (r, nyquist) = (vismatch_acuity::acuity(la).get(), run.ppd[k] / 2.0);
    let needing = sizes.iter().filter(|&&s| s > 1.0).count();
    if size <= 1.0 {
        time.analysis_ms += ms_since(t);
        let reason = format!(
            "skipped: even at the darkest adaptation, {la:.3e} cd/m², the eye resolves \
             {r:.1} cycles/° (eq 15), at least the picture's Nyquist limit of {nyquist:.1} \
             cycles/° (half its {:.1} pixels/°): no pixel would be blurred",
            run.ppd[k]
        );
        return Ok(EffectDecision::auto(false, reason, Prediction::new(0.0, 0.0)));
    }
    let written_before = picture.written_ms.0;
    let pixels = picture.written()?;
    let tb = Instant::now();
    let blur = run.blur(fovea, pixels)?;
    let blur_ms = ms_since(tb);
    let mapping = run.mapping_for(&fovea.luminance)?;
    let (change, sampled) =
        analysis::measure(pixels, |y| blur.row(y), &run.srgb(&mapping)?, run.coef_f32());
    let total_ms = ms_since(t);
    let applied = change.max_codes > VISIBLE_STEP_CODES;
    let (view_share, visible) =
        (percent(needing, sizes.len()), percent(change.over, pixels.len() / 3));
    let jnd = analysis::display_jnd_codes(change.at_value, &run.display);
    let reason = format!(
        "{}: the eye resolves only {r:.1} cycles/° at {la:.3e} cd/m² (eq 15), under the \
         picture's Nyquist limit of {nyquist:.1} cycles/°, on {view_share:.1}% of the view; \
         the blur changes the picture by up to {:.2} code values, {} the visibility threshold \
         of {VISIBLE_STEP_CODES} (on {visible:.2}% of the pixels{}; the display's JND there is \
         {jnd:.1} codes)",
        if applied { "applied" } else { "skipped" },
        change.max_codes,
        if applied { "over" } else { "within" },
        sampled_note(sampled),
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

/// Mesopic colour loss as asked (`on`, or pcond's plan): kept for the map pass, which applies
/// it after the veil and the blur.
pub(crate) fn color_on<'p>(
    run: &EffectRun<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
) -> Result<f64, PipelineError> {
    let t = Instant::now();
    let (h, w, _) = picture.pixels.dim();
    picture.color = Some(run.mesopic(fovea, h, w)?);
    Ok(ms_since(t))
}

/// Colour in the paper mode: `auto` runs the mesopic ramp only if some adaptation sample is
/// below the top of the mesopic range (§5.2), measures its change and keeps it when visible.
pub(crate) fn color_paper<'p>(
    run: &EffectRun<'_>,
    fovea: &'p FovealImage,
    picture: &mut Picture<'p>,
    time: &mut TrialTime,
) -> Result<EffectDecision, PipelineError> {
    if let Some(d) = EffectDecision::forced(run.config.color) {
        if d.applied {
            time.effect_ms = Some(color_on(run, fovea, picture)?);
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
    let pass = run.mesopic(fovea, h, w)?;
    let color_ms = ms_since(tc);
    let mapping = run.mapping_for(&fovea.luminance)?;
    let (change, sampled): (Change, bool) = analysis::measure(
        pixels,
        |y| {
            let row = pass.row(y);
            move |x, px| pass.pixel(row, x, px)
        },
        &run.srgb(&mapping)?,
        run.coef_f32(),
    );
    let applied = change.max_codes > VISIBLE_STEP_CODES;
    let (view_share, visible) =
        (percent(below, fovea.luminance.len()), percent(change.over, pixels.len() / 3));
    let jnd = analysis::display_jnd_codes(change.at_value, &run.display);
    let reason = format!(
        "{}: {view_share:.1}% of the adaptation samples are below the photopic {top} cd/m² \
         (down to {darkest:.3e} cd/m²); the colour loss changes the picture by up to {:.2} \
         code values, {} the visibility threshold of {VISIBLE_STEP_CODES} (on {visible:.2}% \
         of the pixels{}; the display's JND there is {jnd:.1} codes)",
        if applied { "applied" } else { "skipped" },
        change.max_codes,
        if applied { "over" } else { "within" },
        sampled_note(sampled),
    );
    if applied {
        picture.color = Some(pass);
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

/// The paper mode's veil: forced, or [`decide_veil`] from the census pass's cell statistics
/// (gathered here from `pixels` if the census pass did not). Returns the decision and the
/// foveal veil when the analysis computed it.
pub(crate) fn veil_paper(
    run: &EffectRun<'_>,
    fovea: &FovealImage,
    pixels: &Array3<f32>,
    cells: Option<&CellStats>,
    time: &mut TrialTime,
) -> Result<(EffectDecision, Option<FovealVeil>), PipelineError> {
    if let Some(d) = EffectDecision::forced(run.config.veil) {
        return Ok((d, None));
    }
    let t = Instant::now();
    let gathered;
    let stats = match cells {
        Some(stats) => stats,
        None => {
            let grid =
                cell_grid(run.encoding, run.src_primaries, run.coef, (fovea.width, fovea.height))?;
            gathered = analysis::luminances_with_cells(pixels, run.coef, &grid).1;
            &gathered
        }
    };
    let (d, veil) = decide_veil(run, fovea, stats)?;
    time.analysis_ms += ms_since(t);
    Ok((d, veil))
}
