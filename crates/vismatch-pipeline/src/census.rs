//! Pixel census: counting and repairing values a luminance cannot hold, and
//! the luminance statistics of the report.
//!
//! One rule handles every bad value (documented in README and
//! docs/robustness.md): a channel that is NaN or −∞ becomes 0; a negative
//! channel (lossy EXR compression leaves small ones) becomes 0; +∞ becomes
//! the largest finite value of that channel in the picture, so an
//! "infinitely bright" hot pixel stays the brightest thing in view instead of
//! turning into a black hole. Pixels are counted before repair, so the report
//! says how many were touched; `strict` refuses them instead.

use crate::error::PipelineError;
use crate::plan::Plan;
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;
use std::time::Instant;
use vismatch_core::cast::{floor_index, to_f32};

/// What the census found, before repair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Census {
    /// Pixels with at least one NaN or infinite channel.
    pub nonfinite_pixels: u64,
    /// Pixels with at least one negative finite channel (and no non-finite one).
    pub negative_pixels: u64,
}

impl Census {
    /// The decision note on repaired pixels, if any were.
    pub fn repair_note(&self) -> Option<String> {
        (!self.is_clean()).then(|| {
            format!(
                "repaired {} non-finite and {} negative pixels (NaN, -inf and negatives to 0, \
                 +inf to the channel's largest finite value)",
                self.nonfinite_pixels, self.negative_pixels
            )
        })
    }

    /// True when every pixel was already finite and non-negative.
    pub fn is_clean(&self) -> bool {
        self.nonfinite_pixels == 0 && self.negative_pixels == 0
    }
}

/// The census's scan: bad pixels counted, and each channel's largest finite value.
#[derive(Clone, Copy, Default)]
pub(crate) struct Partial {
    nonfinite: u64,
    negative: u64,
    max_finite: [f32; 3],
}

impl Partial {
    /// Counts one pixel (as read) and raises the channels' largest finite values.
    #[inline(always)]
    fn add(&mut self, px: [f32; 3]) {
        let (mut bad, mut neg) = (false, false);
        for (c, &v) in px.iter().enumerate() {
            if !v.is_finite() {
                bad = true;
            } else {
                if v < 0.0 {
                    neg = true;
                }
                self.max_finite[c] = self.max_finite[c].max(v);
            }
        }
        if bad {
            self.nonfinite += 1;
        } else if neg {
            self.negative += 1;
        }
    }

    fn census(&self) -> Census {
        Census { nonfinite_pixels: self.nonfinite, negative_pixels: self.negative }
    }

    fn merge(mut self, o: Partial) -> Partial {
        self.nonfinite += o.nonfinite;
        self.negative += o.negative;
        for c in 0..3 {
            self.max_finite[c] = self.max_finite[c].max(o.max_finite[c]);
        }
        self
    }
}

fn scan(pixels: ArrayView3<f32>) -> Partial {
    pixels
        .axis_iter(Axis(0))
        .into_par_iter()
        .map(|row| {
            let mut p = Partial::default();
            for px in row.outer_iter() {
                p.add([px[0], px[1], px[2]]);
            }
            p
        })
        .reduce(Partial::default, Partial::merge)
}

/// Count bad pixels without changing anything.
pub fn census(pixels: ArrayView3<f32>) -> Census {
    scan(pixels).census()
}

/// Count bad pixels, then repair them by the rule in the module docs.
pub fn repair(pixels: &mut Array3<f32>) -> Census {
    let p = scan(pixels.view());
    repair_with(pixels, &p);
    p.census()
}

/// Repairs the pixels that `p`, the scan of `pixels`, counted, by the rule in the module docs.
fn repair_with(pixels: &mut Array3<f32>, p: &Partial) {
    if p.census().is_clean() {
        return;
    }
    let top = p.max_finite;
    pixels.axis_iter_mut(Axis(0)).into_par_iter().for_each(|mut row| {
        for mut px in row.outer_iter_mut() {
            for c in 0..3 {
                let v = px[c];
                px[c] = if v.is_nan() || v < 0.0 {
                    0.0
                } else if v == f32::INFINITY {
                    top[c]
                } else {
                    v
                };
            }
        }
    });
}

