//! The variable-acuity filter (paper §5.3): blur each pixel to the detail the eye resolves at
//! the adaptation luminance around it.

use crate::acuity::acuity;
use crate::error::AcuityError;
use crate::pyramid::{Coarse, PyramidEdges};
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::floor_index;
use vismatch_core::grid::Tap;

/// How the blur level is chosen from the acuity R (cycles/degree) and the picture's resolution
/// ppd (pixels/degree).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum LevelRule {
    /// The paper's Nyquist criterion: the eye resolves a half-cycle of 1/(2R) degree, so a
    /// pixel needs the blur of a box ppd/(2R) pixels wide. Sizes ≤ 1 leave the pixel unchanged;
    /// otherwise the pyramid level is log2(ppd/(2R)), blended linearly in level. La and ppd are
    /// each interpolated bilinearly from the foveal grid, then R = R(La) per pixel.
    #[default]
    Paper,
    /// `pcond`'s `initacuity`/`acusample` (pcond4.c): the sample size is
    /// sr = (π/180)/√(Ω/2)/R = √2·ppd/R pixels (Ω the pixel's solid angle; `pcond` takes half
    /// the cross product of the ray-direction differentials), i.e. 2√2 ≈ 2.83 times the
    /// paper's size. sr is computed at each inner foveal sample, copied to the outer ones from
    /// their inner neighbours (as `initacuity` does), and interpolated bilinearly (not La);
    /// sr ≤ 1 leaves the pixel unchanged; otherwise the two levels with 2^j ≤ sr < 2^(j+1) are
    /// blended linearly in size, weight (sr − 2^j)/2^j on level j+1. (`pcond` also lets a
    /// negative acuity through, which disables the blur below La ≈ 6.5·10⁻¹⁰ cd/m²; here the
    /// floor of [`crate::acuity`] applies in both rules.)
    Pcond,
}

impl LevelRule {
    /// The blur size in pixels for resolution `ppd` and acuity `r` (cycles/degree).
    pub(crate) fn size(self, ppd: f64, r: f64) -> f64 {
        match self {
            LevelRule::Paper => ppd / (2.0 * r),
            LevelRule::Pcond => std::f64::consts::SQRT_2 * ppd / r,
        }
    }

    /// The fractional pyramid level for a blur size (> 1) in pixels.
    fn level(self, size: f64) -> f64 {
        match self {
            LevelRule::Paper => size.log2(),
            LevelRule::Pcond => {
                let j = floor_index(size.log2());
                let base = 2f64.powi(i32::try_from(j).unwrap_or(i32::MAX));
                j as f64 + (size / base - 1.0).clamp(0.0, 1.0)
            }
        }
    }
}

/// `pcond`'s sample size at every foveal sample (`initacuity`): computed at the inner samples
/// only (pcond's solid angle takes differences of the neighbours' ray directions), and each
/// outer sample given the size of the nearest inner one, so the size is flat over the outer
/// 1½ foveal cells. An axis of fewer than three samples has no inner ones (pcond reads
/// memory it never wrote there); each sample keeps its own size along it.
fn pcond_rates(r: &[f64], ppd: &[f64], fw: usize, fh: usize) -> Vec<f64> {
    let inner = |i: usize, n: usize| if n >= 3 { i.clamp(1, n - 2) } else { i };
    (0..fw * fh)
        .map(|k| {
            let src = inner(k / fw, fh) * fw + inner(k % fw, fw);
            LevelRule::Pcond.size(ppd[src], r[src])
        })
        .collect()
}

/// Bilinear interpolation on the foveal grid, row 0 at the top, at the [`Tap`]s of a pixel's
/// column and row: clamped at the edges (never extrapolated, unlike `pcond`'s `acuscan`, which
/// extrapolates the outer half-cell linearly).
fn lerp2(v: &[f64], fw: usize, gx: Tap, gy: Tap) -> f64 {
    let top = (1.0 - gx.t) * v[gy.lo * fw + gx.lo] + gx.t * v[gy.lo * fw + gx.hi];
    let bot = (1.0 - gx.t) * v[gy.hi * fw + gx.lo] + gx.t * v[gy.hi * fw + gx.hi];
    (1.0 - gy.t) * top + gy.t * bot
}

