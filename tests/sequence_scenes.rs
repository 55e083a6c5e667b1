//! Sequences the tests and docs/sequences.md measure (tests/sequences.rs, examples/sequences.rs):
//! a small office with render noise, a blinking lamp and a light switched off, mapped frame by
//! frame on their own or as a sequence, and the figures of flicker taken from the results.

#![allow(dead_code, reason = "each includer uses part of it")]

use ndarray::Array3;
use vismatch::core::cast::{floor_index, to_f32};
use vismatch::io::{srgb_encode, HdrPicture, PictureFormat, PictureInfo};
use vismatch::pipeline::temporal::{Adapter, TemporalModel};
use vismatch::pipeline::{run_adapted, Adaptation, Config, Mapping, Rendered, RunOptions, Target};

/// RADIANCE's white efficacy: raw value = cd/m² / 179.
const K: f32 = 179.0;
/// The scenes' size, as in the measurements.
pub(crate) const W: usize = 256;
/// Rows.
pub(crate) const H: usize = 192;
/// Their view: 60° wide, so one degree is about 4 pixels.
pub(crate) const VIEW: &str = "-vtv -vh 60 -vv 45";
/// Pixels per degree, about: the size of a block of render noise.
pub(crate) const BLOCK: usize = 4;

/// A deterministic stream of uniform numbers in [0, 1) (a 64-bit LCG, Knuth's constants):
/// noise the same on every machine without another dependency.
pub(crate) struct Lcg(u64);

impl Lcg {
    /// A stream from `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        Lcg(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// The next number.
    pub(crate) fn next(&mut self) -> f64 {
        self.0 =
            self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The lamp's pixels: 2% of the view, in the upper left.
pub(crate) fn in_lamp(x: usize, y: usize) -> bool {
    let (lw, lh) = (W / 10, H / 5); // 10% × 20% = 2%
    x >= W / 10 && x < W / 10 + lw && y >= H / 10 && y < H / 10 + lh
}

/// The office: walls from 15 to 100 cd/m² toward a window of 1 000-3 000 cd/m² (upper right),
/// with a ±20% checker texture; `scale` multiplies everything (a light switched off), `lamp`
/// the lamp's luminance (0: the wall behind it), `noise` the amplitude of independent ±noise in
/// 1° blocks (render noise) drawn from `rng`.
pub(crate) fn office(scale: f32, lamp: f32, noise: f64, rng: &mut Lcg) -> Array3<f32> {
    let (bw, bh) = (W.div_ceil(BLOCK), H.div_ceil(BLOCK));
    let blocks: Vec<f32> =
        (0..bw * bh).map(|_| to_f32(1.0 + noise * (2.0 * rng.next() - 1.0))).collect();
    Array3::from_shape_fn((H, W, 3), |(y, x, c)| {
        let in_window = x > W / 2 && x < W * 9 / 10 && y > H / 8 && y < H / 2;
        let base = if in_lamp(x, y) && lamp > 0.0 {
            lamp
        } else if in_window {
            1000.0 * (1.0 + 2.0 * y as f32 / (H as f32 / 2.0))
        } else {
            15.0 + 85.0 * x as f32 / W as f32
        };
        let tex = if ((x / 8) + (y / 8)) % 2 == 0 { 1.2 } else { 0.8 };
        // A warm white, so the colour stage has colour to lose.
        let tint = [1.1, 1.0, 0.8][c];
        base * tex * tint * scale * blocks[(y / BLOCK) * bw + x / BLOCK] / K
    })
}

/// `pixels` as a picture with the scenes' view.
pub(crate) fn picture(pixels: Array3<f32>) -> HdrPicture {
    let mut info = PictureInfo::new(PictureFormat::RadianceRgbe);
    info.view = Some(VIEW.to_string());
    HdrPicture { pixels, info }
}

/// Each frame mapped on its own (`model` `None`) or as a sequence with `model`, 8-bit sRGB.
pub(crate) fn map_frames(
    frames: Vec<Array3<f32>>,
    config: &Config,
    model: Option<TemporalModel>,
) -> Vec<Rendered> {
    let mut adapter = model.map(|m| Adapter::for_config(m, config).expect("a valid config"));
    frames
        .into_iter()
        .map(|f| {
            let (pic, opts) = (picture(f), RunOptions::default());
            let out = match adapter.as_mut() {
                None => run_adapted(pic, config, Target::Srgb, opts, Adaptation::Own),
                Some(a) => {
                    let mut follow = |own: &vismatch::pipeline::temporal::FovealLevels| {
                        Ok((a.next(own).0, String::new()))
                    };
                    run_adapted(pic, config, Target::Srgb, opts, Adaptation::Follow(&mut follow))
                }
            };
            out.expect("the frame maps")
        })
        .collect()
}

/// The 8-bit code values of a mapped frame (the PNG writer's encoding).
pub(crate) fn codes(r: &Rendered) -> Vec<u8> {
    r.pixels
        .iter()
        .map(|&v| {
            u8::try_from(floor_index(f64::from(srgb_encode(v)) * 255.0 + 0.5)).unwrap_or(u8::MAX)
        })
        .collect()
}

/// The world luminances the tone curves are compared at: 64 steps, log-spaced, over the
/// static office's walls and window (15-3 000 cd/m² before texture).
pub(crate) fn curve_grid() -> Vec<f64> {
    let (lo, hi) = (20f64, 2500f64);
    (0..64).map(|i| lo * (hi / lo).powf(f64::from(i) / 63.0)).collect()
}

/// The largest change of log10 display luminance between two tone curves on `grid`.
pub(crate) fn curve_change(a: &Mapping, b: &Mapping, grid: &[f64]) -> f64 {
    let log = |m: &Mapping, l: f64| m.display_luminance(l).max(1e-9).log10();
    grid.iter().map(|&l| (log(a, l) - log(b, l)).abs()).fold(0.0, f64::max)
}

/// Frame-to-frame tone-curve changes of a run, log10 units.
pub(crate) fn curve_changes(frames: &[Rendered]) -> Vec<f64> {
    let grid = curve_grid();
    frames.windows(2).map(|w| curve_change(&w[0].mapping, &w[1].mapping, &grid)).collect()
}

/// The mean absolute change of the code values outside the lamp between consecutive frames.
pub(crate) fn pulse_outside_lamp(frames: &[Rendered]) -> Vec<f64> {
    let codes: Vec<Vec<u8>> = frames.iter().map(codes).collect();
    codes
        .windows(2)
        .map(|w| {
            let (mut sum, mut n) = (0.0, 0usize);
            for (i, (a, b)) in w[0].iter().zip(&w[1]).enumerate() {
                let (x, y) = ((i / 3) % W, i / 3 / W);
                if !in_lamp(x, y) {
                    sum += (f64::from(*a) - f64::from(*b)).abs();
                    n += 1;
                }
            }
            sum / n.max(1) as f64
        })
        .collect()
}

/// The mean code value of a frame (every pixel and channel).
pub(crate) fn mean_code(r: &Rendered) -> f64 {
    let c = codes(r);
    c.iter().map(|&v| f64::from(v)).sum::<f64>() / c.len().max(1) as f64
}

/// The frame from which the mean code stays within one code value of `steady`, counted from
/// `from` (`None` if it never does).
pub(crate) fn settled_at(means: &[f64], steady: f64, from: usize) -> Option<usize> {
    let last_out = means.iter().rposition(|m| (m - steady).abs() > 1.0);
    match last_out {
        None => Some(from),
        Some(i) if i + 1 < means.len() => Some((i + 1).max(from)),
        Some(_) => None,
    }
}
