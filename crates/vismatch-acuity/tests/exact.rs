//! The exact Gaussian reference of the variable-acuity filter: what it must leave alone, the
//! contrast it must take away, its second moment, and how far the paper's mip-map is from it.

use ndarray::Array3;
use vismatch_acuity::{
    acuity, blur_to_acuity_exact, blur_to_acuity_using, blur_to_acuity_with, gaussian_sigma,
    AcuityFilter, LevelRule,
};

/// A test input's value as a pixel.
#[expect(clippy::cast_possible_truncation, reason = "pixels are f32; tests build them in f64")]
fn px(v: f64) -> f32 {
    v as f32
}

/// One invalid call: picture, La, ppd, fw, fh.
type Case<'a> = (ndarray::ArrayView3<'a, f32>, &'a [f64], &'a [f64], usize, usize);

/// Pixels per degree that make the paper's box `size` pixels wide at adaptation `la`.
fn ppd_for(size: f64, la: f64) -> f64 {
    2.0 * acuity(la).get() * size
}

/// Relative RMS and maximum difference of `fast` from `reference` (all values > 0).
fn relative_difference(fast: &Array3<f32>, reference: &Array3<f32>) -> (f64, f64) {
    let mut sum2 = 0.0f64;
    let mut worst = 0.0f64;
    for (&a, &b) in fast.iter().zip(reference) {
        let d = (f64::from(a) - f64::from(b)).abs() / f64::from(b);
        sum2 += d * d;
        worst = worst.max(d);
    }
    ((sum2 / fast.len() as f64).sqrt(), worst)
}

#[test]
fn uniform_field_is_left_unchanged() {
    let p = Array3::from_elem((30, 40, 3), 0.37f32);
    for la in [0.0, 1e-4, 0.01, 0.5] {
        for ppd in [10.0, 60.0, 200.0] {
            let out = blur_to_acuity_exact(p.view(), &[la; 6], &[ppd; 6], 3, 2, LevelRule::Paper)
                .expect("valid");
            assert_eq!(out, p, "La {la}, ppd {ppd}: a mean of equal values is that value");
        }
    }
}

#[test]
fn pixels_that_need_no_blur_are_left_unchanged() {
    let p = Array3::from_shape_fn((16, 64, 3), |(y, x, c)| ((x * 7 + y * 3 + c) % 5) as f32);
    // Bright everywhere: 2R ≥ ppd, a bit-identical copy.
    let out = blur_to_acuity_exact(p.view(), &[1e4; 4], &[60.0; 4], 2, 2, LevelRule::Paper)
        .expect("valid");
    assert_eq!(out, p, "bright: bit-identical");
    // Bright on the left, dark on the right: the exact filter leaves unchanged exactly the
    // pixels the mip-map leaves unchanged, and blurs the others.
    for rule in [LevelRule::Paper, LevelRule::Pcond] {
        let (la, ppd) = ([1e4, 1e-3], [30.0, 30.0]);
        let exact = blur_to_acuity_exact(p.view(), &la, &ppd, 2, 1, rule).expect("valid");
        let mip = blur_to_acuity_with(p.view(), &la, &ppd, 2, 1, rule).expect("valid");
        let mut kept = 0;
        for ((i, &e), (&m, &src)) in exact.indexed_iter().zip(mip.iter().zip(p.iter())) {
            if m == src && i.1 < 16 {
                assert_eq!(e, src, "{rule:?}: pixel {i:?} needs no blur");
                kept += 1;
            }
        }
        assert!(kept == 16 * 16 * 3, "{rule:?}: the bright quarter is kept ({kept})");
        assert_ne!(exact.slice(ndarray::s![.., 48.., ..]), p.slice(ndarray::s![.., 48.., ..]));
    }
    // A non-finite pixel passes through where no blur is needed, and counts as 0 where it is
    // summed: no NaN spreads.
    let mut q = p.clone();
    q[[8, 4, 0]] = f32::NAN;
    q[[8, 60, 0]] = f32::INFINITY;
    let out = blur_to_acuity_exact(q.view(), &[1e4, 1e-3], &[60.0; 2], 2, 1, LevelRule::Paper)
        .expect("valid");
    assert!(out[[8, 4, 0]].is_nan(), "unblurred NaN passes through");
    assert!(out.iter().filter(|v| !v.is_finite()).count() == 1, "only that one is non-finite");
}

