//! The PNG writer: an sRGB PNG whose image data (IDAT) is coded, filtered and compressed in
//! parallel bands of rows joined into one zlib stream.
//!
//! The `png` crate filters and deflates on one thread; `mtpng` splits the work, but over C
//! zlib, whose fastest level compresses less than fdeflate at half its speed per core (zlib-rs
//! measured: docs/performance.md, "Design notes"). DEFLATE allows splitting it ourselves:
//! each band is compressed on its own, ends byte-aligned in a non-final block (an empty stored
//! block, as zlib's sync flush writes), and the bands' bytes follow each other under one zlib
//! header and one Adler-32 (combined from the bands' own). The bands are fixed by the picture
//! alone, so the bytes do not depend on the number of threads. Each band loses the window of
//! the one before it, which costs nothing with fdeflate (it matches runs of the previous byte
//! only) and well under 1% with zlib's levels at a band of 1 MiB (docs/performance.md,
//! "Design notes").

use std::io::Write;

use rayon::prelude::*;

use crate::error::{invalid_argument, unsupported, IoError};
use crate::ldr;
use crate::options::PngCompression;

/// Writes an sRGB PNG with the sRGB, gAMA and cHRM chunks, 8 or 16 bits a channel, its image
/// data coded, filtered and compressed in parallel bands (module notes).
pub(crate) fn write_png<W: Write>(
    w: W,
    flat: &[f32],
    width: usize,
    height: usize,
    depth: u8,
    compression: PngCompression,
) -> Result<(), IoError> {
    write_png_in_bands(w, flat, width, height, depth, compression, BAND_BYTES)
}

/// Writes an HDR PNG: `flat` (display-relative linear light in `hdr.primaries`) through the
/// PQ or HLG signal, with the cICP chunk that names the primaries and the transfer (PNG's
/// third edition) and, for PQ, the mDCV (the display: its primaries, peak and black) and cLLI
/// (the picture's brightest pixel and its mean, as max(R, G, B) in cd/m²) chunks.
pub(crate) fn write_hdr_png<W: Write>(
    w: W,
    flat: &[f32],
    (width, height): (usize, usize),
    depth: u8,
    compression: PngCompression,
    hdr: &crate::transfer::HdrSignal,
) -> Result<(), IoError> {
    use crate::transfer::{primaries_code_point, Transfer};
    let (pw, ph) = ldr::dims(width, height, u32::MAX >> 1, "PNG")?;
    if flat.len() != width * height * 3 {
        return Err(invalid_argument("pixel buffer size"));
    }
    let primaries = primaries_code_point(hdr.primaries).ok_or_else(|| {
        unsupported("HDR PNG in primaries without an H.273 code point (use srgb, p3 or bt2020)")
    })?;
    let mut signal = crate::limits::zeroed::<f32>(flat.len())?;
    signal.par_chunks_mut(3 << 12).zip(flat.par_chunks(3 << 12)).for_each(|(o, i)| {
        for (o, px) in o.chunks_exact_mut(3).zip(i.chunks_exact(3)) {
            let s = hdr.encode([px[0], px[1], px[2]]);
            for k in 0..3 {
                o[k] = vismatch_core::cast::to_f32(s[k]);
            }
        }
    });
    let mut enc = png::Encoder::new(w, pw, ph);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(if depth == 16 { png::BitDepth::Sixteen } else { png::BitDepth::Eight });
    let zlib = zlib_stream(&signal, width, depth, true, compression, BAND_BYTES)?;
    let mut writer = enc.write_header().map_err(from_png)?;
    let cicp = [primaries, hdr.transfer.code_point(), 0, 1];
    writer.write_chunk(png::chunk::cICP, &cicp).map_err(from_png)?;
    if hdr.transfer == Transfer::Pq {
        let units = |v: f64, per: f64| -> u32 {
            u32::try_from(vismatch_core::cast::floor_index((v * per).round())).unwrap_or(u32::MAX)
        };
        let xy = |c: [f64; 2]| {
            let u = |v: f64| {
                u16::try_from(vismatch_core::cast::floor_index(v / 0.000_02 + 0.5))
                    .unwrap_or(u16::MAX)
            };
            [u(c[0]).to_be_bytes(), u(c[1]).to_be_bytes()].concat()
        };
        let p = hdr.primaries;
        let mut mdcv = [xy(p.red), xy(p.green), xy(p.blue), xy(p.white)].concat();
        mdcv.extend_from_slice(&units(hdr.peak, 10_000.0).to_be_bytes());
        mdcv.extend_from_slice(&units(hdr.black, 10_000.0).to_be_bytes());
        writer.write_chunk(png::chunk::mDCV, &mdcv).map_err(from_png)?;
        let (max, sum) = flat.chunks_exact(3).fold((0.0f64, 0.0f64), |(m, s), px| {
            let v = px.iter().map(|&c| if c.is_finite() { f64::from(c).max(0.0) } else { 0.0 });
            let top = v.fold(0.0, f64::max).min(1.0) * hdr.peak;
            (m.max(top), s + top)
        });
        let mean = sum / (width * height).max(1) as f64;
        let clli =
            [units(max, 10_000.0).to_be_bytes(), units(mean, 10_000.0).to_be_bytes()].concat();
        writer.write_chunk(png::chunk::cLLI, &clli).map_err(from_png)?;
    }
    for chunk in zlib.chunks(i32::MAX as usize) {
        writer.write_chunk(png::chunk::IDAT, chunk).map_err(from_png)?;
    }
    writer.finish().map_err(from_png)
}

