//! What the three effect stages need of the run (the configuration, the rules, the plan, what
//! the histogram counts, the pixels per degree), and the two things the `auto` analysis asks of
//! it: the tone curve the run would use, and the 8-bit output path to predict through.

use crate::config::{Config, VeilNormRule};
use crate::counting::{build_histogram, HistogramInputs};
use crate::decision::EffectDecision;
use crate::display::IDENTITY;
use crate::error::PipelineError;
use crate::fovea::FovealImage;
use crate::map_pass::PixelMap;
use crate::mapping::{Curve, Mapping};
use crate::picture::{Blur, FovealVeil, PendingVeil, Picture};
use crate::plan::Plan;
use crate::rules::Rules;
use ndarray::Array3;
use std::sync::{Arc, Mutex, OnceLock};
use vismatch_acuity::{AcuityBlur, AcuityFilter};
use vismatch_color::MesopicPass;
use vismatch_glare::VeilNorm;
use vismatch_histogram::LogHistogram;
use vismatch_io::ColorEncoding;

/// What the effects need of the run, shared by the three.
pub(crate) struct EffectContext<'a> {
    pub(crate) config: &'a Config,
    pub(crate) rules: &'a Rules,
    pub(crate) plan: &'a Plan,
    pub(crate) inputs: &'a HistogramInputs,
    /// Pixels per degree on the foveal grid (for the blur).
    pub(crate) ppd: Vec<f64>,
    /// The smallest positive and the largest pixel luminance, cd/m² (what the JND-preserving
    /// fallback is built over, [`crate::mapping::choose`]).
    pub(crate) pixels: Option<[f64; 2]>,
    /// The tone curves [`EffectContext::curve_for`] made, by their adaptation samples: the
    /// acuity and colour analyses predict through the curve the veil's analysis already made
    /// (the veiled or the unveiled samples), and the histogram stage maps with it, since with
    /// the JND-preserving fallback a curve costs milliseconds to build.
    pub(crate) curves: Mutex<Vec<(Vec<f64>, Arc<Made>)>>,
    /// A sequence's frame: its state's adaptation levels and the histogram its tone curve is
    /// made from (`None` inside: nothing above the floor).
    pub(crate) sequence: Option<(Vec<f64>, Option<LogHistogram>)>,
}

/// A tone curve the analysis made, and its 8-bit output path once a measurement needed it
/// (the acuity's and the colour's measure the same curve's).
pub(crate) struct Made {
    /// The histogram and its mapping.
    pub(crate) curve: Curve,
    srgb: OnceLock<PixelMap>,
}

/// Timings of one effect stage: time spent deciding, and the effect's own time when it runs.
#[derive(Default)]
pub(crate) struct StageTime {
    pub(crate) analysis_ms: f64,
    pub(crate) effect_ms: Option<f64>,
}