#[test]
fn errors_are_the_mip_maps() {
    let p = Array3::<f32>::zeros((4, 4, 3));
    let e = Array3::<f32>::zeros((0, 4, 3));
    let cases: [Case; 4] = [
        (p.view(), &[1.0; 3], &[60.0; 4], 2, 2),
        (p.view(), &[1.0; 4], &[60.0, 60.0, f64::NAN, 60.0], 2, 2),
        (p.view(), &[], &[], 0, 2),
        (e.view(), &[1.0], &[60.0], 1, 1),
    ];
    for (pic, la, ppd, fw, fh) in cases {
        let fast = blur_to_acuity_with(pic, la, ppd, fw, fh, LevelRule::Paper);
        let exact = blur_to_acuity_exact(pic, la, ppd, fw, fh, LevelRule::Paper);
        let (fast, exact) = (fast.expect_err("the mip-map refuses"), exact.expect_err("refused"));
        // (Compared as messages: a NaN in the error is not equal to itself.)
        assert_eq!(exact.to_string(), fast.to_string(), "same error");
    }
}

#[test]
fn dispatcher_runs_the_chosen_filter() {
    let p = Array3::from_shape_fn((24, 24, 3), |(y, x, _)| ((x / 2 + y / 3) % 2) as f32 + 0.5);
    let (la, ppd) = ([1e-3; 4], [40.0; 4]);
    for (filter, direct) in [
        (AcuityFilter::MipMap, blur_to_acuity_with(p.view(), &la, &ppd, 2, 2, LevelRule::Paper)),
        (
            AcuityFilter::ExactGaussian,
            blur_to_acuity_exact(p.view(), &la, &ppd, 2, 2, LevelRule::Paper),
        ),
    ] {
        let got = blur_to_acuity_using(p.view(), &la, &ppd, 2, 2, LevelRule::Paper, filter);
        assert_eq!(got, direct, "{filter:?}");
    }
    assert_eq!(AcuityFilter::default(), AcuityFilter::MipMap, "the paper's filter by default");
}

#[test]
fn fine_grating_loses_the_contrast_a_gaussian_takes() {
    // A sinusoid of 1/8 cycle per pixel along x, mean 1, amplitude 0.5, at La = 0.01 cd/m²
    // (R ≈ 5.31 cycles/degree) and a resolution making the box 2√12 ≈ 6.93 pixels: σ = 2.
    // A Gaussian multiplies the amplitude by exp(−2π²σ²f²) = exp(−π²/8) ≈ 0.2912; truncation
    // at 3σ (1.1% of the weight) and sampling move that by less than 0.01.
    let (la, sigma, f) = (0.01, 2.0, 1.0 / 8.0);
    let size = sigma * 12f64.sqrt();
    assert!((gaussian_sigma(size) - sigma).abs() < 1e-12, "σ = s/√12");
    let (h, w) = (40, 96);
    let p = Array3::from_shape_fn((h, w, 3), |(_, x, _)| {
        px(1.0 + 0.5 * (2.0 * std::f64::consts::PI * f * x as f64).cos())
    });
    let ppd = ppd_for(size, la);
    let out =
        blur_to_acuity_exact(p.view(), &[la; 4], &[ppd; 4], 2, 2, LevelRule::Paper).expect("valid");
    // Amplitude over whole periods away from the edges (≥ 3σ = 6 pixels from them).
    let y = h / 2;
    let (lo, hi) = (8, 88);
    let amplitude = |a: &Array3<f32>| {
        let (mut c, mut s) = (0.0, 0.0);
        for x in lo..hi {
            let t = 2.0 * std::f64::consts::PI * f * x as f64;
            c += (f64::from(a[[y, x, 0]]) - 1.0) * t.cos();
            s += (f64::from(a[[y, x, 0]]) - 1.0) * t.sin();
        }
        2.0 * c.hypot(s) / (hi - lo) as f64
    };
    let (before, after) = (amplitude(&p), amplitude(&out));
    let want = (-2.0 * std::f64::consts::PI.powi(2) * sigma * sigma * f * f).exp();
    assert!((before - 0.5).abs() < 1e-6, "input amplitude {before}");
    assert!((after / before - want).abs() < 0.01, "gain {} vs {want}", after / before);
}

/// Second moment along x of the filter's kernel at the pixels of row 32, columns 40..88 of a
/// 64×128 picture, by linearity: filtering x and x² gives Σw·x and Σw·x².
fn kernel_variance(filter: AcuityFilter, size: f64) -> Vec<f64> {
    let p = Array3::from_shape_fn((64, 128, 3), |(_, x, c)| {
        let x = x as f32;
        [1.0, x, x * x][c]
    });
    let la = 0.01;
    let ppd = ppd_for(size, la);
    let out = blur_to_acuity_using(p.view(), &[la; 4], &[ppd; 4], 2, 2, LevelRule::Paper, filter)
        .expect("valid");
    (40..88)
        .map(|x| {
            let (m0, m1, m2) = (
                f64::from(out[[32, x, 0]]),
                f64::from(out[[32, x, 1]]),
                f64::from(out[[32, x, 2]]),
            );
            m2 / m0 - (m1 / m0).powi(2)
        })
        .collect()
}

