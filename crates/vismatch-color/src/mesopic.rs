//! The mesopic ramp (§5.2, DESIGN §1.6): colour fades to scotopic grey as light falls from the
//! top to the bottom of the mesopic range.

use ndarray::parallel::prelude::*;
use ndarray::{Array3, Axis};

use vismatch_core::cast::to_f32_saturating;
use vismatch_core::grid::Tap;
use vismatch_core::Mat3;

use crate::scotopic::{
    ScotopicModel, BOTTOM_MESOPIC, PCOND_BOTTOM_MESOPIC, PCOND_TOP_MESOPIC, TOP_MESOPIC,
};
use crate::ColorError;

/// Fraction of a pixel's colour kept at luminance `l` (cd/m²): 0 at or below `bottom`, 1 at or
/// above `top`, linear in luminance in between (§5.2: "interpolate the two colours linearly in
/// luminance"). NaN gives 0. Never divides by zero: with `top <= bottom` it is a step at `top`.
#[must_use]
pub fn color_fraction(l: f64, bottom: f64, top: f64) -> f64 {
    if l.is_nan() || l <= bottom {
        0.0
    } else if l >= top {
        1.0
    } else {
        ((l - bottom) / (top - bottom)).clamp(0.0, 1.0)
    }
}

/// Which luminance the ramp of [`color_fraction`] is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RampOn {
    /// The paper (§5.2): the foveal adaptation luminance La, interpolated bilinearly at the
    /// pixel. Colour vision is a state of the eye, so a dark object seen in a bright surround
    /// keeps its colour.
    #[default]
    Adaptation,
    /// `pcond` (`scotscan`, pcond3.c): the pixel's own luminance, so every dark pixel turns
    /// grey whatever surrounds it.
    Pixel,
}

/// Options for [`apply_mesopic`]. `Default` is the paper: [`BOTTOM_MESOPIC`]–[`TOP_MESOPIC`],
/// ramped on the adaptation luminance, scotopic luminance by eq 13.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mesopic {
    /// Luminance (cd/m²) at and below which no colour is kept.
    pub bottom: f64,
    /// Luminance (cd/m²) at and above which all colour is kept.
    pub top: f64,
    /// Which luminance the ramp is evaluated at.
    pub ramp_on: RampOn,
    /// How the grey's (scotopic) luminance is computed.
    pub scotopic: ScotopicModel,
}

impl Default for Mesopic {
    fn default() -> Self {
        Self::paper()
    }
}

impl Mesopic {
    /// The paper's rule (§5.2, eq 13).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            bottom: BOTTOM_MESOPIC,
            top: TOP_MESOPIC,
            ramp_on: RampOn::Adaptation,
            scotopic: ScotopicModel::Xyz,
        }
    }

    /// `pcond -c` on an RGB picture (`scotscan`): its constants, the pixel's own luminance and
    /// its RGB weights. For an XYZE picture use [`ScotopicModel::XyzPcond`] instead.
    #[must_use]
    pub fn pcond() -> Self {
        Self {
            bottom: PCOND_BOTTOM_MESOPIC,
            top: PCOND_TOP_MESOPIC,
            ramp_on: RampOn::Pixel,
            scotopic: ScotopicModel::PcondRgb,
        }
    }

    /// Checks `0 <= bottom < top < inf`.
    pub fn validate(&self) -> Result<(), ColorError> {
        let (bottom, top) = (self.bottom, self.top);
        if bottom >= 0.0 && top.is_finite() && bottom < top {
            Ok(())
        } else {
            Err(ColorError::InvalidRamp { bottom, top })
        }
    }
}

/// The foveal adaptation grid, checked, with its bilinear interpolation.
#[derive(Clone, Copy)]
struct Grid<'a> {
    la: &'a [f64],
    w: usize,
    h: usize,
}

impl Grid<'_> {
    /// La at the [`Tap`]s of a pixel's row and column (clamped to the outer centres).
    fn at(&self, ya: Tap, xa: Tap) -> f64 {
        let (Tap { lo: y0, hi: y1, t: fy }, Tap { lo: x0, hi: x1, t: fx }) = (ya, xa);
        let v = |x: usize, y: usize| self.la[y * self.w + x];
        let top = v(x0, y0) + fx * (v(x1, y0) - v(x0, y0));
        let bot = v(x0, y1) + fx * (v(x1, y1) - v(x0, y1));
        top + fy * (bot - top)
    }
}