/// The blur size each pixel needs, as both filters (the mip-map and the exact Gaussian)
/// compute it: La and ppd (or, for [`LevelRule::Pcond`], the sample size) interpolated from the
/// foveal grid, then [`LevelRule::size`].
#[derive(Clone)]
pub(crate) struct BlurSizes<'a> {
    la: &'a [f64],
    ppd: &'a [f64],
    fw: usize,
    fh: usize,
    rule: LevelRule,
    /// pcond's rule interpolates the sample size itself, computed at each foveal sample.
    rate: Vec<f64>,
    /// Per foveal cell: whether any pixel in it can need a blur.
    needs: Vec<bool>,
    columns: Vec<Tap>,
}

impl<'a> BlurSizes<'a> {
    /// Sizes for a picture `w` pixels wide on an `fw`×`fh` grid (arguments already validated).
    pub(crate) fn new(
        la: &'a [f64],
        ppd: &'a [f64],
        fw: usize,
        fh: usize,
        w: usize,
        rule: LevelRule,
    ) -> Self {
        let r: Vec<f64> = la.iter().map(|&l| acuity(l).get()).collect();
        let rate: Vec<f64> = match rule {
            LevelRule::Paper => Vec::new(),
            LevelRule::Pcond => pcond_rates(&r, ppd, fw, fh),
        };
        // Per foveal cell (the square between four samples): can any pixel in it need a blur?
        // R is monotonic in La and bilinear weights are convex, so the pixel's R is at least
        // the corners' least and its ppd at most their greatest (and likewise for pcond's
        // interpolated rate).
        let cell = |i: usize, j: usize| -> bool {
            let (i1, j1) = ((i + 1).min(fw - 1), (j + 1).min(fh - 1));
            let idx = [j * fw + i, j * fw + i1, j1 * fw + i, j1 * fw + i1];
            match rule {
                LevelRule::Paper => {
                    let rmin = idx.iter().map(|&k| r[k]).fold(f64::INFINITY, f64::min);
                    let pmax = idx.iter().map(|&k| ppd[k]).fold(0.0, f64::max);
                    rule.size(pmax, rmin) > 1.0
                }
                LevelRule::Pcond => idx.iter().any(|&k| rate[k] > 1.0),
            }
        };
        let needs =
            (0..fh).flat_map(|j| (0..fw).map(move |i| (i, j))).map(|(i, j)| cell(i, j)).collect();
        let columns = (0..w).map(|x| Tap::new(x, w, fw)).collect();
        BlurSizes { la, ppd, fw, fh, rule, rate, needs, columns }
    }

    /// Whether any pixel can need a blur.
    pub(crate) fn any(&self) -> bool {
        self.needs.contains(&true)
    }

    /// The grid position of row `y` of a picture `h` rows high.
    pub(crate) fn row(&self, y: usize, h: usize) -> Tap {
        Tap::new(y, h, self.fh)
    }

    /// The blur size (pixels, > 1) of pixel column `x` in the row at `gy`, or `None` when the
    /// pixel needs no blur.
    pub(crate) fn size(&self, x: usize, gy: Tap) -> Option<f64> {
        let gx = self.columns[x];
        if !self.needs[gy.lo * self.fw + gx.lo] {
            return None;
        }
        let size = match self.rule {
            LevelRule::Paper => {
                let l = lerp2(self.la, self.fw, gx, gy);
                let ppd = lerp2(self.ppd, self.fw, gx, gy);
                self.rule.size(ppd, acuity(l).get())
            }
            LevelRule::Pcond => lerp2(&self.rate, self.fw, gx, gy),
        };
        (size > 1.0).then_some(size)
    }
}

pub(crate) fn validate(
    pixels: &ArrayView3<f32>,
    la: &[f64],
    ppd: &[f64],
    fw: usize,
    fh: usize,
) -> Result<(), AcuityError> {
    let (height, width, channels) = pixels.dim();
    if height == 0 || width == 0 || channels != 3 {
        return Err(AcuityError::InvalidShape { height, width, channels });
    }
    if fw == 0 || fh == 0 {
        return Err(AcuityError::InvalidGrid { fw, fh });
    }
    let expected = fw.checked_mul(fh).ok_or(AcuityError::InvalidGrid { fw, fh })?;
    for (what, len) in [("adaptation luminance", la.len()), ("pixels per degree", ppd.len())] {
        if len != expected {
            return Err(AcuityError::GridLength { what, len, expected });
        }
    }
    if let Some((index, &value)) =
        ppd.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        return Err(AcuityError::InvalidPixelsPerDegree { index, value });
    }
    Ok(())
}

