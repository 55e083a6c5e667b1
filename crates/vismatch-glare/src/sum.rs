//! The direct O(n²) veil sum (eq 9) and the adaptation image (eq 12).

use glam::DVec3;
use rayon::prelude::*;
use vismatch_core::cast::to_f32;

use crate::{GlareError, VeilParams, VeilWeight};

/// Sources are summed this many at a time in independent lanes, so the compiler can vectorise the
/// inner loop; the lanes are combined in a fixed order, so the result depends only on the input.
const LANES: usize = 8;

/// Shortest direction accepted; anything shorter names no direction.
const MIN_DIRECTION_LENGTH: f64 = 1e-12;

/// The sources: unit directions and colours of the samples that have a direction, in
/// structure-of-arrays form for the inner loop.
pub(crate) struct Sources {
    /// Index of each source among all samples, increasing.
    pub(crate) index: Vec<usize>,
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) z: Vec<f64>,
    pub(crate) rgb: [Vec<f64>; 3],
}

impl Sources {
    /// Normalises the directions (`None` samples are left out: they contribute nothing) and
    /// widens the colours, clamping negative channels (lossy-compression noise) to 0.
    pub(crate) fn new(
        directions: &[Option<DVec3>],
        colors: &[[f32; 3]],
    ) -> Result<Self, GlareError> {
        let mut s = Self {
            index: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
            rgb: [Vec::new(), Vec::new(), Vec::new()],
        };
        for (index, (dir, col)) in directions.iter().zip(colors).enumerate() {
            for (channel, &value) in col.iter().enumerate() {
                if !value.is_finite() {
                    return Err(GlareError::InvalidColor { index, channel, value });
                }
            }
            let Some(d) = dir else { continue };
            let length = d.length();
            if !length.is_finite() || length <= MIN_DIRECTION_LENGTH {
                let length = if d.is_finite() { length } else { f64::NAN };
                return Err(GlareError::InvalidDirection { index, length });
            }
            let u = *d / length;
            s.index.push(index);
            s.x.push(u.x);
            s.y.push(u.y);
            s.z.push(u.z);
            for (channel, &value) in col.iter().enumerate() {
                s.rgb[channel].push(f64::from(value.max(0.0)));
            }
        }
        Ok(s)
    }

    /// The unit direction of source `k`.
    pub(crate) fn direction(&self, k: usize) -> DVec3 {
        DVec3::new(self.x[k], self.y[k], self.z[k])
    }

    /// The same sources in the order `order` (indices into these), e.g. a tree's.
    pub(crate) fn permuted(&self, order: &[usize]) -> Self {
        let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        Self {
            index: order.iter().map(|&k| self.index[k]).collect(),
            x: pick(&self.x),
            y: pick(&self.y),
            z: pick(&self.z),
            rgb: [pick(&self.rgb[0]), pick(&self.rgb[1]), pick(&self.rgb[2])],
        }
    }

    /// Per-source values back at their samples' places among `len`; the default (0) for the
    /// samples that have no direction.
    pub(crate) fn scatter<T: Copy + Default>(&self, received: Vec<T>, len: usize) -> Vec<T> {
        let mut out = vec![T::default(); len];
        for (&i, v) in self.index.iter().zip(received) {
            out[i] = v;
        }
        out
    }

    /// Σ w, Σ w·R, Σ w·G, Σ w·B over the sources in `range`, seen from unit direction `r`.
    #[inline(always)]
    pub(crate) fn sums(
        &self,
        r: [f64; 3],
        range: std::ops::Range<usize>,
        weight: VeilWeight,
    ) -> [f64; 4] {
        let (x, y, z) = (&self.x[range.clone()], &self.y[range.clone()], &self.z[range.clone()]);
        let (cr, cg, cb) =
            (&self.rgb[0][range.clone()], &self.rgb[1][range.clone()], &self.rgb[2][range]);
        let mut acc = [[0.0f64; LANES]; 4];
        let chunks =
            x.chunks_exact(LANES).zip(y.chunks_exact(LANES)).zip(z.chunks_exact(LANES)).zip(
                cr.chunks_exact(LANES).zip(cg.chunks_exact(LANES)).zip(cb.chunks_exact(LANES)),
            );
        for (((x, y), z), ((cr, cg), cb)) in chunks {
            // Straight-line lanes: independent weights first, then the accumulations.
            let mut w = [0.0f64; LANES];
            for l in 0..LANES {
                w[l] = weight.weight(r[0] * x[l] + r[1] * y[l] + r[2] * z[l]);
            }
            for l in 0..LANES {
                acc[0][l] += w[l];
                acc[1][l] += w[l] * cr[l];
                acc[2][l] += w[l] * cg[l];
                acc[3][l] += w[l] * cb[l];
            }
        }
        let tail = x.len() - x.len() % LANES;
        for j in tail..x.len() {
            let w = weight.weight(r[0] * x[j] + r[1] * y[j] + r[2] * z[j]);
            acc[0][0] += w;
            acc[1][0] += w * cr[j];
            acc[2][0] += w * cg[j];
            acc[3][0] += w * cb[j];
        }
        acc.map(|lanes| lanes.iter().sum())
    }
}

