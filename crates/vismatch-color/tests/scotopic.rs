//! Eq 13 and pcond's RGB approximation on known colours.

use vismatch_color::{
    rgb_to_xyz, scotopic_from_rgb_pcond, scotopic_from_xyz, Primaries, EQUAL_ENERGY_SCOTOPIC_RATIO,
    SCOTOPIC_WHITE_RATIO,
};
use vismatch_core::mat3::apply;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

#[test]
fn equal_energy_white_is_2_31_times_y() {
    // X = Y = Z: (Y+Z)/X = 2, so Yscot = Y·(1.33·3 − 1.68) = 2.31·Y.
    for y in [1e-6, 1.0, 5.0, 1e6] {
        let s = scotopic_from_xyz([y, y, y]);
        assert!(close(s, 2.31 * y, 1e-12), "Yscot({y}) = {s}");
    }
    // pcond's SWNORM (2.26) is the same ratio from the RGB approximation; eq 13 is 2.2 % higher.
    let excess = EQUAL_ENERGY_SCOTOPIC_RATIO / SCOTOPIC_WHITE_RATIO - 1.0;
    assert!(excess > 0.0215 && excess < 0.0225, "2.31/2.26 − 1 = {excess}");
}

#[test]
fn eq13_matches_its_chromaticity_form() {
    // Yscot/Y = 1.33·(X+Y+Z)/X − 1.68 = 1.33/x − 1.68 for chromaticity (x, y).
    for (x, y) in [(0.3127, 0.3290), (0.64, 0.33), (0.29, 0.60), (0.15, 0.06), (0.45, 0.41)] {
        let lum = 3.0;
        let xyz = [x / y * lum, lum, (1.0 - x - y) / y * lum];
        let s = scotopic_from_xyz(xyz);
        assert!(close(s, lum * (1.33 / x - 1.68), 1e-12), "({x}, {y}): {s}");
    }
    // D65 white, XYZ = (0.95047, 1, 1.08883): 1.33·(1 + 2.08883/0.95047) − 1.68 = 2.5729.
    let d65 = scotopic_from_xyz([0.95047, 1.0, 1.08883]);
    assert!((d65 - 2.5729).abs() < 1e-4, "D65 {d65}");
}

/// The pcond approximation against eq 13 through RADIANCE's matrix. Measured (this crate):
/// white 2.26 vs 2.31 (ratio 0.978), red 0.1401 vs 0.1055 (1.328), green 1.3741 vs 1.9475
/// (0.706), blue 0.7458 vs 0.4656 (1.602). Eq 13 is not linear in RGB, so it cannot agree with
/// any three weights on both white and all primaries; the two models agree on white within
/// 2.2 % but differ by −29 % to +60 % on the saturated primaries.
#[test]
fn pcond_rgb_against_eq13_on_radiance_white_and_primaries() {
    let m = rgb_to_xyz(&Primaries::RADIANCE).expect("RADIANCE primaries");
    let cases = [
        ([1.0, 1.0, 1.0], 2.26, 2.31, 0.978),
        ([1.0, 0.0, 0.0], 0.1401, 0.1055, 1.328),
        ([0.0, 1.0, 0.0], 1.3741, 1.9475, 0.706),
        ([0.0, 0.0, 1.0], 0.7458, 0.4656, 1.602),
    ];
    for (rgb, pcond, eq13, ratio) in cases {
        let p = scotopic_from_rgb_pcond(rgb);
        let e = scotopic_from_xyz(apply(&m, rgb));
        assert!((p - pcond).abs() < 1e-4, "pcond {rgb:?}: {p}");
        assert!((e - eq13).abs() < 1e-4, "eq 13 {rgb:?}: {e}");
        assert!((p / e - ratio).abs() < 1e-3, "ratio {rgb:?}: {}", p / e);
    }
}

#[test]
fn x_at_or_below_zero_is_neutral_not_nan() {
    let y = 2.0;
    for x in [0.0, -0.0, -1e-9, -5.0] {
        let s = scotopic_from_xyz([x, y, 1.0]);
        assert_eq!(s, EQUAL_ENERGY_SCOTOPIC_RATIO * y, "X = {x}");
    }
    // X so small that (Y+Z)/X overflows: also the neutral value, not infinity.
    let s = scotopic_from_xyz([5e-324, 1e300, 1e300]);
    assert_eq!(s, EQUAL_ENERGY_SCOTOPIC_RATIO * 1e300, "overflowing ratio");
}

#[test]
fn no_light_or_bad_numbers_give_zero() {
    let bad = [
        [f64::NAN, 1.0, 1.0],
        [1.0, f64::NAN, 1.0],
        [1.0, 1.0, f64::INFINITY],
        [f64::INFINITY, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, -1.0, 0.0], // negative Y with a negative factor would give +1.68 unguarded
        [1.0, 1.0, -10.0], // negative factor: clamped
    ];
    for xyz in bad {
        assert_eq!(scotopic_from_xyz(xyz), 0.0, "{xyz:?}");
    }
    assert_eq!(scotopic_from_rgb_pcond([f64::NAN, 0.0, 0.0]), 0.0, "NaN");
    assert_eq!(scotopic_from_rgb_pcond([f64::INFINITY, 0.0, 0.0]), 0.0, "inf");
    assert_eq!(scotopic_from_rgb_pcond([-1.0, 0.0, 0.0]), 0.0, "negative");
}

#[test]
fn imaginary_primary_with_x_zero_is_safe() {
    // ACES AP0 green sits at x = 0: its RGB (0, 1, 0) has X = 0.
    let ap0 = Primaries {
        red: [0.7347, 0.2653],
        green: [0.0, 1.0],
        blue: [0.0001, -0.0770],
        white: [0.32168, 0.33767],
    };
    let m = rgb_to_xyz(&ap0).expect("AP0 is valid");
    let xyz = apply(&m, [0.0, 1.0, 0.0]);
    assert!(xyz[0].abs() < 1e-12, "X of AP0 green {}", xyz[0]);
    let s = scotopic_from_xyz(xyz);
    assert!(s.is_finite() && s >= 0.0, "AP0 green scotopic {s}");
}
