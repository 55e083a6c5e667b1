//! The mip-map pyramid behind the variable-acuity filter (paper §5.3: "a mip-map ... with
//! interpolation between levels"; `pcond`'s scan bars in pcond4.c).

use crate::error::AcuityError;
use crate::num::finite_or_zero;
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};

/// The input pixels one output pixel of a 1-D halving covers, with their weights (at most four:
/// a span of n/⌊n/2⌋ ≤ 3 input pixels can straddle four).
#[derive(Clone, Copy, Debug)]
struct Taps {
    start: usize,
    len: usize,
    w: [f64; 4],
}

/// Area-weighted box taps for `n_in` → `n_out` samples. Computed in integers: output `i`
/// covers [i·n_in, (i+1)·n_in) and input `j` covers [j·n_out, (j+1)·n_out) in units of
/// 1/(n_in·n_out), so the weights are exact ratios and every input weighs n_out/n_in in total.
fn halving_taps(n_in: usize, n_out: usize) -> Vec<Taps> {
    (0..n_out)
        .map(|i| {
            let (lo, hi) = (i * n_in, (i + 1) * n_in);
            let start = lo / n_out;
            let end = hi.div_ceil(n_out).min(n_in);
            let mut t = Taps { start, len: 0, w: [0.0; 4] };
            for j in start..end {
                let overlap = hi.min((j + 1) * n_out).saturating_sub(lo.max(j * n_out));
                if overlap > 0 && t.len < 4 {
                    t.w[j - start] = overlap as f64 / n_in as f64;
                    t.len = j - start + 1;
                }
            }
            t
        })
        .collect()
}

/// One level down: each side halved (⌊n/2⌋, at least 1) with an area-weighted box, sums in f64.
/// Rows are computed in parallel, each by one thread, so the result does not depend on the
/// thread count.
fn halve(src: ArrayView3<f32>) -> Array3<f32> {
    let (h, w, _) = src.dim();
    let (oh, ow) = ((h / 2).max(1), (w / 2).max(1));
    let xt = halving_taps(w, ow);
    let yt = halving_taps(h, oh);
    let mut out = Array3::<f32>::zeros((oh, ow, 3));
    out.axis_iter_mut(Axis(0)).into_par_iter().zip(yt.par_iter()).for_each(|(mut row, ty)| {
        for (x, tx) in xt.iter().enumerate() {
            let mut s = [0.0f64; 3];
            for a in 0..ty.len {
                let y = ty.start + a;
                for b in 0..tx.len {
                    let wt = ty.w[a] * tx.w[b];
                    let xi = tx.start + b;
                    for (c, sc) in s.iter_mut().enumerate() {
                        *sc += wt * finite_or_zero(src[[y, xi, c]]);
                    }
                }
            }
            for (c, sc) in s.iter().enumerate() {
                row[[x, c]] = to_f32(*sc);
            }
        }
    });
    out
}

/// A mip-map of a (rows, columns, 3) picture: level 0 is the picture itself (borrowed), each
/// further level halves each side (⌊n/2⌋, at least 1, the sizes `pcond` uses) with an
/// area-weighted 2×2 box, down to 1×1.
///
/// When a side is odd the box is widened to n/⌊n/2⌋ pixels so that every input pixel weighs the
/// same: each level has exactly the mean of the picture (up to f32 rounding), where `pcond`
/// drops the last row or column. Non-finite pixels count as 0 in the coarser levels.
#[derive(Clone, Debug)]
pub struct Pyramid<'a> {
    base: ArrayView3<'a, f32>,
    /// Level 0 in standard (row-major, contiguous) layout when `base` is not: sampling reads
    /// flat slices.
    base_copy: Option<Array3<f32>>,
    coarse: Coarse,
}

/// The levels of a [`Pyramid`] below the picture (1 and up), owned: what the filter samples
/// besides the pixel itself, so that it can write its output over the picture it reads.
#[derive(Clone, Debug)]
pub(crate) struct Coarse {
    levels: Vec<Array3<f32>>,
    /// Per level, 0 included: (columns, rows) of the level over those of the picture, to map
    /// coordinates without a division per sample.
    scale: Vec<(f64, f64)>,
}

