//! RADIANCE pictures (`.hdr`, `.pic`): information header, resolution line, RGBE/XYZE scanlines.
//!
//! The `image` crate has an HDR decoder, but it refuses every orientation except the standard
//! `-Y N +X M` and every `FORMAT=` except RGBE (no XYZE), has no PRIMARIES= or VIEW= fields, and
//! reads through its generic image interface (`u8`/`f32` buffers, its own limits) rather than
//! returning the header lines in order for echoing; so this module parses the format itself.

use std::io::{BufRead, Read, Write};

use ndarray::{Array3, ArrayView3};
use rayon::prelude::*;

use crate::error::LimitKind;
use crate::error::{invalid, invalid_argument, read_error, unsupported, IoError};
use crate::limits::{reserve, zeroed, Limits};
use crate::options::{check_header_line, check_shape, WriteOptions};
use crate::rgbe::{self, ScanError};
use crate::{ColorEncoding, HdrPicture, PictureFormat, PictureInfo, Primaries, ScanOrder};

/// The header must end within this many bytes; real headers are a few KB.
const MAX_HEADER_BYTES: u64 = 1 << 20;
/// The resolution line must end within this many bytes (`-Y 2147483647 +X 2147483647`).
const MAX_RESOLUTION_BYTES: u64 = 80;
/// Working memory per pixel while reading: 3 f32, plus 4 bytes of RGBE when the picture is
/// reoriented; the encoded data get what the limit leaves after this.
const READ_BYTES_PER_PIXEL: u64 = 16;
/// Rows encoded per batch while writing, bounding the encoded data held at once (about
/// 4 MB for a 4096-pixel width) while giving each thread many chunks.
const WRITE_BATCH_ROWS: usize = 256;
/// Rows encoded by one parallel task: the grain of the parallel write.
const WRITE_CHUNK_ROWS: usize = 8;

const RGBE_FORMAT: &str = "32-bit_rle_rgbe";
const XYZE_FORMAT: &str = "32-bit_rle_xyze";

/// Reads a RADIANCE picture (`FORMAT=32-bit_rle_rgbe` or `32-bit_rle_xyze`) from a stream.
///
/// Accepts flat scanlines, old-style and new-style run-length encoding and all eight
/// resolution-line orientations; the result is always top row first, left column first.
/// Values are returned as stored (EXPOSURE= is reported in [`PictureInfo::exposure`], not
/// divided out). Reads exactly the picture, so the stream can be a pipe.
///
/// The scanlines are found by one sequential pass that skips over their data without
/// decoding it (new-RLE scanlines have no length field), then decoded and converted to
/// `f32` in parallel. The result does not depend on the number of threads.
pub fn read_radiance<R: BufRead>(mut reader: R, limits: &Limits) -> Result<HdrPicture, IoError> {
    let mut info = read_header(&mut reader)?;
    let res = read_resolution(&mut reader)?;
    info.scan_order = res.scan_order();
    let (width, height) = (res.width, res.height);
    let npix = limits.check(width as u64, height as u64, READ_BYTES_PER_PIXEL)?;
    let (scans, scan_len) = if res.y_major { (height, width) } else { (width, height) };
    let mapped = |k: usize| {
        move |e| match e {
            ScanError::Truncated => invalid(format!("truncated in scanline {k} of {scans}")),
            ScanError::Corrupt(why) => invalid(format!("scanline {k} of {scans}: {why}")),
            ScanError::Io(e) => IoError::Io(e),
        }
    };
    let encoded = Encoded::take(&mut reader, &res, limits, mapped)?;

    // Allocated only now that the data is known to be complete. `vec!` of zeros takes fresh
    // zeroed pages from the allocator, which the parallel writes below fault in on their own
    // threads, instead of a sequential fill pass over the whole picture.
    let mut data = vec![0.0f32; npix * 3];
    let scratch = || (vec![0u8; scan_len * 4], vec![0u8; scan_len.min(rgbe::MAX_RLE_LENGTH) * 4]);
    if res.is_standard() {
        // Scanlines are the output rows: decode and convert each straight into its row.
        data.par_chunks_mut(width * 3).enumerate().try_for_each_init(
            scratch,
            |(line, planar), (k, row)| {
                encoded.decode(k, line, planar).map_err(mapped(k))?;
                for (out, p) in row.chunks_exact_mut(3).zip(line.chunks_exact(4)) {
                    out.copy_from_slice(&rgbe::decode_pixel([p[0], p[1], p[2], p[3]]));
                }
                Ok::<_, IoError>(())
            },
        )?;
    } else {
        // Decode in file order, then reorient while converting.
        let mut stored = zeroed::<u8>(npix * 4)?;
        stored.par_chunks_mut(scan_len * 4).enumerate().try_for_each_init(
            || vec![0u8; scan_len.min(rgbe::MAX_RLE_LENGTH) * 4],
            |planar, (k, line)| encoded.decode(k, line, planar).map_err(mapped(k)),
        )?;
        data.par_chunks_mut(width * 3).enumerate().for_each(|(row, out)| {
            for (col, o) in out.chunks_exact_mut(3).enumerate() {
                let s = 4 * res.stored_index(row, col);
                o.copy_from_slice(&rgbe::decode_pixel([
                    stored[s],
                    stored[s + 1],
                    stored[s + 2],
                    stored[s + 3],
                ]));
            }
        });
    }
    let pixels = Array3::from_shape_vec((height, width, 3), data)
        .map_err(|e| invalid(format!("internal shape error: {e}")))?;
    Ok(HdrPicture { pixels, info })
}

