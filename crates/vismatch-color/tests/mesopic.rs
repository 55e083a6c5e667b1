//! The mesopic ramp and its application to pictures.

use ndarray::Array3;
use proptest::prelude::*;
use vismatch_color::{
    apply_mesopic, color_fraction, rgb_to_xyz, scotopic_from_xyz, ColorError, Mat3, Mesopic,
    Primaries, RampOn, ScotopicModel, BOTTOM_MESOPIC, TOP_MESOPIC,
};
use vismatch_core::mat3::apply;

fn radiance() -> (Mat3, [f64; 3]) {
    let m = rgb_to_xyz(&Primaries::RADIANCE).expect("valid");
    (m, m[1].map(|y| 179.0 * y))
}

fn pixel_rule(scotopic: ScotopicModel) -> Mesopic {
    Mesopic { ramp_on: RampOn::Pixel, scotopic, ..Mesopic::paper() }
}

/// A 1×n picture whose pixel i is `rgb` scaled to luminance `lum[i]` cd/m².
fn strip(rgb: [f64; 3], lum: &[f64], coef: [f64; 3]) -> Array3<f32> {
    let l1: f64 = rgb.iter().zip(coef).map(|(c, k)| c * k).sum();
    #[allow(clippy::cast_possible_truncation, reason = "test values fit f32")]
    Array3::from_shape_fn((1, lum.len(), 3), |(_, x, c)| (rgb[c] * lum[x] / l1) as f32)
}

#[test]
fn ramp_end_points_and_midpoint() {
    let (b, t) = (BOTTOM_MESOPIC, TOP_MESOPIC);
    assert_eq!(color_fraction(b, b, t), 0.0, "bottom");
    assert_eq!(color_fraction(t, b, t), 1.0, "top");
    assert_eq!(color_fraction(0.0, b, t), 0.0, "below");
    assert_eq!(color_fraction(1e9, b, t), 1.0, "above");
    assert_eq!(color_fraction(f64::NAN, b, t), 0.0, "NaN");
    let mid = color_fraction(0.5 * (b + t), b, t);
    assert!((mid - 0.5).abs() < 1e-15, "mid-way {mid}");
    // Degenerate bounds are a step, not a division by zero.
    assert_eq!(color_fraction(1.0, 2.0, 2.0), 0.0, "step below");
    assert_eq!(color_fraction(3.0, 2.0, 2.0), 1.0, "step above");
}

#[test]
fn scotopic_pixels_become_grey_at_their_scotopic_level() {
    let (m, coef) = radiance();
    let rgb = [0.1, 0.6, 0.3];
    let lum = [1e-4, 1e-3, BOTTOM_MESOPIC];
    for model in [ScotopicModel::Xyz, ScotopicModel::XyzPcond, ScotopicModel::PcondRgb] {
        let mut px = strip(rgb, &lum, coef);
        let before = px.clone();
        apply_mesopic(&mut px, coef, &m, None, &pixel_rule(model)).expect("valid");
        for x in 0..lum.len() {
            let [r, g, b] = [px[[0, x, 0]], px[[0, x, 1]], px[[0, x, 2]]];
            assert!(r == g && g == b, "{model:?} grey at {x}: {r} {g} {b}");
            let raw = [0, 1, 2].map(|c| f64::from(before[[0, x, c]]));
            let want = model.scotopic(raw, &m) / model.white_norm(&m);
            assert!((f64::from(r) - want).abs() <= 1e-6 * want, "{model:?} level {r} vs {want}");
        }
    }
    // White stays white under the paper's normalisation, and under pcond's RGB weights.
    for model in [ScotopicModel::Xyz, ScotopicModel::PcondRgb] {
        let mut px = Array3::from_elem((1, 1, 3), 1e-5_f32);
        apply_mesopic(&mut px, coef, &m, None, &pixel_rule(model)).expect("valid");
        assert!(px.iter().all(|&v| (v - 1e-5).abs() < 1e-11), "{model:?} white {px:?}");
    }
    // pcond's XYZ path divides eq 13's 2.31 by 2.26: white comes out 2.2 % brighter.
    let mut px = Array3::from_elem((1, 1, 3), 1e-5_f32);
    apply_mesopic(&mut px, coef, &m, None, &pixel_rule(ScotopicModel::XyzPcond)).expect("valid");
    let ratio = f64::from(px[[0, 0, 0]]) / 1e-5;
    assert!((ratio - 2.31 / 2.26).abs() < 1e-6, "XyzPcond white ratio {ratio}");
}

