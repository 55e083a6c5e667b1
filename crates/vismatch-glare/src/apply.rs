//! Adding the veil to the full-resolution picture (eq 11).

use ndarray::{Array3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};
use vismatch_core::grid::Tap;

use crate::{GlareError, VeilParams};

/// What the interpolation does beyond the outermost foveal sample centres.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum VeilEdges {
    /// The edge samples' values hold: the veil stays within the range of its samples.
    #[default]
    Clamp,
    /// `pcond`'s `addveil`: the nearest pair of samples is extrapolated linearly (its index is
    /// the position truncated toward zero, kept below the last sample), out to half a sample
    /// beyond the outer centres. Only for reproducing pcond.
    Extrapolate,
}

/// Where pixel `k` of `len` falls between the `samples` foveal centres along one axis:
/// [`Tap::new`] (the edge values hold) or pcond's extrapolating rule.
fn tap(k: usize, len: usize, samples: usize, edges: VeilEdges) -> Tap {
    match edges {
        VeilEdges::Clamp => Tap::new(k, len, samples),
        VeilEdges::Extrapolate if samples >= 2 => {
            let pos = (k as f64 + 0.5) / len as f64 * samples as f64 - 0.5;
            // C's double-to-int conversion truncates toward zero; pos > -0.5 here.
            let lo = floor_index(pos.max(0.0)).min(samples - 2);
            Tap { lo, hi: lo + 1, t: pos - lo as f64 }
        }
        VeilEdges::Extrapolate => Tap::new(k, len, samples),
    }
}

/// Adds the veil to every pixel in place (eq 11): pixel = direct_fraction · pixel + Lv(k), Lv(k)
/// the bilinear interpolation of the four nearest foveal veil samples, so the veil stays smooth
/// at full resolution while only the foveal grid pays for the O(n²) sum.
///
/// `veil` is the `fw` × `fh` foveal grid in row-major order, row 0 at the top, sample (i, j)
/// centred at ((i + 0.5)/fw, (j + 0.5)/fh) of the picture; beyond the outermost centres the
/// edge values hold (`pcond`'s `addveil` extrapolates there instead). `pixels` has shape
/// (rows, cols, 3). Rows run in parallel; the result does not depend on the thread count.
/// Non-finite pixels stay non-finite; no new ones are made from finite input.
///
/// # Errors
/// [`GlareError::InvalidFraction`] for bad `params`, [`GlareError::GridMismatch`] when
/// `fw`·`fh` ≠ `veil.len()` or either is 0, [`GlareError::ChannelCount`] unless the last axis
/// has 3 entries.
///
/// ```
/// use vismatch_glare::{apply_to_picture, VeilParams};
///
/// // A 1 × 4 picture of 10 under a 2 × 1 veil grid: no veil on the left sample, 4 on the right.
/// let mut pixels = ndarray::Array3::<f32>::from_elem((1, 4, 3), 10.0);
/// apply_to_picture(&mut pixels, &[[0.0; 3], [4.0; 3]], 2, 1, &VeilParams::PAPER)?;
/// // The samples sit at pixels 1 and 3 of 4: the outer pixels keep the edge veils, the inner
/// // ones interpolate a quarter and three quarters of the way (eq 11: 0.913 · 10 + Lv).
/// for (x, lv) in [0.0, 1.0, 3.0, 4.0].into_iter().enumerate() {
///     assert!((pixels[[0, x, 0]] - (9.13 + lv)).abs() < 1e-5);
/// }
/// # Ok::<(), vismatch_glare::GlareError>(())
/// ```
pub fn apply_to_picture(
    pixels: &mut Array3<f32>,
    veil: &[[f32; 3]],
    fw: usize,
    fh: usize,
    params: &VeilParams,
) -> Result<(), GlareError> {
    apply_to_picture_with(pixels, veil, fw, fh, params, VeilEdges::Clamp)
}