/// A picture's encoded scanlines, held in memory with where each starts.
struct Encoded {
    /// The scanline data as in the file.
    bytes: Vec<u8>,
    /// Byte offset of each scanline in `bytes`, and one past the last.
    starts: Vec<usize>,
    /// The pixel before each scanline (the last of the previous one), for old-RLE repeats.
    prev: Vec<Option<[u8; 4]>>,
}

impl Encoded {
    /// Takes the `scans` scanlines from `reader`, consuming exactly their bytes, and checks
    /// them with [`rgbe::skip_scanline`]; `error(k)` turns a problem in scanline `k` into the
    /// reader's error. Memory grows with the data actually present, so a short file declaring
    /// a large picture costs only what it contains; it is bounded by what `limits` leave after
    /// the decoded picture.
    fn take<R: BufRead, F: FnOnce(ScanError) -> IoError>(
        reader: &mut R,
        res: &Resolution,
        limits: &Limits,
        error: impl Fn(usize) -> F,
    ) -> Result<Self, IoError> {
        let (scans, scan_len) =
            if res.y_major { (res.height, res.width) } else { (res.width, res.height) };
        let npix = (res.width as u64).saturating_mul(res.height as u64);
        let mut enc = Self { bytes: Vec::new(), starts: vec![0], prev: Vec::new() };
        let picture_bytes = npix.saturating_mul(READ_BYTES_PER_PIXEL);
        let budget = limits.max_alloc_bytes.saturating_sub(picture_bytes);
        let budget = usize::try_from(budget).unwrap_or(usize::MAX);
        let mut prev = None;
        while enc.prev.len() < scans {
            let chunk = match reader.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(error(enc.prev.len())(ScanError::Io(e))),
            };
            if chunk.is_empty() {
                return Err(error(enc.prev.len())(ScanError::Truncated));
            }
            let before = enc.bytes.len();
            if before + chunk.len() > budget {
                return Err(IoError::Limits {
                    width: res.width as u64,
                    height: res.height as u64,
                    kind: LimitKind::AllocBytes,
                    requested: picture_bytes.saturating_add((before + chunk.len()) as u64),
                    limit: limits.max_alloc_bytes,
                });
            }
            reserve(&mut enc.bytes, chunk.len(), budget)?;
            enc.bytes.extend_from_slice(chunk);
            // Every complete scanline in the data so far; an incomplete one is retried with
            // the next chunk appended.
            while enc.prev.len() < scans {
                let start = enc.starts[enc.starts.len() - 1];
                match rgbe::skip_scanline(&enc.bytes[start..], scan_len, prev) {
                    Ok((n, last)) => {
                        enc.prev.push(prev);
                        enc.starts.push(start + n);
                        prev = Some(last);
                    }
                    Err(ScanError::Truncated) => break,
                    Err(e) => return Err(error(enc.prev.len())(e)),
                }
            }
            // All the bytes appended belong to the picture, except those after its last
            // scanline: leave those in the reader.
            let used = if enc.prev.len() == scans { enc.starts[scans] } else { enc.bytes.len() };
            reader.consume(used - before);
            enc.bytes.truncate(used);
        }
        Ok(enc)
    }

    /// Decodes scanline `k` into `dst` (4 bytes a pixel, file order); `planar` is scratch.
    fn decode(&self, k: usize, dst: &mut [u8], planar: &mut [u8]) -> Result<(), ScanError> {
        let data = self.bytes.get(self.starts[k]..self.starts[k + 1]).unwrap_or_default();
        rgbe::read_scanline(&mut &data[..], dst, self.prev[k], planar)
    }
}