/// The veiling luminance at every sample (eq 9):
/// Lv_i = veil_fraction · Σ_{j≠i} C_j w_ij / Σ_{j≠i} w_ij for each colour channel, so the veil
/// has the colour of its sources.
///
/// `directions[i]` is sample i's view direction (any length > 0; normalised here), `None` when
/// it lies outside the projection: such a sample neither receives veil (its veil is 0) nor
/// contributes. Sources at or beyond 90° from i contribute nothing; a sample with no source
/// within 90° gets no veil. `colors` are in any linear unit (the veil comes out in the same one);
/// negative channels count as 0. Pairs closer than [`crate::MIN_SEPARATION`] are weighted as if
/// that far apart. The cost is O(n²), parallel over receivers, and the result does not depend on
/// the number of threads.
///
/// # Errors
/// [`GlareError::InvalidFraction`] for bad `params`, [`GlareError::LengthMismatch`] when the
/// slices differ in length, [`GlareError::InvalidDirection`] for a zero-length or non-finite
/// direction, [`GlareError::InvalidColor`] for a non-finite colour.
///
/// ```
/// use glam::DVec3;
/// use vismatch_glare::{veil, VeilParams};
///
/// // Samples at 0°, 5° and 10° along a line, and one outside the projection; the first is lit.
/// let at = |deg: f64| Some(DVec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos()));
/// let dirs = [at(0.0), at(5.0), at(10.0), None];
/// let colors = [[100.0f32; 3], [0.0; 3], [0.0; 3], [100.0; 3]];
/// let lv = veil(&dirs, &colors, &VeilParams::PAPER)?;
/// // The middle sample sees the light and the dark sample both 5° away: half the light.
/// assert!((lv[1][0] - 0.087 * 50.0).abs() < 1e-4);
/// // The third sees the light at 10° and the dark at 5°: w = cos θ/θ² weighs the light less.
/// let w = |deg: f64| deg.to_radians().cos() / deg.to_radians().powi(2);
/// let want = 0.087 * 100.0 * w(10.0) / (w(10.0) + w(5.0));
/// assert!((f64::from(lv[2][0]) - want).abs() < 1e-4);
/// // A sample with no direction neither receives nor casts a veil.
/// assert_eq!(lv[3], [0.0; 3]);
/// # Ok::<(), vismatch_glare::GlareError>(())
/// ```
pub fn veil(
    directions: &[Option<DVec3>],
    colors: &[[f32; 3]],
    params: &VeilParams,
) -> Result<Vec<[f32; 3]>, GlareError> {
    let src = checked_sources(directions, colors, params)?;
    let received = direct_received(&src, params).into_iter().map(|(v, _)| v).collect();
    Ok(src.scatter(received, directions.len()))
}

/// Eq 9 at every source of `src` (in its order) by the direct sum, with the sum of the weights
/// it divided by (Σ_{j≠i} w_ij; 0 when no source lies within 90°).
pub(crate) fn direct_received(src: &Sources, params: &VeilParams) -> Vec<([f32; 3], f64)> {
    let n = src.index.len();
    let weight = params.weight;
    let fraction = params.veil_fraction;
    // Receivers are the sources themselves (samples without a direction receive nothing).
    (0..n)
        .into_par_iter()
        .map(|k| {
            let r = [src.x[k], src.y[k], src.z[k]];
            let below = src.sums(r, 0..k, weight);
            let above = src.sums(r, k + 1..n, weight);
            let total = below[0] + above[0];
            if !(total > 0.0 && total.is_finite()) {
                return ([0.0; 3], 0.0);
            }
            let scale = fraction / total;
            ([1, 2, 3].map(|c| to_f32((below[c] + above[c]) * scale)), total)
        })
        .collect()
}

/// The checks both veil sums make, and their sources.
pub(crate) fn checked_sources(
    directions: &[Option<DVec3>],
    colors: &[[f32; 3]],
    params: &VeilParams,
) -> Result<Sources, GlareError> {
    params.validate()?;
    if directions.len() != colors.len() {
        return Err(GlareError::LengthMismatch {
            what: "directions against colours",
            left: directions.len(),
            right: colors.len(),
        });
    }
    Sources::new(directions, colors)
}

/// The adaptation colour of each foveal sample (eq 12): La_i = direct_fraction · C_i + Lv_i, the
/// light that reaches the fovea unscattered plus the veil scattered onto it.
///
/// # Errors
/// [`GlareError::InvalidFraction`] for bad `params`, [`GlareError::LengthMismatch`] when
/// `colors` and `veil` differ in length.
pub fn adapt(
    colors: &[[f32; 3]],
    veil: &[[f32; 3]],
    params: &VeilParams,
) -> Result<Vec<[f32; 3]>, GlareError> {
    params.validate()?;
    if colors.len() != veil.len() {
        return Err(GlareError::LengthMismatch {
            what: "colours against veil",
            left: colors.len(),
            right: veil.len(),
        });
    }
    let direct = params.direct_fraction;
    Ok(colors
        .iter()
        .zip(veil)
        .map(|(c, v)| [0, 1, 2].map(|k| to_f32(direct * f64::from(c[k]) + f64::from(v[k]))))
        .collect())
}
