//! The operator in the order it runs (paper §6, DESIGN §1): census, view,
//! foveal image, histogram, adjustment (or the linear operator), and one
//! fused per-pixel pass that maps luminance, converts colour and clips gamut.

use crate::analysis;
use crate::census::{self, Census};
use crate::config::Effect;
use crate::config::{Compat, Config, ConfigError, Contrast};
use crate::display::{self, ColorError, Mat3, IDENTITY};
use crate::effects::{self, EffectsPlan, SceneFacts};
use crate::fovea::{foveal_size_at, FoveaFilter, FoveaRule, FovealImage};
use crate::lut::PixelScale;
use crate::num::{floor_index, to_f32};
use crate::points::{PcondPointSampler, PCOND_POINTS_PER_FOVEAL_SAMPLE};
use crate::report::{
    ms_since, ContrastReport, DisplayReport, FoveaReport, InputReport, LuminanceReport, Report,
    Timings,
};
use crate::stages::{self, EffectRun, Picture, TrialTime};
use crate::view::{default_view, View, ViewError, ViewOptions, ViewSource};
use ndarray::{Array3, Axis};
use rayon::prelude::*;
use std::time::Instant;
use vismatch_acuity::AcuityBlur;
use vismatch_color::MesopicPass;
use vismatch_histogram::{
    self as hist, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalCumulative,
    HistogramBuilder, HistogramSpec, LinearOperator, LogHistogram, StopRule, ToneCurve,
};
use vismatch_io::{ColorEncoding, HdrPicture, Primaries};

/// RADIANCE's luminous efficacy of its white, lm/W (`WHTEFFICACY`).
pub const WHITE_EFFICACY: f64 = 179.0;

