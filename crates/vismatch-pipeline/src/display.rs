//! Display encoding (DESIGN §1.12): from the picture's colour space to the
//! output's, white-balanced, with out-of-gamut colours pulled toward grey at
//! constant luminance.

use vismatch_io::{ColorEncoding, Primaries};

// The matrix type and its product are the workspace's one (`vismatch-core`); re-exported here
// because this module's conversions return them.
pub use vismatch_core::mat3::{mul, Mat3, IDENTITY};

/// RGB → XYZ for `p`, white (1, 1, 1) at Y = 1 (`vismatch_color::rgb_to_xyz`).
pub fn rgb_to_xyz(p: Primaries) -> Result<Mat3, ColorError> {
    vismatch_color::rgb_to_xyz(&p).map_err(|_| ColorError::Degenerate(p))
}

/// The luminance weights of `p` (the Y row of [`rgb_to_xyz`]), or `None` for
/// degenerate primaries.
pub fn luminance_weights(p: Primaries) -> Option<[f64; 3]> {
    rgb_to_xyz(p).ok().map(|m| m[1])
}

/// XYZ of a chromaticity with Y = 1.
fn white_xyz(xy: [f64; 2]) -> [f64; 3] {
    let y = xy[1].max(1e-9);
    [xy[0] / y, 1.0, (1.0 - xy[0] - xy[1]) / y]
}

/// Errors building a colour conversion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ColorError {
    /// Primaries whose matrix cannot be inverted.
    #[error("degenerate primaries {0:?}")]
    Degenerate(Primaries),
}

/// The matrix taking the picture's values (RGB in `from` primaries, or CIE
/// XYZ) to RGB in `to` primaries, white-balanced like RADIANCE's
/// `comprgb2rgbWBmat`/`compxyz2rgbWBmat`: the source white (the primaries'
/// white, or equal-energy white for XYZ, RADIANCE's convention) maps to
/// RGB (1, 1, 1), by scaling in XYZ.
pub fn conversion(
    encoding: ColorEncoding,
    from: Primaries,
    to: Primaries,
) -> Result<Mat3, ColorError> {
    let to_rgb = vismatch_color::xyz_to_rgb(&to).map_err(|_| ColorError::Degenerate(to))?;
    let (src_to_xyz, src_white) = match encoding {
        ColorEncoding::Xyz => (IDENTITY, [1.0 / 3.0, 1.0 / 3.0]),
        _ => (rgb_to_xyz(from)?, from.white),
    };
    let (ws, wd) = (white_xyz(src_white), white_xyz(to.white));
    let mut wb = IDENTITY;
    for c in 0..3 {
        wb[c][c] = wd[c] / ws[c];
    }
    Ok(mul(&to_rgb, &mul(&wb, &src_to_xyz)))
}

/// Bring `c` into [0, 1]³ along the line toward the grey of the same
/// luminance (`lum` are the output space's luminance weights), so hue and,
/// where the luminance itself fits, luminance are kept.
/// Always inlined: it runs once per pixel in the map pass, where a call costs more than the
/// common case (every channel already inside) does.
#[inline(always)]
pub fn clip_toward_grey(c: [f32; 3], lum: [f32; 3]) -> [f32; 3] {
    let inside = c.iter().all(|v| (0.0..=1.0).contains(v));
    if inside {
        return c;
    }
    let y = lum[0] * c[0] + lum[1] * c[1] + lum[2] * c[2];
    let g = if y.is_finite() { y.clamp(0.0, 1.0) } else { 0.0 };
    toward(c, g)
}

/// Moves `c` along the line to the grey `g` ∈ [0, 1] until every channel is in [0, 1].
#[inline(always)]
fn toward(c: [f32; 3], g: f32) -> [f32; 3] {
    let mut t = 1.0f32;
    for &v in &c {
        if v > 1.0 {
            t = t.min((1.0 - g) / (v - g));
        } else if v < 0.0 {
            t = t.min(g / (g - v));
        }
    }
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    c.map(|v| (g + t * (v - g)).clamp(0.0, 1.0))
}

/// RADIANCE's `bright()` weights (color.h `CIE_rf`, `CIE_gf`, `CIE_bf`): the luminance of
/// RGB in its standard primaries, which pcond uses whatever the output primaries are.
pub const RADIANCE_BRIGHT: [f32; 3] = [0.265_074_13, 0.670_114_6, 0.064_811_24];