/// The four foveal samples at the corners of the interpolation square whose lower corner is
/// sample (i, j); clamped at the grid's last row and column.
fn square_corners(i: usize, j: usize, fw: usize, fh: usize) -> [usize; 4] {
    let (i1, j1) = ((i + 1).min(fw - 1), (j + 1).min(fh - 1));
    [j * fw + i, j * fw + i1, j1 * fw + i, j1 * fw + i1]
}

/// Largest paper-rule blur size (pixels) in each interpolation square, from acuities `r`.
fn square_sizes(r: &[f64], ppd: &[f64], fw: usize, fh: usize) -> Vec<f64> {
    (0..fw * fh)
        .map(|k| {
            let idx = square_corners(k % fw, k / fw, fw, fh);
            let rmin = idx.iter().map(|&c| r[c]).fold(f64::INFINITY, f64::min);
            let pmax = idx.iter().map(|&c| ppd[c]).fold(0.0, f64::max);
            LevelRule::Paper.size(pmax, rmin)
        })
        .collect()
}

/// The largest blur the paper's rule ([`LevelRule::Paper`]) gives any pixel, in pixels, for
/// each square between four foveal samples (row-major, indexed by its lower corner; the last
/// row and column are half-squares against the edge), from La and pixels per degree on the
/// foveal grid as [`blur_to_acuity`] takes them. Eq 15's acuity rises with La and bilinear
/// weights are convex, so no pixel of a square needs more blur than this; at most 1 means
/// [`blur_to_acuity`] leaves the whole square untouched. This is the filter's own test, for
/// deciding cheaply whether the eye's loss of acuity touches a picture at all.
///
/// # Errors
/// [`AcuityError::InvalidGrid`], [`AcuityError::GridLength`] and
/// [`AcuityError::InvalidPixelsPerDegree`] as [`blur_to_acuity`].
pub fn blur_sizes(
    la: &[f64],
    pixels_per_degree: &[f64],
    fw: usize,
    fh: usize,
) -> Result<Vec<f64>, AcuityError> {
    if fw == 0 || fh == 0 {
        return Err(AcuityError::InvalidGrid { fw, fh });
    }
    let one = Array3::<f32>::zeros((1, 1, 3));
    validate(&one.view(), la, pixels_per_degree, fw, fh)?;
    let r: Vec<f64> = la.iter().map(|&l| acuity(l).get()).collect();
    Ok(square_sizes(&r, pixels_per_degree, fw, fh))
}

/// The variable-acuity filter of §5.3 with the paper's level rule; see
/// [`blur_to_acuity_with`].
///
/// # Errors
/// As [`blur_to_acuity_with`].
///
/// ```
/// use ndarray::Array3;
/// use vismatch_acuity::blur_to_acuity;
///
/// // One-pixel stripes seen at 20 pixels per degree, on a 2 × 1 foveal grid whose left sample is
/// // adapted to daylight (eq 15: 48 cycles/degree, finer than the picture) and right one to
/// // 0.001 cd/m² (3 cycles/degree: a box of 20/6 = 3.3 pixels).
/// let stripes = Array3::from_shape_fn((8, 16, 3), |(_, x, _)| (x % 2) as f32);
/// let out = blur_to_acuity(stripes.view(), &[100.0, 1e-3], &[20.0; 2], 2, 1)?;
/// assert_eq!(out[[4, 0, 0]], stripes[[4, 0, 0]]); // the left edge: untouched
/// assert!((out[[4, 15, 0]] - 0.5).abs() < 0.05); // the right edge: the stripes merge into grey
/// # Ok::<(), vismatch_acuity::AcuityError>(())
/// ```
pub fn blur_to_acuity(
    pixels: ArrayView3<f32>,
    la: &[f64],
    pixels_per_degree: &[f64],
    fw: usize,
    fh: usize,
) -> Result<Array3<f32>, AcuityError> {
    blur_to_acuity_with(pixels, la, pixels_per_degree, fw, fh, LevelRule::Paper)
}

