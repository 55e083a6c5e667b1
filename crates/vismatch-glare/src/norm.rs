//! How eq 9's weighted mean is normalised, and the veil with its direct share per sample.
//!
//! Eq 9 divides each sample's weighted sum by the weights of the samples *inside the picture*.
//! A sample at the border has half its near neighbours, so the distant samples it does see
//! weigh up to twice as much as they do for a sample inside: a dark border next to a bright
//! interior is veiled more than the columns beside it, and a monotone ramp comes out
//! non-monotone (the paper and pcond alike). The paper's 0.087 is the Stiles-Holladay law
//! integrated over a uniform field outside the fovea (`../shared/research/observer.md`): a
//! statement about the whole visual field, not about the picture's crop.
//!
//! [`VeilNorm::Reference`] divides instead, where a sample's surround is thinner than that of
//! a reference sample (the picture's centre, which has the fullest), by the reference's weight
//! sum: the light of the picture reaches a border sample weighted as it would reach it with
//! the picture extended by black. Samples are not equal cells of the sky (a wide perspective
//! view packs its edge columns twice as densely per steradian as its centre, a panorama its
//! pole rows far more), so "thinner" is judged per steradian: with ω the sample's solid angle,
//! k_i = min(1, W_i·ω_i / (W_ref·ω_ref)), the veil is eq 9's times k_i, and the share of the
//! veil the missing surround would have given, veil_fraction · (1 − k_i), stays with the
//! sample's own light (its direct share grows by as much), so that:
//!
//! - a uniform field is unchanged everywhere, and its centre keeps the paper's 0.087 L veil;
//! - the centre, and any sample surrounded at least as well (a panorama's, where every sample
//!   sees the whole hemisphere), get eq 9 exactly;
//! - no sample is veiled more than eq 9 veils it;
//! - where the divisor W_i/k_i = W_ref·ω_ref/ω_i is constant (equal cells) the veil is a
//!   positive linear filter of the picture, and the adaptation La = (1 − r_i)·C_i + Σ a_ij C_j
//!   (Σ_j a_ij = r_i) is monotone along any row or column ramp: a monotone picture is a sum of
//!   steps, and for each step the weight a receiver gets from the bright side only grows as
//!   it moves toward it, and from the dark side only shrinks as it moves away. Over unequal
//!   cells the divisor varies smoothly with ω, which the property tests of monotone ramps
//!   (tests/properties.rs) check through the whole operator.

use glam::DVec3;

use crate::{GlareError, VeilParams, VeilSum};

/// How each sample's weighted mean is normalised (eq 9).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum VeilNorm<'a> {
    /// By the sample's own weight sum over the picture, as eq 9 and pcond (`compveil`) do.
    #[default]
    Eq9,
    /// Per steradian, by the larger of the sample's own weight sum and that of the sample at
    /// `index` (the picture's centre): the module's rule. `solid_angle` holds every sample's
    /// solid angle (any unit; [`grid_solid_angles`]); a sample whose solid angle is not
    /// positive and finite keeps eq 9, and so does every sample when the reference has no
    /// direction, no source within 90° or no solid angle.
    Reference {
        /// The reference sample.
        index: usize,
        /// Each sample's solid angle.
        solid_angle: &'a [f64],
    },
}

/// The veil of every sample and the share of its own light that reaches the fovea unscattered
/// (eq 11, 12): La_i = direct_i · C_i + light_i.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Veil {
    /// The veiling luminance (eq 9), in the unit of the colours.
    pub light: Vec<[f32; 3]>,
    /// The direct share: [`VeilParams::direct_fraction`] under eq 9's own normalisation, more
    /// where [`VeilNorm::Reference`] left part of the veil fraction with the sample.
    pub direct: Vec<f64>,
}

impl Veil {
    /// Eq 9's veil `light` with the same direct share `direct` at every sample.
    #[must_use]
    pub fn uniform(light: Vec<[f32; 3]>, direct: f64) -> Self {
        let direct = vec![direct; light.len()];
        Self { light, direct }
    }

    /// The direct share when every sample has the same one (always under eq 9's own
    /// normalisation), to be applied as that one number.
    #[must_use]
    pub fn uniform_direct(&self) -> Option<f64> {
        let d = *self.direct.first()?;
        self.direct.iter().all(|&e| e == d).then_some(d)
    }

    /// The adaptation colour of each sample (eq 12): direct_i · C_i + light_i.
    ///
    /// # Errors
    /// [`GlareError::LengthMismatch`] when `colors` is not as long as the veil.
    pub fn adapt(&self, colors: &[[f32; 3]]) -> Result<Vec<[f32; 3]>, GlareError> {
        if colors.len() != self.light.len() {
            return Err(GlareError::LengthMismatch {
                what: "colours against veil",
                left: colors.len(),
                right: self.light.len(),
            });
        }
        Ok(colors
            .iter()
            .zip(&self.light)
            .zip(&self.direct)
            .map(|((c, v), &d)| {
                [0, 1, 2]
                    .map(|k| vismatch_core::cast::to_f32(d * f64::from(c[k]) + f64::from(v[k])))
            })
            .collect())
    }
}

