//! Scotopic (rod) luminance: the paper's eq 13 from CIE XYZ and `pcond`'s RGB approximation.

use vismatch_core::mat3::{self, Mat3};

/// Bottom of the mesopic range in the paper (§5.2): at or below 0.0056 cd/m² only the rods see,
/// so a pixel keeps no colour.
pub const BOTTOM_MESOPIC: f64 = 0.0056;
/// Top of the mesopic range in the paper (§5.2): at or above 5.6 cd/m² the cones dominate, so a
/// pixel keeps all its colour.
pub const TOP_MESOPIC: f64 = 5.6;
/// `pcond`'s bottom of the mesopic range (`BotMesopic`, pcond.h), the paper's value to one more
/// digit.
pub const PCOND_BOTTOM_MESOPIC: f64 = 5.62e-3;
/// `pcond`'s top of the mesopic range (`TopMesopic`, pcond.h).
pub const PCOND_TOP_MESOPIC: f64 = 5.62;
/// Scotopic over photopic luminance of RADIANCE's white (`SWNORM`, pcond.h). `pcond` divides
/// every scotopic luminance by it so that white keeps its brightness when it turns grey.
pub const SCOTOPIC_WHITE_RATIO: f64 = 2.26;
/// Eq 13's scotopic/photopic ratio at X = Y = Z (equal-energy white, RADIANCE's white point):
/// 1.33·3 − 1.68 = 2.31, 2.2 % above [`SCOTOPIC_WHITE_RATIO`]. [`scotopic_from_xyz`] falls back
/// to it when X gives no usable chromaticity.
pub const EQUAL_ENERGY_SCOTOPIC_RATIO: f64 = 1.33 * 3.0 - 1.68;

/// `pcond`'s scotopic weights of RADIANCE R, G, B (`rgblum`, pcond2.c); they sum to 1, so
/// [`scotopic_from_rgb_pcond`] gives RADIANCE white exactly [`SCOTOPIC_WHITE_RATIO`].
pub const PCOND_SCOTOPIC_WEIGHTS: [f64; 3] = [0.062, 0.608, 0.330];

/// Scotopic luminance from CIE XYZ (eq 13): Yscot = Y·(1.33·(1 + (Y+Z)/X) − 1.68), in the units
/// of Y. Eq 13 fits the rods' response to the colour's chromaticity; it is what `pcond`'s
/// `cielum` computes for XYZE pictures.
///
/// Never NaN, never negative:
/// - a component that is not finite, or Y ≤ 0, gives 0 (no light the rods could see);
/// - X ≤ 0 (an imaginary colour, e.g. a small negative left by lossy compression) has no
///   chromaticity eq 13 can use, so the pixel is taken as neutral:
///   [`EQUAL_ENERGY_SCOTOPIC_RATIO`]·Y; the same when X is so small that (Y+Z)/X overflows;
/// - a negative result (possible only with Z < 0) is clamped to 0.
///
/// ```
/// use vismatch_color::scotopic_from_xyz;
///
/// // Equal-energy white: Y · (1.33 · (1 + 2) − 1.68) = 2.31 Y.
/// assert!((scotopic_from_xyz([10.0, 10.0, 10.0]) - 23.1).abs() < 1e-12);
/// // A blue (much Z) excites the rods far more than a red of the same Y (large X, little Z).
/// assert!(scotopic_from_xyz([0.2, 1.0, 5.0]) > 10.0 * scotopic_from_xyz([2.0, 1.0, 0.1]));
/// assert_eq!(scotopic_from_xyz([f64::NAN, 1.0, 1.0]), 0.0);
/// ```
#[must_use]
pub fn scotopic_from_xyz(xyz: [f64; 3]) -> f64 {
    let [x, y, z] = xyz;
    if !(x.is_finite() && y.is_finite() && z.is_finite()) || y <= 0.0 {
        return 0.0;
    }
    let neutral = EQUAL_ENERGY_SCOTOPIC_RATIO * y;
    if x <= 0.0 {
        return neutral;
    }
    let v = y * (1.33 * (1.0 + (y + z) / x) - 1.68);
    if v.is_finite() {
        v.max(0.0)
    } else {
        neutral
    }
}

/// `pcond`'s approximation of scotopic luminance from RADIANCE RGB (`rgblum`, pcond2.c):
/// [`SCOTOPIC_WHITE_RATIO`]·(0.062 R + 0.608 G + 0.330 B), relative to photopic units (white
/// (1, 1, 1) gives 2.26 where its photopic luminance is 1). Multiply by the luminance scale
/// (179 lm/W over the exposure for RADIANCE pictures) for cd/m². The weights are meant for
/// RADIANCE's primaries; `pcond` applies them whatever the picture's primaries.
///
/// Negative results are clamped to 0 and non-finite ones give 0, so the value is never NaN.
#[must_use]
pub fn scotopic_from_rgb_pcond(rgb: [f64; 3]) -> f64 {
    let [wr, wg, wb] = PCOND_SCOTOPIC_WEIGHTS;
    let v = SCOTOPIC_WHITE_RATIO * (wr * rgb[0] + wg * rgb[1] + wb * rgb[2]);
    if v.is_finite() {
        v.max(0.0)
    } else {
        0.0
    }
}

/// How a pixel's scotopic luminance is computed, and what it is normalised to so that white
/// keeps its brightness when it turns grey.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScotopicModel {
    /// Eq 13 through the picture's RGB→XYZ matrix, normalised by the picture white's own eq 13
    /// value, so R = G = B stays exactly as it is. The paper's model.
    #[default]
    Xyz,
    /// Eq 13 through the matrix, normalised by [`SCOTOPIC_WHITE_RATIO`] as `pcond` does for
    /// XYZE pictures (`cielum` in `scotscan`, pcond3.c): an equal-energy white comes out
    /// 2.31/2.26 ≈ 2.2 % brighter.
    XyzPcond,
    /// `pcond`'s RGB weights ([`scotopic_from_rgb_pcond`]), normalised by
    /// [`SCOTOPIC_WHITE_RATIO`]; `pcond`'s model for RGB pictures. Correct only for RADIANCE
    /// primaries.
    PcondRgb,
}

impl ScotopicModel {
    /// Scotopic luminance of a raw RGB value, relative to photopic units (Y of the matrix);
    /// never NaN or negative.
    #[must_use]
    pub fn scotopic(self, rgb: [f64; 3], rgb_to_xyz: &Mat3) -> f64 {
        match self {
            Self::Xyz | Self::XyzPcond => scotopic_from_xyz(mat3::apply(rgb_to_xyz, rgb)),
            Self::PcondRgb => scotopic_from_rgb_pcond(rgb),
        }
    }

    /// The divisor that turns [`ScotopicModel::scotopic`] into the level of a neutral grey
    /// (R = G = B) in raw units: the scotopic luminance of white (1, 1, 1) for
    /// [`ScotopicModel::Xyz`], [`SCOTOPIC_WHITE_RATIO`] for the `pcond` models.
    #[must_use]
    pub fn white_norm(self, rgb_to_xyz: &Mat3) -> f64 {
        match self {
            Self::Xyz => self.scotopic([1.0; 3], rgb_to_xyz),
            Self::XyzPcond | Self::PcondRgb => SCOTOPIC_WHITE_RATIO,
        }
    }
}
