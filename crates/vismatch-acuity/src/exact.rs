//! The reference for the variable-acuity filter: a spatially varying Gaussian summed directly,
//! beside the paper's mip-map ([`crate::blur_to_acuity_with`]).
//!
//! # Why it is the reference
//!
//! Each output pixel is, by construction, a normalised weighted mean of the input pixels around
//! it with a kernel that is isotropic, centred on the pixel and sized from the pixel's own
//! blur size: nothing depends on where the pixel falls in a pyramid grid, on power-of-two
//! levels or on interpolation between them. It is the blur the mip-map approximates, written
//! out as a sum, so a reader can check it term by term.
//!
//! The kernel is matched in second moment to the box the level rule asks for: a box `s`
//! pixels wide has variance s²/12 per axis, so σ = s/√12. (The mip-map itself blurs more
//! than its nominal box: bilinear reconstruction between the samples of a level adds a tent
//! of the level's spacing, and blending levels linearly in level adds variance between
//! powers of two; see `tests/exact.rs` for the measured second moments.)
//!
//! # Cost
//!
//! O(N·σ²): each blurred pixel sums every input pixel within 3σ of it, about 28σ² taps, so
//! the time grows with the square of the blur. Where the whole picture is blurred at the
//! acuity floor (σ ≈ 0.19·ppd) it is far slower than the mip-map, whose cost does not depend
//! on the blur; it is meant for checking, and measuring, the fast path.

use crate::error::AcuityError;
use crate::filter::{blur_to_acuity_with, validate, BlurSizes, LevelRule};
use crate::num::finite_or_zero;
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};

/// Which implementation of the variable-acuity filter to run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum AcuityFilter {
    /// The paper's mip-map with interpolation between levels ([`blur_to_acuity_with`]):
    /// a cost independent of the blur size.
    #[default]
    MipMap,
    /// The exact spatially varying Gaussian summed directly ([`blur_to_acuity_exact`]):
    /// the reference, O(N·σ²).
    ExactGaussian,
}

/// How far the Gaussian is summed, in standard deviations: offsets (dx, dy) with
/// dx² + dy² ≤ (3σ)². The truncated tail holds e^(−4.5) ≈ 1.1% of the weight of a continuous
/// 2-D Gaussian; the weights are renormalised over what is summed.
pub const EXACT_TRUNCATION_SIGMAS: f64 = 3.0;

/// The standard deviation (pixels) of the Gaussian matching a box `size` pixels wide in second
/// moment: a box of width s has variance s²/12.
#[must_use]
pub fn gaussian_sigma(size: f64) -> f64 {
    size / 12f64.sqrt()
}

/// The variable-acuity filter with a choice of implementation: [`blur_to_acuity_with`] for
/// [`AcuityFilter::MipMap`], [`blur_to_acuity_exact`] for [`AcuityFilter::ExactGaussian`].
///
/// # Errors
/// As [`blur_to_acuity_with`].
pub fn blur_to_acuity_using(
    pixels: ArrayView3<f32>,
    la: &[f64],
    pixels_per_degree: &[f64],
    fw: usize,
    fh: usize,
    rule: LevelRule,
    filter: AcuityFilter,
) -> Result<Array3<f32>, AcuityError> {
    match filter {
        AcuityFilter::MipMap => blur_to_acuity_with(pixels, la, pixels_per_degree, fw, fh, rule),
        AcuityFilter::ExactGaussian => {
            blur_to_acuity_exact(pixels, la, pixels_per_degree, fw, fh, rule)
        }
    }
}