/// Where a RADIANCE picture's scanlines run, from its resolution line (`resolu.h`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Resolution {
    width: usize,
    height: usize,
    /// Scanlines are rows (`±Y N ±X M`) rather than columns (`±X M ±Y N`).
    y_major: bool,
    /// X decreases along the file: right to left.
    x_decreasing: bool,
    /// Y decreases along the file: top to bottom (RADIANCE's Y points up).
    y_decreasing: bool,
}

impl Resolution {
    /// RADIANCE's standard `-Y N +X M`: file order is already top-left first, row by row.
    fn is_standard(&self) -> bool {
        self.y_major && self.y_decreasing && !self.x_decreasing
    }

    /// The same orientation, as the public [`ScanOrder`].
    fn scan_order(&self) -> ScanOrder {
        ScanOrder {
            columns: !self.y_major,
            right_to_left: self.x_decreasing,
            bottom_to_top: !self.y_decreasing,
        }
    }

    /// Index in file order of the pixel at `row` (from the top) and `col` (from the left).
    #[inline]
    fn stored_index(&self, row: usize, col: usize) -> usize {
        let x = if self.x_decreasing { self.width - 1 - col } else { col };
        let y = if self.y_decreasing { row } else { self.height - 1 - row };
        if self.y_major {
            y * self.width + x
        } else {
            x * self.height + y
        }
    }
}

/// Reads one `\n`-terminated line of at most `max` bytes; `None` at end of input.
/// `cap` is the limit named in the error message when the line is too long.
fn read_line<R: BufRead>(
    r: &mut R,
    max: u64,
    what: &str,
    cap: u64,
) -> Result<Option<Vec<u8>>, IoError> {
    let mut line = Vec::new();
    let n = r
        .by_ref()
        .take(max)
        .read_until(b'\n', &mut line)
        .map_err(|e| read_error(e, || what.to_owned()))?;
    match line.last() {
        _ if n == 0 => Ok(None),
        Some(b'\n') => {
            line.pop();
            if line.last() == Some(&b'\r') {
                line.pop();
            }
            Ok(Some(line))
        }
        _ if n as u64 >= max => Err(invalid(format!("{what} longer than {cap} bytes"))),
        _ => Err(invalid(format!("truncated {what}"))),
    }
}

