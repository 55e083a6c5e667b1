//! RADIANCE's 32-bit shared-exponent pixel (RGBE/XYZE): three 8-bit mantissas and one
//! exponent byte `e`, component = (m + 0.5) · 2^(e−136), `e = 0` black (`colr_color` in
//! RADIANCE's `color.c`). The readers and writers of `vismatch-io` code scanlines of them; the
//! foveal filter imitating `pfilt` rounds through one ([`round_trip`]).

use crate::cast::to_f32;

/// Decodes one pixel with RADIANCE's convention (mantissa + 0.5, exponent bias 128 + 8).
#[inline]
#[must_use]
pub fn decode_pixel(p: [u8; 4]) -> [f32; 3] {
    if p[3] == 0 {
        return [0.0; 3];
    }
    // 2^(e − 136) built from its bits: the biased f64 exponent is e − 136 + 1023 ∈ [888, 1142].
    let scale = f64::from_bits((u64::from(p[3]) + 1023 - 136) << 52);
    [p[0], p[1], p[2]].map(|m| to_f32((f64::from(m) + 0.5) * scale))
}

/// Encodes one pixel as RADIANCE's `setcolr` does (truncating mantissas, so that decoding's
/// +0.5 lands in the middle of the interval). Non-finite and negative components become 0,
/// which RGBE cannot represent; values of 2¹²⁷ and more saturate to the largest pixel.
#[inline]
#[must_use]
pub fn encode_pixel(rgb: [f32; 3]) -> [u8; 4] {
    // In f32, which gives the same bytes as RADIANCE's double arithmetic (a test compares
    // them): the scale is a power of two, so `v · scale` is exact wherever it is ≥ 1, and
    // below 1 the mantissa is 0 either way.
    let c = rgb.map(|v| if v.is_finite() && v > 0.0 { v } else { 0.0 });
    let max = c[0].max(c[1]).max(c[2]);
    if f64::from(max) <= 1e-32 {
        return [0; 4];
    }
    // frexp: max = f · 2^e with f ∈ [0.5, 1); max ≥ 1e-32 is a normal f32, so read its bits.
    let e = i32::try_from((max.to_bits() >> 23) & 0xff).unwrap_or(0) - 126;
    let Ok(exponent) = u8::try_from(e + 128) else {
        return [255; 4];
    };
    // 2^(8 − e), again from bits: 8 − e ∈ [−119, 114] for e within the u8 range above.
    let scale = f32::from_bits(u32::try_from(8 - e + 127).unwrap_or(127) << 23);
    let m = c.map(|v| mantissa(v * scale));
    [m[0], m[1], m[2], exponent]
}

#[inline]
#[expect(clippy::cast_possible_truncation, reason = "v ∈ [0, 256) by construction; `as` floors")]
fn mantissa(v: f32) -> u8 {
    v as u8
}

/// What a colour becomes when stored in a RADIANCE picture and read back: RGBE keeps 8 bits
/// of mantissa under a shared exponent. pcond reads its foveal image from `pfilt` through such
/// a picture, so a faithful imitation of pcond rounds the same way.
#[inline]
#[must_use]
pub fn round_trip(rgb: [f32; 3]) -> [f32; 3] {
    decode_pixel(encode_pixel(rgb))
}