/// The variable-acuity filter (paper §5.3, eq 15): each pixel of `pixels` (rows, columns, 3)
/// gets the blur for the acuity of its adaptation luminance, La (cd/m², row-major `fw`×`fh`
/// foveal grid, row 0 at the top) interpolated bilinearly from the four nearest foveal samples —
/// never from the pixel itself, since the eye adapts to its 1° surround. `pixels_per_degree` is
/// a grid of the same size (the pipeline computes it from the view), interpolated the same way.
///
/// A pixel where the picture cannot show finer detail than the eye resolves (2R ≥ ppd under the
/// paper's rule) is copied unchanged; otherwise it is a trilinear [`crate::Pyramid::sample`] at the
/// level `rule` gives. Non-finite La counts as no light (the acuity floor). Rows run in
/// parallel, each computed by one thread, so the output does not depend on the thread count;
/// for finite non-negative input the output is finite and non-negative.
///
/// [`crate::blur_to_acuity_exact`] is the reference beside it: the same blur sizes, each pixel
/// a directly summed Gaussian of σ = s/√12. The mip-map's kernel is wider than that (on average
/// √3 times the σ at power-of-two sizes, from the bilinear reconstruction within a level) and
/// varies with the pixel's place on the level's grid; docs/accuracy-acuity.md has the figures.
///
/// # Errors
/// [`AcuityError::InvalidShape`] for an empty or non-RGB picture, [`AcuityError::InvalidGrid`]
/// for a zero-sized grid, [`AcuityError::GridLength`] when a slice is not fw·fh long, and
/// [`AcuityError::InvalidPixelsPerDegree`] for a ppd that is not finite and positive.
pub fn blur_to_acuity_with(
    pixels: ArrayView3<f32>,
    la: &[f64],
    pixels_per_degree: &[f64],
    fw: usize,
    fh: usize,
    rule: LevelRule,
) -> Result<Array3<f32>, AcuityError> {
    let blur = AcuityBlur::new(pixels, la, pixels_per_degree, fw, fh, rule)?;
    let mut out = pixels.to_owned();
    blur.apply_in_place(&mut out);
    Ok(out)
}

/// [`blur_to_acuity_with`] written over the picture it reads: the same output, bit for bit,
/// without a second full-size picture (the pyramid's coarser levels, a third of the picture,
/// are all it keeps besides).
///
/// # Errors
/// As [`blur_to_acuity_with`].
pub fn blur_to_acuity_in_place(
    pixels: &mut Array3<f32>,
    la: &[f64],
    pixels_per_degree: &[f64],
    fw: usize,
    fh: usize,
    rule: LevelRule,
) -> Result<(), AcuityError> {
    let blur = AcuityBlur::new(pixels.view(), la, pixels_per_degree, fw, fh, rule)?;
    blur.apply_in_place(pixels);
    Ok(())
}

/// The variable-acuity filter one pixel at a time, for passes that do more per pixel (the
/// pipeline blurs inside its map pass) and for blurring in place.
///
/// Built from the picture, it keeps the pyramid's levels 1 and up and the blur sizes; a pixel's
/// output then depends only on its own value and those levels. Level 0 is sampled only at pixel
/// centres, where its bilinear value is the pixel itself, so [`AcuityBlur::pixel`] needs
/// nothing of the picture but the pixel: any pass may write its output over the picture.
#[derive(Clone)]
pub struct AcuityBlur<'a> {
    sizes: BlurSizes<'a>,
    coarse: Option<Coarse>,
    rule: LevelRule,
    width: usize,
    height: usize,
}

impl std::fmt::Debug for AcuityBlur<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AcuityBlur")
            .field("rule", &self.rule)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("blurs", &self.coarse.is_some())
            .finish_non_exhaustive()
    }
}

/// The grid row of one picture row of an [`AcuityBlur`] ([`AcuityBlur::row`]).
#[derive(Clone, Copy, Debug)]
pub struct BlurRow {
    y: usize,
    gy: Tap,
}

impl<'a> AcuityBlur<'a> {
    /// Prepares the filter for `pixels` (see [`blur_to_acuity_with`] for the arguments), with
    /// the pyramid's default borders ([`PyramidEdges::Clamp`]). The pyramid is built only when
    /// some pixel needs a blur.
    ///
    /// # Errors
    /// As [`blur_to_acuity_with`].
    pub fn new(
        pixels: ArrayView3<f32>,
        la: &'a [f64],
        pixels_per_degree: &'a [f64],
        fw: usize,
        fh: usize,
        rule: LevelRule,
    ) -> Result<Self, AcuityError> {
        Self::with_edges(pixels, la, pixels_per_degree, fw, fh, rule, PyramidEdges::Clamp)
    }

