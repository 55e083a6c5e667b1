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

use crate::num::{floor_index, to_f32};
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;

/// What the census found, before repair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Census {
    /// Pixels with at least one NaN or infinite channel.
    pub nonfinite_pixels: u64,
    /// Pixels with at least one negative finite channel (and no non-finite one).
    pub negative_pixels: u64,
}

impl Census {
    /// True when every pixel was already finite and non-negative.
    pub fn is_clean(&self) -> bool {
        self.nonfinite_pixels == 0 && self.negative_pixels == 0
    }
}

#[derive(Clone, Copy, Default)]
struct Partial {
    nonfinite: u64,
    negative: u64,
    max_finite: [f32; 3],
}

impl Partial {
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
                let (mut bad, mut neg) = (false, false);
                for c in 0..3 {
                    let v = px[c];
                    if !v.is_finite() {
                        bad = true;
                    } else {
                        if v < 0.0 {
                            neg = true;
                        }
                        p.max_finite[c] = p.max_finite[c].max(v);
                    }
                }
                if bad {
                    p.nonfinite += 1;
                } else if neg {
                    p.negative += 1;
                }
            }
            p
        })
        .reduce(Partial::default, Partial::merge)
}

/// Count bad pixels without changing anything.
pub fn census(pixels: ArrayView3<f32>) -> Census {
    let p = scan(pixels);
    Census { nonfinite_pixels: p.nonfinite, negative_pixels: p.negative }
}

/// Count bad pixels, then repair them by the rule in the module docs.
pub fn repair(pixels: &mut Array3<f32>) -> Census {
    let p = scan(pixels.view());
    let census = Census { nonfinite_pixels: p.nonfinite, negative_pixels: p.negative };
    if census.is_clean() {
        return census;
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
    census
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
    let (c0, c1, c2) = (to_f32(coef[0]), to_f32(coef[1]), to_f32(coef[2]));
    let w = pixels.dim().1;
    let mut out = vec![0.0f32; pixels.dim().0 * w];
    if w == 0 {
        return out;
    }
    out.par_chunks_mut(w).zip(pixels.axis_iter(Axis(0)).into_par_iter()).for_each(|(o, row)| {
        for (l, px) in o.iter_mut().zip(row.outer_iter()) {
            *l = pixel_luminance([px[0], px[1], px[2]], [c0, c1, c2]);
        }
    });
    out
}

/// One pixel's luminance as [`luminances`] computes it (`c` the coefficients as f32): never
/// negative or non-finite.
#[inline]
pub(crate) fn pixel_luminance(px: [f32; 3], c: [f32; 3]) -> f32 {
    let v = c[0] * px[0] + c[1] * px[1] + c[2] * px[2];
    if v.is_finite() {
        v.max(0.0)
    } else {
        0.0
    }
}

/// Order statistics of a luminance buffer (reorders it). Percentiles are the
/// nearest-rank values, so they are luminances that occur in the picture.
pub fn stats(lum: &mut [f32]) -> LuminanceStats {
    if lum.is_empty() {
        return LuminanceStats::default();
    }
    let n = lum.len();
    let rank = |q: f64| -> usize { floor_index((q * n as f64).ceil()).clamp(1, n) - 1 };
    let mut pick = |k: usize| -> f64 {
        let (_, v, _) = lum.select_nth_unstable_by(k, f32::total_cmp);
        f64::from(*v)
    };
    // Select from the top down so each call partitions a smaller range next.
    let max = pick(n - 1);
    let p95 = pick(rank(0.95));
    let median = pick(rank(0.5));
    let p05 = pick(rank(0.05));
    let min = pick(0);
    LuminanceStats { min, p05, median, p95, max }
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
    fn nearest_rank_percentiles() {
        let mut v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        v.reverse();
        let s = stats(&mut v);
        assert_eq!((s.min, s.p05, s.median, s.p95, s.max), (1.0, 5.0, 50.0, 95.0, 100.0), "ranks");
        assert_eq!(stats(&mut []), LuminanceStats::default(), "empty");
    }
}
