//! The mip-map pyramid: sizes, exact means for odd sizes, hand-worked odd halvings, and
//! sampling at the borders.

use ndarray::Array3;
use vismatch_acuity::{AcuityError, Pyramid};

fn mean(a: ndarray::ArrayView3<f32>, c: usize) -> f64 {
    let (h, w, _) = a.dim();
    let mut s = 0.0f64;
    for y in 0..h {
        for x in 0..w {
            s += f64::from(a[[y, x, c]]);
        }
    }
    s / (h * w) as f64
}

/// A deterministic, non-repeating test picture.
fn picture(h: usize, w: usize) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        let v = ((x * 7919 + y * 104_729 + c * 31) % 1009) as f32;
        v * 0.01 + c as f32
    })
}

#[test]
fn every_level_keeps_the_mean_for_odd_sizes() {
    for (h, w) in [(5, 7), (1, 4000), (4000, 1), (3, 3), (1, 1), (9, 2), (33, 17)] {
        let p = picture(h, w);
        let pyr = Pyramid::new(p.view()).expect("valid picture");
        let top = h.max(w).ilog2() as usize + 1;
        assert_eq!(pyr.levels(), top, "levels for {h}x{w}");
        for k in 0..pyr.levels() {
            let lv = pyr.level(k);
            let (lh, lw, _) = lv.dim();
            assert_eq!(
                (lh, lw),
                ((h >> k).max(1), (w >> k).max(1)),
                "size of level {k} of {h}x{w}"
            );
            for c in 0..3 {
                let (m0, mk) = (mean(p.view(), c), mean(lv, c));
                assert!(
                    (mk - m0).abs() <= 1e-6 * m0.abs().max(1.0),
                    "{h}x{w} level {k}: {mk} vs {m0}"
                );
            }
        }
        assert_eq!(pyr.level(pyr.levels() - 1).dim(), (1, 1, 3), "last level is 1x1");
    }
}

#[test]
fn odd_halving_weights_every_pixel_equally() {
    // 1×5 → 1×2: output 0 covers [0, 2.5), output 1 covers [2.5, 5).
    let p = Array3::from_shape_fn((1, 5, 3), |(_, x, _)| (x + 1) as f32);
    let pyr = Pyramid::new(p.view()).expect("valid");
    let l1 = pyr.level(1);
    assert!((l1[[0, 0, 0]] - 1.8).abs() < 1e-6, "(1 + 2 + 0.5·3)/2.5 = 1.8, got {}", l1[[0, 0, 0]]);
    assert!((l1[[0, 1, 0]] - 4.2).abs() < 1e-6, "(0.5·3 + 4 + 5)/2.5 = 4.2, got {}", l1[[0, 1, 0]]);
    // 1×3 → 1×1 is the plain mean.
    let p = Array3::from_shape_fn((1, 3, 3), |(_, x, _)| [1.0, 2.0, 6.0][x]);
    let pyr = Pyramid::new(p.view()).expect("valid");
    assert!((pyr.level(1)[[0, 0, 1]] - 3.0).abs() < 1e-6, "mean of 1, 2, 6");
}

#[test]
fn sampling_at_pixels_borders_and_between_levels() {
    let p = picture(6, 10);
    let pyr = Pyramid::new(p.view()).expect("valid");
    // Level 0 at integer coordinates is the pixel itself.
    for (y, x) in [(0, 0), (5, 9), (2, 7)] {
        let s = pyr.sample(x as f64, y as f64, 0.0);
        assert_eq!(s, [p[[y, x, 0]], p[[y, x, 1]], p[[y, x, 2]]], "pixel ({x}, {y})");
    }
    // Beyond the borders the edge pixel extends (no extrapolation, no panic).
    assert_eq!(pyr.sample(-7.0, -3.0, 0.0)[0], p[[0, 0, 0]], "top-left corner");
    assert_eq!(pyr.sample(1e9, 1e9, 0.0)[2], p[[5, 9, 2]], "bottom-right corner");
    assert_eq!(pyr.sample(f64::NAN, f64::NAN, f64::NAN)[1], p[[0, 0, 1]], "NaN coordinates → 0");
    // Half-way between two pixels is their average.
    let mid = pyr.sample(3.5, 2.0, 0.0)[0];
    let want = 0.5 * (p[[2, 3, 0]] + p[[2, 4, 0]]);
    assert!((mid - want).abs() < 1e-5, "midpoint {mid} vs {want}");
    // Past the top level: the 1×1 mean everywhere.
    let m = mean(p.view(), 0);
    for level in [3.0, 50.0, f64::INFINITY] {
        let s = f64::from(pyr.sample(0.0, 0.0, level)[0]);
        assert!((s - m).abs() < 1e-5 * m, "level {level}: {s} vs mean {m}");
    }
    // Fractional level: the linear blend of the two levels at that point.
    let (a, b) = (pyr.sample(4.0, 2.0, 1.0)[0], pyr.sample(4.0, 2.0, 2.0)[0]);
    let c = pyr.sample(4.0, 2.0, 1.25)[0];
    assert!((c - (0.75 * a + 0.25 * b)).abs() < 1e-5, "blend {c} vs {a}, {b}");
}

#[test]
fn bad_shapes_are_errors() {
    let empty = Array3::<f32>::zeros((0, 4, 3));
    assert!(matches!(Pyramid::new(empty.view()), Err(AcuityError::InvalidShape { .. })), "empty");
    let rgba = Array3::<f32>::zeros((2, 2, 4));
    let e = Pyramid::new(rgba.view()).expect_err("four channels");
    assert_eq!(
        e.to_string(),
        "invalid picture shape 2x2x4 (expected height, width >= 1 and 3 channels)",
        "message names the shape"
    );
}

#[test]
fn non_finite_pixels_do_not_spread() {
    let mut p = Array3::from_elem((4, 4, 3), 1.0f32);
    p[[1, 1, 0]] = f32::NAN;
    p[[2, 2, 1]] = f32::INFINITY;
    let pyr = Pyramid::new(p.view()).expect("valid");
    for k in 1..pyr.levels() {
        assert!(pyr.level(k).iter().all(|v| v.is_finite()), "level {k} finite");
    }
    assert!(pyr.sample(1.0, 1.0, 0.5).iter().all(|v| v.is_finite()), "blend finite");
}
