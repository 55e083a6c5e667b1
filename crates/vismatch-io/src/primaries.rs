//! RGB colour spaces given by their CIE xy chromaticities.

/// The CIE 1931 xy chromaticities of an RGB space's three primaries and its white point.
///
/// RADIANCE records them in a `PRIMARIES=` header line, OpenEXR in the `chromaticities`
/// attribute. They decide how R, G, B combine into luminance, so the operator needs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primaries {
    /// Red primary, CIE (x, y).
    pub red: [f64; 2],
    /// Green primary, CIE (x, y).
    pub green: [f64; 2],
    /// Blue primary, CIE (x, y).
    pub blue: [f64; 2],
    /// White point (the colour of R = G = B), CIE (x, y).
    pub white: [f64; 2],
}

/// A 3×3 matrix, row-major: `out[i] = Σ_j m[i][j] · in[j]`.
type Mat3 = [[f64; 3]; 3];

impl Primaries {
    /// RADIANCE's standard primaries (`color.h`: `CIE_x_r` ... `CIE_y_w`), assumed when a
    /// RADIANCE picture has no `PRIMARIES=` line. Equal-energy white.
    pub const RADIANCE: Self = Self {
        red: [0.640, 0.330],
        green: [0.290, 0.600],
        blue: [0.150, 0.060],
        white: [1.0 / 3.0, 1.0 / 3.0],
    };

    /// ITU-R BT.709 / sRGB primaries with the D65 white point; what PNG, JPEG and TIFF
    /// outputs are encoded in.
    pub const SRGB: Self = Self {
        red: [0.640, 0.330],
        green: [0.300, 0.600],
        blue: [0.150, 0.060],
        white: [0.3127, 0.3290],
    };

    /// The matrix from linear RGB to CIE XYZ, scaled so that RGB = (1, 1, 1) (the white
    /// point) has Y = 1. `None` when the chromaticities are not finite, the white point has
    /// y = 0, or the primaries are collinear.
    pub fn rgb_to_xyz(&self) -> Option<[[f64; 3]; 3]> {
        let all = [self.red, self.green, self.blue, self.white];
        if all.iter().flatten().any(|v| !v.is_finite()) || self.white[1].abs() < 1e-12 {
            return None;
        }
        // Columns are the primaries' unnormalised XYZ (x, y, 1 − x − y); each gets the scale
        // that makes their sum the white point with Y = 1. Not dividing by each primary's y
        // keeps imaginary primaries with y ≤ 0 (ACES AP0 blue) usable.
        let xyz = |[x, y]: [f64; 2]| [x, y, 1.0 - x - y];
        let (r, g, b) = (xyz(self.red), xyz(self.green), xyz(self.blue));
        let columns: Mat3 = [[r[0], g[0], b[0]], [r[1], g[1], b[1]], [r[2], g[2], b[2]]];
        let [wx, wy] = self.white;
        let white = [wx / wy, 1.0, (1.0 - wx - wy) / wy];
        let scale = mul_vec(&invert(&columns)?, white);
        let mut m = columns;
        for row in &mut m {
            for (v, s) in row.iter_mut().zip(scale) {
                *v *= s;
            }
        }
        m.iter().flatten().all(|v| v.is_finite()).then_some(m)
    }

    /// The matrix from CIE XYZ to linear RGB, the inverse of [`Primaries::rgb_to_xyz`].
    pub fn xyz_to_rgb(&self) -> Option<[[f64; 3]; 3]> {
        invert(&self.rgb_to_xyz()?)
    }

    /// The Y row of [`Primaries::rgb_to_xyz`]: luminance = `c[0]·R + c[1]·G + c[2]·B`
    /// (≈ 0.265, 0.670, 0.065 for [`Primaries::RADIANCE`]); the three sum to 1.
    pub fn luminance_coefficients(&self) -> Option<[f64; 3]> {
        self.rgb_to_xyz().map(|m| m[1])
    }
}

fn mul_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