impl Coarse {
    /// Levels 1 and up of `pixels` (already checked non-empty with three channels).
    pub(crate) fn new(pixels: ArrayView3<'_, f32>) -> Self {
        let (height, width, _) = pixels.dim();
        let mut levels: Vec<Array3<f32>> = Vec::new();
        let (mut h, mut w) = (height, width);
        while h > 1 || w > 1 {
            let next = match levels.last() {
                Some(prev) => halve(prev.view()),
                None => halve(pixels),
            };
            (h, w) = (next.dim().0, next.dim().1);
            levels.push(next);
        }
        let scale = std::iter::once((1.0, 1.0))
            .chain(
                levels
                    .iter()
                    .map(|c| (c.dim().1 as f64 / width as f64, c.dim().0 as f64 / height as f64)),
            )
            .collect();
        Coarse { levels, scale }
    }

    /// Number of levels, the picture included.
    pub(crate) fn levels(&self) -> usize {
        self.levels.len() + 1
    }

    /// Bilinear value of coarse level `k` ≥ 1 (clamped to the last) at picture coordinates, as
    /// [`Pyramid`] samples it.
    #[inline]
    fn bilinear(&self, k: usize, x: f64, y: f64) -> [f64; 3] {
        let i = k.clamp(1, self.levels.len().max(1)) - 1;
        let Some(lv) = self.levels.get(i) else { return [0.0; 3] };
        let (h, w, _) = lv.dim();
        // Standard layout by construction (fresh arrays).
        let data = lv.as_slice().unwrap_or(&[]);
        bilinear_in(data, w, h, self.scale[i + 1], x, y)
    }

    /// Trilinear sample at picture coordinates (x, y), pixel centres at integers, as
    /// [`Pyramid::sample`]: `own` is the picture's own value at (x, y) when x and y are whole
    /// pixels (level 0's bilinear there is the pixel itself), `None` otherwise (level 0 is then
    /// not available here; only levels ≥ 1 may be asked for).
    #[inline]
    pub(crate) fn sample_at_pixel(&self, own: [f32; 3], x: f64, y: f64, level: f64) -> [f32; 3] {
        let top = (self.levels() - 1) as f64;
        let level = if level.is_nan() { 0.0 } else { level.clamp(0.0, top) };
        let k0 = floor_index(level);
        let t = level - k0 as f64;
        // Level 0 at a pixel centre: both bilinear weights are 0, the pixel's own value. The
        // `+ 0.0` is what the weighted sum adds for the neighbours' zero weights.
        let at = |k: usize| -> [f64; 3] {
            if k == 0 {
                own.map(|v| finite_or_zero(v) + 0.0)
            } else {
                self.bilinear(k, x, y)
            }
        };
        let a = at(k0);
        if t <= 0.0 {
            return a.map(to_f32);
        }
        let b = at(k0 + 1);
        [0, 1, 2].map(|c| to_f32((1.0 - t) * a[c] + t * b[c]))
    }
}

impl<'a> Pyramid<'a> {
    /// Build the pyramid of `pixels`, shape (rows, columns, 3), any memory layout.
    ///
    /// # Errors
    /// [`AcuityError::InvalidShape`] for an empty picture or one without three channels.
    pub fn new(pixels: ArrayView3<'a, f32>) -> Result<Self, AcuityError> {
        let (height, width, channels) = pixels.dim();
        if height == 0 || width == 0 || channels != 3 {
            return Err(AcuityError::InvalidShape { height, width, channels });
        }
        let coarse = Coarse::new(pixels);
        let base_copy =
            (!pixels.is_standard_layout()).then(|| pixels.as_standard_layout().into_owned());
        Ok(Pyramid { base: pixels, base_copy, coarse })
    }

    /// Number of levels, the picture included: ⌊log2 max(width, height)⌋ + 1.
    #[must_use]
    pub fn levels(&self) -> usize {
        self.coarse.levels()
    }

