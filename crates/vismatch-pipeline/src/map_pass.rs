//! The map pass (DESIGN §1.10-1.12): each pixel's luminance to its display value, the colour
//! conversion to the output's primaries and the gamut clip, in one pass over the picture with
//! the pending per-pixel effects (the mip-map blur of eq 15, the colour loss of eq 13) fused
//! in. `PixelMap` (crate-private) is the same path for one pixel, which the scene analysis
//! predicts through.

use crate::census;
use crate::display;
use crate::error::PipelineError;
use crate::lut::PixelScale;
use crate::mapping::Mapping;
use crate::picture::Picture;
use crate::plan::Plan;
use crate::plan::{GamutClip, OutputSpace};
use crate::timing::ms_since;
use ndarray::Array3;
use rayon::prelude::*;
use std::time::Instant;
use vismatch_acuity::AcuityBlur;
use vismatch_color::MesopicPass;
use vismatch_core::cast::to_f32;
use vismatch_histogram::DisplayRange;

/// The effects decided but not yet written into the picture, which [`map_picture`] applies to
/// each pixel on its way to the display, in the paper's order (§6): the mip-map blur (eq 15),
/// then the mesopic colour loss (eq 13). The veil (eq 11) is written into the picture in a pass
/// of its own just before: inside this loop, bound by its per-pixel division, the veil's f64
/// blend costs more than a second pass over the picture (docs/performance.md).
#[derive(Clone, Copy, Default)]
pub struct Pending<'a, 'p> {
    /// The mip-map blur to acuity, sampled per pixel.
    pub blur: Option<&'a AcuityBlur<'p>>,
    /// The mesopic colour loss, per pixel.
    pub color: Option<&'a MesopicPass<'p>>,
}

/// The map pass with the pending effects fused in: for each pixel, the blur sampled
/// ([`AcuityBlur::pixel`]), the colour loss ([`MesopicPass::pixel`]), its luminance
/// (as [`crate::census::luminances`] computes it, `c` the coefficients as f32) and the mapping to
/// `output` ([`PixelScale`] for the multiplier), one read and one write of the picture instead
/// of one per effect. Each step is the stage crate's own per-pixel function, so the output is
/// bit for bit that of writing each effect into the picture and then mapping it (tested). Rows
/// in parallel, each by one thread. `pixels` must be in standard layout (the run's census
/// makes it so); a picture that is not is left as it is.
pub fn map_picture(
    pixels: &mut Array3<f32>,
    pending: &Pending<'_, '_>,
    c: [f32; 3],
    scale: &PixelScale,
    output: &OutputSpace,
) {
    let (m, clip) = (&output.matrix, output.clip);
    let mf: [[f32; 3]; 3] = m.map(|r| r.map(to_f32));
    let w = pixels.dim().1;
    if w == 0 {
        return;
    }
    // The run makes the picture standard layout before its first pass.
    let Some(flat) = pixels.as_slice_mut() else { return };
    // Per row: the effects written in place, then the luminances, the multipliers
    // ([`PixelScale::fill`]: the divisions in a loop of their own) and the mapping.
    flat.par_chunks_mut(3 * w).enumerate().for_each_init(
        || (vec![0.0f32; w], vec![0.0f32; w]),
        |(lum, mult), (y, row)| {
            // Without effects the row is the mapping alone (one branch per row, not per pixel).
            if pending.blur.is_some() || pending.color.is_some() {
                let blur = pending.blur.map(|b| (b, b.row(y)));
                let color = pending.color.map(|m| (m, m.row(y)));
                for (x, out) in row.chunks_exact_mut(3).enumerate() {
                    let mut p = [out[0], out[1], out[2]];
                    if let Some((b, r)) = blur {
                        p = b.pixel(r, x, p);
                    }
                    if let Some((m, r)) = color {
                        p = m.pixel(r, x, p);
                    }
                    out.copy_from_slice(&p);
                }
            }
            for (l, px) in lum.iter_mut().zip(row.chunks_exact(3)) {
                *l = census::pixel_luminance([px[0], px[1], px[2]], c);
            }
            scale.fill(lum, mult);
            for (out, &m) in row.chunks_exact_mut(3).zip(mult.iter()) {
                let o = map_scaled(m, &mf, clip, [out[0], out[1], out[2]]);
                out.copy_from_slice(&o);
            }
        },
    );
}