/// Inverse by the adjugate; `None` when (nearly) singular relative to the entries' size.
fn invert(m: &Mat3) -> Option<Mat3> {
    let cof =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adj = [
        [cof(1, 2, 1, 2), -cof(0, 2, 1, 2), cof(0, 1, 1, 2)],
        [-cof(1, 2, 0, 2), cof(0, 2, 0, 2), -cof(0, 1, 0, 2)],
        [cof(1, 2, 0, 1), -cof(0, 2, 0, 1), cof(0, 1, 0, 1)],
    ];
    let det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
    let size = m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    if !det.is_finite() || det.abs() <= 1e-12 * size * size * size {
        return None;
    }
    let inv = adj.map(|row| row.map(|v| v / det));
    inv.iter().flatten().all(|v| v.is_finite()).then_some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn radiance_luminance_row_matches_radiance() {
        // RADIANCE color.h documents CIE_rf ≈ .265, CIE_gf ≈ .670, CIE_bf ≈ .065.
        let y = Primaries::RADIANCE.luminance_coefficients().expect("valid primaries");
        assert!(close(y[0], 0.2651, 5e-4), "red {}", y[0]);
        assert!(close(y[1], 0.6701, 5e-4), "green {}", y[1]);
        assert!(close(y[2], 0.0648, 5e-4), "blue {}", y[2]);
        assert!(close(y.iter().sum::<f64>(), 1.0, 1e-12), "white has Y = 1");
    }

    #[test]
    fn srgb_matrix_matches_iec_61966() {
        // IEC 61966-2-1 gives the Y row 0.2126 0.7152 0.0722 and X row 0.4124 0.3576 0.1805.
        let m = Primaries::SRGB.rgb_to_xyz().expect("valid primaries");
        for (got, want) in m[1].iter().zip([0.2126, 0.7152, 0.0722]) {
            assert!(close(*got, want, 1e-4), "Y row {got} vs {want}");
        }
        for (got, want) in m[0].iter().zip([0.4124, 0.3576, 0.1805]) {
            assert!(close(*got, want, 1e-4), "X row {got} vs {want}");
        }
    }

    #[test]
    fn inverse_round_trips() {
        let p = Primaries::RADIANCE;
        let (f, b) = (p.rgb_to_xyz().expect("fwd"), p.xyz_to_rgb().expect("inv"));
        for (i, row) in b.iter().enumerate() {
            for j in 0..3 {
                let v: f64 = row.iter().zip(&f).map(|(x, frow)| x * frow[j]).sum();
                assert!(close(v, f64::from(u8::from(i == j)), 1e-12), "identity at {i},{j}: {v}");
            }
        }
    }

    #[test]
    fn degenerate_primaries_give_none() {
        let collinear =
            Primaries { red: [0.1, 0.1], green: [0.2, 0.2], blue: [0.3, 0.3], white: [0.25, 0.25] };
        assert!(collinear.rgb_to_xyz().is_none(), "collinear primaries");
        let black_white = Primaries { white: [0.3, 0.0], ..Primaries::SRGB };
        assert!(black_white.luminance_coefficients().is_none(), "white with y = 0");
        let nan = Primaries { red: [f64::NAN, 0.3], ..Primaries::SRGB };
        assert!(nan.xyz_to_rgb().is_none(), "NaN chromaticity");
    }

    #[test]
    fn imaginary_primaries_work() {
        // ACES AP0: blue has y < 0.
        let ap0 = Primaries {
            red: [0.7347, 0.2653],
            green: [0.0, 1.0],
            blue: [0.0001, -0.0770],
            white: [0.32168, 0.33767],
        };
        let y = ap0.luminance_coefficients().expect("AP0 is valid");
        // SMPTE ST 2065-1 gives Y = 0.3439664498 R + 0.7281660966 G − 0.0721325464 B.
        for (got, want) in y.iter().zip([0.343_966_449_8, 0.728_166_096_6, -0.072_132_546_4]) {
            assert!(close(*got, want, 1e-6), "AP0 Y row {got} vs {want}");
        }
    }
}
