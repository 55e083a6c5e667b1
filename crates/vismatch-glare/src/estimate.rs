//! A fast estimate of the veil (eq 9), for deciding whether a scene's veil is visible before
//! paying for the exact O(n²) sum.
//!
//! Each receiver sums the samples of its own and the nearby blocks of b×b samples exactly (the
//! near field, where the glare spread cos θ/θ² is steep), and every farther block as one source
//! at its centre: the luminance-weighted mean direction for the colours (so the first-order
//! error of the grouping cancels) and the plain mean direction for the weights. Far blocks are at
//! least [`NEAR_BLOCKS`] blocks away, so their members' angles differ from the centre's by a
//! small fraction, and the error is of second order in it.

use glam::DVec3;
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};

use crate::sum::{checked_sources, Sources};
use crate::{GlareError, VeilParams, VeilWeight};

/// Blocks within this many block steps of the receiver's own (in both directions) are summed
/// sample by sample: with 2, a far block's nearest member is at least 2 block sides away, 2.8
/// times the block's half-diagonal. With 1 the far blocks are too close for their one-term
/// grouping to stay within [`ESTIMATE_ERROR`]; with 3 the near field costs more than the exact
/// sum on small grids (docs/auto-effects.md, "Design notes").
pub const NEAR_BLOCKS: usize = 2;

/// The largest relative error of [`veil_estimate`] against [`crate::veil`] on the tests' grids
/// (seeded noise with 2% bright sources on 7×5, 40×30 and 83×62 perspective grids and a 90×90
/// grid of a 180° fisheye: worst 3.8%, on 40×30), channel by channel, rounded up: what a caller
/// should allow for. Checked by the unit test `estimate_is_within_its_stated_error`.
pub const ESTIMATE_ERROR: f64 = 0.05;

/// Block side for an `n`-sample grid: about the size that balances the far blocks (n/b²)
/// against the near samples ((2·[`NEAR_BLOCKS`] + 1)² b²) a receiver sums, at least 1.
fn block_side(n: usize) -> usize {
    let near = (2 * NEAR_BLOCKS + 1) as f64;
    let b = (n as f64).sqrt().sqrt() / near.sqrt();
    if b.is_finite() && b >= 1.0 {
        floor_index(b.round().min(64.0))
    } else {
        1
    }
}

/// The far blocks in structure-of-arrays form (row-major over the block grid; an empty block
/// has zero count and sums, so it adds nothing): centres for colours and for weights, colour
/// sums and member counts.
#[derive(Default)]
struct Blocks {
    lum: [Vec<f64>; 3],
    geo: [Vec<f64>; 3],
    sum: [Vec<f64>; 3],
    count: Vec<f64>,
}

impl Blocks {
    /// Σ w·count and Σ w·sum over blocks `range`, seen from unit direction `r`.
    fn sums(&self, r: DVec3, range: std::ops::Range<usize>, weight: VeilWeight) -> [f64; 4] {
        let mut acc = [0.0f64; 4];
        for k in range {
            let cl = r.x * self.lum[0][k] + r.y * self.lum[1][k] + r.z * self.lum[2][k];
            let cg = r.x * self.geo[0][k] + r.y * self.geo[1][k] + r.z * self.geo[2][k];
            let (wn, wd) = (weight.weight(cl), weight.weight(cg));
            acc[0] += wd * self.count[k];
            acc[1] += wn * self.sum[0][k];
            acc[2] += wn * self.sum[1][k];
            acc[3] += wn * self.sum[2][k];
        }
        acc
    }
}

