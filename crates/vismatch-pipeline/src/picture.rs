//! The picture between the census and the map pass, with the effects that have been decided
//! but not yet written into it.

use crate::error::PipelineError;
use crate::timing::ms_since;
use ndarray::Array3;
use std::time::Instant;
use vismatch_acuity::AcuityBlur;
use vismatch_color::MesopicPass;
use vismatch_glare::VeilEdges;

/// The veil of each foveal sample, row-major, with each sample's direct share.
pub(crate) type FovealVeil = vismatch_glare::Veil;

/// The acuity filter as [`crate::context::EffectContext::blur`] gives it.
pub(crate) enum Blur<'p> {
    /// The mip-map, one pixel at a time: it runs inside the map pass (or is written into the
    /// picture when a later stage must read the blurred picture).
    MipMap(AcuityBlur<'p>),
    /// The exact Gaussian's output (the reference filter: a second picture).
    Exact(Array3<f32>),
}

impl Blur<'_> {
    /// The blur of row `y`: the blurred value of column `x` whose value is `px`.
    pub(crate) fn row(&self, y: usize) -> impl Fn(usize, [f32; 3]) -> [f32; 3] + '_ {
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
/// ([`crate::map_pass::map_picture`]) instead of each writing a full picture first; the veil
/// (eq 11) waits until a stage reads the picture (the blur reads the veiled picture) or the map
/// pass is about to run, and is written then in a pass of its own (faster than in the map
/// loop: see [`crate::map_pass::Pending`]). A stage that must read the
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
            vismatch_glare::apply_veil_to_picture(&mut self.pixels, v.veil, v.fw, v.fh, v.edges)?;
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

    /// Keeps the colour loss for the map pass (the last effect: nothing reads the picture
    /// after it).
    pub(crate) fn keep_color(&mut self, pass: MesopicPass<'p>) {
        self.color = Some(pass);
    }

    /// Rows, columns and channels of the picture.
    pub(crate) fn dim(&self) -> (usize, usize, usize) {
        self.pixels.dim()
    }

    /// Keeps the blur `b` (made from [`Picture::written`]'s pixels) for the map pass, or writes
    /// the exact filter's output.
    pub(crate) fn keep_blur(&mut self, b: Blur<'p>) {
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

/// The veil decided for every pixel (eq 11), as [`vismatch_glare::apply_veil_to_picture`]
/// takes it.
pub(crate) struct PendingVeil<'v> {
    pub(crate) veil: &'v FovealVeil,
    pub(crate) fw: usize,
    pub(crate) fh: usize,
    pub(crate) edges: VeilEdges,
}