fn read_header<R: BufRead>(r: &mut R) -> Result<PictureInfo, IoError> {
    let first = read_line(r, MAX_HEADER_BYTES, "header", MAX_HEADER_BYTES)?
        .ok_or_else(|| invalid("empty file"))?;
    if !first.starts_with(b"#?") {
        return Err(invalid("not a RADIANCE picture (no #?RADIANCE line)"));
    }
    let mut budget = MAX_HEADER_BYTES.saturating_sub(first.len() as u64 + 1);
    let mut info = PictureInfo::new(PictureFormat::RadianceRgbe);
    let mut format = None;
    let mut views = Vec::new();
    loop {
        let line = read_line(r, budget.max(1), "header", MAX_HEADER_BYTES)?
            .ok_or_else(|| invalid("truncated header"))?;
        budget = budget.saturating_sub(line.len() as u64 + 1);
        if line.is_empty() {
            break;
        }
        let line = String::from_utf8_lossy(&line).into_owned();
        if let Some(v) = line.strip_prefix("FORMAT=") {
            format = Some(v.split_whitespace().next().unwrap_or("").to_owned());
        } else if let Some(v) = line.strip_prefix("EXPOSURE=") {
            info.exposure *= positive_numbers::<1>(v, "EXPOSURE")?[0];
        } else if let Some(v) = line.strip_prefix("COLORCORR=") {
            let c = positive_numbers::<3>(v, "COLORCORR")?;
            info.color_correction.iter_mut().zip(c).for_each(|(a, b)| *a *= b);
        } else if let Some(v) = line.strip_prefix("PIXASPECT=") {
            info.pixel_aspect *= positive_numbers::<1>(v, "PIXASPECT")?[0];
        } else if let Some(v) = line.strip_prefix("PRIMARIES=") {
            let p = numbers::<8>(v)
                .ok_or_else(|| invalid(format!("bad PRIMARIES= value {:?}", v.trim())))?;
            info.primaries = Some(Primaries {
                red: [p[0], p[1]],
                green: [p[2], p[3]],
                blue: [p[4], p[5]],
                white: [p[6], p[7]],
            });
        } else if let Some(v) = line.strip_prefix("VIEW=") {
            views.push(v.trim().to_owned());
        } else {
            info.other_lines.push(line);
        }
    }
    match format.as_deref() {
        None | Some(RGBE_FORMAT) => {}
        Some(XYZE_FORMAT) => {
            info.format = PictureFormat::RadianceXyze;
            info.encoding = ColorEncoding::Xyz;
        }
        Some(other) => {
            return Err(unsupported(format!(
                "RADIANCE FORMAT={} (expected {RGBE_FORMAT} or {XYZE_FORMAT})",
                other.escape_debug()
            )))
        }
    }
    views.retain(|v| !v.is_empty());
    info.view = (!views.is_empty()).then(|| views.join(" "));
    Ok(info)
}

/// The first `N` whitespace-separated numbers of `s`, all finite.
fn numbers<const N: usize>(s: &str) -> Option<[f64; N]> {
    let mut out = [0.0; N];
    let mut it = s.split_whitespace();
    for v in &mut out {
        *v = it.next()?.parse().ok().filter(|x: &f64| x.is_finite())?;
    }
    Some(out)
}

fn positive_numbers<const N: usize>(s: &str, key: &str) -> Result<[f64; N], IoError> {
    numbers::<N>(s).filter(|v| v.iter().all(|&x| x > 0.0)).ok_or_else(|| {
        invalid(format!("bad {key}= value {:?} (expected {N} positive number(s))", s.trim()))
    })
}