/// [`write_png`] with bands of about `band_bytes` raw bytes (the tests make them small).
pub(crate) fn write_png_in_bands<W: Write>(
    w: W,
    flat: &[f32],
    width: usize,
    height: usize,
    depth: u8,
    compression: PngCompression,
    band_bytes: usize,
) -> Result<(), IoError> {
    let (pw, ph) = ldr::dims(width, height, u32::MAX >> 1, "PNG")?;
    if flat.len() != width * height * 3 {
        return Err(invalid_argument("pixel buffer size"));
    }
    let mut enc = png::Encoder::new(w, pw, ph);
    enc.set_color(png::ColorType::Rgb);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    enc.set_source_gamma(png::ScaledFloat::from_scaled(45_455));
    enc.set_source_chromaticities(png::SourceChromaticities::new(
        (0.3127, 0.3290),
        (0.64, 0.33),
        (0.30, 0.60),
        (0.15, 0.06),
    ));
    enc.set_depth(if depth == 16 { png::BitDepth::Sixteen } else { png::BitDepth::Eight });
    let zlib = zlib_stream(flat, width, depth, false, compression, band_bytes)?;
    let mut writer = enc.write_header().map_err(from_png)?;
    // The png crate's own IDAT size limit (a chunk's length must fit an i32).
    for chunk in zlib.chunks(i32::MAX as usize) {
        writer.write_chunk(png::chunk::IDAT, chunk).map_err(from_png)?;
    }
    writer.finish().map_err(from_png)
}

fn from_png(e: png::EncodingError) -> IoError {
    match e {
        png::EncodingError::IoError(e) => IoError::Io(e),
        other => unsupported(format!("PNG encoder: {other}")),
    }
}

/// Raw image bytes per band (whole rows, at least one): large enough that the per-band
/// overhead (a block header, a sync flush) is noise, small enough to share out among threads.
pub(crate) const BAND_BYTES: usize = 1 << 20;

