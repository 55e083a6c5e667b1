//! 8- and 16-bit outputs (PNG, JPEG, TIFF): sRGB transfer function and quantisation.

use std::io::{Seek, Write};
use std::sync::OnceLock;

use image::ImageEncoder;
use rayon::prelude::*;
use vismatch_core::cast::to_f32;

use crate::error::{invalid_argument, unsupported, IoError};
use crate::limits::zeroed;

/// The sRGB transfer function (IEC 61966-2-1), from linear light to the encoded value.
///
/// Total on `f32`: NaN and values ≤ 0 give 0, values ≥ 1 give 1, so callers need no
/// pre-clamping. Computed in f64.
pub fn srgb_encode(linear: f32) -> f32 {
    to_f32(encode(f64::from(linear)))
}

fn encode(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The sRGB transfer function's inverse, from the encoded value to linear light (on [0, 1]).
pub(crate) fn srgb_decode(v: f64) -> f64 {
    decode(v.clamp(0.0, 1.0))
}

/// Inverse of [`encode`] on [0, 1].
fn decode(v: f64) -> f64 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The code value for linear `x` at `max` (255 or 65535): `round(encode(x) · max)`.
#[inline]
#[expect(
    clippy::cast_possible_truncation,
    reason = "the value is in [0, max] because encode is in [0, 1]"
)]
fn quantise(x: f32, max: u16) -> u16 {
    (encode(f64::from(x)) * f64::from(max) + 0.5).floor() as u16
}

/// `thresholds_8()[k − 1]` is the smallest f32 whose 8-bit code is at least k, so the code of
/// `x` is the number of thresholds ≤ x, giving exactly [`quantise`]'s result without a `powf`
/// (each threshold is checked against it).
#[cfg(test)]
fn thresholds_8() -> &'static [f32] {
    &lut_8().thresholds[..255]
}

/// The 8-bit encoder's tables: the thresholds, and a bucket index over the f32 bit pattern so
/// a code costs one table load and one compare instead of a binary search, which would make
/// the code conversion most of a PNG write (docs/performance.md, "Design notes").
struct Lut8 {
    /// The 255 thresholds, then +∞ so that `thresholds[255]` ends every refinement.
    thresholds: [f32; 256],
    /// Bit pattern of the first bucket: the bucket holding the code-1 threshold.
    base: u32,
    /// The code at the start of each bucket of `1 << BUCKET_SHIFT` consecutive f32 bit
    /// patterns, from `base` to 1.0, and 255 for the bucket that starts at 1.0.
    buckets: Vec<u8>,
}

/// Each bucket spans 2¹⁶ f32 bit patterns (7 mantissa bits, a relative width of 1/128), narrower
/// than the spacing of the sRGB thresholds everywhere in [0, 1] (a test checks that a bucket
/// holds at most one threshold), so the refinement after the load is a single compare.
const BUCKET_SHIFT: u32 = 16;

fn lut_8() -> &'static Lut8 {
    static TABLE: OnceLock<Lut8> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut thresholds = [f32::INFINITY; 256];
        for (k, t) in (1..=255u16).zip(thresholds.iter_mut()) {
            let reaches = |t: f32| quantise(t, 255) >= k;
            let mut v = to_f32(decode((f64::from(k) - 0.5) / 255.0));
            while v > 0.0 && reaches(f32::from_bits(v.to_bits() - 1)) {
                v = f32::from_bits(v.to_bits() - 1);
            }
            while !reaches(v) {
                v = f32::from_bits(v.to_bits() + 1);
            }
            *t = v;
        }
        let base = thresholds[0].to_bits() >> BUCKET_SHIFT << BUCKET_SHIFT;
        let end = 1.0f32.to_bits();
        let buckets = (base..=end)
            .step_by(1 << BUCKET_SHIFT)
            .map(|b| {
                let start = f32::from_bits(b);
                u8::try_from(thresholds.partition_point(|&t| t <= start)).unwrap_or(u8::MAX)
            })
            .collect();
        Lut8 { thresholds, base, buckets }
    })
}

/// The 8-bit sRGB code of linear `x` (NaN and negatives → 0, ≥ 1 → 255).
#[cfg(test)]
fn code_8(x: f32) -> u8 {
    code_8_with(lut_8(), x)
}

/// Branch-free, so that the codes of a picture's mixed bright and dark pixels cost no
/// mispredicted branches: the clamp sends NaN and negatives to 0 (`max` returns the non-NaN
/// operand; the sign bit is cleared for −0), the bucket below the first threshold starts at
/// code 0 and the extra bucket at 1.0 at code 255, and a bucket holds at most one threshold.
#[inline]
fn code_8_with(lut: &Lut8, x: f32) -> u8 {
    #[expect(clippy::manual_clamp, reason = "clamp keeps NaN; max(0.0) turns it into 0")]
    let x = x.max(0.0).min(1.0);
    let bits = x.to_bits() & 0x7fff_ffff;
    let i = usize::try_from(bits.saturating_sub(lut.base) >> BUCKET_SHIFT).unwrap_or(0);
    let c = lut.buckets.get(i).copied().unwrap_or(u8::MAX);
    c + u8::from(x >= lut.thresholds[usize::from(c)])
}