/// Where the mapped picture goes, which decides its colour space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// 8/16-bit sRGB files: linear sRGB primaries, gamut-clipped to [0, 1]
    /// (the writer applies the transfer function).
    Srgb,
    /// Floating-point files (.hdr, .exr, .pfm): display-relative values in the
    /// picture's own RGB primaries, or RADIANCE's for XYZ pictures, like pcond.
    Native,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// A bad setting.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A bad view (header or options).
    #[error("view: {0}")]
    View(#[from] ViewError),
    /// Unusable primaries.
    #[error(transparent)]
    Color(#[from] ColorError),
    /// Strict mode found pixels that are not finite and non-negative.
    #[error("{nonfinite} non-finite and {negative} negative pixels (refused by --strict)")]
    BadPixels {
        /// Count of NaN/infinite pixels.
        nonfinite: u64,
        /// Count of negative pixels.
        negative: u64,
    },
    /// The histogram stage refused its input.
    #[error("histogram: {0}")]
    Histogram(#[from] hist::HistogramError),
    /// The veil stage refused its input.
    #[error("veil: {0}")]
    Glare(#[from] vismatch_glare::GlareError),
    /// The acuity stage refused its input.
    #[error("acuity: {0}")]
    Acuity(#[from] vismatch_acuity::AcuityError),
    /// The colour stage refused its input.
    #[error("colour: {0}")]
    Mesopic(#[from] vismatch_color::ColorError),
}

/// The mapped picture and its report.
#[derive(Debug)]
pub struct Rendered {
    /// Display values, shape (rows, columns, 3), in the target's colour space.
    pub pixels: Array3<f32>,
    /// The primaries of `pixels`.
    pub primaries: Primaries,
    /// The view used (for output headers).
    pub view: View,
    /// What happened.
    pub report: Report,
}

/// Options of a run that are not about the picture's look.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Refuse pictures with NaN, infinite or negative pixels.
    pub strict: bool,
}

/// The world-to-display luminance mapping that was chosen.
#[derive(Clone, Debug)]
pub enum Mapping {
    /// The histogram-adjusted curve (eq 4 under a ceiling).
    Histogram(ToneCurve),
    /// The linear operator (DESIGN §1.11).
    Linear(LinearOperator),
    /// Nothing in the picture is above the visibility floor.
    Black,
}

impl Mapping {
    /// Display luminance for the mapping table: clamped to the display.
    pub fn display_luminance(&self, lw: f64) -> f64 {
        match self {
            Mapping::Histogram(c) => c.display_luminance(lw),
            Mapping::Linear(l) => l.display_luminance(lw),
            Mapping::Black => 0.0,
        }
    }

    /// Display-relative value of a pixel of world luminance `lw` (DESIGN §1.10).
    #[inline]
    pub fn display_value(&self, lw: f64, ld_min: f64, ld_max: f64) -> f64 {
        match self {
            // pcond's display model: the black level Ldmin adds to every value.
            Mapping::Histogram(c) => (c.display_luminance(lw) - ld_min) / (ld_max - ld_min),
            // pcond's linear operator scales without offset or clamp; the
            // display encoding clips what does not fit.
            Mapping::Linear(l) => l.display_luminance_unclamped(lw) / ld_max,
            Mapping::Black => 0.0,
        }
    }
}

/// cd/m² per raw unit of R, G, B for this picture.
pub fn luminance_coefficients(pic: &HdrPicture, config: &Config) -> [f64; 3] {
    let info = &pic.info;
    let exposure =
        if info.exposure.is_finite() && info.exposure > 0.0 { info.exposure } else { 1.0 };
    match info.encoding {
        ColorEncoding::Xyz => {
            let k = config.luminance_scale.unwrap_or(1.0);
            [0.0, k / exposure, 0.0]
        }
        _ => {
            let k = config.luminance_scale.unwrap_or(WHITE_EFFICACY);
            let y = info
                .primaries
                .and_then(display::luminance_weights)
                .or_else(|| display::luminance_weights(Primaries::RADIANCE))
                .unwrap_or([0.265, 0.670, 0.065]);
            y.map(|c| c * k / exposure)
        }
    }
}

/// Resolve the view of the picture from its header and the configuration.
fn resolve_view(pic: &HdrPicture, config: &Config) -> Result<(View, ViewSource), ViewError> {
    let mut opts = ViewOptions::default();
    if let Some(v) = &pic.info.view {
        // A header view RADIANCE itself could not parse is no view at all,
        // as in pcond (its `sscanview` skips what it does not know).
        if opts.merge(v).is_err() {
            opts = ViewOptions::default();
        }
    }
    if let Some(v) = &config.view {
        opts.merge(v)?;
    }
    let (w, h) = (pic.width(), pic.height());
    let aspect = if pic.info.pixel_aspect.is_finite() && pic.info.pixel_aspect > 0.0 {
        pic.info.pixel_aspect
    } else {
        1.0
    };
    Ok(match View::resolve(&opts, config.projection, config.fov, w, h, aspect)? {
        Some(v) => (v, ViewSource::Given),
        None => (default_view(w, h, aspect), ViewSource::Default40),
    })
}

/// Run the operator on `pic`, consuming it (pixels are mapped in place).
pub fn run(
    pic: HdrPicture,
    config: &Config,
    target: Target,
    opts: RunOptions,
) -> Result<Rendered, PipelineError> {
    config.validate()?;
    let display = DisplayRange::new(config.display_max, config.display_range)?;
    let mut timings = Timings::default();
    let mut decisions = Vec::new();
    let (w, h) = (pic.width(), pic.height());
    let format = pic.info.format.name();
    let encoding = pic.info.encoding;
    let src_primaries = pic.info.primaries.unwrap_or(Primaries::RADIANCE);
    let scan_order = pic.info.scan_order;
    let has_primaries_line = pic.info.primaries.is_some();

    // Census and repair of bad pixels; per-pixel luminance, the luminance statistics of the
    // report and, for the paper mode's `auto` veil, the cell statistics its decision reads,
    // all in the census pass.
    let t = Instant::now();
    let coef = luminance_coefficients(&pic, config);
    let (view, view_source) = resolve_view(&pic, config)?;
    let mut pixels = pic.pixels;
    if !pixels.is_standard_layout() {
        // Every pass below reads rows as flat slices.
        pixels = pixels.as_standard_layout().into_owned();
    }
    let census: Census = if opts.strict {
        let c = census::census(pixels.view());
        if !c.is_clean() {
            return Err(PipelineError::BadPixels {
                nonfinite: c.nonfinite_pixels,
                negative: c.negative_pixels,
            });
        }
        c
    } else {
        census::repair(&mut pixels)
    };
    if !census.is_clean() {
        decisions.push(format!(
            "repaired {} non-finite and {} negative pixels (NaN, -inf and negatives to 0, \
             +inf to the channel's largest finite value)",
            census.nonfinite_pixels, census.negative_pixels
        ));
    }
    let rule = match config.compat {
        Compat::Paper => FoveaRule::Paper,
        Compat::Pcond => FoveaRule::Pcond,
    };
    let fsize = foveal_size_at(&view, w, h, rule, config.fovea_deg);
    let (lum, cells) = if config.compat == Compat::Paper && config.veil == Effect::Auto {
        let grid = stages::cell_grid(encoding, src_primaries, coef, fsize)?;
        let (lum, cells) = analysis::luminances_with_cells(&pixels, coef, &grid);
        (lum, Some(cells))
    } else {
        (census::luminances(pixels.view(), coef), None)
    };
    // Statistics describe the picture as read.
    let stats = census::stats(&lum);
    timings.census = Some(ms_since(t));
    if view_source == ViewSource::Default40 {
        decisions.push(format!(
            "no usable view in the picture or options: pcond's rule, {:.1}°x{:.1}° perspective",
            view.horiz, view.vert
        ));
    }

    // Foveal image (eq 1).
    let t = Instant::now();
    let filter = match config.compat {
        Compat::Paper => FoveaFilter::AreaWeighted,
        Compat::Pcond => FoveaFilter::Pfilt,
    };
    let fovea = FovealImage::with_filter(pixels.view(), &view, fsize, coef, filter);
    timings.fovea = Some(ms_since(t));

    // What the histogram counts, before any effect: pcond's point samples
    // (drawn from the picture as read), centre weights and fixation cells.
    let t = Instant::now();
    let spec = match config.compat {
        Compat::Paper => HistogramSpec { bins: config.bins, ..HistogramSpec::paper() },
        Compat::Pcond => HistogramSpec { bins: config.bins, ..HistogramSpec::pcond() },
    };
    let mut sampler = PcondPointSampler::new();
    let n_points = PCOND_POINTS_PER_FOVEAL_SAMPLE * fovea.luminance.len();
    let points = match config.compat {
        Compat::Paper => Vec::new(),
        Compat::Pcond => sampler.draw(&lum, w, h, scan_order, n_points),
    };
    let inputs = HistogramInputs {
        weights: sample_weights(fovea.width, fovea.height, config.center_weighted),
        points,
        fixation_cells: config
            .fixations
            .as_ref()
            .map(|f| (f.share, fixation_cells(&f.points, w, h, fovea.width, fovea.height))),
    };
    let mut fovea = fovea;

    // Which effects to simulate, and the effects themselves, in the paper's
    // order. pcond's mode decides all three from the histogram before the veil
    // (pcond's order: `comphist`, then `check2do`); the paper mode decides each
    // by what it would visibly change, just before it would run.
    let prelim = build_histogram(&fovea.luminance, &inputs, &spec)?;
    let pcond_plan = (config.compat == Compat::Pcond).then(|| {
        let facts = scene_facts(prelim.as_ref(), &view, w, h, config.compat);
        effects::plan(config.veil, config.acuity, config.color, &facts)
    });
    let pcond_veil = pcond_plan.as_ref().is_some_and(|p| p.veil.applied);
    let veiled_points = pcond_veil.then(|| {
        // pcond recomputes its histogram after the veil with fresh point samples of the
        // picture as read, continuing its random stream (`compveil` → `comphist`): drawn now,
        // while the luminances as read are at hand.
        sampler.draw(&lum, w, h, scan_order, n_points)
    });
    // Nothing further reads the luminances as read: the map pass computes each pixel's own.
    drop(lum);
    let mut time = TrialTime { analysis_ms: ms_since(t), effect_ms: None };
    let ppd = pixels_per_degree_grid(&view, w, h, fovea.width, fovea.height);
    let run = EffectRun {
        config,
        coef,
        display,
        encoding,
        src_primaries,
        inputs: &inputs,
        spec: &spec,
        ppd,
    };
    // Veil (eq 9-12): on the foveal adaptation samples now; on every pixel in the map pass.
    let (veil_d, foveal_veil) = match &pcond_plan {
        Some(p) => (p.veil.clone(), None),
        None => stages::veil_paper(&run, &fovea, &pixels, cells.as_ref(), &mut time)?,
    };
    drop(cells);
    decisions.push(format!("veil: {}", veil_d.reason));
    let veil = if veil_d.applied {
        let t = Instant::now();
        let v = run.apply_veil(&mut fovea, foveal_veil)?;
        timings.veil = Some(ms_since(t));
        Some(v)
    } else {
        None
    };
    let fovea = fovea;
    let mut picture = Picture::new(pixels);
    if let Some(v) = &veil {
        picture.defer_veil(run.veil_pending(v, &fovea));
    }
    // Acuity (eq 15), from the adaptation (veil included), never the pixel.
    let acuity_d = match &pcond_plan {
        Some(p) => {
            if p.acuity.applied {
                timings.acuity = Some(stages::acuity_on(&run, &fovea, &mut picture)?);
            }
            p.acuity.clone()
        }
        None => {
            let mut at = TrialTime::default();
            let d = stages::acuity_paper(&run, &fovea, &mut picture, &mut at)?;
            time.analysis_ms += at.analysis_ms;
            timings.acuity = at.effect_ms;
            d
        }
    };
    decisions.push(format!("acuity: {}", acuity_d.reason));
    // Mesopic colour loss (eq 13).
    let color_d = match &pcond_plan {
        Some(p) => {
            if p.color.applied {
                timings.color = Some(stages::color_on(&run, &fovea, &mut picture)?);
            }
            p.color.clone()
        }
        None => {
            let mut ct = TrialTime::default();
            let d = stages::color_paper(&run, &fovea, &mut picture, &mut ct)?;
            time.analysis_ms += ct.analysis_ms;
            timings.color = ct.effect_ms;
            d
        }
    };
    decisions.push(format!("colour: {}", color_d.reason));
    timings.analysis = Some(time.analysis_ms);
    let plan = EffectsPlan { veil: veil_d, acuity: acuity_d, color: color_d };
    // The veil's own pass over the picture (if no stage has needed it written yet), and any
    // writing of a pending effect for a later stage to read, are the effect's time.
    picture.write_veil()?;
    let (veil_written, blur_written) = picture.written_ms;
    if veil_written > 0.0 {
        timings.veil = Some(timings.veil.unwrap_or(0.0) + veil_written);
    }
    if blur_written > 0.0 {
        timings.acuity = Some(timings.acuity.unwrap_or(0.0) + blur_written);
    }
    let veiled_inputs = veiled_points.map(|points| HistogramInputs { points, ..inputs.clone() });
    let final_inputs = veiled_inputs.as_ref().unwrap_or(&inputs);

    // Histogram of the adaptation luminances (§4.2), veil included.
    let t = Instant::now();
    let histogram = if let Some(rows) = &config.precomputed_histogram {
        decisions.push(format!("histogram: {} precomputed bins given", rows.len()));
        Some(LogHistogram::from_precomputed(rows, &spec)?)
    } else if plan.veil.applied {
        build_histogram(&fovea.luminance, final_inputs, &spec)?
    } else {
        prelim
    };
    let mut contrast = ContrastReport::new(config.contrast, config.compat, config.bins);
    let (mapping, table) = match &histogram {
        Some(hg) => {
            contrast.histogram_range = [hg.bw_min().exp(), hg.bw_max().exp()];
            let mapping =
                choose_mapping(hg, config, &display, coef, &mut contrast, &mut decisions)?;
            let table: Vec<[f64; 2]> = (0..hg.bins())
                .map(|i| {
                    let lw = hg.bin_center(i).exp();
                    [lw, mapping.display_luminance(lw)]
                })
                .collect();
            (mapping, table)
        }
        None => {
            // Below the visibility floor, or (pcond's rules) all above its 10⁷ cd/m² top.
            decisions.push(
                "no sample lies inside the histogram's range (above its visibility floor and, \
                 under pcond's rules, below its 1e7 cd/m² top): the picture is black"
                    .to_string(),
            );
            contrast.operator = "black";
            (Mapping::Black, Vec::new())
        }
    };
    if let Mapping::Linear(op) = &mapping {
        contrast.operator = "linear";
        contrast.linear_scale = Some(op.scale());
    }
    timings.histogram = Some(ms_since(t));

    // The fused per-pixel pass.
    let t = Instant::now();
    // pcond converts to its output primaries and clips the gamut (`matscan`) whenever the
    // input is XYZ, has a PRIMARIES= line (even the standard one: pcond compares pointers,
    // and reads the header after choosing its output primaries) or -p is given.
    let pcond_matscan = config.compat == Compat::Pcond
        && target == Target::Native
        && (has_primaries_line
            || encoding == ColorEncoding::Xyz
            || config.output_primaries.is_some());
    let (matrix, out_primaries, lum_out) = match (target, config.output_primaries) {
        (Target::Native, Some(dest)) => {
            let m = display::conversion(encoding, src_primaries, dest)?;
            let y = display::luminance_weights(dest).ok_or(ColorError::Degenerate(dest))?;
            (m, dest, y.map(to_f32))
        }
        (Target::Native, None) if pcond_matscan => {
            let dest = Primaries::RADIANCE;
            (display::conversion(encoding, src_primaries, dest)?, dest, [0.0; 3])
        }
        _ => output_space(encoding, src_primaries, target)?,
    };
    let clip = match target {
        Target::Srgb => GamutClip::TowardGrey(lum_out),
        Target::Native if pcond_matscan => GamutClip::PcondGreypoint,
        Target::Native => GamutClip::None,
    };
    let scale = PixelScale::new(&mapping, &display, coef_norm(coef), config.map_exact);
    let (mut pixels, deferred) = picture.into_parts()?;
    let pending = Pending { blur: deferred.blur.as_ref(), color: deferred.color.as_ref() };
    map_fused(&mut pixels, &pending, census::coef_f32(coef), &scale, &matrix, clip);
    timings.map = Some(ms_since(t));
    let report = Report {
        input: InputReport {
            path: String::new(),
            width: w,
            height: h,
            format,
            projection: view.projection.name(),
            fov_deg: [view.horiz, view.vert],
            view_source,
            luminance_per_unit: coef_norm(coef),
        },
        luminance: LuminanceReport {
            stats,
            nonfinite_pixels: census.nonfinite_pixels,
            negative_pixels: census.negative_pixels,
        },
        fovea: FoveaReport { width: fovea.width, height: fovea.height },
        contrast,
        display: DisplayReport { max: display.ld_max(), range: config.display_range },
        effects: plan,
        mapping: table,
        timings_ms: timings,
        decisions,
    };
    Ok(Rendered { pixels, primaries: out_primaries, view, report })
}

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

/// Build the histogram of adaptation luminances `la`, or `None` when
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

/// pixels per degree at each foveal cell, from the angle between the
/// directions of neighbouring pixels there (mean of both axes); cells outside
/// the projection take the mean of the others.
fn pixels_per_degree_grid(view: &View, w: usize, h: usize, fw: usize, fh: usize) -> Vec<f64> {
    let (dx, dy) = (0.5 / w.max(1) as f64, 0.5 / h.max(1) as f64);
    let angle = |a: Option<glam::DVec3>, b: Option<glam::DVec3>| -> Option<f64> {
        Some(a?.dot(b?).clamp(-1.0, 1.0).acos().to_degrees())
    };
    let ppd: Vec<Option<f64>> = (0..fw * fh)
        .into_par_iter()
        .map(|k| {
            let x = ((k % fw) as f64 + 0.5) / fw as f64;
            let y = 1.0 - ((k / fw) as f64 + 0.5) / fh as f64;
            let ah = angle(view.direction(x - dx, y), view.direction(x + dx, y))?;
            let av = angle(view.direction(x, y - dy), view.direction(x, y + dy))?;
            let mean = 0.5 * (ah + av);
            (mean > 0.0).then(|| 1.0 / mean)
        })
        .collect();
    let known: Vec<f64> = ppd.iter().flatten().copied().collect();
    let fallback = if known.is_empty() {
        w.max(h) as f64 / view.horiz.max(1e-9)
    } else {
        known.iter().sum::<f64>() / known.len() as f64
    };
    ppd.into_iter().map(|p| p.unwrap_or(fallback)).collect()
}

/// The figures pcond's `check2do` looks at.
fn scene_facts(
    hist: Option<&LogHistogram>,
    view: &View,
    w: usize,
    h: usize,
    compat: Compat,
) -> SceneFacts {
    let (ln_range, p05) = match hist {
        Some(hg) => (
            hg.bw_max() - hg.bw_min(),
            effects::histogram_percentile(hg.counts(), hg.bw_min(), hg.bw_max(), 0.05),
        ),
        None => (0.0, 0.0),
    };
    // pcond: (xres/sqrt(hn2) + yres/sqrt(vn2)) / (2·180/π), pixels per degree.
    let ppd = (w as f64 / view.plane_width() + h as f64 / view.plane_height())
        / (2.0 * 180.0 / std::f64::consts::PI);
    SceneFacts {
        ln_range,
        p05,
        acuity_at_p05: vismatch_acuity::acuity(p05).get(),
        pixels_per_degree: ppd,
        top_mesopic: match compat {
            Compat::Paper => vismatch_color::TOP_MESOPIC,
            Compat::Pcond => vismatch_color::PCOND_TOP_MESOPIC,
        },
    }
}

/// The histogram adjustment, or the linear operator where it is asked for or
/// the scene needs no compression (DESIGN §1.8, §1.11).
pub(crate) fn choose_mapping(
    histogram: &LogHistogram,
    config: &Config,
    display: &DisplayRange,
    coef: [f64; 3],
    contrast: &mut ContrastReport,
    decisions: &mut Vec<String>,
) -> Result<Mapping, PipelineError> {
    let display = *display;
    let log_average = histogram.log_average().unwrap_or(1.0);
    let ceiling_fn = vismatch_tvi::ceiling_ratio;
    let ceiling = match config.contrast {
        Contrast::Human => Ceiling::Human(&ceiling_fn),
        Contrast::Linear => Ceiling::Linear,
        Contrast::None => Ceiling::None,
    };
    let linear_for = |why: String, decisions: &mut Vec<String>| -> Result<Mapping, PipelineError> {
        decisions.push(why);
        let op = match config.exposure_ev {
            Some(ev) => {
                let raw_to_display = 2f64.powf(ev);
                // display value = raw × 2^EV, Ld = value × Ldmax, Lw = raw × k.
                LinearOperator::with_scale(
                    raw_to_display * display.ld_max() / coef_norm(coef),
                    &display,
                )?
            }
            None => LinearOperator::from_log_average(log_average, &display, &ceiling)?,
        };
        Ok(Mapping::Linear(op))
    };
    let (lw_lo, lw_hi) = (histogram.bw_min().exp(), histogram.bw_max().exp());
    let mapping = if config.linear || config.exposure_ev.is_some() {
        linear_for("linear operator requested".to_string(), decisions)?
    } else if histogram.fits_display(&display) {
        contrast.linear_fallback = true;
        linear_for(
            format!(
                "scene range {:.3e}..{:.3e} cd/m² ({:.1}:1) fits the display's {:.0}:1: \
                 linear operator",
                lw_lo,
                lw_hi,
                lw_hi / lw_lo,
                config.display_range
            ),
            decisions,
        )?
    } else {
        // The paper stops when a pass trims at most 2.5% of the ORIGINAL
        // total and maps with the freshly trimmed histogram; pcond (since
        // 2021) compares with the current total and its curve lags one pass
        // (its `mkcumf` runs at the top of the loop). Measured on the dimmed
        // office (tests/scenes, office-dim2): the current-total rule with a
        // fresh curve trims for 47 passes until nothing is left ("no
        // compression needed"), while the paper's rule stops after 6 with a
        // compressed curve, as pcond's lagged curve does after 23. The
        // price of the paper's rule is that the last pass may leave bins
        // above the ceiling by up to 2.5% of the original total; the
        // property tests derive their tolerance from that.
        let aopts = AdjustOptions {
            ceiling,
            tolerance: config.tolerance,
            stop_rule: match config.compat {
                Compat::Paper => StopRule::OriginalTotal,
                Compat::Pcond => StopRule::CurrentTotal,
            },
            final_cumulative: match config.compat {
                Compat::Paper => FinalCumulative::Trimmed,
                Compat::Pcond => FinalCumulative::BeforeLastPass,
            },
            ..AdjustOptions::paper(ceiling)
        };
        match hist::adjust(histogram, &display, &aopts)? {
            Adjustment::Compressed { curve, iterations, trimmed_fraction } => {
                contrast.iterations = iterations;
                decisions.push(format!(
                    "histogram adjustment under the {} ceiling: {} iterations, {:.1}% of the \
                     samples trimmed",
                    config.contrast.name(),
                    iterations,
                    100.0 * trimmed_fraction
                ));
                Mapping::Histogram(curve)
            }
            Adjustment::NoCompressionNeeded { iterations } => {
                contrast.iterations = iterations;
                contrast.linear_fallback = true;
                linear_for(
                    format!(
                        "the {} ceiling trimmed the histogram below {:.1}% of its total after \
                         {iterations} iterations: no compression needed, linear operator",
                        config.contrast.name(),
                        100.0 * config.tolerance
                    ),
                    decisions,
                )?
            }
        }
    };
    Ok(mapping)
}

/// cd/m² per raw unit of a white (R = G = B) or Y value.
pub(crate) fn coef_norm(coef: [f64; 3]) -> f64 {
    coef[0] + coef[1] + coef[2]
}

/// The matrix from picture values to output values, the output primaries and
/// the output's luminance weights (for gamut clipping), for [`map_pixels`].
pub fn output_space(
    encoding: ColorEncoding,
    src: Primaries,
    target: Target,
) -> Result<(Mat3, Primaries, [f32; 3]), ColorError> {
    let dest = match (target, encoding) {
        (Target::Srgb, _) => Primaries::SRGB,
        (Target::Native, ColorEncoding::Xyz) => Primaries::RADIANCE,
        (Target::Native, _) => src,
    };
    let m = if target == Target::Native && encoding != ColorEncoding::Xyz {
        IDENTITY
    } else {
        display::conversion(encoding, src, dest)?
    };
    let y = display::luminance_weights(dest).ok_or(ColorError::Degenerate(dest))?;
    Ok((m, dest, y.map(to_f32)))
}

/// How [`map_pixels`] brings output colours into the display's gamut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GamutClip {
    /// Not at all: floating-point outputs keep values above 1 and below 0.
    None,
    /// [`display::clip_toward_grey`] with these output luminance weights (sRGB files).
    TowardGrey([f32; 3]),
    /// pcond's `clipgamut` toward its `greypoint` ([`display::clip_like_pcond`]).
    PcondGreypoint,
}

/// Map every pixel: luminance to display luminance, display-relative value
/// (DESIGN §1.10), colour conversion and gamut clipping. One pass over the
/// picture, rows in parallel, no allocation. `lum` is the per-pixel
/// luminance ([`crate::census::luminances`]), `coef` the
/// [`luminance_coefficients`], and `m` comes from [`output_space`].
pub fn map_pixels(
    pixels: &mut Array3<f32>,
    lum: &[f32],
    scale: &PixelScale,
    m: &Mat3,
    clip: GamutClip,
) {
    let mf: [[f32; 3]; 3] = m.map(|r| r.map(to_f32));
    let w = pixels.dim().1;
    if w == 0 {
        return;
    }
    let apply = |row: &mut [f32], lrow: &[f32]| {
        for (px, &l) in row.chunks_exact_mut(3).zip(lrow) {
            let o = map_one(scale, &mf, clip, [px[0], px[1], px[2]], l);
            px.copy_from_slice(&o);
        }
    };
    match pixels.as_slice_mut() {
        Some(flat) => {
            flat.par_chunks_mut(3 * w).zip(lum.par_chunks(w)).for_each(|(r, l)| apply(r, l));
        }
        None => pixels.axis_iter_mut(Axis(0)).into_par_iter().zip(lum.par_chunks(w)).for_each(
            |(mut row, lrow)| {
                for (mut px, &l) in row.outer_iter_mut().zip(lrow) {
                    let o = map_one(scale, &mf, clip, [px[0], px[1], px[2]], l);
                    px.iter_mut().zip(o).for_each(|(p, o)| *p = o);
                }
            },
        ),
    }
}

/// The effects decided but not yet written into the picture, which [`map_fused`] applies to
/// each pixel on its way to the display, in the paper's order (§6): the mip-map blur (eq 15),
/// then the mesopic colour loss (eq 13). The veil (eq 11) is written into the picture in a pass
/// of its own just before (`Picture::write_veil`): adding it inside this loop was measured
/// slower (4096 × 3072, one thread, the same run: 280 ms fused against 225 ms for the two
/// passes), the loop being bound by its per-pixel division and the veil's f64 blend lengthening
/// it more than a second pass over the picture costs.
#[derive(Clone, Copy, Default)]
pub(crate) struct Pending<'a, 'p> {
    pub(crate) blur: Option<&'a AcuityBlur<'p>>,
    pub(crate) color: Option<&'a MesopicPass<'p>>,
}

/// The map pass with the pending effects fused in: for each pixel, the blur sampled
/// ([`AcuityBlur::pixel`]), the colour loss ([`MesopicPass::pixel`]), its luminance
/// ([`crate::census::pixel_luminance`], `c` the coefficients as f32) and [`map_pixels`]'s
/// mapping, one read and one write of the picture instead of one per effect. Each step is the
/// stage crate's own per-pixel function, so the output is bit for bit that of writing each
/// effect into the picture and then mapping it. Rows in parallel, each by one thread.
pub(crate) fn map_fused(
    pixels: &mut Array3<f32>,
    pending: &Pending<'_, '_>,
    c: [f32; 3],
    scale: &PixelScale,
    m: &Mat3,
    clip: GamutClip,
) {
    let mf: [[f32; 3]; 3] = m.map(|r| r.map(to_f32));
    let w = pixels.dim().1;
    if w == 0 {
        return;
    }
    // The run makes the picture standard layout before its first pass.
    let Some(flat) = pixels.as_slice_mut() else { return };
    flat.par_chunks_mut(3 * w).enumerate().for_each(|(y, row)| {
        let px = row.chunks_exact_mut(3);
        // Without effects the loop is the mapping alone (one branch per row, not per pixel).
        if pending.blur.is_none() && pending.color.is_none() {
            for out in px {
                map_into(out, [out[0], out[1], out[2]], scale, &mf, clip, c);
            }
            return;
        }
        let blur = pending.blur.map(|b| (b, b.row(y)));
        let color = pending.color.map(|m| (m, m.row(y)));
        for (x, out) in px.enumerate() {
            let mut p = [out[0], out[1], out[2]];
            if let Some((b, r)) = blur {
                p = b.pixel(r, x, p);
            }
            if let Some((m, r)) = color {
                p = m.pixel(r, x, p);
            }
            map_into(out, p, scale, &mf, clip, c);
        }
    });
}

/// [`map_one`] of `p` with its own luminance, written to `out`. A function rather than a closure
/// so that it can be always inlined: called per pixel, a call costs as much as the mapping.
#[inline(always)]
fn map_into(
    out: &mut [f32],
    p: [f32; 3],
    scale: &PixelScale,
    mf: &[[f32; 3]; 3],
    clip: GamutClip,
    c: [f32; 3],
) {
    let o = map_one(scale, mf, clip, p, census::pixel_luminance(p, c));
    out.copy_from_slice(&o);
}

/// One pixel of [`map_pixels`]: scale the colour so its luminance, in display-relative units,
/// is the mapped value (pcond's `mapscan`), convert it, clip it. Non-finite results become 0.
/// Always inlined: in the fused pass's loop a call per pixel costs more than the mapping.
#[inline(always)]
fn map_one(
    scale: &PixelScale,
    mf: &[[f32; 3]; 3],
    clip: GamutClip,
    px: [f32; 3],
    l: f32,
) -> [f32; 3] {
    let mult = scale.get(l);
    let c = px.map(|v| v * mult);
    let mut o = [0.0f32; 3];
    for (i, oi) in o.iter_mut().enumerate() {
        *oi = mf[i][0] * c[0] + mf[i][1] * c[1] + mf[i][2] * c[2];
    }
    match clip {
        GamutClip::None => {}
        GamutClip::TowardGrey(lum_out) => o = display::clip_toward_grey(o, lum_out),
        GamutClip::PcondGreypoint => o = display::clip_like_pcond(o),
    }
    o.map(|v| if v.is_finite() { v } else { 0.0 })
}

/// The per-pixel part of [`map_pixels`], shared with the scene analysis so
/// that its predictions go through exactly the output path.
pub(crate) struct PixelMap<'a> {
    mapping: &'a Mapping,
    ld_min: f64,
    ld_max: f64,
    scale: PixelScale,
    mf: [[f32; 3]; 3],
    clip: GamutClip,
}

impl<'a> PixelMap<'a> {
    pub(crate) fn new(
        mapping: &'a Mapping,
        display: &DisplayRange,
        coef: [f64; 3],
        m: &Mat3,
        lum_out: [f32; 3],
        target: Target,
    ) -> Self {
        let clip = match target {
            Target::Srgb => GamutClip::TowardGrey(lum_out),
            Target::Native => GamutClip::None,
        };
        PixelMap {
            mapping,
            ld_min: display.ld_min(),
            ld_max: display.ld_max(),
            scale: PixelScale::new(mapping, display, coef_norm(coef), false),
            mf: m.map(|r| r.map(to_f32)),
            clip,
        }
    }

    /// Display-relative value of world luminance `lw` (0 for no light).
    #[inline]
    pub(crate) fn display_value(&self, lw: f64) -> f64 {
        if lw > 0.0 {
            self.mapping.display_value(lw, self.ld_min, self.ld_max)
        } else {
            0.0
        }
    }

    /// The output of one pixel of raw colour `px` and world luminance `lw`.
    #[inline]
    pub(crate) fn map(&self, px: [f32; 3], lw: f64) -> [f32; 3] {
        map_one(&self.scale, &self.mf, self.clip, px, to_f32(lw))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_acuity::LevelRule;
    use vismatch_color::Mesopic;
    use vismatch_glare::{VeilEdges, VeilParams};

    /// A seeded picture over six decades, 0.001 to 1000 cd/m² in RADIANCE units.
    fn picture(h: usize, w: usize) -> Array3<f32> {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        Array3::from_shape_fn((h, w, 3), |_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            to_f32(10f64.powf((x >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0) / 179.0)
        })
    }

    /// The fused pass gives, bit for bit, what writing each effect into the picture and then
    /// mapping it gives (glare's, acuity's and colour's whole-picture functions, then
    /// [`map_pixels`]), for each combination of effects and both edge and level rules.
    #[test]
    fn fused_pass_is_each_effect_written_then_mapped() {
        let (h, w, fw, fh) = (37, 53, 5, 4);
        let coef = [0.265 * 179.0, 0.670 * 179.0, 0.065 * 179.0];
        let c = census::coef_f32(coef);
        let veil: Vec<[f32; 3]> =
            (0..fw * fh).map(|k| [0.02 * k as f32, 0.03, 0.01 * (k % 3) as f32]).collect();
        // Dark enough for the blur and the colour loss to act on part of the grid.
        let la: Vec<f64> = (0..fw * fh).map(|k| 10f64.powf(k as f64 / 4.0 - 3.0)).collect();
        let ppd = vec![40.0; fw * fh];
        let display = DisplayRange::new(100.0, 100.0).unwrap();
        let mapping = Mapping::Linear(LinearOperator::with_scale(0.5, &display).unwrap());
        let scale = PixelScale::new(&mapping, &display, coef_norm(coef), true);
        let (m, _, lum_out) =
            output_space(ColorEncoding::Rgb, Primaries::RADIANCE, Target::Srgb).unwrap();
        let clip = GamutClip::TowardGrey(lum_out);
        let to_xyz = display::rgb_to_xyz(Primaries::RADIANCE).unwrap();
        let mesopic = Mesopic::paper();
        for (edges, rule) in
            [(VeilEdges::Clamp, LevelRule::Paper), (VeilEdges::Extrapolate, LevelRule::Pcond)]
        {
            for (with_veil, with_blur, with_color) in [
                (true, false, false),
                (true, true, true),
                (false, true, false),
                (false, false, true),
            ] {
                let mut want = picture(h, w);
                let params = VeilParams::PAPER;
                if with_veil {
                    vismatch_glare::apply_to_picture_with(&mut want, &veil, fw, fh, &params, edges)
                        .unwrap();
                }
                // The fused pass takes the blur made from the veiled picture.
                let veiled = want.clone();
                if with_blur {
                    want =
                        vismatch_acuity::blur_to_acuity_with(want.view(), &la, &ppd, fw, fh, rule)
                            .unwrap();
                }
                if with_color {
                    vismatch_color::apply_mesopic(
                        &mut want,
                        coef,
                        &to_xyz,
                        Some((&la, fw, fh)),
                        &mesopic,
                    )
                    .unwrap();
                }
                let lum = census::luminances(want.view(), coef);
                map_pixels(&mut want, &lum, &scale, &m, clip);

                // The veil is written first, by its own pass, as the pipeline does.
                let mut got = veiled.clone();
                let blur = AcuityBlur::new(veiled.view(), &la, &ppd, fw, fh, rule).unwrap();
                let color =
                    MesopicPass::new(coef, &to_xyz, Some((&la, fw, fh)), &mesopic, w, h).unwrap();
                let pending = Pending {
                    blur: with_blur.then_some(&blur),
                    color: with_color.then_some(&color),
                };
                map_fused(&mut got, &pending, c, &scale, &m, clip);
                let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(
                    same,
                    "{edges:?} {rule:?} veil {with_veil} blur {with_blur} colour {with_color}"
                );
                assert!(got.iter().all(|v| v.is_finite()), "finite output");
            }
        }
        assert!(
            AcuityBlur::new(picture(h, w).view(), &la, &ppd, fw, fh, LevelRule::Paper)
                .unwrap()
                .blurs(),
            "the test blurs something"
        );
    }
}
