//! The variable-acuity filter (§5.3): unchanged where the eye out-resolves the picture, blurred
//! to the checkerboard's mean where it cannot, hand-worked fractional levels, La taken from the
//! foveal grid, errors, and thread-count independence.

use ndarray::Array3;
use vismatch_acuity::{
    acuity, blur_to_acuity, blur_to_acuity_using, blur_to_acuity_with, AcuityError, AcuityFilter,
    LevelRule, ACUITY_FLOOR,
};

/// One-pixel checkerboard of 2 and 0 (mean 1): every 2×2 box of it is exactly 1.
fn board(h: usize, w: usize) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, _)| if (x + y) % 2 == 0 { 2.0 } else { 0.0 })
}

#[test]
fn bright_adaptation_leaves_the_picture_unchanged() {
    let p = board(16, 16);
    // R(1e4) = 49.94 cycles/degree: 2R = 99.9 ≥ 60 pixels/degree.
    assert!(2.0 * acuity(1e4).get() >= 60.0, "premise");
    let out = blur_to_acuity(p.view(), &[1e4; 4], &[60.0; 4], 2, 2).expect("valid");
    assert_eq!(out, p, "bright: bit-identical");
    // Just at the limit, 2R = ppd: still unchanged.
    let ppd = 2.0 * acuity(25.0).get();
    let out = blur_to_acuity(p.view(), &[25.0; 4], &[ppd; 4], 2, 2).expect("valid");
    assert_eq!(out, p, "2R = ppd: unchanged");
}

#[test]
fn dark_adaptation_blurs_a_fine_checkerboard_to_its_mean() {
    // R(0.05) = 8.92: box 60/(2·8.92) = 3.36 pixels, level 1.75, between levels 1 and 2, both
    // exactly 1 for a 16×16 board; only f32 rounding (≤ 1e-6) remains.
    let p = board(16, 16);
    let out = blur_to_acuity(p.view(), &[0.05; 9], &[60.0; 9], 3, 3).expect("valid");
    assert!(out.iter().all(|&v| (v - 1.0).abs() < 1e-6), "not the mean: {out:?}");
    // At the floor (La = 0) the box is 60/(2·0.7557) ≈ 39.7 pixels, level 5.3, past the top
    // level (4) of a 16×16 picture: any picture becomes its mean.
    let level = (60.0 / (2.0 * ACUITY_FLOOR)).log2();
    let q = Array3::from_shape_fn((16, 16, 3), |(y, x, c)| ((x * x + 3 * y + c) % 17) as f32);
    let out = blur_to_acuity(q.view(), &[0.0; 9], &[60.0; 9], 3, 3).expect("valid");
    assert!(level > 4.0, "level {level}");
    for c in 0..3 {
        let ch = q.slice(ndarray::s![.., .., c]);
        let mean = ch.iter().map(|&v| f64::from(v)).sum::<f64>() / ch.len() as f64;
        for &v in out.slice(ndarray::s![.., .., c]) {
            assert!((f64::from(v) - mean).abs() < 1e-5, "channel {c}: {v} vs mean {mean}");
        }
    }
}

#[test]
fn half_a_level_is_half_way_to_the_mean() {
    // Box √2 pixels → level 0.5: (pixel + 1)/2, i.e. 1.5 on the 2s and 0.5 on the 0s.
    let r = acuity(0.05).get();
    let ppd = 2.0 * std::f64::consts::SQRT_2 * r;
    let p = board(8, 8);
    let out = blur_to_acuity(p.view(), &[0.05; 4], &[ppd; 4], 2, 2).expect("valid");
    for ((y, x, c), &v) in out.indexed_iter() {
        let want = 0.5 * (p[[y, x, c]] + 1.0);
        assert!((v - want).abs() < 1e-5, "({x}, {y}): {v} vs {want}");
    }
    // pcond's rule: size √2·ppd/R = 1.5 → level 0.5 as well (weight (1.5 − 1)/1 on level 1).
    let ppd = 1.5 * r / std::f64::consts::SQRT_2;
    let out = blur_to_acuity_with(p.view(), &[0.05; 4], &[ppd; 4], 2, 2, LevelRule::Pcond)
        .expect("valid");
    for ((y, x, c), &v) in out.indexed_iter() {
        let want = 0.5 * (p[[y, x, c]] + 1.0);
        assert!((v - want).abs() < 1e-5, "pcond ({x}, {y}): {v} vs {want}");
    }
    // The same ppd under the paper's rule gives a box < 1 pixel: unchanged.
    let out = blur_to_acuity(p.view(), &[0.05; 4], &[ppd; 4], 2, 2).expect("valid");
    assert_eq!(out, p, "paper rule at 0.53 pixel box");
}

