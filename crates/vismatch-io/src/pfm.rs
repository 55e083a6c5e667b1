//! Portable float maps: `PF` (RGB) and `Pf` (grey) headers, 32-bit floats, rows bottom-up.
//!
//! The header is three whitespace-separated tokens after the magic: width, height and a
//! scale whose sign gives the byte order (negative: little-endian). A single whitespace byte
//! separates the scale from the data.

use std::io::{BufRead, Write};

use ndarray::{Array3, ArrayView3};

use crate::error::{invalid, read_error, IoError};
use crate::limits::{reserve, Limits};
use crate::options::check_shape;
use crate::{HdrPicture, PictureFormat, PictureInfo};

/// Longest header token accepted (a width, height or scale).
const MAX_TOKEN: usize = 64;

/// Reads a PFM picture. Grey (`Pf`) pictures are replicated to three channels; values are
/// returned as stored (the scale's magnitude is not applied, as most writers put 1 there).
pub fn read_pfm<R: BufRead>(mut reader: R, limits: &Limits) -> Result<HdrPicture, IoError> {
    let mut magic = [0u8; 2];
    reader.read_exact(&mut magic).map_err(|e| read_error(e, || "PFM header".into()))?;
    let channels = match &magic {
        b"PF" => 3,
        b"Pf" => 1,
        _ => return Err(invalid("not a PFM picture (no PF or Pf magic)")),
    };
    let mut sep = [0u8; 1];
    reader.read_exact(&mut sep).map_err(|e| read_error(e, || "PFM header".into()))?;
    if !sep[0].is_ascii_whitespace() {
        return Err(invalid("not a PFM picture (no whitespace after the magic)"));
    }
    let width = token(&mut reader, "width")?;
    let height = token(&mut reader, "height")?;
    let scale = token(&mut reader, "scale")?;
    let size = |s: &str, what: &str| {
        s.parse::<u32>().map_err(|_| invalid(format!("bad PFM {what} {s:?}"))).and_then(|n| {
            usize::try_from(n)
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| invalid(format!("zero PFM {what}")))
        })
    };
    let (width, height) = (size(&width, "width")?, size(&height, "height")?);
    let scale: f64 =
        scale.parse().ok().filter(|s: &f64| s.is_finite() && *s != 0.0).ok_or_else(|| {
            invalid(format!("bad PFM scale {scale:?} (its sign gives the byte order)"))
        })?;
    let little_endian = scale < 0.0;

    // The output grows with the data actually present (bottom row first, as stored) and is
    // flipped once complete, so a short file declaring a large picture costs little.
    let npix = limits.check(width as u64, height as u64, 12)?;
    let row_len = width * 3;
    let total = npix * channels;
    let mut data = Vec::new();
    let mut chunk = [0u8; 1 << 15];
    let mut done = 0;
    while done < total {
        let n = (chunk.len() / 4).min(total - done);
        reader.read_exact(&mut chunk[..n * 4]).map_err(|e| {
            read_error(e, || format!("PFM data in row {} of {height}", done / (width * channels)))
        })?;
        let values = chunk[..n * 4].chunks_exact(4).map(|b| {
            let b = [b[0], b[1], b[2], b[3]];
            if little_endian {
                f32::from_le_bytes(b)
            } else {
                f32::from_be_bytes(b)
            }
        });
        reserve(&mut data, n * 3 / channels, npix * 3)?;
        if channels == 3 {
            data.extend(values);
        } else {
            data.extend(values.flat_map(|v| [v; 3]));
        }
        done += n;
    }
    for k in 0..height / 2 {
        let (top, bottom) = data.split_at_mut((height - 1 - k) * row_len);
        top[k * row_len..][..row_len].swap_with_slice(&mut bottom[..row_len]);
    }
    let pixels = Array3::from_shape_vec((height, width, 3), data)
        .map_err(|e| invalid(format!("internal shape error: {e}")))?;
    Ok(HdrPicture { pixels, info: PictureInfo::new(PictureFormat::Pfm) })
}

/// Skips whitespace, then reads one token and the single whitespace byte that ends it.
fn token<R: BufRead>(r: &mut R, what: &str) -> Result<String, IoError> {
    let mut tok = Vec::new();
    loop {
        let mut b = [0u8; 1];
        r.read_exact(&mut b)
            .map_err(|e| read_error(e, || format!("PFM header before the {what}")))?;
        match b[0] {
            c if c.is_ascii_whitespace() && tok.is_empty() => {}
            c if c.is_ascii_whitespace() => break,
            c if tok.len() < MAX_TOKEN => tok.push(c),
            _ => return Err(invalid(format!("PFM {what} longer than {MAX_TOKEN} bytes"))),
        }
    }
    Ok(String::from_utf8_lossy(&tok).into_owned())
}

/// Writes a colour PFM, little-endian, rows bottom-up; non-finite values become 0.
pub fn write_pfm<W: Write>(mut w: W, pixels: ArrayView3<f32>) -> Result<(), IoError> {
    let (height, width) = check_shape(&pixels)?;
    w.write_all(format!("PF\n{width} {height}\n-1.0\n").as_bytes())?;
    let mut row = Vec::new();
    for k in (0..height).rev() {
        row.clear();
        for c in 0..width {
            for ch in 0..3 {
                let v = pixels[[k, c, ch]];
                row.extend_from_slice(&(if v.is_finite() { v } else { 0.0 }).to_le_bytes());
            }
        }
        w.write_all(&row)?;
    }
    w.flush()?;
    Ok(())
}