/// [`apply_to_picture`] with the rule beyond the outermost sample centres chosen.
///
/// # Errors
/// As [`apply_to_picture`].
pub fn apply_to_picture_with(
    pixels: &mut Array3<f32>,
    veil: &[[f32; 3]],
    fw: usize,
    fh: usize,
    params: &VeilParams,
    edges: VeilEdges,
) -> Result<(), GlareError> {
    params.validate()?;
    apply_field(pixels, veil, Direct::Uniform(params.direct_fraction), fw, fh, edges)
}

/// Eq 11 with each foveal sample's own direct share ([`crate::Veil`], from
/// [`crate::veil_normalised`]): pixel = direct(k) · pixel + Lv(k), both interpolated from the
/// foveal grid as [`apply_to_picture`] interpolates the veil.
///
/// # Errors
/// As [`apply_to_picture`] (the veil's two vectors must both hold `fw`·`fh` samples).
pub fn apply_veil_to_picture(
    pixels: &mut Array3<f32>,
    veil: &crate::Veil,
    fw: usize,
    fh: usize,
    edges: VeilEdges,
) -> Result<(), GlareError> {
    if veil.direct.len() != veil.light.len() {
        return Err(GlareError::LengthMismatch {
            what: "direct shares against veil",
            left: veil.direct.len(),
            right: veil.light.len(),
        });
    }
    // One share everywhere (eq 9's normalisation) is applied as one number, as
    // [`apply_to_picture`] applies it: bit for bit the same picture.
    let direct = match veil.uniform_direct() {
        Some(d) => Direct::Uniform(d),
        None => Direct::PerSample(&veil.direct),
    };
    apply_field(pixels, &veil.light, direct, fw, fh, edges)
}

fn apply_field(
    pixels: &mut Array3<f32>,
    veil: &[[f32; 3]],
    direct: Direct<'_>,
    fw: usize,
    fh: usize,
    edges: VeilEdges,
) -> Result<(), GlareError> {
    let (rows, cols, channels) = pixels.dim();
    let field = VeilField::new(veil, direct, fw, fh, rows, cols, edges)?;
    if channels != 3 {
        return Err(GlareError::ChannelCount { channels });
    }
    // One blended veil row per worker, reused from row to row.
    pixels.axis_iter_mut(Axis(0)).into_par_iter().enumerate().for_each_init(
        || field.line(),
        |line, (y, mut row)| {
            field.blend_row(y, line);
            match row.as_slice_mut() {
                Some(flat) => {
                    for (x, px) in flat.chunks_exact_mut(3).enumerate() {
                        let v = field.add(line, x, [px[0], px[1], px[2]]);
                        px.copy_from_slice(&v);
                    }
                }
                None => {
                    for (x, mut px) in row.axis_iter_mut(Axis(0)).enumerate() {
                        let v = field.add(line, x, [px[0], px[1], px[2]]);
                        px.iter_mut().zip(v).for_each(|(p, v)| *p = v);
                    }
                }
            }
        },
    );
    Ok(())
}

/// Eq 11 for one pixel at a time: [`apply_to_picture_with`] is this applied to every pixel.
///
/// Per row, [`VeilField::blend_row`] blends the two neighbouring foveal veil rows once into a
/// line of `fw` samples (f64); per pixel, [`VeilField::add`] blends the line's two
/// neighbours and returns direct_fraction · pixel + Lv.
#[derive(Debug, Clone)]
pub(crate) struct VeilField<'a> {
    veil: &'a [[f32; 3]],
    direct: Direct<'a>,
    fw: usize,
    fh: usize,
    rows: usize,
    columns: Vec<Tap>,
    edges: VeilEdges,
}

/// The share of a pixel's own light that reaches the fovea unscattered: one for the picture,
/// or one per foveal sample, interpolated as the veil is.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Direct<'a> {
    Uniform(f64),
    PerSample(&'a [f64]),
}

