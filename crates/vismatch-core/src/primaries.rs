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

// The matrices these chromaticities imply live in `vismatch-color`
// (`rgb_to_xyz`); the readers of `vismatch-io` find them in headers.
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

    /// ITU-R BT.2020 / BT.2100 primaries with the D65 white: what HDR (PQ, HLG) outputs are
    /// encoded in.
    pub const BT2020: Self = Self {
        red: [0.708, 0.292],
        green: [0.170, 0.797],
        blue: [0.131, 0.046],
        white: [0.3127, 0.3290],
    };

    /// Display P3: the DCI-P3 primaries with the D65 white (SMPTE EG 432-1), wide-gamut
    /// laptop and phone screens.
    pub const P3_D65: Self = Self {
        red: [0.680, 0.320],
        green: [0.265, 0.690],
        blue: [0.150, 0.060],
        white: [0.3127, 0.3290],
    };
}