/// Mesopic colour loss in place (§5.2, eq 13, DESIGN §1.6), rows in parallel.
///
/// Each pixel becomes t·rgb + (1 − t)·(g, g, g), where g is its scotopic luminance
/// ([`ScotopicModel::scotopic`]) divided by [`ScotopicModel::white_norm`], so a grey has the
/// scotopic luminance of the pixel while white keeps its value; t = [`color_fraction`] of the
/// pixel's luminance Σ `lum_coef`·rgb ([`RampOn::Pixel`]) or of the adaptation luminance
/// interpolated bilinearly from `la` ([`RampOn::Adaptation`]).
///
/// - `pixels`: (height, width, 3) raw R, G, B.
/// - `lum_coef`: cd/m² per raw unit of R, G, B (luminance weights × scale / exposure).
/// - `rgb_to_xyz`: the picture's matrix (used by the eq 13 models).
/// - `la`: (values, fw, fh), row-major from the top row, sample (i, j) centred at
///   ((i + 0.5)/fw, (j + 0.5)/fh) of the picture; needed for [`RampOn::Adaptation`], ignored
///   for [`RampOn::Pixel`].
///
/// Pixels with t ≥ 1 are left untouched, bit for bit. A pixel that is processed comes out
/// finite: non-finite channels count as 0. [`MesopicPass`] is the same one pixel at a time.
///
/// ```
/// use ndarray::Array3;
/// use vismatch_color::{apply_mesopic, scotopic_from_xyz, Mesopic};
///
/// // An XYZ picture in cd/m²: the matrix is the identity and the luminance is Y.
/// let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let xyz = [0.4f32, 0.5, 0.9];
/// let mut px = Array3::from_shape_fn((1, 1, 3), |(_, _, c)| xyz[c]);
/// // The eye adapted to 0.5 cd/m², part of the way up the mesopic ramp.
/// apply_mesopic(&mut px, [0.0, 1.0, 0.0], &identity, Some((&[0.5], 1, 1)), &Mesopic::paper())?;
/// let t = (0.5 - 0.0056) / (5.6 - 0.0056);
/// // The grey: the pixel's eq 13 luminance over white's (2.31), so white would keep its level.
/// let grey = scotopic_from_xyz(xyz.map(f64::from)) / 2.31;
/// for c in 0..3 {
///     let want = t * f64::from(xyz[c]) + (1.0 - t) * grey;
///     assert!((f64::from(px[[0, 0, c]]) - want).abs() < 1e-6);
/// }
/// # Ok::<(), vismatch_color::ColorError>(())
/// ```
pub fn apply_mesopic(
    pixels: &mut Array3<f32>,
    lum_coef: [f64; 3],
    rgb_to_xyz: &Mat3,
    la: Option<(&[f64], usize, usize)>,
    m: &Mesopic,
) -> Result<(), ColorError> {
    let channels = pixels.len_of(Axis(2));
    let (h, w) = (pixels.len_of(Axis(0)), pixels.len_of(Axis(1)));
    let pass = MesopicPass::new(lum_coef, rgb_to_xyz, la, m, w, h)?;
    if channels != 3 {
        return Err(ColorError::InvalidChannels { channels });
    }
    if h == 0 || w == 0 {
        return Ok(());
    }
    pixels.axis_iter_mut(Axis(0)).into_par_iter().enumerate().for_each(|(y, mut row)| {
        let r = pass.row(y);
        for (x, mut px) in row.axis_iter_mut(Axis(0)).enumerate() {
            let v = pass.pixel(r, x, [px[0], px[1], px[2]]);
            px.iter_mut().zip(v).for_each(|(p, v)| *p = v);
        }
    });
    Ok(())
}

fn check_grid((la, w, h): (&[f64], usize, usize)) -> Result<Grid<'_>, ColorError> {
    if w == 0 || h == 0 || w.checked_mul(h) != Some(la.len()) {
        return Err(ColorError::InvalidAdaptationGrid { len: la.len(), width: w, height: h });
    }
    if let Some((index, &value)) =
        la.iter().enumerate().find(|(_, v)| !(**v >= 0.0 && v.is_finite()))
    {
        return Err(ColorError::InvalidAdaptation { index, value });
    }
    Ok(Grid { la, w, h })
}

