//! The mip-map pyramid behind the variable-acuity filter (paper §5.3: "a mip-map ... with
//! interpolation between levels"; `pcond`'s scan bars in pcond4.c).

use crate::error::AcuityError;
use crate::num::finite_or_zero;
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};

/// How a [`Pyramid`] is built and read near the picture's borders: the one place where the
/// paper's mip-map (which says nothing of borders) and RADIANCE `pcond`'s scan bars differ
/// (pcond4.c: `getascan` builds them, `ascanval` reads them). The sizes of the levels are the
/// same in both (⌊n/2⌋ per side and level, at least 1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum PyramidEdges {
    /// Every pixel weighs the same in every level (an odd side widens the box to n/⌊n/2⌋
    /// pixels, so each level keeps the picture's mean) and a level's samples are mapped onto
    /// the picture by the ratio of their sizes; beyond the outermost sample centres the edge
    /// values hold (clamped, never extrapolated). The default, and the paper mode's rule.
    #[default]
    Clamp,
    /// What `pcond` does, so that its pictures are reproduced up to their borders:
    ///
    /// - each level is the plain 2×2 mean of the one below (`getascan`), so an odd last row or
    ///   column is dropped at every level: level k is the 2ᵏ×2ᵏ box mean of the picture's first
    ///   ⌊W/2ᵏ⌋·2ᵏ columns and ⌊H/2ᵏ⌋·2ᵏ rows, and its sample i is centred on picture pixel
    ///   (i + ½)·2ᵏ − ½ whatever the picture's size;
    /// - `ascanval` interpolates between the two samples nearest to the pixel that lie inside
    ///   the level (the pair starting at index ⌊u⌋ held to [0, n − 2]) with the weight left
    ///   free, so within half a sample of the first centre, and beyond the last (up to
    ///   1½ samples where rows or columns were dropped), it extrapolates the line through
    ///   the two outermost samples;
    /// - and it raises a negative result of that extrapolation to 0, channel by channel.
    ///
    /// Where a level has a single sample on an axis (`pcond` reads outside its arrays there),
    /// that sample holds across the axis. `pcond` only interpolates between levels; here the
    /// level index is still clamped to the last level, so a blur wider than the picture is
    /// not extrapolated across levels as `pcond`'s `acusample` would.
    Pcond,
}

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

/// `pcond`'s taps for `n_in` → ⌊n_in/2⌋ samples (`getascan`): output i is the mean of inputs
/// 2i and 2i + 1, so an odd last input is left out; a single input is kept as it is.
fn pair_taps(n_in: usize, n_out: usize) -> Vec<Taps> {
    (0..n_out)
        .map(|i| {
            if n_in >= 2 {
                Taps { start: 2 * i, len: 2, w: [0.5, 0.5, 0.0, 0.0] }
            } else {
                Taps { start: 0, len: 1, w: [1.0, 0.0, 0.0, 0.0] }
            }
        })
        .collect()
}

/// One level down: each side halved (⌊n/2⌋, at least 1) with the box of `edges` (area-weighted,
/// or `pcond`'s 2×2 pairs), sums in f64. Rows are computed in parallel, each by one thread, so
/// the result does not depend on the thread count.
fn halve(src: ArrayView3<f32>, edges: PyramidEdges) -> Array3<f32> {
    let (h, w, _) = src.dim();
    let (oh, ow) = ((h / 2).max(1), (w / 2).max(1));
    let taps = match edges {
        PyramidEdges::Clamp => halving_taps,
        PyramidEdges::Pcond => pair_taps,
    };
    let xt = taps(w, ow);
    let yt = taps(h, oh);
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
/// By default ([`PyramidEdges::Clamp`]) when a side is odd the box is widened to n/⌊n/2⌋
/// pixels so that every input pixel weighs the same: each level has exactly the mean of the
/// picture (up to f32 rounding), and sampling clamps at the borders. [`PyramidEdges::Pcond`]
/// drops the odd last row or column and extrapolates near the borders, as `pcond` does.
/// Non-finite pixels count as 0 in the coarser levels.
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
    /// Per level, 0 included: the factor from picture coordinates to the level's on each
    /// axis (columns, rows), to map coordinates without a division per sample: the level's
    /// size over the picture's ([`PyramidEdges::Clamp`]) or 2⁻ᵏ ([`PyramidEdges::Pcond`]).
    scale: Vec<(f64, f64)>,
    edges: PyramidEdges,
    /// The picture's (columns, rows), to which sampling coordinates are clamped.
    size: (usize, usize),
}