#[test]
fn second_moments_of_the_exact_and_mip_map_kernels() {
    // The exact kernel is a 2-D Gaussian truncated to the disc r ≤ 3σ: its variance along one
    // axis is σ²·(1 − 5.5·e^−4.5)/(1 − e^−4.5) = 0.9494·σ², the same at every pixel.
    for size in [3.0, 6.0, 12.0] {
        let want = 0.9494 * (size * size / 12.0);
        for (i, v) in kernel_variance(AcuityFilter::ExactGaussian, size).into_iter().enumerate() {
            assert!((v / want - 1.0).abs() < 0.01, "box {size}, column {}: {v} vs {want}", 40 + i);
        }
    }
    // The mip-map's kernel depends on where the pixel falls on the level's grid. At a box of
    // n = 2^k pixels (level k exactly) a pixel is the bilinear blend, weights 1 − t and t, of
    // two boxes n pixels apart, each of discrete variance (n² − 1)/12, so its variance is
    // (n² − 1)/12 + n²·t(1 − t). Level k's centres sit at (i + ½)·n − ½, so at integer pixels
    // t = (2j + 1)/(2n): least (n² − 1)/12 + (2n − 1)/4, most (n² − 1)/3, and on average
    // exactly n²/4 — three times the nominal s²/12, a σ √3 times the box's. Measured: box 4
    // gives 3.0 and 5.0 pixels² alternately (2.25 and 3.75 times 4²/12), box 8 from 9 to 21.
    for n in [4.0, 8.0] {
        let v = kernel_variance(AcuityFilter::MipMap, n);
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let (lo, hi) = v.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        let box_var = (n * n - 1.0) / 12.0;
        assert!((mean / (n * n / 4.0) - 1.0).abs() < 1e-3, "box {n}: mean variance {mean}");
        assert!((lo - (box_var + (2.0 * n - 1.0) / 4.0)).abs() < 1e-2, "box {n}: least {lo}");
        assert!((hi - (n * n - 1.0) / 3.0).abs() < 1e-2, "box {n}: most {hi}");
    }
}

#[test]
fn mip_map_and_exact_gaussian_agree_on_a_grating_and_an_edge() {
    // Square-wave grating (vertical bars of 1 and 3, period 8 pixels) and a step edge (1 | 3),
    // 64×96, blurred to boxes of 1.5 to 12 pixels at La = 0.01 cd/m². Relative difference of
    // the mip-map from the exact Gaussian over every pixel, measured:
    //
    //   box (pixels)       1.5     3       6       12
    //   grating  RMS       0.087   0.059   0.102   0.056
    //            max       0.166   0.081   0.499   0.330
    //   edge     RMS       0.018   0.012   0.013   0.016
    //            max       0.166   0.081   0.071   0.071
    //
    // The differences are the mip-map's: it blurs by about √3 times the σ of its nominal box
    // (see the second-moment test above), by an amount that depends on the pixel's place on
    // each level's grid, so a grating whose period is near the blur keeps less contrast in it,
    // unevenly. The bounds below are the measured figures with some headroom; the exact filter
    // is deterministic, so a change in either filter that moves them is a change to look at.
    let grating =
        Array3::from_shape_fn((64, 96, 3), |(_, x, _)| if (x / 4) % 2 == 0 { 1.0 } else { 3.0 });
    let edge = Array3::from_shape_fn((64, 96, 3), |(_, x, _)| if x < 48 { 1.0 } else { 3.0 });
    let la = 0.01;
    for (name, p, rms_bound, max_bound) in
        [("grating", &grating, 0.11, 0.52), ("edge", &edge, 0.02, 0.17)]
    {
        for size in [1.5, 3.0, 6.0, 12.0] {
            let ppd = ppd_for(size, la);
            let run = |filter| {
                blur_to_acuity_using(p.view(), &[la; 4], &[ppd; 4], 2, 2, LevelRule::Paper, filter)
                    .expect("valid")
            };
            let (mip, exact) = (run(AcuityFilter::MipMap), run(AcuityFilter::ExactGaussian));
            assert_ne!(exact, *p, "{name} box {size}: the exact filter blurs");
            let (rms, max) = relative_difference(&mip, &exact);
            assert!(rms <= rms_bound, "{name} box {size}: RMS relative difference {rms}");
            assert!(max <= max_bound, "{name} box {size}: largest relative difference {max}");
        }
    }
}