#[test]
fn photopic_pixels_are_unchanged_bit_for_bit() {
    let (m, coef) = radiance();
    let mut px = strip([0.9, 0.05, 0.05], &[6.0, 10.0, 1e6], coef);
    px[[0, 1, 2]] = -0.0; // odd values survive too
    let before = px.clone();
    for rule in [pixel_rule(ScotopicModel::Xyz), Mesopic::pcond()] {
        let mut p = px.clone();
        apply_mesopic(&mut p, coef, &m, None, &rule).expect("valid");
        for (a, b) in p.iter().zip(before.iter()) {
            assert_eq!(a.to_bits(), b.to_bits(), "{rule:?}");
        }
    }
    // Under the paper's rule a bright adaptation leaves even a dark pixel untouched.
    let mut dark = Array3::from_elem((2, 2, 3), 1e-7_f32);
    dark[[0, 0, 0]] = 2e-7;
    let before = dark.clone();
    apply_mesopic(&mut dark, coef, &m, Some((&[100.0], 1, 1)), &Mesopic::paper()).expect("valid");
    assert_eq!(dark, before, "bright adaptation");
}

#[test]
fn continuous_across_the_ramp() {
    let (m, coef) = radiance();
    let rgb = [0.8, 0.15, 0.05];
    // Fine steps through both ends of the ramp and the middle.
    let mut lum = Vec::new();
    for centre in [BOTTOM_MESOPIC, 0.5 * (BOTTOM_MESOPIC + TOP_MESOPIC), TOP_MESOPIC] {
        lum.extend((-50..=50).map(|i| centre * (1.0 + 1e-4 * f64::from(i))));
    }
    let mut px = strip(rgb, &lum, coef);
    let before = px.clone();
    apply_mesopic(&mut px, coef, &m, None, &pixel_rule(ScotopicModel::Xyz)).expect("valid");
    // Relative to the pixel's own scale, neighbours differ by the input step (1e-4) plus the
    // ramp's slope times it, never a jump.
    for x in 1..lum.len() {
        if x % 101 == 0 {
            continue; // between the three runs
        }
        for c in 0..3 {
            let (a, b) = (f64::from(px[[0, x - 1, c]]), f64::from(px[[0, x, c]]));
            let scale = f64::from(before[[0, x, 0]]);
            assert!((a - b).abs() <= 1e-3 * scale, "jump at {} channel {c}: {a} -> {b}", lum[x]);
        }
    }
    // Just below the top the colour is nearly intact; just above the bottom nearly grey.
    let top = 202 + 49; // index of TOP·(1 − 1e-4)
    let rel = (f64::from(px[[0, top, 0]]) - f64::from(before[[0, top, 0]])).abs()
        / f64::from(before[[0, top, 0]]);
    assert!(rel < 1e-3, "near the top {rel}");
    let bot = 51; // BOTTOM·(1 + 1e-4)
    let spread = f64::from(px[[0, bot, 0]] - px[[0, bot, 2]]).abs() / f64::from(px[[0, bot, 1]]);
    assert!(spread < 1e-3, "near the bottom {spread}");
}

#[test]
fn midway_mixes_half_and_half() {
    let (m, coef) = radiance();
    let rgb = [0.2, 0.3, 0.5];
    let mid = 0.5 * (BOTTOM_MESOPIC + TOP_MESOPIC);
    let mut px = strip(rgb, &[mid], coef);
    let raw = [0, 1, 2].map(|c| f64::from(px[[0, 0, c]]));
    apply_mesopic(&mut px, coef, &m, None, &pixel_rule(ScotopicModel::Xyz)).expect("valid");
    let grey = scotopic_from_xyz(apply(&m, raw)) / scotopic_from_xyz(apply(&m, [1.0; 3]));
    for (c, r) in raw.iter().enumerate() {
        let want = 0.5 * r + 0.5 * grey;
        let got = f64::from(px[[0, 0, c]]);
        assert!((got - want).abs() < 1e-6 * want, "channel {c}: {got} vs {want}");
    }
}