fn read_resolution<R: BufRead>(r: &mut R) -> Result<Resolution, IoError> {
    let line = read_line(r, MAX_RESOLUTION_BYTES, "resolution line", MAX_RESOLUTION_BYTES)?
        .ok_or_else(|| invalid("truncated before the resolution line"))?;
    let text = String::from_utf8_lossy(&line);
    let bad =
        || invalid(format!("bad resolution line {:?}", text.chars().take(40).collect::<String>()));
    let t: Vec<&str> = text.split_whitespace().collect();
    let [a, n1, b, n2] = t[..] else { return Err(bad()) };
    let axis = |s: &str| match s {
        "-Y" => Some(('Y', true)),
        "+Y" => Some(('Y', false)),
        "-X" => Some(('X', true)),
        "+X" => Some(('X', false)),
        _ => None,
    };
    let size = |s: &str| s.parse::<u32>().ok().and_then(|n| usize::try_from(n).ok());
    let ((a, a_decr), (b, b_decr)) = (axis(a).ok_or_else(bad)?, axis(b).ok_or_else(bad)?);
    let (n1, n2) = (size(n1).ok_or_else(bad)?, size(n2).ok_or_else(bad)?);
    if a == b {
        return Err(bad());
    }
    if n1 == 0 || n2 == 0 {
        return Err(invalid(format!("zero-sized picture in resolution line {text:?}")));
    }
    let y_major = a == 'Y';
    let (width, height, x_decreasing, y_decreasing) =
        if y_major { (n2, n1, b_decr, a_decr) } else { (n1, n2, a_decr, b_decr) };
    Ok(Resolution { width, height, y_major, x_decreasing, y_decreasing })
}