#[test]
fn adaptation_comes_from_the_foveal_grid_not_the_pixel() {
    // 2×1 grid: bright on the left, dark on the right. Pixels left of the first sample centre
    // (x < 16 of 64) adapt to the bright sample alone, right of the second (x ≥ 48) to the dark.
    let p = board(16, 64);
    let out = blur_to_acuity(p.view(), &[1e4, 0.05], &[60.0, 60.0], 2, 1).expect("valid");
    for y in 0..16 {
        for x in 0..16 {
            assert_eq!(out[[y, x, 0]], p[[y, x, 0]], "bright side changed at ({x}, {y})");
        }
        for x in 48..64 {
            assert!((out[[y, x, 0]] - 1.0).abs() < 1e-6, "dark side not blurred at ({x}, {y})");
        }
    }
    // The blur never decreases across the transition: contrast falls from left to right.
    // (La is interpolated linearly, so 1e4 dominates: even at x = 47, La ≈ 160 and R ≈ 48.)
    let contrast = |x: usize| (out[[8, x, 0]] - out[[8, x + 1, 0]]).abs();
    for x in 0..62 {
        assert!(contrast(x + 1) <= contrast(x) + 1e-6, "contrast rises at x = {x}");
    }
    assert!(contrast(0) > 1.99 && contrast(50) < 1e-5, "sharp left, flat right");
}

#[test]
fn ppd_grid_is_interpolated_too() {
    // Uniform dark La, resolution 4 pixels/degree on the left (box 0.22: sharp) and 60 on the
    // right (box 3.4: blurred).
    let p = board(8, 32);
    let out = blur_to_acuity(p.view(), &[0.05, 0.05], &[4.0, 60.0], 2, 1).expect("valid");
    assert_eq!(out[[3, 2, 0]], p[[3, 2, 0]], "coarse side sharp");
    assert!((out[[3, 30, 0]] - 1.0).abs() < 1e-6, "fine side blurred");
}

#[test]
fn bad_arguments_are_errors_not_panics() {
    let p = board(4, 4);
    let e = blur_to_acuity(p.view(), &[1.0; 3], &[60.0; 4], 2, 2).expect_err("short La");
    assert_eq!(
        e,
        AcuityError::GridLength { what: "adaptation luminance", len: 3, expected: 4 },
        "La length"
    );
    let e = blur_to_acuity(p.view(), &[1.0; 4], &[60.0; 5], 2, 2).expect_err("long ppd");
    assert!(matches!(e, AcuityError::GridLength { len: 5, .. }), "{e}");
    let e = blur_to_acuity(p.view(), &[], &[], 0, 2).expect_err("zero grid");
    assert_eq!(e.to_string(), "invalid foveal grid 0x2 (expected both >= 1)", "message");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = blur_to_acuity(p.view(), &[1.0; 4], &[60.0, 60.0, bad, 60.0], 2, 2)
            .expect_err("bad ppd");
        assert!(matches!(e, AcuityError::InvalidPixelsPerDegree { index: 2, .. }), "{e}");
    }
    let e = blur_to_acuity(Array3::<f32>::zeros((0, 0, 3)).view(), &[1.0], &[60.0], 1, 1)
        .expect_err("empty");
    assert!(matches!(e, AcuityError::InvalidShape { .. }), "{e}");
    // NaN La is no light: the floor, not a panic or a NaN.
    let out = blur_to_acuity(p.view(), &[f64::NAN; 4], &[60.0; 4], 2, 2).expect("NaN La");
    assert!(out.iter().all(|&v| (v - 1.0).abs() < 1e-6), "NaN La blurs fully");
}

/// Both filters, the mip-map and the exact Gaussian: rows are split among threads, never a
/// row's sum, so the thread count cannot change a bit.
#[test]
fn same_result_on_one_and_two_threads() {
    let p = Array3::from_shape_fn((37, 53, 3), |(y, x, c)| ((x * 31 + y * 17 + c) % 23) as f32);
    let la: Vec<f64> = (0..12).map(|i| 10f64.powf(f64::from(i) / 2.0 - 4.0)).collect();
    let ppd: Vec<f64> = (0..12).map(|i| 20.0 + 5.0 * f64::from(i)).collect();
    let run = |n: usize, rule: LevelRule, filter: AcuityFilter| {
        rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("pool").install(|| {
            blur_to_acuity_using(p.view(), &la, &ppd, 4, 3, rule, filter).expect("valid")
        })
    };
    for filter in [AcuityFilter::MipMap, AcuityFilter::ExactGaussian] {
        for rule in [LevelRule::Paper, LevelRule::Pcond] {
            let (a, b) = (run(1, rule, filter), run(2, rule, filter));
            assert_eq!(a, b, "thread count changed the output ({filter:?}, {rule:?})");
            assert_ne!(a, p, "this scene does blur somewhere ({filter:?}, {rule:?})");
        }
    }
}