/// The map pass as the run makes it: the pending veil written, then [`map_picture`] with the
/// pending blur and colour loss, the run's multiplier (`exact`: per pixel instead of the table)
/// and output space. Returns the display values and the milliseconds.
pub(crate) fn stage(
    picture: Picture<'_>,
    plan: &Plan,
    mapping: &Mapping,
    exact: bool,
) -> Result<(Array3<f32>, f64), PipelineError> {
    let t = Instant::now();
    let scale = PixelScale::for_picture(
        mapping,
        &plan.display,
        plan.white_luminance(),
        exact,
        plan.pixels(),
    );
    let (mut pixels, deferred) = picture.into_parts()?;
    let pending = Pending { blur: deferred.blur.as_ref(), color: deferred.color.as_ref() };
    map_picture(&mut pixels, &pending, census::coef_f32(plan.coef), &scale, &plan.output);
    Ok((pixels, ms_since(t)))
}

/// One pixel of [`map_picture`]: scale the colour so its luminance, in display-relative units,
/// is the mapped value (pcond's `mapscan`), convert it, clip it. Non-finite results become 0.
/// Always inlined: in the fused pass's loop a call per pixel costs more than the mapping.
#[inline(always)]
fn map_one(
    scale: &PixelScale,
    mf: &[[f32; 3]; 3],
    clip: GamutClip,
    px: [f32; 3],
    l: f32,
) -> [f32; 3] {
    map_scaled(scale.get(l), mf, clip, px)
}

/// [`map_one`] with the pixel's multiplier `mult` already known.
#[inline(always)]
fn map_scaled(mult: f32, mf: &[[f32; 3]; 3], clip: GamutClip, px: [f32; 3]) -> [f32; 3] {
    let c = px.map(|v| v * mult);
    let mut o = [0.0f32; 3];
    for (i, oi) in o.iter_mut().enumerate() {
        *oi = mf[i][0] * c[0] + mf[i][1] * c[1] + mf[i][2] * c[2];
    }
    match clip {
        GamutClip::None => {}
        GamutClip::TowardGrey(lum_out) => o = display::clip_toward_grey(o, lum_out),
        GamutClip::PcondGreypoint => o = display::clip_like_pcond(o),
    }
    o.map(|v| if v.is_finite() { v } else { 0.0 })
}

/// The per-pixel part of [`map_picture`], shared with the scene analysis so
/// that its predictions go through exactly the output path.
pub(crate) struct PixelMap {
    scale: PixelScale,
    mf: [[f32; 3]; 3],
    clip: GamutClip,
}

impl PixelMap {
    /// `mapping` on `display` to `output`, for a picture of `pixels` pixels whose raw white is
    /// `white` cd/m² (tabulated as the map pass tabulates it: [`PixelScale::for_picture`]).
    pub(crate) fn new(
        mapping: &Mapping,
        display: &DisplayRange,
        white: f64,
        output: &OutputSpace,
        pixels: usize,
    ) -> Self {
        PixelMap {
            scale: PixelScale::for_picture(mapping, display, white, false, pixels),
            mf: output.matrix.map(|r| r.map(to_f32)),
            clip: output.clip,
        }
    }