#[test]
fn dark_object_in_bright_surround_keeps_colour_only_under_the_paper() {
    let (m, coef) = radiance();
    // A dim navy patch (1e-3 cd/m²) where the eye is adapted to 50 cd/m².
    let mut paper = strip([0.05, 0.1, 0.9], &[1e-3], coef);
    let before = paper.clone();
    let mut pcond = paper.clone();
    apply_mesopic(&mut paper, coef, &m, Some((&[50.0], 1, 1)), &Mesopic::paper()).expect("ok");
    apply_mesopic(&mut pcond, coef, &m, Some((&[50.0], 1, 1)), &Mesopic::pcond()).expect("ok");
    assert_eq!(paper, before, "paper keeps the colour");
    assert!(pcond[[0, 0, 0]] == pcond[[0, 0, 2]], "pcond turns it grey: {pcond:?}");
}

#[test]
fn adaptation_is_interpolated_bilinearly_between_sample_centres() {
    let (m, coef) = radiance();
    // Two foveal samples across 8 pixels: La = bottom on the left, top on the right. Pixel
    // centres at (x + 0.5)/8, sample centres at 1/4 and 3/4: pixels 0-1 clamp to the left
    // sample, 6-7 to the right, and t rises by 1/4 per pixel in between.
    let la = [BOTTOM_MESOPIC, TOP_MESOPIC];
    let rgb = [0.9, 0.05, 0.05];
    let mut px = strip(rgb, &[1e-3; 8], coef);
    let raw = [0, 1, 2].map(|c| f64::from(px[[0, 0, c]]));
    apply_mesopic(&mut px, coef, &m, Some((&la, 2, 1)), &Mesopic::paper()).expect("valid");
    let grey = scotopic_from_xyz(apply(&m, raw)) / scotopic_from_xyz(apply(&m, [1.0; 3]));
    let want_t = [0.0, 0.0, 0.125, 0.375, 0.625, 0.875, 1.0, 1.0];
    for (x, t) in want_t.iter().enumerate() {
        let want = t * raw[0] + (1.0 - t) * grey;
        let got = f64::from(px[[0, x, 0]]);
        assert!((got - want).abs() < 1e-6 * raw[0], "pixel {x}: {got} vs {want} (t {t})");
    }
}

#[test]
fn non_finite_pixels_that_are_processed_come_out_finite() {
    let (m, coef) = radiance();
    let mut px = Array3::from_elem((1, 3, 3), 1e-6_f32);
    px[[0, 0, 0]] = f32::NAN;
    px[[0, 1, 1]] = f32::NEG_INFINITY;
    px[[0, 2, 2]] = -1e-6;
    apply_mesopic(&mut px, coef, &m, None, &pixel_rule(ScotopicModel::Xyz)).expect("valid");
    assert!(px.iter().all(|v| v.is_finite()), "{px:?}");
    let mut px = Array3::from_elem((1, 2, 3), f32::NAN);
    apply_mesopic(&mut px, coef, &m, Some((&[0.0], 1, 1)), &Mesopic::paper()).expect("valid");
    assert!(px.iter().all(|&v| v == 0.0), "NaN at scotopic adaptation -> black {px:?}");
}

