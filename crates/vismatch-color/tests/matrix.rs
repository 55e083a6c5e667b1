//! RGB↔XYZ matrices from chromaticities.

use vismatch_color::{invert, rgb_to_xyz, xyz_to_rgb, ColorError, Primaries};
use vismatch_core::mat3::apply;

#[test]
fn radiance_y_row_matches_color_h() {
    // RADIANCE color.h: CIE_Y_r 0.265, CIE_Y_g 0.670, CIE_Y_b 0.065 ("computed luminances").
    let m = rgb_to_xyz(&Primaries::RADIANCE).expect("valid");
    for (got, want) in m[1].iter().zip([0.265, 0.670, 0.065]) {
        assert!((got - want).abs() < 5e-4, "Y row {got} vs {want}");
    }
}

#[test]
fn srgb_matrix_matches_iec_61966_2_1() {
    let want = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
    let m = rgb_to_xyz(&Primaries::SRGB).expect("valid");
    for (r, w) in m.iter().flatten().zip(want.iter().flatten()) {
        assert!((r - w).abs() < 1e-4, "sRGB {r} vs {w}");
    }
}

#[test]
fn white_maps_to_y_one_at_the_white_point() {
    for c in [Primaries::RADIANCE, Primaries::SRGB] {
        let m = rgb_to_xyz(&c).expect("valid");
        let [x, y, z] = apply(&m, [1.0, 1.0, 1.0]);
        assert!((y - 1.0).abs() < 1e-14, "Y of white {y}");
        let sum = x + y + z;
        assert!((x / sum - c.white[0]).abs() < 1e-12, "white x {}", x / sum);
        assert!((y / sum - c.white[1]).abs() < 1e-12, "white y {}", y / sum);
    }
}

#[test]
fn matrices_round_trip() {
    for c in [Primaries::RADIANCE, Primaries::SRGB] {
        let (f, b) = (rgb_to_xyz(&c).expect("valid"), xyz_to_rgb(&c).expect("valid"));
        for rgb in [[1.0, 0.0, 0.0], [0.2, 0.7, 0.1], [3.0, -0.5, 12.0]] {
            let back = apply(&b, apply(&f, rgb));
            for (a, r) in back.iter().zip(rgb) {
                assert!((a - r).abs() < 1e-12, "round trip {rgb:?} -> {back:?}");
            }
        }
    }
}

#[test]
fn bad_chromaticities_are_errors() {
    let nan = Primaries { green: [f64::NAN, 0.6], ..Primaries::RADIANCE };
    assert!(
        matches!(rgb_to_xyz(&nan), Err(ColorError::InvalidChromaticity { which: "green", .. })),
        "NaN green"
    );
    let line =
        Primaries { red: [0.1, 0.1], green: [0.2, 0.2], blue: [0.3, 0.3], ..Primaries::RADIANCE };
    assert!(
        matches!(xyz_to_rgb(&line), Err(ColorError::DegenerateChromaticities { .. })),
        "collinear"
    );
    let white = Primaries { white: [0.3, 0.0], ..Primaries::RADIANCE };
    assert!(
        matches!(rgb_to_xyz(&white), Err(ColorError::DegenerateChromaticities { .. })),
        "white y = 0"
    );
    assert!(
        matches!(
            invert(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]),
            Err(ColorError::DegenerateChromaticities { .. })
        ),
        "singular"
    );
    assert!(matches!(invert(&[[f64::NAN; 3]; 3]), Err(ColorError::InvalidMatrix { .. })), "NaN");
}