impl<'a> VeilField<'a> {
    /// The field of the `fw` × `fh` foveal `veil` (as [`apply_to_picture`] takes it) over a
    /// picture of `rows` × `cols` pixels.
    ///
    /// # Errors
    /// [`GlareError::InvalidFraction`] for bad `params`, [`GlareError::GridMismatch`] when
    /// `fw`·`fh` ≠ `veil.len()` or either is 0.
    pub(crate) fn new(
        veil: &'a [[f32; 3]],
        direct: Direct<'a>,
        fw: usize,
        fh: usize,
        rows: usize,
        cols: usize,
        edges: VeilEdges,
    ) -> Result<Self, GlareError> {
        let samples = veil.len();
        if fw == 0 || fh == 0 || fw.checked_mul(fh) != Some(samples) {
            return Err(GlareError::GridMismatch { fw, fh, samples });
        }
        if let Direct::PerSample(d) = direct {
            if d.len() != samples {
                return Err(GlareError::GridMismatch { fw, fh, samples: d.len() });
            }
        }
        let columns = (0..cols).map(|x| tap(x, cols, fw, edges)).collect();
        Ok(Self { veil, direct, fw, fh, rows, columns, edges })
    }

    /// A line buffer for [`VeilField::blend_row`] (one per worker, not per pixel): the three
    /// veil channels and the direct share.
    #[must_use]
    pub(crate) fn line(&self) -> Vec<[f64; 4]> {
        vec![[0.0; 4]; self.fw]
    }

    /// Blends the two foveal rows around picture row `y` into `line` (`fw` long).
    pub(crate) fn blend_row(&self, y: usize, line: &mut [[f64; 4]]) {
        let ty = tap(y, self.rows, self.fh, self.edges);
        let fw = self.fw;
        let (top, bottom) = (ty.lo * fw, ty.hi * fw);
        for (x, l) in line.iter_mut().enumerate() {
            let (t, b) = (self.veil[top + x], self.veil[bottom + x]);
            for c in 0..3 {
                l[c] = (1.0 - ty.t) * f64::from(t[c]) + ty.t * f64::from(b[c]);
            }
            if let Direct::PerSample(d) = self.direct {
                l[3] = (1.0 - ty.t) * d[top + x] + ty.t * d[bottom + x];
            }
        }
    }

    /// Pixel `x` of the row blended into `line`, veiled (eq 11): direct · `px` + Lv(x).
    /// Non-finite channels stay non-finite; finite input gives finite output. (Always inlined:
    /// it is a step of a per-pixel loop.)
    #[inline(always)]
    #[must_use]
    pub(crate) fn add(&self, line: &[[f64; 4]], x: usize, px: [f32; 3]) -> [f32; 3] {
        let tx = self.columns[x];
        let (a, b) = (line[tx.lo], line[tx.hi]);
        // One share for the picture is used as it is (no interpolation to round it).
        let direct = match self.direct {
            Direct::Uniform(d) => d,
            Direct::PerSample(_) => (1.0 - tx.t) * a[3] + tx.t * b[3],
        };
        let mut out = [0.0f32; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let lv = (1.0 - tx.t) * a[c] + tx.t * b[c];
            *o = to_f32(direct * f64::from(px[c]) + lv);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcond_taps_extrapolate_half_a_sample_beyond_the_edges() {
        // 8 pixels over 2 samples: pixel 0 sits at position -0.375, pixel 7 at 1.375.
        let t0 = tap(0, 8, 2, VeilEdges::Extrapolate);
        assert_eq!((t0.lo, t0.hi, t0.t), (0, 1, -0.375), "left of the first centre");
        let t7 = tap(7, 8, 2, VeilEdges::Extrapolate);
        assert_eq!((t7.lo, t7.hi, t7.t), (0, 1, 1.375), "right of the last centre");
        let inside = tap(3, 8, 2, VeilEdges::Extrapolate);
        assert_eq!(inside, Tap::new(3, 8, 2), "between centres both rules agree");
    }
}