/// Luminance statistics over every pixel, cd/m².
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LuminanceStats {
    /// Smallest.
    pub min: f64,
    /// 5th percentile.
    pub p05: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

/// Per-pixel luminance (`coef` · rgb, clamped at 0), row-major.
pub fn luminances(pixels: ArrayView3<f32>, coef: [f64; 3]) -> Vec<f32> {
    luminances_scanned(pixels, coef).0
}

/// [`luminances`] and, in the same pass, the census's scan of the pixels as read.
fn luminances_scanned(pixels: ArrayView3<f32>, coef: [f64; 3]) -> (Vec<f32>, Partial) {
    let c = coef_f32(coef);
    let w = pixels.dim().1;
    let mut out = vec![0.0f32; pixels.dim().0 * w];
    if w == 0 {
        return (out, Partial::default());
    }
    let std = pixels.as_standard_layout();
    let data = std.as_slice().unwrap_or(&[]);
    let p = out
        .par_chunks_mut(w)
        .zip(data.par_chunks(3 * w))
        .map(|(o, row)| {
            let mut p = Partial::default();
            for (l, px) in o.iter_mut().zip(row.chunks_exact(3)) {
                let px = [px[0], px[1], px[2]];
                p.add(px);
                *l = pixel_luminance(px, c);
            }
            p
        })
        .reduce(Partial::default, Partial::merge);
    (out, p)
}

/// The luminance coefficients as the per-pixel luminance uses them.
pub(crate) fn coef_f32(coef: [f64; 3]) -> [f32; 3] {
    coef.map(to_f32)
}

/// One pixel's luminance as [`luminances`] computes it (`c` the coefficients as f32): never
/// negative or non-finite.
#[inline(always)]
pub(crate) fn pixel_luminance(px: [f32; 3], c: [f32; 3]) -> f32 {
    let v = c[0] * px[0] + c[1] * px[1] + c[2] * px[2];
    if v.is_finite() {
        v.max(0.0)
    } else {
        0.0
    }
}

/// Order statistics of a luminance buffer. Percentiles are the nearest-rank values, so they
/// are luminances that occur in the picture: the value of rank k in [`f32::total_cmp`] order.
///
/// Found by a two-level radix select instead of sorting: a first pass counts the values by the
/// top 16 bits of their order key, which gives the bucket holding each wanted rank; a second
/// counts, within those buckets only, by the low 16 bits, which gives the value itself. Two
/// parallel passes, no copy of the buffer, and exactly the value a sort would put at that rank.
/// Buffers of fewer than 2¹⁴ values (`SORT_BELOW`) are sorted instead (a copy of their keys): the
/// same values, without zeroing and scanning the 2¹⁶-bucket histograms.
pub fn stats(lum: &[f32]) -> LuminanceStats {
    if lum.is_empty() {
        return LuminanceStats::default();
    }
    let n = lum.len();
    let rank = |q: f64| -> usize { floor_index((q * n as f64).ceil()).clamp(1, n) - 1 };
    let ranks = [0, rank(0.05), rank(0.5), rank(0.95), n - 1];
    let [min, p05, median, p95, max] = select_ranks(lum, ranks).map(f64::from);
    LuminanceStats { min, p05, median, p95, max }
}

/// The key whose unsigned order is [`f32::total_cmp`]'s order.
#[inline]
fn order_key(v: f32) -> u32 {
    let b = v.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

fn key_value(k: u32) -> f32 {
    f32::from_bits(if k >> 31 == 1 { k & 0x7fff_ffff } else { !k })
}

/// Values per rayon task of the counting passes.
const COUNT_CHUNK: usize = 1 << 20;

/// Below this many values [`select_ranks`] sorts rather than counts. The counting passes zero
/// and scan 512 KiB histograms (2¹⁶ buckets), two for the first level and two per distinct
/// wanted bucket for the second, whatever the picture's size: most of a 16×16 picture's run
/// (the pipeline fuzz target's), where sorting 256 keys costs microseconds.
const SORT_BELOW: usize = 1 << 14;

/// The values of `lum` at each of `ranks` (each < `lum.len()`) in total order.
fn select_ranks<const K: usize>(lum: &[f32], ranks: [usize; K]) -> [f32; K] {
    if lum.len() < SORT_BELOW {
        sort_ranks(lum, ranks)
    } else {
        count_ranks(lum, ranks)
    }
}

/// [`select_ranks`] by sorting a copy of the order keys.
fn sort_ranks<const K: usize>(lum: &[f32], ranks: [usize; K]) -> [f32; K] {
    let mut keys: Vec<u32> = lum.iter().map(|&v| order_key(v)).collect();
    keys.sort_unstable();
    ranks.map(|r| key_value(keys[r]))
}

/// [`select_ranks`] by the two-level radix select.
fn count_ranks<const K: usize>(lum: &[f32], ranks: [usize; K]) -> [f32; K] {
    const B: usize = 1 << 16;
    fn count(lum: &[f32], pick: impl Fn(u32) -> Option<usize> + Sync, buckets: usize) -> Vec<u64> {
        lum.par_chunks(COUNT_CHUNK)
            .map(|chunk| {
                let mut h = vec![0u64; buckets];
                for &v in chunk {
                    if let Some(i) = pick(order_key(v)) {
                        h[i] += 1;
                    }
                }
                h
            })
            .reduce(
                || vec![0u64; buckets],
                |mut a, b| {
                    a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                    a
                },
            )
    }
    // The bucket (and the rank within it) of rank r in a histogram.
    let locate = |h: &[u64], r: usize| -> (usize, usize) {
        let mut left = r as u64;
        for (i, &c) in h.iter().enumerate() {
            if left < c {
                return (i, usize::try_from(left).unwrap_or(0));
            }
            left -= c;
        }
        (h.len() - 1, 0)
    };
    let high = count(lum, |k| Some((k >> 16) as usize), B);
    let first = ranks.map(|r| locate(&high, r));
    // Second level: the low 16 bits, one histogram per distinct high bucket.
    let mut wanted: Vec<usize> = first.iter().map(|f| f.0).collect();
    wanted.sort_unstable();
    wanted.dedup();
    // Which second-level histogram each high bucket counts into, if any.
    let mut slot_of = vec![usize::MAX; B];
    for (s, &hi) in wanted.iter().enumerate() {
        slot_of[hi] = s;
    }
    let slot = |hi: usize| Some(slot_of[hi]).filter(|&s| s != usize::MAX);
    let low = count(
        lum,
        |k| slot((k >> 16) as usize).map(|s| s * B + (k & 0xffff) as usize),
        wanted.len() * B,
    );
    first.map(|(hi, r)| {
        let s = slot(hi).unwrap_or(0);
        let (lo, _) = locate(&low[s * B..(s + 1) * B], r);
        // Both below 2¹⁶: the key fits.
        key_value(u32::try_from((hi << 16) | lo).unwrap_or(u32::MAX))
    })
}

/// Per foveal (box-filter) cell: the darkest and brightest pixel luminance (min > max for a
/// cell no pixel falls in) and the largest ratio of an output channel to the output luminance
/// (how far a saturated colour's brightest channel runs ahead of its luminance).
pub(crate) struct CellStats {
    pub(crate) min: Vec<f64>,
    pub(crate) max: Vec<f64>,
    pub(crate) sat: Vec<f64>,
}

/// What [`luminances_with_cells`] needs to gather [`CellStats`]: the foveal grid, the matrix to
/// linear sRGB and `k`, the luminance of raw white.
pub(crate) struct CellGrid {
    pub(crate) fw: usize,
    pub(crate) fh: usize,
    pub(crate) to_srgb: [[f64; 3]; 3],
    pub(crate) k: f64,
}

impl CellGrid {
    /// The plan's foveal grid, its sRGB output path and its white.
    pub(crate) fn of(plan: &Plan) -> Self {
        let (fw, fh) = plan.fovea_size;
        CellGrid { fw, fh, to_srgb: plan.srgb.matrix, k: plan.white_luminance() }
    }
}

/// The per-pixel luminance ([`luminances`]) and, in the same pass over the
/// picture, the [`CellStats`] of `grid`: the veil decision's statistics cost no pass of their
/// own, nor does the census's scan of the pixels as read (returned last). Cells are bands of
/// whole rows (a pixel belongs to the cell its centre falls in), each band computed by one
/// thread, so the result does not depend on the thread count.
pub(crate) fn luminances_with_cells(
    pixels: &Array3<f32>,
    coef: [f64; 3],
    grid: &CellGrid,
) -> (Vec<f32>, CellStats, Partial) {
    let (h, w, _) = pixels.dim();
    let (fw, fh) = (grid.fw, grid.fh);
    let c = coef_f32(coef);
    let cell_of = |p: usize, n: usize, g: usize| -> usize {
        floor_index((p as f64 + 0.5) * g as f64 / n as f64).min(g - 1)
    };
    let cols: Vec<usize> = (0..w).map(|x| cell_of(x, w, fw)).collect();
    let mut lum = vec![0.0f32; h * w];
    let std = pixels.as_standard_layout();
    let data = std.as_slice().unwrap_or(&[]);
    // Each band's rows, its slice of `lum` and of the pixels (cell_of is monotonic in y).
    let mut bands: Vec<(std::ops::Range<usize>, &mut [f32])> = Vec::new();
    let mut rest: &mut [f32] = &mut lum;
    let mut y0 = 0;
    for cy in 0..fh {
        let mut y1 = y0;
        while y1 < h && cell_of(y1, h, fh) == cy {
            y1 += 1;
        }
        let (band, tail) = std::mem::take(&mut rest).split_at_mut((y1 - y0) * w);
        bands.push((y0..y1, band));
        rest = tail;
        y0 = y1;
    }
    // Per band: each cell's (min, max, saturation), and the band's scan.
    type BandCells = (Vec<(f64, f64, f64)>, Partial);
    let per_band: Vec<BandCells> = bands
        .into_par_iter()
        .map(|(ys, band)| {
            let mut acc = vec![(f64::INFINITY, 0.0f64, 1.0f64); fw];
            let mut p = Partial::default();
            for (y, lrow) in ys.zip(band.chunks_exact_mut(w.max(1))) {
                let row = &data[y * w * 3..(y + 1) * w * 3];
                for ((l_out, px), &cx) in lrow.iter_mut().zip(row.chunks_exact(3)).zip(&cols) {
                    let px = [px[0], px[1], px[2]];
                    p.add(px);
                    let l32 = pixel_luminance(px, c);
                    *l_out = l32;
                    cell_add(&mut acc[cx], px, f64::from(l32), grid);
                }
            }
            (acc, p)
        })
        .collect();
    let scan = per_band.iter().fold(Partial::default(), |a, b| a.merge(b.1));
    let flat: Vec<(f64, f64, f64)> = per_band.into_iter().flat_map(|b| b.0).collect();
    let stats = CellStats {
        // A cell no pixel falls in (a grid larger than a tiny picture) keeps min > max.
        min: flat.iter().map(|c| c.0).collect(),
        max: flat.iter().map(|c| c.1).collect(),
        sat: flat.iter().map(|c| c.2).collect(),
    };
    (lum, stats, scan)
}

/// One pixel of [`luminances_with_cells`] into its cell's (min, max, saturation).
#[inline]
fn cell_add(a: &mut (f64, f64, f64), px: [f32; 3], l: f64, grid: &CellGrid) {
    a.0 = a.0.min(l);
    a.1 = a.1.max(l);
    if l > 0.0 {
        let rgb = px.map(|v| f64::from(v.max(0.0)));
        let m = &grid.to_srgb;
        let top = (0..3)
            .map(|i| m[i][0] * rgb[0] + m[i][1] * rgb[1] + m[i][2] * rgb[2])
            .fold(0.0f64, f64::max);
        // Most pixels cannot raise the cell's saturation: skip the division for them. The
        // margin covers the rounding of the product, so the maximum is that of the quotients.
        let num = top * grid.k;
        if num >= a.2 * l * (1.0 - 1e-9) {
            let s = num / l;
            if s.is_finite() {
                a.2 = a.2.max(s);
            }
        }
    }
}

/// What the census pass gives the stages after it.
pub(crate) struct CensusStage {
    /// The picture, bad pixels repaired, in standard layout.
    pub(crate) pixels: Array3<f32>,
    /// How many pixels were repaired.
    pub(crate) census: Census,
    /// Each pixel's luminance as read, cd/m².
    pub(crate) lum: Vec<f32>,
    /// The cells' statistics for the `auto` veil decision, when it needs them.
    pub(crate) cells: Option<CellStats>,
    /// Luminance statistics of the picture as read.
    pub(crate) stats: LuminanceStats,
    /// Milliseconds.
    pub(crate) ms: f64,
}

/// The census stage: repair (or, `strict`, refuse) bad pixels, then per-pixel luminance, its
/// statistics and, with `with_cells`, the per-cell figures the `auto` veil decision reads, all
/// in one pass over the picture.
pub(crate) fn stage(
    pixels: Array3<f32>,
    plan: &Plan,
    with_cells: bool,
    strict: bool,
) -> Result<CensusStage, PipelineError> {
    let t = Instant::now();
    let mut pixels = pixels;
    if !pixels.is_standard_layout() {
        // Every pass below reads rows as flat slices.
        pixels = pixels.as_standard_layout().into_owned();
    }
    // One pass gives the luminances and counts the bad pixels; only a picture that has some
    // is repaired and passed over again (the luminances of the pixels as repaired).
    let pass = |pixels: &Array3<f32>| {
        if with_cells {
            let (lum, cells, scan) = luminances_with_cells(pixels, plan.coef, &CellGrid::of(plan));
            (lum, Some(cells), scan)
        } else {
            let (lum, scan) = luminances_scanned(pixels.view(), plan.coef);
            (lum, None, scan)
        }
    };
    let (mut lum, mut cells, scan) = pass(&pixels);
    let census = scan.census();
    if !census.is_clean() {
        if strict {
            return Err(PipelineError::BadPixels {
                nonfinite: census.nonfinite_pixels,
                negative: census.negative_pixels,
            });
        }
        repair_with(&mut pixels, &scan);
        (lum, cells, _) = pass(&pixels);
    }
    let stats = stats(&lum);
    Ok(CensusStage { pixels, census, lum, cells, stats, ms: crate::timing::ms_since(t) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repair_follows_the_rule_and_counts() {
        let mut p = Array3::<f32>::zeros((1, 4, 3));
        p[[0, 0, 0]] = f32::NAN;
        p[[0, 1, 1]] = f32::INFINITY;
        p[[0, 2, 2]] = -0.01;
        p[[0, 3, 1]] = 5.0;
        p[[0, 3, 2]] = f32::NEG_INFINITY;
        let c = repair(&mut p);
        assert_eq!(c.nonfinite_pixels, 3, "NaN, +inf, -inf pixels");
        assert_eq!(c.negative_pixels, 1, "negative pixel");
        assert_eq!(p[[0, 0, 0]], 0.0, "NaN -> 0");
        assert_eq!(p[[0, 1, 1]], 5.0, "+inf -> channel max");
        assert_eq!(p[[0, 2, 2]], 0.0, "negative -> 0");
        assert_eq!(p[[0, 3, 2]], 0.0, "-inf -> 0");
        assert!(p.iter().all(|v| v.is_finite() && *v >= 0.0), "all repaired");
        assert!(repair(&mut p).is_clean(), "second pass finds nothing");
    }

    #[test]
    fn sorting_and_counting_select_the_same_values() {
        // Special values, duplicates, both signs, across several high buckets, at the sizes
        // either side of the switch between the two.
        let mut rng = drand48::DRAND48::seed(19);
        let special = [0.0, -0.0, f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
        let special = [special.as_slice(), &[f32::MIN_POSITIVE / 3.0, f32::MAX, 1.0, 1.0]].concat();
        for n in [1, 2, 7, 256, SORT_BELOW - 1, SORT_BELOW] {
            let lum: Vec<f32> = (0..n)
                .map(|i| match rng.frand48() {
                    x if x < 0.1 => special[i % special.len()],
                    x if x < 0.5 => {
                        f32::from_bits(u32::try_from(rng.next() & 0xffff_ffff).unwrap_or(0))
                    }
                    x => x * 100.0,
                })
                .collect();
            let ranks = [0, n / 20, n / 2, n - 1 - n / 20, n - 1];
            let (sorted, counted) = (sort_ranks(&lum, ranks), count_ranks(&lum, ranks));
            assert_eq!(sorted.map(f32::to_bits), counted.map(f32::to_bits), "n = {n}");
            assert_eq!(select_ranks(&lum, ranks).map(f32::to_bits), sorted.map(f32::to_bits), "n");
        }
    }

    #[test]
    fn nearest_rank_percentiles() {
        let mut v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        v.reverse();
        let s = stats(&v);
        assert_eq!((s.min, s.p05, s.median, s.p95, s.max), (1.0, 5.0, 50.0, 95.0, 100.0), "ranks");
        assert_eq!(stats(&[]), LuminanceStats::default(), "empty");
    }

    #[test]
    fn radix_select_matches_a_sort() {
        // Seeded values over many octaves, with repeats, zeros, -0.0 and a subnormal, in
        // several chunks of the counting pass.
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut v: Vec<f32> = (0..COUNT_CHUNK * 2 + 12_345)
            .map(|i| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                match i % 97 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => 1.0e-40,
                    3 => 42.0,
                    _ => to_f32(((x >> 11) as f64 / (1u64 << 53) as f64 * 40.0 - 20.0).exp2()),
                }
            })
            .collect();
        let s = stats(&v);
        v.sort_unstable_by(f32::total_cmp);
        let n = v.len();
        let at = |q: f64| f64::from(v[floor_index((q * n as f64).ceil()).clamp(1, n) - 1]);
        let want = (f64::from(v[0]), at(0.05), at(0.5), at(0.95), f64::from(v[n - 1]));
        assert_eq!((s.min, s.p05, s.median, s.p95, s.max), want, "as sorted");
        assert!(s.min.to_bits() == (-0.0f64).to_bits(), "-0.0 sorts first: {}", s.min);
        let same = vec![3.5f32; 1000];
        assert_eq!(stats(&same).median, 3.5, "one value");
    }

    #[test]
    fn the_luminance_passes_scan_as_the_census_does() {
        // Bad pixels of each kind scattered over several rows and cell bands.
        let (h, w) = (23, 17);
        let mut p = Array3::from_shape_fn((h, w, 3), |(y, x, c)| (y * w + x + c) as f32 * 0.01);
        for (i, v) in
            [f32::NAN, f32::INFINITY, -0.5, f32::NEG_INFINITY, -0.0, 1e30].iter().enumerate()
        {
            p[[(i * 7) % h, (i * 5) % w, i % 3]] = *v;
        }
        let want = scan(p.view());
        let grid = CellGrid {
            fw: 3,
            fh: 4,
            to_srgb: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            k: 1.0,
        };
        let coef = [0.3, 0.6, 0.1];
        let (lum, scanned) = luminances_scanned(p.view(), coef);
        let (lum_cells, _, scanned_cells) = luminances_with_cells(&p, coef, &grid);
        for got in [scanned, scanned_cells] {
            assert_eq!(got.census(), want.census(), "counts");
            assert_eq!(got.max_finite, want.max_finite, "largest finite values");
        }
        assert_eq!(want.census(), Census { nonfinite_pixels: 3, negative_pixels: 1 }, "found");
        let same = lum.iter().zip(&lum_cells).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same && lum == luminances(p.view(), coef), "one luminance");
    }
}