/// Writes a RADIANCE picture to a stream, as RADIANCE does: `#?RADIANCE`, the
/// [`WriteOptions::header_lines`], `PRIMARIES=` if given, `FORMAT=`, then `-Y N +X M` scanlines
/// with new-style RLE (flat for widths outside 8..=32767).
///
/// `pixels` is `(height, width, 3)`, top row first. Non-finite and negative values become 0,
/// which RGBE cannot hold. For [`ColorEncoding::Xyz`] the values must already be CIE XYZ.
pub fn write_radiance<W: Write>(
    mut w: W,
    pixels: ArrayView3<f32>,
    opts: &WriteOptions,
) -> Result<(), IoError> {
    let (height, width) = check_shape(&pixels)?;
    let mut header = String::from("#?RADIANCE\n");
    for line in &opts.header_lines {
        check_header_line(line)?;
        header.push_str(line);
        header.push('\n');
    }
    if let Some(p) = opts.primaries {
        let v = [p.red, p.green, p.blue, p.white].concat();
        if v.iter().any(|x| !x.is_finite()) {
            return Err(invalid_argument(format!("non-finite primaries {v:?}")));
        }
        let v: Vec<String> = v.iter().map(f64::to_string).collect();
        header.push_str(&format!("PRIMARIES= {}\n", v.join(" ")));
    }
    let format = match opts.encoding {
        ColorEncoding::Rgb => RGBE_FORMAT,
        ColorEncoding::Xyz => XYZE_FORMAT,
    };
    header.push_str(&format!("FORMAT={format}\n\n-Y {height} +X {width}\n"));
    w.write_all(header.as_bytes())?;

    let pixels = pixels.as_standard_layout();
    let flat = pixels.as_slice().ok_or_else(|| invalid_argument("pixel array not contiguous"))?;
    // Each scanline is encoded on its own, so the bytes cannot depend on how the work is split;
    // the fixed chunks only set the parallel grain and bound the encoded data held at once.
    for batch in flat.chunks(WRITE_BATCH_ROWS * width * 3) {
        let encoded: Vec<Vec<u8>> = batch
            .par_chunks(WRITE_CHUNK_ROWS * width * 3)
            .map_init(Vec::new, |planes, rows| {
                // RLE rarely grows a scanline beyond its flat size (4 bytes a pixel).
                #[expect(
                    clippy::disallowed_methods,
                    reason = "sized from the caller's pixel array, not from a file header"
                )]
                let mut out = Vec::with_capacity(rows.len() / 3 * 4 + WRITE_CHUNK_ROWS * 4);
                for row in rows.chunks_exact(width * 3) {
                    rgbe::write_row(row, planes, &mut out);
                }
                out
            })
            .collect();
        for chunk in encoded {
            w.write_all(&chunk)?;
        }
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn res(line: &str) -> Result<Resolution, IoError> {
        read_resolution(&mut format!("{line}\n").as_bytes())
    }

    #[test]
    fn scan_order_inverts_the_stored_index_in_all_eight_orientations() {
        for line in [
            "-Y 2 +X 3",
            "-Y 2 -X 3",
            "+Y 2 +X 3",
            "+Y 2 -X 3",
            "+X 3 +Y 2",
            "+X 3 -Y 2",
            "-X 3 +Y 2",
            "-X 3 -Y 2",
        ] {
            let r = res(line).expect("orientation");
            let order = r.scan_order();
            for i in 0..6 {
                let (row, col) = order.pixel(3, 2, i);
                assert_eq!(r.stored_index(row, col), i, "{line}: file index {i}");
            }
        }
    }

    #[test]
    fn parses_all_orientations() {
        let r = res("-Y 2 +X 3").expect("standard");
        assert_eq!(
            (r.width, r.height, r.y_major, r.x_decreasing, r.y_decreasing),
            (3, 2, true, false, true),
            "std"
        );
        let r = res("+X 3 +Y 2").expect("x major");
        assert_eq!(
            (r.width, r.height, r.y_major, r.x_decreasing, r.y_decreasing),
            (3, 2, false, false, false),
            "xm"
        );
        // RADIANCE pads the numbers; pvalue reports pixel (x=0, y=bottom) first for +X +Y.
        let r = res("+X        3 +Y        2").expect("padded");
        assert_eq!(r.stored_index(1, 0), 0, "bottom-left is stored first");
        assert_eq!(r.stored_index(0, 0), 1, "then up the first column");
        assert_eq!(res("-Y 2 -X 3").expect("flipped").stored_index(0, 0), 2, "top-right first");
    }

    #[test]
    fn rejects_bad_resolution_lines() {
        for line in [
            "-Y 0 +X 3",
            "-Y 2 +Y 3",
            "-Y 2 +X",
            "-Y -2 +X 3",
            "Y 2 X 3",
            "-Y 2 +X 3 extra",
            "-Y 2 +X 99999999999",
        ] {
            assert!(matches!(res(line), Err(IoError::Invalid(_))), "{line} should be invalid");
        }
    }

    #[test]
    fn header_values_combine() {
        let text = "#?RADIANCE\nEXPOSURE=2\nsoftware x\nEXPOSURE= 1.5\nCOLORCORR= 1 2 4\nCOLORCORR=2 2 2\nVIEW= -vtv -vh 40\nVIEW= -vh 50\nPIXASPECT=0.5\n\n";
        let info = read_header(&mut text.as_bytes()).expect("header parses");
        assert_eq!(info.exposure, 3.0, "exposures multiply");
        assert_eq!(info.color_correction, [2.0, 4.0, 8.0], "colour corrections multiply");
        assert_eq!(info.view.as_deref(), Some("-vtv -vh 40 -vh 50"), "views concatenate");
        assert_eq!(info.pixel_aspect, 0.5, "aspect");
        assert_eq!(info.other_lines, ["software x"], "others kept");
        assert_eq!(info.format, PictureFormat::RadianceRgbe, "no FORMAT= means RGBE");
    }

    #[test]
    fn header_errors() {
        let bad_exposure = "#?RADIANCE\nEXPOSURE=abc\n\n";
        assert!(
            matches!(read_header(&mut bad_exposure.as_bytes()), Err(IoError::Invalid(_))),
            "bad exposure"
        );
        let other_format = "#?RADIANCE\nFORMAT=ascii\n\n";
        assert!(
            matches!(read_header(&mut other_format.as_bytes()), Err(IoError::Unsupported(_))),
            "format"
        );
        let endless = format!("#?RADIANCE\n{}", "x".repeat(2 << 20));
        assert!(
            matches!(read_header(&mut endless.as_bytes()), Err(IoError::Invalid(_))),
            "endless"
        );
    }
}