    /// [`AcuityBlur::new`] with the pyramid's border rule `edges`: [`PyramidEdges::Pcond`]
    /// (with [`LevelRule::Pcond`]) reproduces `pcond -a` up to the picture's borders.
    ///
    /// # Errors
    /// As [`blur_to_acuity_with`].
    pub fn with_edges(
        pixels: ArrayView3<f32>,
        la: &'a [f64],
        pixels_per_degree: &'a [f64],
        fw: usize,
        fh: usize,
        rule: LevelRule,
        edges: PyramidEdges,
    ) -> Result<Self, AcuityError> {
        validate(&pixels, la, pixels_per_degree, fw, fh)?;
        let (height, width, _) = pixels.dim();
        let sizes = BlurSizes::new(la, pixels_per_degree, fw, fh, width, rule);
        let coarse = sizes.any().then(|| Coarse::new(pixels, edges));
        Ok(AcuityBlur { sizes, coarse, rule, width, height })
    }

    /// Whether any pixel is blurred at all (if not, [`AcuityBlur::pixel`] is the identity).
    #[must_use]
    pub fn blurs(&self) -> bool {
        self.coarse.is_some()
    }

    /// What [`AcuityBlur::pixel`] needs of picture row `y` (computed once per row).
    #[must_use]
    pub fn row(&self, y: usize) -> BlurRow {
        BlurRow { y, gy: self.sizes.row(y, self.height) }
    }

    /// The output of pixel `x` of `row`, whose value in the picture the filter was built from
    /// is `own`: unchanged (bit for bit) where the eye resolves what the picture shows,
    /// otherwise the trilinear mip-map sample at the level of eq 15's blur size.
    #[inline]
    #[must_use]
    pub fn pixel(&self, row: BlurRow, x: usize, own: [f32; 3]) -> [f32; 3] {
        let Some(coarse) = &self.coarse else { return own };
        match self.sizes.size(x, row.gy) {
            Some(size) => {
                coarse.sample_at_pixel(own, x as f64, row.y as f64, self.rule.level(size))
            }
            None => own,
        }
    }