/// The reference variable-acuity filter: the same inputs, blur sizes, validation and errors as
/// [`blur_to_acuity_with`], with each blurred pixel the Gaussian-weighted mean of its
/// neighbourhood instead of a mip-map sample.
///
/// For each pixel, the level rule gives the blur size s (pixels) from La and ppd interpolated
/// exactly as the mip-map filter does. A pixel with s ≤ 1 is copied unchanged (bit for bit,
/// as the mip-map filter does). Otherwise, with σ = s/√12 ([`gaussian_sigma`]), the output is
///
/// Σ w(dx, dy)·p(x + dx, y + dy) / Σ w(dx, dy),  w = exp(−(dx² + dy²) / (2σ²)),
///
/// over the offsets with dx² + dy² ≤ (3σ)² ([`EXACT_TRUNCATION_SIGMAS`]) that fall inside the
/// picture: at the edges the weights are renormalised over the pixels that exist (clamped, no
/// extrapolation). Non-finite pixels count as 0 where they are summed, as in the pyramid.
/// Sums are in f64; the centre weight is 1, so the denominator is never below 1 and finite
/// input gives finite output, within the range of the pixels summed.
///
/// Summation is direct, per pixel, in two dimensions: O(N·σ²) (see the module notes), with
/// rows in parallel and each row computed by one thread, so the output does not depend on the
/// thread count.
///
/// # Errors
/// As [`blur_to_acuity_with`].
pub fn blur_to_acuity_exact(
    pixels: ArrayView3<f32>,
    la: &[f64],
    pixels_per_degree: &[f64],
    fw: usize,
    fh: usize,
    rule: LevelRule,
) -> Result<Array3<f32>, AcuityError> {
    validate(&pixels, la, pixels_per_degree, fw, fh)?;
    let (h, w, _) = pixels.dim();
    let sizes = BlurSizes::new(la, pixels_per_degree, fw, fh, w, rule);
    if !sizes.any() {
        return Ok(pixels.to_owned());
    }
    let standard = pixels.as_standard_layout();
    let data = standard.as_slice().unwrap_or(&[]);
    let mut out = Array3::<f32>::zeros((h, w, 3));
    out.axis_iter_mut(Axis(0)).into_par_iter().enumerate().for_each(|(y, mut row)| {
        let gy = sizes.row(y, h);
        let src = pixels.index_axis(Axis(0), y);
        // 1-D weights exp(−d²/(2σ²)) for d = 0..=radius, reused across the row.
        let mut g: Vec<f64> = Vec::new();
        for x in 0..w {
            let Some(size) = sizes.size(x, gy) else {
                for c in 0..3 {
                    row[[x, c]] = src[[x, c]];
                }
                continue;
            };
            let v = gaussian_mean(data, w, h, x, y, gaussian_sigma(size), &mut g);
            for c in 0..3 {
                row[[x, c]] = to_f32(v[c]);
            }
        }
    });
    Ok(out)
}

/// The truncated, renormalised Gaussian mean of the picture `data` (row-major, `w`×`h`×3)
/// around pixel (x, y) with standard deviation `sigma`; `g` is scratch space.
fn gaussian_mean(
    data: &[f32],
    w: usize,
    h: usize,
    x: usize,
    y: usize,
    sigma: f64,
    g: &mut Vec<f64>,
) -> [f64; 3] {
    let reach = EXACT_TRUNCATION_SIGMAS * sigma;
    let reach2 = reach * reach;
    // No offset beyond the picture can fall inside it.
    let radius = floor_index(reach).min(w.max(h));
    g.clear();
    g.extend((0..=radius).map(|d| {
        let d = d as f64;
        (-d * d / (2.0 * sigma * sigma)).exp()
    }));
    let (y0, y1) = (y.saturating_sub(radius), (y + radius).min(h - 1));
    let mut sum = [0.0f64; 3];
    let mut weight = 0.0f64;
    for yy in y0..=y1 {
        let dy = yy.abs_diff(y);
        // The disc dx² + dy² ≤ reach² on this row.
        let half = disc_half_width(reach2, dy).min(radius);
        let (x0, x1) = (x.saturating_sub(half), (x + half).min(w - 1));
        let gy = g[dy];
        let line = &data[yy * w * 3..(yy + 1) * w * 3];
        for xx in x0..=x1 {
            let wt = gy * g[xx.abs_diff(x)];
            let p = &line[xx * 3..xx * 3 + 3];
            for (s, &v) in sum.iter_mut().zip(p) {
                *s += wt * finite_or_zero(v);
            }
            weight += wt;
        }
    }
    sum.map(|s| s / weight)
}

/// The largest k ≥ 0 with k² + dy² ≤ `reach2`, or 0 when dy² > reach2 (the caller only asks
/// for rows with dy ≤ the radius, where dy² ≤ reach2).
fn disc_half_width(reach2: f64, dy: usize) -> usize {
    let dy2 = (dy * dy) as f64;
    if dy2 > reach2 {
        return 0;
    }
    let mut k = floor_index((reach2 - dy2).sqrt());
    // Correct a square root rounded across an integer.
    while k > 0 && (k * k) as f64 + dy2 > reach2 {
        k -= 1;
    }
    while ((k + 1) * (k + 1)) as f64 + dy2 <= reach2 {
        k += 1;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::disc_half_width;
    use vismatch_core::cast::floor_index;

    #[test]
    fn disc_rows_are_the_integer_points_of_the_disc() {
        for reach in [0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 5.0, 7.3] {
            let reach2: f64 = reach * reach;
            for dy in 0..=floor_index(reach) {
                let k = disc_half_width(reach2, dy);
                let inside = |k: usize| ((k * k + dy * dy) as f64) <= reach2;
                assert!(inside(k), "reach {reach}, dy {dy}: k = {k} outside");
                assert!(!inside(k + 1), "reach {reach}, dy {dy}: k + 1 = {} inside", k + 1);
            }
        }
    }
}