    /// The output of one pixel of raw colour `px` and world luminance `lw`.
    #[inline]
    pub(crate) fn map(&self, px: [f32; 3], lw: f64) -> [f32; 3] {
        map_one(&self.scale, &self.mf, self.clip, px, to_f32(lw))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::display::Mat3;
    use crate::plan::{output_space, Target};
    use ndarray::Axis;
    use vismatch_acuity::{LevelRule, PyramidEdges};
    use vismatch_color::Mesopic;
    use vismatch_glare::{VeilEdges, VeilParams};
    use vismatch_histogram::LinearOperator;
    use vismatch_io::{ColorEncoding, Primaries};

    /// The plain reference for the map pass: every pixel mapped with its luminance as given
    /// (`lum`, from [`crate::census::luminances`]), with no effect fused in.
    fn map_pixels(
        pixels: &mut Array3<f32>,
        lum: &[f32],
        scale: &PixelScale,
        m: &Mat3,
        clip: GamutClip,
    ) {
        let mf: [[f32; 3]; 3] = m.map(|r| r.map(to_f32));
        let w = pixels.dim().1;
        if w == 0 {
            return;
        }
        let apply = |row: &mut [f32], lrow: &[f32]| {
            for (px, &l) in row.chunks_exact_mut(3).zip(lrow) {
                let o = map_one(scale, &mf, clip, [px[0], px[1], px[2]], l);
                px.copy_from_slice(&o);
            }
        };
        match pixels.as_slice_mut() {
            Some(flat) => {
                flat.par_chunks_mut(3 * w).zip(lum.par_chunks(w)).for_each(|(r, l)| apply(r, l));
            }
            None => pixels.axis_iter_mut(Axis(0)).into_par_iter().zip(lum.par_chunks(w)).for_each(
                |(mut row, lrow)| {
                    for (mut px, &l) in row.outer_iter_mut().zip(lrow) {
                        let o = map_one(scale, &mf, clip, [px[0], px[1], px[2]], l);
                        px.iter_mut().zip(o).for_each(|(p, o)| *p = o);
                    }
                },
            ),
        }
    }

    /// A seeded picture over six decades, 0.001 to 1000 cd/m² in RADIANCE units.
    fn picture(h: usize, w: usize) -> Array3<f32> {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        Array3::from_shape_fn((h, w, 3), |_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            to_f32(10f64.powf((x >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0) / 179.0)
        })
    }

    /// The fused pass gives, bit for bit, what writing each effect into the picture and then
    /// mapping it gives (glare's, acuity's and colour's whole-picture functions, then
    /// [`map_pixels`]), for each combination of effects and both edge and level rules.
    #[test]
    fn fused_pass_is_each_effect_written_then_mapped() {
        let (h, w, fw, fh) = (37, 53, 5, 4);
        let coef = [0.265 * 179.0, 0.670 * 179.0, 0.065 * 179.0];
        let c = census::coef_f32(coef);
        let veil: Vec<[f32; 3]> =
            (0..fw * fh).map(|k| [0.02 * k as f32, 0.03, 0.01 * (k % 3) as f32]).collect();
        // Dark enough for the blur and the colour loss to act on part of the grid.
        let la: Vec<f64> = (0..fw * fh).map(|k| 10f64.powf(k as f64 / 4.0 - 3.0)).collect();
        let ppd = vec![40.0; fw * fh];
        let display = DisplayRange::new(100.0, 100.0).unwrap();
        let mapping = Mapping::Linear(LinearOperator::with_scale(0.5, &display).unwrap());
        let scale = PixelScale::new(&mapping, &display, crate::plan::coef_norm(coef), true);
        let output = output_space(ColorEncoding::Rgb, Primaries::RADIANCE, Target::Srgb).unwrap();
        let (m, clip) = (output.matrix, output.clip);
        let to_xyz = display::rgb_to_xyz(Primaries::RADIANCE).unwrap();
        let mesopic = Mesopic::paper();
        for (edges, rule, pyramid) in [
            (VeilEdges::Clamp, LevelRule::Paper, PyramidEdges::Clamp),
            (VeilEdges::Extrapolate, LevelRule::Pcond, PyramidEdges::Pcond),
        ] {
            for (with_veil, with_blur, with_color) in [
                (true, false, false),
                (true, true, true),
                (false, true, false),
                (false, false, true),
            ] {
                let mut want = picture(h, w);
                let params = VeilParams::PAPER;
                if with_veil {
                    vismatch_glare::apply_to_picture_with(&mut want, &veil, fw, fh, &params, edges)
                        .unwrap();
                }
                // The fused pass takes the blur made from the veiled picture.
                let veiled = want.clone();
                if with_blur {
                    let b = AcuityBlur::with_edges(want.view(), &la, &ppd, fw, fh, rule, pyramid)
                        .unwrap();
                    let mut blurred = want.clone();
                    b.apply_in_place(&mut blurred);
                    want = blurred;
                }
                if with_color {
                    vismatch_color::apply_mesopic(
                        &mut want,
                        coef,
                        &to_xyz,
                        Some((&la, fw, fh)),
                        &mesopic,
                    )
                    .unwrap();
                }
                let lum = census::luminances(want.view(), coef);
                map_pixels(&mut want, &lum, &scale, &m, clip);

                // The veil is written first, by its own pass, as the pipeline does.
                let mut got = veiled.clone();
                let blur = AcuityBlur::with_edges(veiled.view(), &la, &ppd, fw, fh, rule, pyramid)
                    .unwrap();
                let color =
                    MesopicPass::new(coef, &to_xyz, Some((&la, fw, fh)), &mesopic, w, h).unwrap();
                let pending = Pending {
                    blur: with_blur.then_some(&blur),
                    color: with_color.then_some(&color),
                };
                map_picture(&mut got, &pending, c, &scale, &output);
                let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(
                    same,
                    "{edges:?} {rule:?} veil {with_veil} blur {with_blur} colour {with_color}"
                );
                assert!(got.iter().all(|v| v.is_finite()), "finite output");
            }
        }
        assert!(
            AcuityBlur::new(picture(h, w).view(), &la, &ppd, fw, fh, LevelRule::Paper)
                .unwrap()
                .blurs(),
            "the test blurs something"
        );
    }
}