impl Coarse {
    /// Levels 1 and up of `pixels` (already checked non-empty with three channels), built and
    /// read by the rule of `edges`.
    pub(crate) fn new(pixels: ArrayView3<'_, f32>, edges: PyramidEdges) -> Self {
        let (height, width, _) = pixels.dim();
        let mut levels: Vec<Array3<f32>> = Vec::new();
        let (mut h, mut w) = (height, width);
        while h > 1 || w > 1 {
            let next = match levels.last() {
                Some(prev) => halve(prev.view(), edges),
                None => halve(pixels, edges),
            };
            (h, w) = (next.dim().0, next.dim().1);
            levels.push(next);
        }
        let mut cell = 1.0f64;
        let scale = std::iter::once((1.0, 1.0))
            .chain(levels.iter().map(|c| match edges {
                PyramidEdges::Clamp => {
                    (c.dim().1 as f64 / width as f64, c.dim().0 as f64 / height as f64)
                }
                PyramidEdges::Pcond => {
                    cell *= 0.5;
                    (cell, cell)
                }
            }))
            .collect();
        Coarse { levels, scale, edges, size: (width, height) }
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
        let level = Level { data, w, h, scale: self.scale[i + 1] };
        match self.edges {
            PyramidEdges::Clamp => level.bilinear(x, y),
            PyramidEdges::Pcond => level.pcond(x, y, self.size),
        }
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
    /// Build the pyramid of `pixels`, shape (rows, columns, 3), any memory layout, with the
    /// default borders ([`PyramidEdges::Clamp`]).
    ///
    /// # Errors
    /// [`AcuityError::InvalidShape`] for an empty picture or one without three channels.
    pub fn new(pixels: ArrayView3<'a, f32>) -> Result<Self, AcuityError> {
        Self::with_edges(pixels, PyramidEdges::Clamp)
    }

    /// Build the pyramid of `pixels` with the border rule `edges` ([`PyramidEdges::Pcond`]
    /// to reproduce `pcond`).
    ///
    /// # Errors
    /// [`AcuityError::InvalidShape`] for an empty picture or one without three channels.
    pub fn with_edges(
        pixels: ArrayView3<'a, f32>,
        edges: PyramidEdges,
    ) -> Result<Self, AcuityError> {
        let (height, width, channels) = pixels.dim();
        if height == 0 || width == 0 || channels != 3 {
            return Err(AcuityError::InvalidShape { height, width, channels });
        }
        let coarse = Coarse::new(pixels, edges);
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
    /// pixels extend outward (clamped coordinates), never extrapolated; under
    /// [`PyramidEdges::Pcond`] the coarser levels are read as that rule says (level 0 is the
    /// same in both at pixel centres, the only places `pcond` reads it).
    #[inline]
    fn bilinear(&self, k: usize, x: f64, y: f64) -> [f64; 3] {
        if k.min(self.coarse.levels.len()) > 0 {
            return self.coarse.bilinear(k, x, y);
        }
        let lv = self.base_copy.as_ref().map_or(self.base.view(), |a| a.view());
        let (h, w, _) = lv.dim();
        // Standard layout: `base_copy` exists whenever the picture's own layout is not.
        Level { data: lv.to_slice().unwrap_or(&[]), w, h, scale: (1.0, 1.0) }.bilinear(x, y)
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

/// One level as sampling reads it: row-major `w`×`h`×3 `data`, and `scale` the factor from
/// picture coordinates to the level's on each axis.
struct Level<'d> {
    data: &'d [f32],
    w: usize,
    h: usize,
    scale: (f64, f64),
}

impl Level<'_> {
    /// The bilinear mix of the four samples (`i0`, `j0`)–(`i1`, `j1`) with weights `fx`, `fy`
    /// of the second ones (any real: outside [0, 1] it extrapolates).
    #[inline]
    fn mix(
        &self,
        (i0, i1, fx): (usize, usize, f64),
        (j0, j1, fy): (usize, usize, f64),
    ) -> [f64; 3] {
        let w = self.w;
        let (r0, r1) = (j0 * w * 3, j1 * w * 3);
        let (a, b, c, d) = (r0 + i0 * 3, r0 + i1 * 3, r1 + i0 * 3, r1 + i1 * 3);
        let data = self.data;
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

    /// Bilinear value at picture coordinates (x, y), clamped to the outermost sample centres
    /// ([`PyramidEdges::Clamp`]).
    #[inline]
    fn bilinear(&self, x: f64, y: f64) -> [f64; 3] {
        self.mix(axis_pos(x, self.scale.0, self.w), axis_pos(y, self.scale.1, self.h))
    }

    /// `pcond`'s `ascanval` at picture coordinates (x, y), held to the picture of `size`
    /// (columns, rows): extrapolated beyond the outer sample centres, then raised to 0.
    #[inline]
    fn pcond(&self, x: f64, y: f64, size: (usize, usize)) -> [f64; 3] {
        let gx = axis_pos_pcond(x, self.scale.0, self.w, size.0);
        let gy = axis_pos_pcond(y, self.scale.1, self.h, size.1);
        // Finite input extrapolated up to 2½ samples out stays within a few times its range;
        // the upper bound keeps the f32 result finite even for values near f32::MAX.
        self.mix(gx, gy).map(|v| v.clamp(0.0, f64::from(f32::MAX)))
    }
}

/// Position on one axis of a level with `n` samples, `scale` = n over the picture's pixels on
/// that axis, for picture coordinate `p`: the two neighbouring sample indices and the weight of
/// the second, clamped to the outermost samples.
#[inline]
fn axis_pos(p: f64, scale: f64, n: usize) -> (usize, usize, f64) {
    let p = if p.is_nan() { 0.0 } else { p };
    let u = ((p + 0.5) * scale - 0.5).clamp(0.0, (n - 1) as f64);
    let i0 = floor_index(u).min(n - 1);
    let i1 = (i0 + 1).min(n - 1);
    (i0, i1, u - i0 as f64)
}

/// `pcond`'s position on one axis (`ascanval`): picture coordinate `p` (held to the `n0`
/// pixels of the picture, NaN → 0) at `scale` = 2⁻ᵏ of a level with `n` samples gives
/// u = (p + ½)·2⁻ᵏ − ½; the pair of samples from ⌊u⌋ held to [0, n − 2], and u's offset from
/// the first, free to leave [0, 1]. A level with one sample gives it alone.
#[inline]
fn axis_pos_pcond(p: f64, scale: f64, n: usize, n0: usize) -> (usize, usize, f64) {
    let p = if p.is_nan() { 0.0 } else { p.clamp(0.0, n0.saturating_sub(1) as f64) };
    if n < 2 {
        return (0, 0, 0.0);
    }
    let u = (p + 0.5) * scale - 0.5;
    // u ≥ −½ here, and `floor_index` gives 0 below 0: C's truncation toward zero, as pcond.
    let i0 = floor_index(u).min(n - 2);
    (i0, i0 + 1, u - i0 as f64)
}