/// The 16-bit sRGB code of linear `x` (NaN and negatives → 0, ≥ 1 → 65535).
#[inline]
pub(crate) fn code_16(x: f32) -> u16 {
    quantise(x, u16::MAX)
}

/// The 8-bit sRGB codes of linear values (row-major, any length), exactly as the PNG writer
/// stores them: for callers that want the pixels of an 8-bit output without the file (the
/// Python package's `tonemap`).
pub fn srgb8_codes(flat: &[f32]) -> Vec<u8> {
    let lut = lut_8();
    flat.iter().map(|&x| code_8_with(lut, x)).collect()
}

/// The 8-bit codes of the whole picture, in parallel.
fn codes_8(flat: &[f32]) -> Result<Vec<u8>, IoError> {
    let lut = lut_8();
    codes(flat, |x| code_8_with(lut, x))
}

/// Encodes the whole picture (row-major RGB, linear sRGB primaries) in parallel, in fixed
/// chunks, so the result does not depend on the number of threads.
fn codes<T: Copy + Default + Send + Sync>(
    flat: &[f32],
    f: impl Fn(f32) -> T + Sync,
) -> Result<Vec<T>, IoError> {
    let mut out = zeroed::<T>(flat.len())?;
    out.par_chunks_mut(1 << 14).zip(flat.par_chunks(1 << 14)).for_each(|(o, i)| {
        o.iter_mut().zip(i).for_each(|(o, &v)| *o = f(v));
    });
    Ok(out)
}

pub(crate) fn dims(
    width: usize,
    height: usize,
    limit: u32,
    what: &str,
) -> Result<(u32, u32), IoError> {
    let fit = |v: usize| u32::try_from(v).ok().filter(|&v| v <= limit);
    match (fit(width), fit(height)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(unsupported(format!(
            "{width}x{height} is too large for {what} (at most {limit} a side)"
        ))),
    }
}

/// The code of an already encoded signal `s` (0 to 1) at `max`: `round(s · max)`.
#[inline]
#[expect(clippy::cast_possible_truncation, reason = "the value is clamped to [0, max]")]
pub(crate) fn signal_code(s: f32, max: u16) -> u16 {
    let s = if s.is_nan() { 0.0 } else { f64::from(s).clamp(0.0, 1.0) };
    (s * f64::from(max) + 0.5).floor() as u16
}

/// Appends the 8-bit codes, or the big-endian 16-bit codes, of `flat` to `out` (one thread:
/// the PNG bands call it in parallel): of linear light through sRGB, or of an already encoded
/// `signal` (PQ, HLG) as it is.
pub(crate) fn encode_codes(
    flat: &[f32],
    depth: u8,
    signal: bool,
    out: &mut Vec<u8>,
) -> Result<(), IoError> {
    let start = out.len();
    let bytes = if depth == 16 { flat.len() * 2 } else { flat.len() };
    out.try_reserve_exact(bytes).map_err(|_| unsupported("PNG band too large to hold"))?;
    out.resize(start + bytes, 0);
    let dest = &mut out[start..];
    if signal {
        if depth == 16 {
            for (o, &v) in dest.chunks_exact_mut(2).zip(flat) {
                o.copy_from_slice(&signal_code(v, u16::MAX).to_be_bytes());
            }
        } else {
            for (o, &v) in dest.iter_mut().zip(flat) {
                *o = u8::try_from(signal_code(v, 255)).unwrap_or(u8::MAX);
            }
        }
    } else if depth == 16 {
        for (o, &v) in dest.chunks_exact_mut(2).zip(flat) {
            o.copy_from_slice(&code_16(v).to_be_bytes());
        }
    } else {
        let lut = lut_8();
        dest.iter_mut().zip(flat).for_each(|(o, &v)| *o = code_8_with(lut, v));
    }
    Ok(())
}

/// Writes a baseline JPEG (8 bits, sRGB) at `quality` (1..=100).
pub(crate) fn write_jpeg<W: Write>(
    w: W,
    flat: &[f32],
    width: usize,
    height: usize,
    quality: u8,
) -> Result<(), IoError> {
    let (jw, jh) = dims(width, height, 65_535, "JPEG")?;
    let bytes = codes_8(flat)?;
    image::codecs::jpeg::JpegEncoder::new_with_quality(w, quality)
        .write_image(&bytes, jw, jh, image::ExtendedColorType::Rgb8)
        .map_err(from_image)
}

