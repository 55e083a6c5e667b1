//! The veil sum (eq 9, 10) against hand-worked values.

mod common;

use common::{at, grid, noise, rel};
use vismatch_glare::{adapt, veil, veil_with, GlareError, VeilParams, VeilSum, VeilWeight};

const EXACT: VeilParams = VeilParams::PAPER;
const APPROX: VeilParams =
    VeilParams { weight: VeilWeight::Paper, veil_fraction: 0.087, direct_fraction: 0.913 };

#[test]
fn uniform_field_veil_is_the_fraction_of_its_luminance() {
    // Eq 9 is a weighted mean: a uniform field's veil is veil_fraction · L whatever the weights.
    let dirs = grid(15, 11, 3.0);
    let colors = vec![[2.0f32, 30.0, 500.0]; dirs.len()];
    for params in [EXACT, APPROX, VeilParams::PCOND] {
        let lv = veil(&dirs, &colors, &params).expect("valid input");
        for (i, v) in lv.iter().enumerate() {
            for c in 0..3 {
                let want = params.veil_fraction * f64::from(colors[i][c]);
                assert!(rel(f64::from(v[c]), want) < 1e-6, "sample {i} channel {c}: {v:?}");
            }
        }
    }
}

/// Receiver on the axis, a source of luminance 1000 at `a` degrees and a black one at `b`
/// degrees on the other side: Lv = f·1000·w(a)/(w(a) + w(b)), so w(a)/w(b) = Lv/(f·1000 − Lv).
fn measured_ratio(a: f64, b: f64, params: &VeilParams) -> f64 {
    let lv = veil(&[at(0.0), at(a), at(-b)], &[[0.0; 3], [1000.0; 3], [0.0; 3]], params)
        .expect("valid input");
    let v = f64::from(lv[0][1]);
    v / (params.veil_fraction * 1000.0 - v)
}

#[test]
fn single_source_falls_off_as_cos_over_theta_squared() {
    // Exact: (cos 10°/(π/18)²) / (cos 60°/(π/3)²) = 32.3293 / 0.455945 = 70.906;
    // (cos 30°/(π/6)²) / (cos 80°/(4π/9)²) = 3.15888 / 0.0890708 = 35.465.
    assert!(rel(measured_ratio(10.0, 60.0, &EXACT), 70.906) < 1e-4, "exact 10°/60°");
    assert!(rel(measured_ratio(30.0, 80.0, &EXACT), 35.465) < 1e-4, "exact 30°/80°");
    // Eq 10: (cos 10°/(2 − 2 cos 10°)) / (0.5/1) = 64.823; 3.23205 / 0.105069 = 30.761.
    assert!(rel(measured_ratio(10.0, 60.0, &APPROX), 64.823) < 1e-4, "eq 10 10°/60°");
    assert!(rel(measured_ratio(30.0, 80.0, &APPROX), 30.761) < 1e-4, "eq 10 30°/80°");
}

#[test]
fn exact_and_approximate_weights_agree_near_and_diverge_far() {
    // 2 − 2 cos θ = θ²(1 − θ²/12 + …): eq 10 weighs more, by (x/sin x)², x = θ/2.
    for deg in [0.5, 1.0, 5.0, 10.0, 19.7] {
        let c = f64::to_radians(deg).cos();
        let ratio = VeilWeight::Paper.weight(c) / VeilWeight::Exact.weight(c);
        assert!((1.0..1.01).contains(&ratio), "{deg}°: ratio {ratio}");
    }
    let c = f64::to_radians(89.999).cos();
    let ratio = VeilWeight::Paper.weight(c) / VeilWeight::Exact.weight(c);
    assert!(rel(ratio, std::f64::consts::PI.powi(2) / 8.0) < 1e-4, "near 90°: ratio {ratio}");
    // On a 1°-spaced grid the normalised veils differ far less than the weights do.
    let dirs = grid(21, 21, 1.0);
    let colors: Vec<[f32; 3]> = noise(dirs.len(), 7).iter().map(|&r| [r * r * 1e4; 3]).collect();
    let (e, p) =
        (veil(&dirs, &colors, &EXACT).expect("ok"), veil(&dirs, &colors, &APPROX).expect("ok"));
    let worst =
        e.iter().zip(&p).map(|(a, b)| rel(f64::from(a[0]), f64::from(b[0]))).fold(0.0, f64::max);
    assert!(worst < 0.01 && worst > 1e-5, "exact vs eq 10 on a 20° grid: {worst}");
}