/// [`apply_mesopic`] one pixel at a time, for passes that do more per pixel (the pipeline
/// applies it inside its map pass) and for measuring the change without a changed copy of the
/// picture. Checked once by [`MesopicPass::new`]; [`MesopicPass::pixel`] cannot fail.
#[derive(Clone)]
pub struct MesopicPass<'a> {
    lum_coef: [f64; 3],
    rgb_to_xyz: Mat3,
    norm: f64,
    m: Mesopic,
    grid: Option<Grid<'a>>,
    /// Each column's [`Tap`] into the grid (the same for every row: made once, not per pixel).
    cols: Vec<Tap>,
    w: usize,
    h: usize,
}

impl std::fmt::Debug for MesopicPass<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MesopicPass")
            .field("mesopic", &self.m)
            .field("width", &self.w)
            .field("height", &self.h)
            .finish_non_exhaustive()
    }
}

/// The interpolation row of one picture row of a [`MesopicPass`] ([`MesopicPass::row`]).
#[derive(Clone, Copy, Debug)]
pub struct MesopicRow {
    ya: Option<Tap>,
}

impl<'a> MesopicPass<'a> {
    /// The pass for a `width` × `height` picture, with [`apply_mesopic`]'s arguments.
    ///
    /// # Errors
    /// As [`apply_mesopic`] (all but the channel count, which a pixel at a time cannot have
    /// wrong).
    pub fn new(
        lum_coef: [f64; 3],
        rgb_to_xyz: &Mat3,
        la: Option<(&'a [f64], usize, usize)>,
        m: &Mesopic,
        width: usize,
        height: usize,
    ) -> Result<Self, ColorError> {
        m.validate()?;
        if !lum_coef.iter().all(|c| c.is_finite()) {
            return Err(ColorError::InvalidLuminanceCoefficients { coef: lum_coef });
        }
        if !rgb_to_xyz.iter().flatten().all(|v| v.is_finite()) {
            return Err(ColorError::InvalidMatrix { matrix: *rgb_to_xyz });
        }
        let norm = m.scotopic.white_norm(rgb_to_xyz);
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(ColorError::DegenerateWhite { scotopic: norm });
        }
        let grid = match m.ramp_on {
            RampOn::Pixel => None,
            RampOn::Adaptation => Some(check_grid(la.ok_or(ColorError::MissingAdaptation)?)?),
        };
        let cols =
            grid.map_or_else(Vec::new, |g| (0..width).map(|x| Tap::new(x, width, g.w)).collect());
        Ok(MesopicPass {
            lum_coef,
            rgb_to_xyz: *rgb_to_xyz,
            norm,
            m: *m,
            grid,
            cols,
            w: width,
            h: height,
        })
    }

    /// What [`MesopicPass::pixel`] needs of picture row `y` (computed once per row).
    #[must_use]
    pub fn row(&self, y: usize) -> MesopicRow {
        MesopicRow { ya: self.grid.map(|g| Tap::new(y, self.h, g.h)) }
    }

    /// Pixel `x` of `row`, of raw colour `raw`, after the colour loss.
    #[inline]
    #[must_use]
    pub fn pixel(&self, row: MesopicRow, x: usize, raw: [f32; 3]) -> [f32; 3] {
        let l = match (self.grid, row.ya) {
            (Some(g), Some(ya)) => {
                let xa = self.cols.get(x).copied().unwrap_or_else(|| Tap::new(x, self.w, g.w));
                g.at(ya, xa)
            }
            _ => {
                let c = self.lum_coef;
                c[0] * f64::from(raw[0]) + c[1] * f64::from(raw[1]) + c[2] * f64::from(raw[2])
            }
        };
        let t = color_fraction(l, self.m.bottom, self.m.top);
        if t >= 1.0 {
            return raw;
        }
        let rgb = raw.map(|v| if v.is_finite() { f64::from(v) } else { 0.0 });
        let grey = self.m.scotopic.scotopic(rgb, &self.rgb_to_xyz) / self.norm;
        rgb.map(|c| {
            if t <= 0.0 {
                to_f32_saturating(grey)
            } else {
                to_f32_saturating(t * c + (1.0 - t) * grey)
            }
        })
    }
}
