//! The mip-map pyramid: sizes, exact means for odd sizes, hand-worked odd halvings, and
//! sampling at the borders.

use ndarray::Array3;
use vismatch_acuity::{AcuityError, Pyramid, PyramidEdges};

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

/// A one-row picture of the given values, the same in all three channels.
fn row(values: &[f32]) -> Array3<f32> {
    Array3::from_shape_fn((1, values.len(), 3), |(_, x, _)| values[x])
}

#[test]
fn pcond_levels_drop_the_odd_last_row_and_column() {
    // 3×5 → 1×2: each sample the plain 2×2 mean of rows 0-1 and columns 0-1 or 2-3; row 2
    // and column 4 take no part (pcond's `getascan`).
    let base = Array3::from_shape_fn((3, 5, 3), |(y, x, c)| (10 * y + x + c) as f32);
    let mut changed = base.clone();
    for x in 0..5 {
        changed[[2, x, 0]] = 1e6;
    }
    for y in 0..3 {
        changed[[y, 4, 1]] = -5.0;
    }
    for p in [&base, &changed] {
        let pyr = Pyramid::with_edges(p.view(), PyramidEdges::Pcond).expect("valid");
        assert_eq!(pyr.levels(), 3, "the same number of levels as the default pyramid");
        let l1 = pyr.level(1);
        assert_eq!(l1.dim(), (1, 2, 3), "⌊3/2⌋ × ⌊5/2⌋");
        // (0 + 1 + 10 + 11)/4 = 5.5 and (2 + 3 + 12 + 13)/4 = 7.5, plus the channel.
        for c in 0..3 {
            assert_eq!(l1[[0, 0, c]], 5.5 + c as f32, "sample 0, channel {c}");
            assert_eq!(l1[[0, 1, c]], 7.5 + c as f32, "sample 1, channel {c}");
        }
        // 1×2 → 1×1: the mean of the two; a single row is kept as it is.
        assert_eq!(pyr.level(2)[[0, 0, 0]], 6.5, "level 2");
    }
    // The default pyramid weighs every pixel: the changed row moves its level 1.
    let d = Pyramid::new(changed.view()).expect("valid");
    assert!(d.level(1)[[0, 0, 0]] > 1e4, "default level 1 counts row 2");
}

#[test]
fn pcond_sampling_extrapolates_near_the_borders_and_clamps_at_zero() {
    // 1×7: level 1 is [2, 3.5, 6] centred on pixels 0.5, 2.5, 4.5 (pixel 6 dropped), level 2
    // is [2.75] alone.
    let p = row(&[1.0, 3.0, 5.0, 2.0, 8.0, 4.0, 100.0]);
    let pyr = Pyramid::with_edges(p.view(), PyramidEdges::Pcond).expect("valid");
    let at = |x: f64, level: f64| pyr.sample(x, 0.0, level)[0];
    // Pixel x reads level 1 at u = (x + ½)/2 − ½ between samples ⌊u⌋ (held to 0..=1) and the
    // next, with the weight u − ⌊u⌋ left free (`ascanval`).
    let cases = [
        (0.0, 2.0 - 0.25 * 1.5), // u = −¼: before the first centre, extrapolated
        (1.0, 2.0 + 0.25 * 1.5), // u = ¼: inside
        (3.0, 3.5 + 0.25 * 2.5), // u = 1¼
        (5.0, 3.5 + 1.25 * 2.5), // u = 2¼: past the last centre, extrapolated
        (6.0, 3.5 + 1.75 * 2.5), // u = 2¾: the dropped pixel, 1¼ samples out
    ];
    for (x, want) in cases {
        let got = at(x, 1.0);
        assert!((f64::from(got) - want).abs() < 1e-6, "pixel {x}: {got}, want {want}");
    }
    // A single sample holds along its axis; coordinates are held to the picture.
    assert_eq!(at(0.0, 2.0), 2.75, "level 2 at the left");
    assert_eq!(at(6.0, 2.0), 2.75, "level 2 at the right");
    assert_eq!(at(-40.0, 1.0), at(0.0, 1.0), "held to the first pixel");
    assert_eq!(at(f64::NAN, 1.0), at(0.0, 1.0), "NaN → 0");
    // Between levels: the linear blend of the two levels' values.
    let blend = at(6.0, 1.5);
    assert!((f64::from(blend) - 0.5 * (7.875 + 2.75)).abs() < 1e-6, "blend {blend}");
    // The default pyramid clamps: pixel 0 reads the first sample (its mean of 1, 3, ⅓·5).
    let d = Pyramid::new(p.view()).expect("valid");
    assert!((d.sample(0.0, 0.0, 1.0)[0] - d.level(1)[[0, 0, 0]]).abs() < 1e-6, "clamped");

    // [9, 7, 1, 1]: level 1 is [8, 1]; pixel 3 (u = 1¼) extrapolates to 8 − 1¼·7 < 0, which
    // pcond raises to 0, and pixel 0 (u = −¼) to 8 + ¼·7.
    let p = row(&[9.0, 7.0, 1.0, 1.0]);
    let pyr = Pyramid::with_edges(p.view(), PyramidEdges::Pcond).expect("valid");
    assert_eq!(pyr.sample(3.0, 0.0, 1.0), [0.0; 3], "negative extrapolation raised to 0");
    assert_eq!(pyr.sample(0.0, 0.0, 1.0)[1], 9.75, "above the edge pixel's own level");
}

#[test]
fn pcond_sampling_extrapolates_in_both_directions() {
    // A plane a + b·x + c·y is reproduced exactly by extrapolated bilinear interpolation of
    // its 2×2 means wherever the level has two samples a side; the default pyramid clamps.
    let (h, w) = (13, 11);
    let plane = |x: f64, y: f64| 50.0 + 2.0 * x + 3.0 * y;
    let p = Array3::from_shape_fn((h, w, 3), |(y, x, _)| {
        vismatch_core::cast::to_f32(plane(x as f64, y as f64))
    });
    let pyr = Pyramid::with_edges(p.view(), PyramidEdges::Pcond).expect("valid");
    let clamped = Pyramid::new(p.view()).expect("valid");
    for (y, x) in [(0, 0), (12, 10), (0, 10), (12, 0), (6, 5)] {
        for level in [1.0, 2.0] {
            let got = f64::from(pyr.sample(x as f64, y as f64, level)[0]);
            let want = plane(x as f64, y as f64);
            assert!((got - want).abs() < 1e-4, "({x}, {y}) level {level}: {got} vs {want}");
        }
    }
    let corner = f64::from(clamped.sample(0.0, 0.0, 2.0)[0]);
    assert!(corner > plane(0.0, 0.0) + 1.0, "the default pyramid holds the first sample");
}