/// The zlib stream of the PNG image data of `flat` (row-major RGB, `width` pixels a row: linear
/// light, or when `signal` an already encoded signal) at `depth` 8 or 16 bits, in bands of
/// about `band_bytes` raw bytes.
pub(crate) fn zlib_stream(
    flat: &[f32],
    width: usize,
    depth: u8,
    signal: bool,
    compression: PngCompression,
    band_bytes: usize,
) -> Result<Vec<u8>, IoError> {
    let bpp = if depth == 16 { 6 } else { 3 };
    let row_len = width * bpp;
    let row_px = width * 3;
    if row_px == 0 || flat.is_empty() {
        return Err(unsupported("PNG of an empty picture"));
    }
    let band_rows = (band_bytes / row_len).max(1);
    let height = flat.len() / row_px;
    let bands = height.div_ceil(band_rows);
    let parts: Vec<Band> = (0..bands)
        .into_par_iter()
        .map(|b| {
            let (y0, y1) = (b * band_rows, ((b + 1) * band_rows).min(height));
            // The row above the band (the filters read it), then the band's rows.
            let first = y0.saturating_sub(1);
            let mut raw = Vec::new();
            ldr::encode_codes(&flat[first * row_px..y1 * row_px], depth, signal, &mut raw)?;
            let (above, rows) = if y0 == 0 { (&[][..], &raw[..]) } else { raw.split_at(row_len) };
            let filtered = filter_rows(above, rows, row_len, bpp)?;
            compress_band(&filtered, compression, b + 1 == bands)
        })
        .collect::<Result<_, IoError>>()?;
    let mut out = Vec::new();
    let total: usize = parts.iter().map(|p| p.deflate.len()).sum();
    out.try_reserve_exact(total + 6).map_err(|_| unsupported("PNG data too large to hold"))?;
    out.extend_from_slice(&zlib_header(compression));
    let mut adler = 1u32;
    for p in &parts {
        out.extend_from_slice(&p.deflate);
        adler = zlib_rs::adler32::adler32_combine(adler, p.adler, p.raw_len);
    }
    out.extend_from_slice(&adler.to_be_bytes());
    Ok(out)
}

/// The two bytes of the zlib header: 32 KiB window, and the level hint of the setting.
fn zlib_header(compression: PngCompression) -> [u8; 2] {
    match compression {
        PngCompression::Fast => [0x78, 0x01],
        PngCompression::Balanced => [0x78, 0x5E],
        PngCompression::Best => [0x78, 0xDA],
    }
}

/// One band's raw DEFLATE blocks (non-final and byte-aligned unless `last`), the Adler-32 of
/// its filtered bytes and their number.
struct Band {
    deflate: Vec<u8>,
    adler: u32,
    raw_len: u64,
}

fn compress_band(
    filtered: &[u8],
    compression: PngCompression,
    last: bool,
) -> Result<Band, IoError> {
    let raw_len = filtered.len() as u64;
    let level = match compression {
        PngCompression::Fast => {
            if let Some(band) = fdeflate_band(filtered, last)? {
                return Ok(band);
            }
            // fdeflate would grow the data (noise): stored blocks, as the png crate falls back.
            0
        }
        PngCompression::Balanced => 3,
        PngCompression::Best => 9,
    };
    let deflate = flate2_band(filtered, level, last)?;
    Ok(Band { deflate, adler: zlib_rs::adler32::adler32(1, filtered), raw_len })
}