/// The veil (eq 9, evaluated as `sum` says) normalised as `norm` says, with each sample's
/// direct share. Arguments as [`crate::veil`]; `norm` as [`VeilNorm`].
///
/// # Errors
/// As [`crate::veil_with`], and [`GlareError::LengthMismatch`] when the solid angles are not
/// one per direction.
///
/// ```
/// use glam::DVec3;
/// use vismatch_glare::{veil_normalised, VeilNorm, VeilParams, VeilSum};
///
/// // A row of 5 samples 1° apart, uniform: eq 9 gives every sample 0.087; normalised by the
/// // centre, the ends get less veil and keep more of their own light, so La stays 1.
/// let dirs: Vec<Option<DVec3>> = (-2..=2)
///     .map(|k| {
///         let a = f64::from(k).to_radians();
///         Some(DVec3::new(a.sin(), 0.0, a.cos()))
///     })
///     .collect();
/// let colors = [[1.0f32; 3]; 5];
/// let norm = VeilNorm::Reference { index: 2, solid_angle: &[1.0; 5] };
/// let v = veil_normalised(&dirs, &colors, &VeilParams::PAPER, VeilSum::Direct, norm)?;
/// assert!((v.light[2][0] - 0.087).abs() < 1e-6);
/// assert!(v.light[0][0] < v.light[1][0] && v.light[1][0] < v.light[2][0]);
/// for la in v.adapt(&colors)? {
///     assert!((la[0] - 1.0).abs() < 1e-6);
/// }
/// # Ok::<(), vismatch_glare::GlareError>(())
/// ```
pub fn veil_normalised(
    directions: &[Option<DVec3>],
    colors: &[[f32; 3]],
    params: &VeilParams,
    sum: VeilSum,
    norm: VeilNorm,
) -> Result<Veil, GlareError> {
    let n = directions.len();
    if let VeilNorm::Reference { solid_angle, .. } = norm {
        if solid_angle.len() != n {
            return Err(GlareError::LengthMismatch {
                what: "solid angles against directions",
                left: solid_angle.len(),
                right: n,
            });
        }
    }
    let (src, received) = crate::tree::received_with(directions, colors, params, sum)?;
    let usable = |w: f64| w.is_finite() && w > 0.0;
    // The reference's weight per steradian, and the solid angles.
    let reference = match norm {
        VeilNorm::Eq9 => None,
        VeilNorm::Reference { index, solid_angle } => src
            .index
            .iter()
            .position(|&i| i == index)
            .map(|k| received[k].1 * solid_angle[index])
            .filter(|&w| usable(w))
            .map(|w| (w, solid_angle)),
    };
    let Some((w_ref, omega)) = reference else {
        let light = src.scatter(received.into_iter().map(|(v, _)| v).collect(), n);
        return Ok(Veil::uniform(light, params.direct_fraction));
    };
    let (mut light, mut direct) = (Vec::new(), Vec::new());
    for (&i, (v, w)) in src.index.iter().zip(received) {
        // The share of eq 9's weighted mean this sample's own surround supplies, per steradian
        // (1 where it is as full as the reference's).
        let wi = w * omega[i];
        let k = if usable(wi) { (wi / w_ref).min(1.0) } else { 1.0 };
        light.push(v.map(|c| vismatch_core::cast::to_f32(f64::from(c) * k)));
        direct.push(params.direct_fraction + params.veil_fraction * (1.0 - k));
    }
    let light = src.scatter(light, n);
    // Samples without a direction keep the plain direct share (they receive no veil).
    let mut all = vec![params.direct_fraction; n];
    for (&i, d) in src.index.iter().zip(direct) {
        all[i] = d;
    }
    Ok(Veil { light, direct: all })
}

/// The solid angle of each sample of a `fw` × `fh` row-major grid of `directions`, from the
/// central differences of its neighbours' directions (one-sided at the edges and beside
/// samples without a direction): |∂d/∂x × ∂d/∂y|, in steradians per cell. A grid one sample
/// thick uses the square of its one step; a sample with no neighbour, or without a
/// direction, gets 0. Cheap (O(n)), and enough for [`VeilNorm::Reference`], which compares
/// densities of samples, not areas.
#[must_use]
pub fn grid_solid_angles(directions: &[Option<DVec3>], fw: usize, fh: usize) -> Vec<f64> {
    let at = |x: usize, y: usize| directions.get(y * fw + x).copied().flatten();
    // The derivative of the direction along one axis at position `k` of `len`.
    let step = |get: &dyn Fn(usize) -> Option<DVec3>, k: usize, len: usize| -> Option<DVec3> {
        let before = k.checked_sub(1).and_then(get);
        let after = if k + 1 < len { get(k + 1) } else { None };
        match (before, after, get(k)) {
            (Some(b), Some(a), _) => Some((a - b) * 0.5),
            (None, Some(a), Some(c)) => Some(a - c),
            (Some(b), None, Some(c)) => Some(c - b),
            _ => None,
        }
    };
    let mut out = vec![0.0; directions.len()];
    if fw.checked_mul(fh) != Some(directions.len()) {
        return out;
    }
    for y in 0..fh {
        for x in 0..fw {
            if at(x, y).is_none() {
                continue;
            }
            let dx = step(&|k| at(k, y), x, fw);
            let dy = step(&|k| at(x, k), y, fh);
            out[y * fw + x] = match (dx, dy) {
                (Some(a), Some(b)) => a.cross(b).length(),
                (Some(a), None) | (None, Some(a)) => a.length_squared(),
                (None, None) => 0.0,
            };
        }
    }
    out
}