#[test]
fn bad_arguments_are_errors() {
    let (m, coef) = radiance();
    let mut px = Array3::<f32>::zeros((2, 2, 3));
    let paper = Mesopic::paper();
    let err = |px: &mut Array3<f32>, c, mat: &Mat3, la, rule: &Mesopic| {
        apply_mesopic(px, c, mat, la, rule).expect_err("must fail")
    };
    assert_eq!(err(&mut px, coef, &m, None, &paper), ColorError::MissingAdaptation, "no La");
    assert!(
        matches!(
            err(&mut px, coef, &m, Some((&[1.0; 3], 2, 2)), &paper),
            ColorError::InvalidAdaptationGrid { len: 3, width: 2, height: 2 }
        ),
        "short grid"
    );
    assert!(
        matches!(
            err(&mut px, coef, &m, Some((&[], 0, 0)), &paper),
            ColorError::InvalidAdaptationGrid { .. }
        ),
        "empty grid"
    );
    assert!(
        matches!(
            err(&mut px, coef, &m, Some((&[1.0, f64::NAN], 2, 1)), &paper),
            ColorError::InvalidAdaptation { index: 1, .. }
        ),
        "NaN La"
    );
    for (bottom, top) in [(1.0, 1.0), (-1.0, 1.0), (0.0, f64::INFINITY), (f64::NAN, 1.0)] {
        let rule = Mesopic { bottom, top, ..Mesopic::pcond() };
        assert!(
            matches!(err(&mut px, coef, &m, None, &rule), ColorError::InvalidRamp { .. }),
            "ramp [{bottom}, {top}]"
        );
    }
    let pc = Mesopic::pcond();
    assert!(
        matches!(
            err(&mut px, [f64::NAN, 0.0, 0.0], &m, None, &pc),
            ColorError::InvalidLuminanceCoefficients { .. }
        ),
        "NaN coefficients"
    );
    assert!(
        matches!(
            err(&mut px, coef, &[[f64::INFINITY; 3]; 3], None, &pc),
            ColorError::InvalidMatrix { .. }
        ),
        "inf matrix"
    );
    assert!(
        matches!(
            err(&mut px, coef, &[[0.0; 3]; 3], None, &pixel_rule(ScotopicModel::Xyz)),
            ColorError::DegenerateWhite { .. }
        ),
        "zero matrix"
    );
    let mut four = Array3::<f32>::zeros((1, 1, 4));
    assert_eq!(
        err(&mut four, coef, &m, None, &pc),
        ColorError::InvalidChannels { channels: 4 },
        "4 channels"
    );
    let mut empty = Array3::<f32>::zeros((0, 5, 3));
    assert_eq!(apply_mesopic(&mut empty, coef, &m, None, &pc), Ok(()), "empty picture");
}

#[test]
fn deterministic_across_thread_counts() {
    let (m, coef) = radiance();
    let (h, w) = (37, 53);
    let px = Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        let v = f64::from(u32::try_from((y * 131 + x * 71 + c * 29) % 97).expect("small"));
        #[allow(clippy::cast_possible_truncation, reason = "test values fit f32")]
        let out =
            (1e-4 * (1.0 + v) * 10f64.powf(f64::from(u32::try_from(x % 5).expect("small")) - 2.0))
                as f32;
        out
    });
    let la: Vec<f64> = (0..12).map(|i| 1e-3 * 4f64.powi(i)).collect();
    let run = |threads: usize, rule: Mesopic| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let mut p = px.clone();
        pool.install(|| apply_mesopic(&mut p, coef, &m, Some((&la, 4, 3)), &rule)).expect("ok");
        p
    };
    for rule in [Mesopic::paper(), Mesopic::pcond()] {
        let (one, two) = (run(1, rule), run(2, rule));
        assert!(one.iter().zip(two.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{rule:?}");
        assert_ne!(one, px, "{rule:?} changed something");
    }
}

/// `PROPTEST_CASES` when set (a longer local run), else `default`: an explicit case count would
/// otherwise override the variable.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(200)))]

    /// Every output channel lies between the input channel and the grey it is mixed with, and
    /// is finite.
    #[test]
    fn output_between_colour_and_grey(
        r in 0.0f32..1e-1, g in 0.0f32..1e-1, b in 0.0f32..1e-1, pcond in any::<bool>(),
    ) {
        let (m, coef) = radiance();
        let rule = if pcond { Mesopic::pcond() } else { pixel_rule(ScotopicModel::Xyz) };
        let mut px = Array3::from_shape_vec((1, 1, 3), vec![r, g, b]).expect("shape");
        apply_mesopic(&mut px, coef, &m, None, &rule).expect("valid");
        let raw = [r, g, b].map(f64::from);
        let grey = rule.scotopic.scotopic(raw, &m) / rule.scotopic.white_norm(&m);
        for (c, v) in raw.iter().enumerate() {
            let out = f64::from(px[[0, 0, c]]);
            prop_assert!(out.is_finite(), "finite");
            let (lo, hi) = (v.min(grey), v.max(grey));
            prop_assert!(out >= lo * (1.0 - 1e-6) - 1e-30 && out <= hi * (1.0 + 1e-6) + 1e-30,
                "channel {} = {} outside [{}, {}]", c, out, lo, hi);
        }
    }
}
