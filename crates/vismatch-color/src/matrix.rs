//! RGB↔XYZ matrices from primaries' chromaticities: eq 13 needs CIE XYZ, pictures carry RGB.
//! The chromaticities ([`Primaries`]) and the matrix type ([`Mat3`]) are the workspace's own,
//! from `vismatch-core`, so a picture's `PRIMARIES=` as `vismatch-io` reads it goes straight in.

use glam::DMat3;

use vismatch_core::{Mat3, Primaries};

use crate::ColorError;

/// The matrix from linear RGB to CIE XYZ, scaled so that white (1, 1, 1) has Y = 1; its Y row
/// is the luminance weights (≈ 0.265, 0.670, 0.065 for [`Primaries::RADIANCE`]).
///
/// Each primary's column is (x, y, 1 − x − y) scaled so that the three sum to the white point
/// (x/y, 1, (1 − x − y)/y). Primaries are never divided by their own y, so imaginary primaries
/// with y ≤ 0 (ACES AP0 blue) work. Errors when a coordinate is not finite, the white has y = 0
/// or the primaries are collinear.
pub fn rgb_to_xyz(c: &Primaries) -> Result<Mat3, ColorError> {
    for (which, [x, y]) in
        [("red", c.red), ("green", c.green), ("blue", c.blue), ("white", c.white)]
    {
        if !(x.is_finite() && y.is_finite()) {
            return Err(ColorError::InvalidChromaticity { which, x, y });
        }
    }
    let [wx, wy] = c.white;
    if wy.abs() < 1e-12 {
        return Err(ColorError::DegenerateChromaticities { reason: "white point has y = 0" });
    }
    let col = |[x, y]: [f64; 2]| glam::DVec3::new(x, y, 1.0 - x - y);
    let prim = DMat3::from_cols(col(c.red), col(c.green), col(c.blue));
    let det = prim.determinant();
    // The chromaticities lie in [-1, 2]-ish, so an absolute threshold suits collinearity.
    if det.is_nan() || det.abs() <= 1e-12 {
        return Err(ColorError::DegenerateChromaticities { reason: "primaries are collinear" });
    }
    let white = glam::DVec3::new(wx / wy, 1.0, (1.0 - wx - wy) / wy);
    let scale = prim.inverse() * white;
    let m = prim * DMat3::from_diagonal(scale);
    let out = to_rows(&m);
    if out.iter().flatten().all(|v| v.is_finite()) {
        Ok(out)
    } else {
        Err(ColorError::DegenerateChromaticities { reason: "matrix is not finite" })
    }
}

/// The matrix from CIE XYZ to linear RGB, the inverse of [`rgb_to_xyz`].
pub fn xyz_to_rgb(c: &Primaries) -> Result<Mat3, ColorError> {
    invert(&rgb_to_xyz(c)?)
}

/// The inverse of a row-major matrix; errors when it is singular or not finite.
pub fn invert(m: &Mat3) -> Result<Mat3, ColorError> {
    if !m.iter().flatten().all(|v| v.is_finite()) {
        return Err(ColorError::InvalidMatrix { matrix: *m });
    }
    let g = from_rows(m);
    let det = g.determinant();
    let scale = m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    if det.is_nan() || det.abs() <= 1e-12 * scale * scale * scale {
        return Err(ColorError::DegenerateChromaticities { reason: "matrix is singular" });
    }
    let out = to_rows(&g.inverse());
    if out.iter().flatten().all(|v| v.is_finite()) {
        Ok(out)
    } else {
        Err(ColorError::DegenerateChromaticities { reason: "matrix is singular" })
    }
}

fn from_rows(m: &Mat3) -> DMat3 {
    DMat3::from_cols_array_2d(m).transpose()
}

fn to_rows(m: &DMat3) -> Mat3 {
    m.transpose().to_cols_array_2d()
}