    /// Level `k` (0 = the picture), shape (rows, columns, 3); `k` past the last level gives the
    /// last (1×1) level.
    #[must_use]
    pub fn level(&self, k: usize) -> ArrayView3<'_, f32> {
        match k.min(self.coarse.levels.len()).checked_sub(1) {
            None => self.base.view(),
            Some(i) => self.coarse.levels[i].view(),
        }
    }

    /// Bilinear value of level `k` at picture coordinates: pixel (column i, row j) of level 0 is
    /// centred at (x, y) = (i, j), so level k's pixel centres sit at (x + ½)·Wk/W0 − ½. Edge
    /// pixels extend outward (clamped coordinates), never extrapolated.
    #[inline]
    fn bilinear(&self, k: usize, x: f64, y: f64) -> [f64; 3] {
        if k.min(self.coarse.levels.len()) > 0 {
            return self.coarse.bilinear(k, x, y);
        }
        let lv = self.base_copy.as_ref().map_or(self.base.view(), |a| a.view());
        let (h, w, _) = lv.dim();
        // Standard layout: `base_copy` exists whenever the picture's own layout is not.
        bilinear_in(lv.to_slice().unwrap_or(&[]), w, h, (1.0, 1.0), x, y)
    }

    /// Trilinear sample: bilinear at picture coordinates (x, y) (column, row of level 0, pixel
    /// centres at integers, continuous) in the two levels around the fractional `level`,
    /// blended linearly in level. `level` is clamped to [0, levels − 1] (NaN → 0) and (x, y) to
    /// the picture (NaN → 0), so any input gives finite output for finite pixels.
    #[must_use]
    pub fn sample(&self, x: f64, y: f64, level: f64) -> [f32; 3] {
        let top = (self.levels() - 1) as f64;
        let level = if level.is_nan() { 0.0 } else { level.clamp(0.0, top) };
        let k0 = floor_index(level);
        let t = level - k0 as f64;
        let a = self.bilinear(k0, x, y);
        if t <= 0.0 {
            return a.map(to_f32);
        }
        let b = self.bilinear(k0 + 1, x, y);
        [0, 1, 2].map(|c| to_f32((1.0 - t) * a[c] + t * b[c]))
    }
}

/// Bilinear value of a level stored row-major in `data` (`w`×`h`×3), `scale` its size over the
/// picture's, at picture coordinates (x, y).
#[inline]
fn bilinear_in(data: &[f32], w: usize, h: usize, scale: (f64, f64), x: f64, y: f64) -> [f64; 3] {
    let (sx, sy) = scale;
    let (i0, i1, fx) = axis_pos(x, sx, w);
    let (j0, j1, fy) = axis_pos(y, sy, h);
    let (r0, r1) = (j0 * w * 3, j1 * w * 3);
    let (a, b, c, d) = (r0 + i0 * 3, r0 + i1 * 3, r1 + i0 * 3, r1 + i1 * 3);
    let (Some(pa), Some(pb), Some(pc), Some(pd)) =
        (data.get(a..a + 3), data.get(b..b + 3), data.get(c..c + 3), data.get(d..d + 3))
    else {
        return [0.0; 3];
    };
    let mut out = [0.0f64; 3];
    for (ch, o) in out.iter_mut().enumerate() {
        let top = (1.0 - fx) * finite_or_zero(pa[ch]) + fx * finite_or_zero(pb[ch]);
        let bot = (1.0 - fx) * finite_or_zero(pc[ch]) + fx * finite_or_zero(pd[ch]);
        *o = (1.0 - fy) * top + fy * bot;
    }
    out
}

/// Position on one axis of a level with `n` samples, `scale` = n over the picture's pixels on
/// that axis, for picture coordinate `p`: the two neighbouring sample indices and the weight of
/// the second.
#[inline]
fn axis_pos(p: f64, scale: f64, n: usize) -> (usize, usize, f64) {
    let p = if p.is_nan() { 0.0 } else { p };
    let u = ((p + 0.5) * scale - 0.5).clamp(0.0, (n - 1) as f64);
    let i0 = floor_index(u).min(n - 1);
    let i1 = (i0 + 1).min(n - 1);
    (i0, i1, u - i0 as f64)
}