/// pcond's gamut clip (`matscan`: `clipgamut(col, greypoint(col), CGAMUT, 0, 1)`): the grey
/// target is the brightness of the colour with each channel first clamped to [0, 1], and the
/// colour moves toward it until every channel is in [0, 1]. Not luminance-preserving for
/// saturated colours (the clamped grey is darker), which is why [`clip_toward_grey`] is the
/// default; this one is for reproducing pcond.
#[inline(always)]
pub fn clip_like_pcond(c: [f32; 3]) -> [f32; 3] {
    if c.iter().all(|v| (0.0..=1.0).contains(v)) {
        return c;
    }
    let clamped = c.map(|v| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 });
    let g = RADIANCE_BRIGHT.iter().zip(clamped).map(|(w, v)| w * v).sum::<f32>();
    toward(c, g)
}

#[cfg(test)]
mod tests {
    #[test]
    fn pcond_clip_matches_a_pcond_pixel() {
        // A blue bulb in the lamps scene: vismatch's unclipped value and pcond's output
        // (pvalue -o -d; pcond's RGBE output rounds to 1/128 at this exponent).
        let o = clip_like_pcond([0.3594, 0.5469, 4.891]);
        let pcond = [0.5039f32, 0.5273, 1.004];
        for (a, b) in o.iter().zip(pcond) {
            assert!((a - b).abs() <= 1.0 / 128.0, "{o:?} vs pcond {pcond:?}");
        }
    }

    use super::*;
    use vismatch_core::mat3::apply;

    #[test]
    fn white_maps_to_white() {
        for (enc, from) in [
            (ColorEncoding::Rgb, Primaries::RADIANCE),
            (ColorEncoding::Rgb, Primaries::SRGB),
            (ColorEncoding::Xyz, Primaries::RADIANCE),
        ] {
            let m = conversion(enc, from, Primaries::SRGB).unwrap();
            let w = apply(&m, [1.0, 1.0, 1.0]);
            for c in w {
                assert!((c - 1.0).abs() < 1e-9, "{enc:?} white -> {w:?}");
            }
        }
        let m = conversion(ColorEncoding::Rgb, Primaries::SRGB, Primaries::SRGB).unwrap();
        let r = apply(&m, [1.0, 0.0, 0.0]);
        assert!((r[0] - 1.0).abs() < 1e-9 && r[1].abs() < 1e-9, "same space is identity {r:?}");
    }

    #[test]
    fn luminance_weights_of_known_primaries() {
        // RADIANCE color.h: CIE_rf ≈ .265, CIE_gf ≈ .670, CIE_bf ≈ .065.
        let y = luminance_weights(Primaries::RADIANCE).unwrap();
        for (got, want) in y.iter().zip([0.2651, 0.6701, 0.0648]) {
            assert!((got - want).abs() < 5e-4, "RADIANCE Y row {got} vs {want}");
        }
        // IEC 61966-2-1.
        let y = luminance_weights(Primaries::SRGB).unwrap();
        for (got, want) in y.iter().zip([0.2126, 0.7152, 0.0722]) {
            assert!((got - want).abs() < 1e-4, "sRGB Y row {got} vs {want}");
        }
        let collinear =
            Primaries { red: [0.1, 0.1], green: [0.2, 0.2], blue: [0.3, 0.3], white: [0.25, 0.25] };
        assert_eq!(luminance_weights(collinear), None, "collinear primaries");
        let nan = Primaries { red: [f64::NAN, 0.3], ..Primaries::SRGB };
        assert_eq!(luminance_weights(nan), None, "NaN chromaticity");
    }

    #[test]
    fn clipping_keeps_luminance_and_stays_in_gamut() {
        let lum = [0.2126f32, 0.7152, 0.0722];
        let c = [1.6f32, 0.2, 0.1];
        let y = lum[0] * c[0] + lum[1] * c[1] + lum[2] * c[2];
        let o = clip_toward_grey(c, lum);
        let yo = lum[0] * o[0] + lum[1] * o[1] + lum[2] * o[2];
        assert!(o.iter().all(|v| (0.0..=1.0).contains(v)), "in gamut {o:?}");
        assert!((y - yo).abs() < 1e-5, "luminance kept {y} {yo}");
        assert!(o[0] > o[1] && o[1] > o[2], "hue order kept {o:?}");
        assert_eq!(clip_toward_grey([0.5, 0.4, 0.3], lum), [0.5, 0.4, 0.3], "inside untouched");
        let neg = clip_toward_grey([0.5, -0.1, 0.3], lum);
        assert!(neg.iter().all(|v| (0.0..=1.0).contains(v)), "negative pulled in {neg:?}");
        let bright = clip_toward_grey([3.0, 3.0, 3.0], lum);
        assert_eq!(bright, [1.0, 1.0, 1.0], "over-white clips to white");
    }
}