impl EffectContext<'_> {
    /// The foveal veil of `fovea` (eq 9).
    pub(crate) fn foveal_veil(
        &self,
        fovea: &FovealImage,
        colors: &[[f32; 3]],
    ) -> Result<FovealVeil, PipelineError> {
        let r = self.rules;
        let (fw, fh) = (fovea.width, fovea.height);
        let omega;
        let norm = match r.veil_norm {
            VeilNormRule::Eq9 => VeilNorm::Eq9,
            // The sample at the grid's centre: the fullest surround of a perspective view or
            // fisheye; a panorama's equator sample, surrounded as well as any other.
            VeilNormRule::Centre => {
                omega = vismatch_glare::grid_solid_angles(&fovea.direction, fw, fh);
                VeilNorm::Reference { index: fh / 2 * fw + fw / 2, solid_angle: &omega }
            }
        };
        Ok(vismatch_glare::veil_normalised(&fovea.direction, colors, &r.veil, r.veil_sum, norm)?)
    }

    /// The veil on the adaptation samples (eq 12), `veil` the foveal veil when the analysis
    /// has computed it already. Returns the foveal veil, which [`EffectContext::veil_pending`]
    /// interpolates to every pixel (eq 11).
    pub(crate) fn apply_veil(
        &self,
        fovea: &mut FovealImage,
        veil: Option<FovealVeil>,
    ) -> Result<FovealVeil, PipelineError> {
        let colors = fovea.colors();
        let veil = match veil {
            Some(v) => v,
            None => self.foveal_veil(fovea, &colors)?,
        };
        let adapted = veil.adapt(&colors)?;
        fovea.set_colors(&adapted, self.plan.coef);
        Ok(veil)
    }

    /// The veil of eq 11 for every pixel, from the foveal `veil`, to be written into the
    /// picture ([`crate::picture::Picture::defer_veil`]).
    pub(crate) fn veil_pending<'v>(
        &self,
        veil: &'v FovealVeil,
        fovea: &FovealImage,
    ) -> PendingVeil<'v> {
        PendingVeil { veil, fw: fovea.width, fh: fovea.height, edges: self.rules.veil_edges }
    }

    /// The acuity filter (eq 15) from the adaptation (veil included), never the pixel: the
    /// mip-map as a per-pixel filter (it runs inside the map pass), or the exact Gaussian's
    /// output.
    pub(crate) fn blur<'p>(
        &'p self,
        fovea: &'p FovealImage,
        pixels: &Array3<f32>,
    ) -> Result<Blur<'p>, PipelineError> {
        let rule = self.rules.acuity_levels;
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
            Blur::MipMap(AcuityBlur::with_edges(
                pixels.view(),
                la,
                ppd,
                fw,
                fh,
                rule,
                self.rules.acuity_edges,
            )?)
        })
    }

    /// Mesopic colour loss (eq 13) one pixel at a time, for a `rows` × `cols` picture.
    pub(crate) fn mesopic<'p>(
        &self,
        fovea: &'p FovealImage,
        rows: usize,
        cols: usize,
    ) -> Result<MesopicPass<'p>, PipelineError> {
        let (m, to_xyz) = match self.plan.encoding {
            ColorEncoding::Xyz => (self.rules.mesopic_xyz, IDENTITY),
            _ => (self.rules.mesopic_rgb, vismatch_color::rgb_to_xyz(&self.plan.src_primaries)?),
        };
        Ok(MesopicPass::new(
            self.plan.coef,
            &to_xyz,
            Some((&fovea.luminance, fovea.width, fovea.height)),
            &m,
            cols,
            rows,
        )?)
    }

    /// The tone curve the run would use with adaptation samples `la` (the histogram and the
    /// mapping of [`crate::mapping::choose`]): what the analysis maps its predictions through,
    /// made once per set of samples ([`EffectContext::curves`]).
    pub(crate) fn curve_for(&self, la: &[f64]) -> Result<Arc<Made>, PipelineError> {
        if let Some(c) = self.known_curve(la) {
            return Ok(c);
        }
        let spec = &self.rules.histogram;
        let same = |k: &[f64]| {
            k.len() == la.len() && k.iter().zip(la).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        let given = self.sequence.as_ref().filter(|(levels, _)| same(levels)).map(|(_, h)| h);
        let hg: Option<LogHistogram> = match (&self.config.precomputed_histogram, given) {
            (Some(rows), _) => Some(LogHistogram::from_precomputed(rows, spec)?),
            (None, Some(h)) => h.clone(),
            (None, None) => build_histogram(la, self.inputs, spec)?,
        };
        let curve = Curve::of(hg, self.config, self.rules, self.plan, self.pixels)?;
        let c = Arc::new(Made { curve, srgb: OnceLock::new() });
        if let Ok(mut curves) = self.curves.lock() {
            // The veil's two curves are all the later analyses and the histogram stage can
            // ask for again.
            if curves.len() == 2 {
                curves.remove(0);
            }
            curves.push((la.to_vec(), Arc::clone(&c)));
        }
        Ok(c)
    }

    /// The curve [`EffectContext::curve_for`] made for adaptation samples `la`, if it did:
    /// the histogram stage's own when `la` are the samples it maps with (the run's histogram
    /// inputs, as the analysis counts them).
    pub(crate) fn known_curve(&self, la: &[f64]) -> Option<Arc<Made>> {
        let same = |k: &[f64]| {
            k.len() == la.len() && k.iter().zip(la).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        let curves = self.curves.lock().ok()?;
        curves.iter().find(|(k, _)| same(k)).map(|(_, c)| Arc::clone(c))
    }

    /// The output path to 8-bit sRGB for `mapping` (whatever the run's own target).
    pub(crate) fn srgb(&self, mapping: &Mapping) -> PixelMap {
        let p = self.plan;
        PixelMap::new(mapping, &p.display, p.white_luminance(), &p.srgb, p.pixels())
    }

    /// The output path to 8-bit sRGB of the curve `made`, made once.
    pub(crate) fn srgb_of<'c>(&self, made: &'c Made) -> &'c PixelMap {
        made.srgb.get_or_init(|| self.srgb(&made.curve.choice.mapping))
    }

    /// The coefficients as the per-pixel luminance uses them.
    pub(crate) fn coef_f32(&self) -> [f32; 3] {
        crate::census::coef_f32(self.plan.coef)
    }
}

/// An effect stage's decision and timings: as `upfront` decided (pcond's rules, made before the
/// veil), running the effect with `on` when it applies; else by `own` (as requested, or by the
/// visible change), which times itself.
pub(crate) fn decide<'p>(
    upfront: Option<&EffectDecision>,
    picture: &mut Picture<'p>,
    on: impl FnOnce(&mut Picture<'p>) -> Result<f64, PipelineError>,
    own: impl FnOnce(&mut Picture<'p>, &mut StageTime) -> Result<EffectDecision, PipelineError>,
) -> Result<(EffectDecision, StageTime), PipelineError> {
    let mut time = StageTime::default();
    let decision = match upfront {
        Some(d) => {
            if d.applied {
                time.effect_ms = Some(on(picture)?);
            }
            d.clone()
        }
        None => own(picture, &mut time)?,
    };
    Ok((decision, time))
}