/// An estimate of [`crate::veil`] on a `fw`×`fh` grid (row-major), within [`ESTIMATE_ERROR`]
/// of it on the tests' grids, at a fraction of the cost: about n·(n/b² + 25b²) weights instead
/// of n², b the block side ([`NEAR_BLOCKS`] = 2), so its share of the exact sum's time falls as
/// the grid grows (`cargo run --release -p vismatch-glare --example veil_estimate_cost`; figures
/// in docs/auto-effects.md). Same arguments, units and edge rules as [`crate::veil`]; the result
/// does not depend on the number of threads.
///
/// # Errors
/// As [`crate::veil`], and [`GlareError::GridMismatch`] when `fw`·`fh` is not the number of
/// samples.
pub fn veil_estimate(
    directions: &[Option<DVec3>],
    colors: &[[f32; 3]],
    fw: usize,
    fh: usize,
    params: &VeilParams,
) -> Result<Vec<[f32; 3]>, GlareError> {
    let src = checked_sources(directions, colors, params)?;
    if fw == 0 || fh == 0 || fw.checked_mul(fh) != Some(directions.len()) {
        return Err(GlareError::GridMismatch { fw, fh, samples: directions.len() });
    }
    let b = block_side(directions.len());
    let (bw, bh) = (fw.div_ceil(b), fh.div_ceil(b));
    let mut blocks = Blocks::default();
    for k in 0..bw * bh {
        let (lum, geo, sum, count) = block(&src, (k % bw) * b, (k / bw) * b, b, fw, fh);
        for c in 0..3 {
            blocks.lum[c].push(lum[c]);
            blocks.geo[c].push(geo[c]);
            blocks.sum[c].push(sum[c]);
        }
        blocks.count.push(count);
    }
    // Position in `src` of each grid cell's first source at or after it.
    let at = |cell: usize| src.index.partition_point(|&i| i < cell);
    let weight = params.weight;
    let fraction = params.veil_fraction;
    let received: Vec<[f32; 3]> = (0..src.index.len())
        .into_par_iter()
        .map(|k| {
            let i = src.index[k];
            let (x, y) = (i % fw, i / fw);
            let r = [src.x[k], src.y[k], src.z[k]];
            let rv = DVec3::from_array(r);
            let (bx, by) = (x / b, y / b);
            let (bx0, bx1) = (bx.saturating_sub(NEAR_BLOCKS), (bx + NEAR_BLOCKS).min(bw - 1));
            let (by0, by1) = (by.saturating_sub(NEAR_BLOCKS), (by + NEAR_BLOCKS).min(bh - 1));
            let mut acc = [0.0f64; 4];
            // Near field: each grid row of the near blocks is one contiguous run of sources.
            let (x0, x1) = (bx0 * b, ((bx1 + 1) * b).min(fw));
            for row in by0 * b..((by1 + 1) * b).min(fh) {
                let (lo, hi) = (at(row * fw + x0), at(row * fw + x1));
                let parts = if (lo..hi).contains(&k) { [lo..k, k + 1..hi] } else { [lo..hi, 0..0] };
                for part in parts {
                    let s = src.sums(r, part, weight);
                    for (a, v) in acc.iter_mut().zip(s) {
                        *a += v;
                    }
                }
            }
            // Far field: one source per block, in runs of whole block rows, or of the parts of
            // a near block row left and right of the near blocks.
            for cy in 0..bh {
                let row = cy * bw;
                let runs = if (by0..=by1).contains(&cy) {
                    [row..row + bx0, row + bx1 + 1..row + bw]
                } else {
                    [row..row + bw, 0..0]
                };
                for run in runs {
                    let s = blocks.sums(rv, run, weight);
                    for (a, v) in acc.iter_mut().zip(s) {
                        *a += v;
                    }
                }
            }
            if !(acc[0] > 0.0 && acc[0].is_finite()) {
                return [0.0; 3];
            }
            let scale = fraction / acc[0];
            [1, 2, 3].map(|c| to_f32(acc[c] * scale))
        })
        .collect();
    let mut out = vec![[0.0f32; 3]; directions.len()];
    for (&i, v) in src.index.iter().zip(received) {
        out[i] = v;
    }
    Ok(out)
}

/// The block of side `b` with top-left sample (x0, y0): its luminance-weighted and plain mean
/// directions, colour sums and count (all zero when none of its samples has a direction).
fn block(
    src: &Sources,
    x0: usize,
    y0: usize,
    b: usize,
    fw: usize,
    fh: usize,
) -> (DVec3, DVec3, [f64; 3], f64) {
    let (mut geo, mut lum) = (DVec3::ZERO, DVec3::ZERO);
    let (mut sum, mut count) = ([0.0f64; 3], 0.0f64);
    for y in y0..(y0 + b).min(fh) {
        let (lo, hi) = (
            src.index.partition_point(|&i| i < y * fw + x0),
            src.index.partition_point(|&i| i < y * fw + (x0 + b).min(fw)),
        );
        for k in lo..hi {
            let d = DVec3::new(src.x[k], src.y[k], src.z[k]);
            let l = src.rgb[0][k] + src.rgb[1][k] + src.rgb[2][k];
            geo += d;
            lum += d * l;
            for (c, s) in sum.iter_mut().enumerate() {
                *s += src.rgb[c][k];
            }
            count += 1.0;
        }
    }
    let geo = geo.try_normalize().unwrap_or(DVec3::Z);
    let lum = lum.try_normalize().unwrap_or(geo);
    if count == 0.0 {
        return (geo, geo, [0.0; 3], 0.0);
    }
    (lum, geo, sum, count)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::veil;

    mod grid {
        include!("../examples/support/grid.rs");
    }
    use grid::grid;

    #[test]
    fn estimate_is_within_its_stated_error() {
        for (fw, fh, fisheye, seed) in
            [(7, 5, None, 1), (40, 30, None, 2), (83, 62, None, 3), (90, 90, Some(180.0), 4)]
        {
            let (dirs, cols) = grid(fw, fh, fisheye, seed);
            for params in [VeilParams::PAPER, VeilParams::PCOND] {
                let exact = veil(&dirs, &cols, &params).unwrap();
                let est = veil_estimate(&dirs, &cols, fw, fh, &params).unwrap();
                let mut worst = 0.0f64;
                for (e, a) in exact.iter().zip(&est) {
                    for c in 0..3 {
                        if e[c] > 0.0 {
                            worst = worst.max((f64::from(a[c]) / f64::from(e[c]) - 1.0).abs());
                        } else {
                            assert_eq!(a[c], 0.0, "no veil where the exact sum has none");
                        }
                    }
                }
                eprintln!("{fw}x{fh}: worst relative error {worst:.4}");
                assert!(worst <= ESTIMATE_ERROR, "{fw}x{fh}: error {worst} > {ESTIMATE_ERROR}");
            }
        }
    }

    #[test]
    fn bad_grids_are_errors() {
        let (dirs, cols) = grid(4, 4, None, 5);
        let e = veil_estimate(&dirs, &cols, 3, 4, &VeilParams::PAPER);
        assert!(matches!(e, Err(GlareError::GridMismatch { .. })), "grid must match: {e:?}");
    }
}