#[test]
fn sources_at_or_beyond_ninety_degrees_contribute_nothing() {
    let colors = [[0.0; 3], [5.0; 3], [1e9; 3], [1e9; 3]];
    let right = Some(glam::DVec3::X); // exactly 90° from +z
    let lv = veil(&[at(0.0), at(-30.0), right, at(120.0)], &colors, &EXACT).expect("ok");
    assert!(rel(f64::from(lv[0][0]), 0.087 * 5.0) < 1e-7, "only the 30° source counts: {lv:?}");
    // Only sources behind: no veil and no NaN.
    let lv = veil(&[at(0.0), right, at(180.0)], &[[1.0; 3]; 3], &EXACT).expect("ok");
    assert_eq!(lv[0], [0.0; 3], "nothing within 90°");
}

#[test]
fn the_veil_has_the_colour_of_its_sources() {
    // Red at 10°, blue at 20°, both seen from the axis: each channel is its source's share.
    let lv = veil(
        &[at(0.0), at(10.0), at(-20.0)],
        &[[0.0; 3], [100.0, 0.0, 0.0], [0.0, 0.0, 100.0]],
        &EXACT,
    )
    .expect("ok");
    let (w10, w20) = (VeilWeight::Exact.weight(0.98480775), VeilWeight::Exact.weight(0.93969262));
    assert!(rel(f64::from(lv[0][0]), 8.7 * w10 / (w10 + w20)) < 1e-5, "red: {:?}", lv[0]);
    assert_eq!(lv[0][1], 0.0, "no green source");
    assert!(rel(f64::from(lv[0][2]), 8.7 * w20 / (w10 + w20)) < 1e-5, "blue: {:?}", lv[0]);
}

#[test]
fn samples_outside_the_projection_neither_receive_nor_contribute() {
    let dirs = [at(0.0), None, at(5.0), at(-5.0)];
    let colors = [[1.0; 3], [1e9; 3], [3.0; 3], [3.0; 3]];
    let with = veil(&dirs, &colors, &EXACT).expect("ok");
    let without =
        veil(&[at(0.0), at(5.0), at(-5.0)], &[[1.0; 3], [3.0; 3], [3.0; 3]], &EXACT).expect("ok");
    assert_eq!(with[1], [0.0; 3], "an outside sample receives no veil");
    assert_eq!([with[0], with[2], with[3]], [without[0], without[1], without[2]], "nor gives any");
}

#[test]
fn coincident_directions_stay_finite() {
    let dirs = [at(0.0), at(0.0), at(3.0)];
    let lv = veil(&dirs, &[[1.0; 3], [2.0; 3], [50.0; 3]], &EXACT).expect("ok");
    // The twin at θ = 0 is weighted as 1e-4 rad away: cos/θ² = 1e8, against 365 for 3°.
    let (w0, w3) =
        (VeilWeight::Exact.weight(1.0), VeilWeight::Exact.weight(f64::to_radians(3.0).cos()));
    assert!(rel(w0, 1e8) < 1e-6, "weight at the separation floor: {w0}");
    assert!(rel(f64::from(lv[0][0]), 0.087 * (2.0 * w0 + 50.0 * w3) / (w0 + w3)) < 1e-6, "{lv:?}");
    assert!(lv.iter().flatten().all(|v| v.is_finite()), "finite: {lv:?}");
}