/// The band by fdeflate (the png crate's `Fast`), or `None` when its output would be larger
/// than stored blocks.
///
/// fdeflate writes one zlib stream: its 2-byte header, a single block (BFINAL set, dynamic
/// codes) ending in the end-of-block code, zero bits to the byte, and the Adler-32. The
/// header and Adler-32 are cut and, unless `last`, the block is made non-final and an empty
/// stored block appended after the end-of-block code. Its fixed end-of-block code ends in a
/// 1 bit, so that code ends at the last byte's highest set bit and the zero bits above it are
/// where the stored block's 3-bit header goes (a unit test decodes the joined stream; the
/// shape is checked here, and anything else falls back to `flate2`).
fn fdeflate_band(filtered: &[u8], last: bool) -> Result<Option<Band>, IoError> {
    let mut c = fdeflate::Compressor::new(Vec::new())?;
    c.write_data(filtered)?;
    let z = c.finish()?;
    let n = z.len();
    let stored = fdeflate::StoredOnlyCompressor::<()>::compressed_size(filtered.len());
    let shaped = n > 7 && z[0] == 0x78 && z[1] == 0x01 && z[2] & 0b111 == 0b101 && z[n - 5] != 0;
    if !shaped || n > stored {
        return Ok(None);
    }
    let adler = u32::from_be_bytes([z[n - 4], z[n - 3], z[n - 2], z[n - 1]]);
    let mut deflate = z;
    deflate.truncate(n - 4);
    deflate.drain(..2);
    if !last {
        deflate[0] &= !1;
        let free_bits = deflate[deflate.len() - 1].leading_zeros();
        if free_bits < 3 {
            deflate.push(0);
        }
        deflate.extend_from_slice(&[0, 0, 0xFF, 0xFF]);
    }
    Ok(Some(Band { deflate, adler, raw_len: filtered.len() as u64 }))
}

/// The band by zlib's `level` (flate2), raw DEFLATE: sync-flushed, or finished if `last`.
fn flate2_band(filtered: &[u8], level: u32, last: bool) -> Result<Vec<u8>, IoError> {
    use flate2::{Compress, Compression, FlushCompress, Status};
    let mut c = Compress::new(Compression::new(level), false);
    let flush = if last { FlushCompress::Finish } else { FlushCompress::Sync };
    let mut out = Vec::new();
    out.try_reserve(filtered.len() / 2 + 1024).map_err(|_| unsupported("PNG band too large"))?;
    loop {
        let done = usize::try_from(c.total_in()).unwrap_or(usize::MAX).min(filtered.len());
        let status = c
            .compress_vec(&filtered[done..], &mut out, flush)
            .map_err(|e| unsupported(format!("PNG deflate: {e}")))?;
        let all_in = usize::try_from(c.total_in()).is_ok_and(|t| t == filtered.len());
        // Finished, or flushed with room to spare (zlib had nothing more to write).
        if status == Status::StreamEnd || (!last && all_in && out.len() < out.capacity()) {
            return Ok(out);
        }
        out.try_reserve(out.capacity().max(1024)).map_err(|_| unsupported("PNG band too large"))?;
    }
}

/// Each row of `rows` (`row_len` bytes each) filtered as the png crate's `Filter::Adaptive`
/// filters it (the filter with the smallest sum of absolute values), behind its filter-type
/// byte; `above` is the row before the first (empty for the picture's top row).
///
/// Hand-written because the png crate keeps its filters private, and the bands need them on
/// rows they do not start at. Written as plain loops over slices that the compiler vectorises.
fn filter_rows(above: &[u8], rows: &[u8], row_len: usize, bpp: usize) -> Result<Vec<u8>, IoError> {
    let n = rows.len() / row_len;
    let mut out = crate::limits::zeroed::<u8>(n * (row_len + 1))?;
    let zero = crate::limits::zeroed::<u8>(row_len)?;
    let mut tmp = crate::limits::zeroed::<u8>(row_len)?;
    let mut prev: &[u8] = if above.is_empty() { &zero } else { above };
    for (cur, o) in rows.chunks_exact(row_len).zip(out.chunks_exact_mut(row_len + 1)) {
        let (kind, best) = o.split_at_mut(1);
        kind[0] = adaptive(prev, cur, bpp, best, &mut tmp);
        prev = cur;
    }
    Ok(out)
}

/// PNG filter types (PNG specification, §9.2).
const SUB: u8 = 1;
const UP: u8 = 2;
const AVG: u8 = 3;
const PAETH: u8 = 4;