/// Writes an uncompressed sRGB TIFF, 8 or 16 bits a channel.
pub(crate) fn write_tiff<W: Write + Seek>(
    w: W,
    flat: &[f32],
    width: usize,
    height: usize,
    depth: u8,
) -> Result<(), IoError> {
    let (tw, th) = dims(width, height, u32::MAX, "TIFF")?;
    let enc = image::codecs::tiff::TiffEncoder::new(w);
    if depth == 8 {
        let buf = image::RgbImage::from_raw(tw, th, codes_8(flat)?);
        buf.ok_or_else(|| invalid_argument("pixel buffer size"))?
            .write_with_encoder(enc)
            .map_err(from_image)
    } else {
        let buf = image::ImageBuffer::<image::Rgb<u16>, _>::from_raw(tw, th, codes(flat, code_16)?);
        buf.ok_or_else(|| invalid_argument("pixel buffer size"))?
            .write_with_encoder(enc)
            .map_err(from_image)
    }
}

fn from_image(e: image::ImageError) -> IoError {
    match e {
        image::ImageError::IoError(e) => IoError::Io(e),
        other => unsupported(format!("{other}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_function_matches_iec_61966() {
        assert_eq!(srgb_encode(0.0), 0.0, "black");
        assert_eq!(srgb_encode(1.0), 1.0, "white");
        assert!((srgb_encode(0.5) - 0.735_357).abs() < 1e-6, "mid grey {}", srgb_encode(0.5));
        assert!((srgb_encode(0.001) - 0.012_92).abs() < 1e-7, "linear toe");
        assert_eq!(srgb_encode(f32::NAN), 0.0, "NaN");
        assert_eq!(srgb_encode(-3.0), 0.0, "negative");
        assert_eq!(srgb_encode(7.0), 1.0, "clamped");
        for k in 0..=100 {
            let v = f64::from(k) / 100.0;
            assert!((encode(decode(v)) - v).abs() < 1e-12, "inverse at {v}");
        }
    }

    #[test]
    fn known_code_values() {
        let cases =
            [(0.0, 0, 0), (1.0, 255, 65535), (0.5, 188, 48192), (0.2, 124, 31754), (0.001, 3, 847)];
        for (x, c8, c16) in cases {
            assert_eq!(code_8(x), c8, "8-bit code of {x}");
            assert_eq!(code_16(x), c16, "16-bit code of {x}");
        }
        assert_eq!(
            (code_8(f32::NAN), code_8(-1.0), code_8(f32::INFINITY)),
            (0, 0, 255),
            "8-bit edges"
        );
        assert_eq!((code_16(f32::NAN), code_16(-1.0), code_16(2.0)), (0, 0, 65535), "16-bit edges");
    }

    #[test]
    fn table_lookup_equals_direct_quantisation() {
        // Every threshold and its neighbours, plus a dense sweep.
        for &t in thresholds_8() {
            for x in [f32::from_bits(t.to_bits() - 1), t, f32::from_bits(t.to_bits() + 1)] {
                assert_eq!(u16::from(code_8(x)), quantise(x, 255), "at {x}");
            }
        }
        for i in 0..=200_000u32 {
            let x = f64::from(i) / 200_000.0;
            let x = to_f32(x * x);
            assert_eq!(u16::from(code_8(x)), quantise(x, 255), "at {x}");
        }
        // Every bucket edge and its neighbours, and a strided sweep over every bit pattern
        // from 0 to a little past 1.
        let lut = lut_8();
        for b in (0..=lut.buckets.len())
            .map(|i| lut.base + (u32::try_from(i).unwrap_or(0) << BUCKET_SHIFT))
        {
            for x in [b - 1, b, b + 1].map(f32::from_bits) {
                assert_eq!(u16::from(code_8(x)), quantise(x, 255), "at bucket edge {x}");
            }
        }
        for bits in (0..=1.01f32.to_bits()).step_by(4099) {
            let x = f32::from_bits(bits);
            assert_eq!(u16::from(code_8(x)), quantise(x, 255), "at {x}");
        }
    }

    #[test]
    fn a_bucket_holds_at_most_one_threshold() {
        // The lookup is then one load and one compare (the refinement loop runs at most once).
        let lut = lut_8();
        for (i, &start) in lut.buckets.iter().enumerate() {
            let end = f32::from_bits(
                lut.base + (u32::try_from(i + 1).unwrap_or(u32::MAX) << BUCKET_SHIFT) - 1,
            );
            let codes_in_bucket = u16::from(code_8(end.min(1.0))) - u16::from(start);
            assert!(codes_in_bucket <= 1, "bucket {i} spans {codes_in_bucket} thresholds");
        }
    }
}