#[test]
fn adaptation_is_direct_light_plus_veil() {
    let la = adapt(&[[10.0, 20.0, 30.0]], &[[1.0, 2.0, 3.0]], &VeilParams::PCOND).expect("ok");
    assert_eq!(la, vec![[10.2, 20.4, 30.6]], "0.92·C + Lv");
    assert!(
        matches!(
            adapt(&[[1.0; 3]], &[], &EXACT),
            Err(GlareError::LengthMismatch { left: 1, right: 0, .. })
        ),
        "lengths must agree"
    );
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let dirs = grid(40, 30, 1.5);
    let colors: Vec<[f32; 3]> =
        noise(dirs.len() * 3, 11).chunks(3).map(|c| [c[0] * 1e3, c[1], c[2] * 1e-3]).collect();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| veil(&dirs, &colors, &EXACT).expect("ok"))
    };
    let (one, two) = (run(1), run(2));
    assert!(
        one.iter().flatten().zip(two.iter().flatten()).all(|(a, b)| a.to_bits() == b.to_bits()),
        "bitwise"
    );
}

#[test]
fn the_grouped_sum_gives_identical_bits_on_any_number_of_threads() {
    // Large enough that the tree's halves are split in parallel and the leaves' lists are
    // made on different threads.
    let dirs = grid(80, 60, 1.5);
    let colors: Vec<[f32; 3]> =
        noise(dirs.len() * 3, 5).chunks(3).map(|c| [c[0] * 1e4, c[1], c[2] * 1e-2]).collect();
    for params in [EXACT, VeilParams::PCOND] {
        let run = |threads| {
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool").install(
                || veil_with(&dirs, &colors, &params, VeilSum::Tree { opening: 0.25 }).expect("ok"),
            )
        };
        let (one, three) = (run(1), run(3));
        assert!(
            one.iter()
                .flatten()
                .zip(three.iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{params:?}: bitwise"
        );
    }
}

#[test]
fn the_plain_entry_point_is_the_direct_sum() {
    let dirs = grid(40, 30, 1.5);
    let colors: Vec<[f32; 3]> =
        noise(dirs.len() * 3, 7).chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert_eq!(
        veil(&dirs, &colors, &VeilParams::PAPER).expect("ok"),
        veil_with(&dirs, &colors, &VeilParams::PAPER, VeilSum::Direct).expect("ok"),
        "same"
    );
}

#[test]
fn bad_input_is_an_error() {
    let one = [at(0.0)];
    let bad = |p: VeilParams| veil(&one, &[[1.0; 3]], &p);
    assert!(
        matches!(
            bad(VeilParams { veil_fraction: -0.1, ..EXACT }),
            Err(GlareError::InvalidFraction { what: "veil_fraction", .. })
        ),
        "negative veil"
    );
    assert!(
        matches!(
            bad(VeilParams { direct_fraction: f64::NAN, ..EXACT }),
            Err(GlareError::InvalidFraction { what: "direct_fraction", .. })
        ),
        "NaN direct"
    );
    assert!(matches!(veil(&one, &[], &EXACT), Err(GlareError::LengthMismatch { .. })), "lengths");
    let zero = [Some(glam::DVec3::ZERO)];
    assert!(
        matches!(
            veil(&zero, &[[1.0; 3]], &EXACT),
            Err(GlareError::InvalidDirection { index: 0, .. })
        ),
        "zero dir"
    );
    let inf = [at(0.0), Some(glam::DVec3::new(f64::INFINITY, 0.0, 1.0))];
    assert!(
        matches!(
            veil(&inf, &[[1.0; 3]; 2], &EXACT),
            Err(GlareError::InvalidDirection { index: 1, .. })
        ),
        "inf dir"
    );
    let e = veil(&[at(0.0), at(1.0)], &[[1.0; 3], [1.0, f32::NAN, 1.0]], &EXACT)
        .expect_err("NaN colour");
    assert!(
        matches!(e, GlareError::InvalidColor { index: 1, channel: 1, value } if value.is_nan()),
        "{e}"
    );
    assert_eq!(veil(&[], &[], &EXACT), Ok(vec![]), "empty is fine");
}