    /// Blurs `pixels`, the picture the filter was built from, in place; rows in parallel.
    pub fn apply_in_place(&self, pixels: &mut Array3<f32>) {
        if !self.blurs() || pixels.dim() != (self.height, self.width, 3) {
            return;
        }
        pixels.axis_iter_mut(Axis(0)).into_par_iter().enumerate().for_each(|(y, mut line)| {
            let row = self.row(y);
            for (x, mut px) in line.axis_iter_mut(Axis(0)).enumerate() {
                let v = self.pixel(row, x, [px[0], px[1], px[2]]);
                px.iter_mut().zip(v).for_each(|(p, v)| *p = v);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::LevelRule;

    #[test]
    fn paper_level_is_log2_of_the_nyquist_box() {
        // R = 10 cycles/degree at 60 pixels/degree: a half-cycle is 3 pixels, level log2 3.
        let size = LevelRule::Paper.size(60.0, 10.0);
        assert!((size - 3.0).abs() < 1e-12, "size {size}");
        assert!((LevelRule::Paper.level(size) - 3f64.log2()).abs() < 1e-12, "paper level");
    }

    #[test]
    fn pcond_level_is_linear_in_size_between_powers_of_two() {
        // pcond4.c acusample: with 2^j <= sr < 2^(j+1), weight (sr - 2^j)/2^j on level j+1.
        let size = LevelRule::Pcond.size(60.0, 10.0);
        assert!((size - 6.0 * std::f64::consts::SQRT_2).abs() < 1e-12, "size {size}");
        for (sr, want) in [(1.5, 0.5), (2.0, 1.0), (3.0, 1.5), (4.0, 2.0), (6.0, 2.5), (7.9, 2.975)]
        {
            let got = LevelRule::Pcond.level(sr);
            assert!((got - want).abs() < 1e-12, "pcond level({sr}) = {got}, want {want}");
        }
    }
}

#[cfg(test)]
mod pcond_rate_tests {
    use super::*;

    #[test]
    fn pcond_rates_copy_the_perimeter_from_the_inner_samples() {
        // initacuity: sizes at the inner samples of a 4×3 grid, each outer one copied from its
        // nearest inner neighbour (column held to 1..=2, row to 1).
        let (fw, fh) = (4, 3);
        let la: Vec<f64> = (0..fw * fh).map(|k| 10f64.powf(k as f64 / 3.0 - 4.0)).collect();
        let ppd: Vec<f64> = (0..fw * fh).map(|k| 20.0 + k as f64).collect();
        let sizes = BlurSizes::new(&la, &ppd, fw, fh, 40, LevelRule::Pcond);
        let own = |k: usize| LevelRule::Pcond.size(ppd[k], acuity(la[k]).get());
        for (k, src) in [(0, 5), (1, 5), (2, 6), (3, 6), (4, 5), (5, 5), (6, 6), (7, 6), (8, 5)] {
            assert_eq!(sizes.rate[k].to_bits(), own(src).to_bits(), "sample {k} from {src}");
        }
        assert_eq!(sizes.rate[11].to_bits(), own(6).to_bits(), "corner from the inner corner");
        assert_ne!(sizes.rate[0], own(0), "the outer sample's own size is not used");
        // Fewer than three samples on an axis: no inner ones; each keeps its own along it.
        let sizes = BlurSizes::new(&la[..8], &ppd[..8], 4, 2, 40, LevelRule::Pcond);
        for (k, src) in [(0, 1), (4, 5), (7, 6)] {
            assert_eq!(sizes.rate[k].to_bits(), own(src).to_bits(), "2-row grid: {k} from {src}");
        }
    }
}

#[cfg(test)]
mod in_place_tests {
    use super::*;
    use crate::Pyramid;

    /// The filter as it was before it could write over its input: every blurred pixel a
    /// [`Pyramid::sample`] of the unblurred picture, level 0 included.
    fn reference(
        pixels: &Array3<f32>,
        la: &[f64],
        ppd: &[f64],
        (fw, fh): (usize, usize),
        rule: LevelRule,
        edges: PyramidEdges,
    ) -> Array3<f32> {
        let (h, w, _) = pixels.dim();
        let sizes = BlurSizes::new(la, ppd, fw, fh, w, rule);
        let pyr = Pyramid::with_edges(pixels.view(), edges).expect("pyramid");
        let mut out = pixels.clone();
        for y in 0..h {
            let gy = sizes.row(y, h);
            for x in 0..w {
                if let Some(size) = sizes.size(x, gy) {
                    let v = pyr.sample(x as f64, y as f64, rule.level(size));
                    for c in 0..3 {
                        out[[y, x, c]] = v[c];
                    }
                }
            }
        }
        out
    }

    #[test]
    fn in_place_blur_is_the_pyramid_sample_bit_for_bit() {
        let (h, w, fw, fh) = (45, 62, 6, 5);
        let mut s = 12345u64;
        let pixels = Array3::from_shape_fn((h, w, 3), |_| {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            vismatch_core::cast::to_f32((s >> 11) as f64 / (1u64 << 53) as f64 * 4.0)
        });
        // From the acuity floor up to daylight across the grid: some pixels blurred, some not,
        // at levels below and above 1.
        let la: Vec<f64> = (0..fw * fh).map(|k| 10f64.powf(k as f64 / 3.0 - 4.0)).collect();
        let ppd = vec![30.0; fw * fh];
        for rule in [LevelRule::Paper, LevelRule::Pcond] {
            let want = reference(&pixels, &la, &ppd, (fw, fh), rule, PyramidEdges::Clamp);
            let mut got = pixels.clone();
            blur_to_acuity_in_place(&mut got, &la, &ppd, fw, fh, rule).expect("blur");
            let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{rule:?}: in place differs from the pyramid sample");
            let changed = got.iter().zip(&pixels).filter(|(a, b)| a != b).count();
            assert!(changed > 0 && changed < got.len(), "{rule:?}: {changed} changed");
            // pcond's borders, through the per-pixel filter.
            let edges = PyramidEdges::Pcond;
            let want = reference(&pixels, &la, &ppd, (fw, fh), rule, edges);
            let blur = AcuityBlur::with_edges(pixels.view(), &la, &ppd, fw, fh, rule, edges)
                .expect("blur");
            let mut got = pixels.clone();
            blur.apply_in_place(&mut got);
            let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{rule:?} {edges:?}: the filter differs from the pyramid sample");
            assert!(got.iter().all(|v| v.is_finite() && *v >= 0.0), "{rule:?}: finite, ≥ 0");
        }
    }
}