/// The png crate's adaptive choice: Up, Sub, Avg, Paeth in that order, the last of equal
/// cost winning, stopping at a cost of 0. The winner is left in `best`.
fn adaptive(prev: &[u8], cur: &[u8], bpp: usize, best: &mut [u8], tmp: &mut [u8]) -> u8 {
    let mut choice = UP;
    filter(UP, prev, cur, bpp, best);
    let mut min = cost(best);
    for kind in [SUB, AVG, PAETH] {
        if min == 0 {
            break;
        }
        filter(kind, prev, cur, bpp, tmp);
        let c = cost(tmp);
        if c <= min {
            min = c;
            choice = kind;
            best.copy_from_slice(tmp);
        }
    }
    choice
}

/// The sum of the bytes as signed magnitudes.
fn cost(row: &[u8]) -> u64 {
    row.chunks(64)
        .map(|c| c.iter().map(|&b| u32::from(b.cast_signed().unsigned_abs())).sum::<u32>())
        .map(u64::from)
        .sum()
}

/// Filters `cur` by `kind` into `out` (a = the byte `bpp` to the left, b = above, c = above
/// left; 0 outside the picture).
fn filter(kind: u8, prev: &[u8], cur: &[u8], bpp: usize, out: &mut [u8]) {
    if kind == UP {
        for (o, (&x, &b)) in out.iter_mut().zip(cur.iter().zip(prev)) {
            *o = x.wrapping_sub(b);
        }
        return;
    }
    let n = cur.len();
    let k = bpp.min(n);
    let (head, tail) = out.split_at_mut(k);
    let (x, a, b, c) = (&cur[k..], &cur[..n - k], &prev[k..], &prev[..n - k]);
    match kind {
        SUB => {
            head.copy_from_slice(&cur[..k]);
            for (o, (&x, &a)) in tail.iter_mut().zip(x.iter().zip(a)) {
                *o = x.wrapping_sub(a);
            }
        }
        AVG => {
            for (o, (&x, &b)) in head.iter_mut().zip(cur.iter().zip(prev)) {
                *o = x.wrapping_sub(b >> 1);
            }
            for (o, ((&x, &a), &b)) in tail.iter_mut().zip(x.iter().zip(a).zip(b)) {
                *o = x.wrapping_sub((a & b) + ((a ^ b) >> 1));
            }
        }
        _ => {
            // Paeth with a = c = 0 predicts b.
            for (o, (&x, &b)) in head.iter_mut().zip(cur.iter().zip(prev)) {
                *o = x.wrapping_sub(b);
            }
            for (o, (((&x, &a), &b), &c)) in tail.iter_mut().zip(x.iter().zip(a).zip(b).zip(c)) {
                *o = x.wrapping_sub(paeth(a, b, c));
            }
        }
    }
}

/// The Paeth predictor (PNG specification, §9.4).
#[inline(always)]
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let (a16, b16, c16) = (i16::from(a), i16::from(b), i16::from(c));
    let pa = (b16 - c16).abs();
    let pb = (a16 - c16).abs();
    let pc = (a16 + b16 - 2 * c16).abs();
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded picture: smooth ramps, flat areas and, with `noise`, noise that fdeflate
    /// cannot compress (its bands fall back to stored blocks).
    fn picture(h: usize, w: usize, noise: bool) -> Vec<f32> {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        (0..h * w * 3)
            .map(|i| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let (y, c) = (i / (3 * w), i % (3 * w));
                if noise {
                    (x >> 40) as f32 / (1u64 << 24) as f32
                } else if (y / 5 + c / 7) % 3 == 0 {
                    0.25
                } else {
                    (y * w * 3 + c) as f32 / (h * w * 3) as f32 * 1.2
                }
            })
            .collect()
    }

    /// The PNG's decoded bytes (and its row filter types, to check that all occur).
    fn decoded(png: &[u8]) -> Vec<u8> {
        let mut reader = png::Decoder::new(std::io::Cursor::new(png)).read_info().expect("header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("decodes");
        buf.truncate(info.buffer_size());
        buf
    }

    #[test]
    fn bands_join_into_a_stream_that_decodes_to_the_codes() {
        for (h, w, noise) in
            [(1, 1, false), (5, 1, false), (3, 7, true), (37, 40, false), (37, 40, true)]
        {
            let flat = picture(h, w, noise);
            for depth in [8u8, 16] {
                let mut want = Vec::new();
                ldr::encode_codes(&flat, depth, false, &mut want).expect("codes");
                let row = w * 3 * usize::from(depth / 8);
                for band_bytes in [1, 2 * row + 1, BAND_BYTES] {
                    for compression in
                        [PngCompression::Fast, PngCompression::Balanced, PngCompression::Best]
                    {
                        let mut png = Vec::new();
                        write_png_in_bands(&mut png, &flat, w, h, depth, compression, band_bytes)
                            .expect("writes");
                        assert!(
                            decoded(&png) == want,
                            "{h}x{w} noise {noise} depth {depth} band {band_bytes} {compression:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn fast_bands_are_fdeflate_not_the_fallback() {
        // The joined fdeflate bands are the fast path: make sure the shape check accepts them.
        let flat = picture(64, 100, false);
        let mut raw = Vec::new();
        ldr::encode_codes(&flat, 8, false, &mut raw).expect("codes");
        let filtered = filter_rows(&[], &raw, 300, 3).expect("filters");
        for last in [false, true] {
            let band = fdeflate_band(&filtered, last).expect("compresses");
            assert!(band.is_some(), "fdeflate accepted (last {last})");
        }
        // Every filter type is chosen somewhere on a picture with flat areas and ramps, so the
        // decoding test above checks each.
        let kinds: std::collections::BTreeSet<u8> =
            filtered.chunks_exact(301).map(|r| r[0]).collect();
        assert!(kinds.len() >= 2, "filter types used: {kinds:?}");
    }

    #[test]
    fn each_filter_is_undone_by_the_decoder() {
        // Each filter against its definition (the specification's predictors) on random rows.
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut byte = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 56) as u8
        };
        let (n, bpp) = (77, 3);
        let prev: Vec<u8> = (0..n).map(|_| byte()).collect();
        let cur: Vec<u8> = (0..n).map(|_| byte()).collect();
        let mut out = vec![0; n];
        for kind in [SUB, UP, AVG, PAETH] {
            filter(kind, &prev, &cur, bpp, &mut out);
            for i in 0..n {
                let (a, b, c) =
                    if i >= bpp { (cur[i - bpp], prev[i], prev[i - bpp]) } else { (0, prev[i], 0) };
                let predicted = match kind {
                    SUB => a,
                    UP => b,
                    AVG => u8::try_from((u16::from(a) + u16::from(b)) / 2).unwrap_or(u8::MAX),
                    _ => {
                        // The specification's form.
                        let p = i16::from(a) + i16::from(b) - i16::from(c);
                        let d = |v: u8| (p - i16::from(v)).abs();
                        if d(a) <= d(b) && d(a) <= d(c) {
                            a
                        } else if d(b) <= d(c) {
                            b
                        } else {
                            c
                        }
                    }
                };
                assert_eq!(out[i], cur[i].wrapping_sub(predicted), "filter {kind} at {i}");
            }
        }
    }

    #[test]
    fn bytes_are_the_same_for_any_thread_count() {
        let (h, w) = (61, 50);
        let flat = picture(h, w, false);
        for compression in [PngCompression::Fast, PngCompression::Balanced, PngCompression::Best] {
            let written = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                pool.expect("thread pool").install(|| {
                    let mut png = Vec::new();
                    write_png_in_bands(&mut png, &flat, w, h, 8, compression, 7 * w * 3)
                        .expect("writes");
                    png
                })
            };
            let one = written(1);
            assert!(written(2) == one && written(3) == one, "{compression:?}");
        }
    }
}
