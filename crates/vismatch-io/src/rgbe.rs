//! RADIANCE's 32-bit shared-exponent pixels (RGBE/XYZE) and their run-length encodings.
//!
//! A pixel is three 8-bit mantissas and one exponent byte `e`: component = (m + 0.5) · 2^(e−136),
//! and `e = 0` means black (`colr_color` in RADIANCE's `color.c`). A scanline is stored either
//! flat (4 bytes a pixel), in the "old" RLE where a pixel (1, 1, 1, n) repeats the previous pixel
//! n times (n·256 for a second repeat record in a row, and so on), or in the "new" adaptive RLE:
//! the bytes 2, 2, len>>8, len&255, then each of the four components separately as runs
//! (count+128, value) and literal stretches (count ≤ 128, values).

use std::io::{self, BufRead};

/// Longest scanline RADIANCE stores with the new RLE (`MAXELEN`).
pub(crate) const MAX_RLE_LENGTH: usize = 0x7fff;
/// Shortest and longest scanlines RADIANCE stores with the new RLE (`MINELEN`, `MAXELEN`).
const NEW_RLE_LENGTHS: std::ops::RangeInclusive<usize> = 8..=MAX_RLE_LENGTH;
/// Runs shorter than this are cheaper as literals (RADIANCE's `MINRUN`).
const MIN_RUN: usize = 4;

pub(crate) use vismatch_core::rgbe::{decode_pixel, encode_pixel};

/// Why a scanline could not be decoded.
#[derive(Debug)]
pub(crate) enum ScanError {
    /// The data ended inside the scanline.
    Truncated,
    /// The data is inconsistent.
    Corrupt(&'static str),
    /// The reader failed.
    Io(io::Error),
}

impl From<io::Error> for ScanError {
    fn from(e: io::Error) -> Self {
        if e.kind() == io::ErrorKind::UnexpectedEof {
            Self::Truncated
        } else {
            Self::Io(e)
        }
    }
}

#[inline]
fn byte<R: BufRead>(r: &mut R) -> Result<u8, ScanError> {
    loop {
        match r.fill_buf() {
            Ok([]) => return Err(ScanError::Truncated),
            Ok(&[b, ..]) => {
                r.consume(1);
                return Ok(b);
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e.into()),
        }
    }
}

/// Reads one scanline of `dst.len() / 4` pixels into `dst` (4 bytes a pixel, in file order),
/// whatever its encoding. `prev` is the pixel before the scanline (the end of the previous
/// one), which an old-RLE repeat at the very start refers to. `planar` is scratch space of
/// at least `dst.len()` bytes, reused across scanlines.
pub(crate) fn read_scanline<R: BufRead>(
    r: &mut R,
    dst: &mut [u8],
    prev: Option<[u8; 4]>,
    planar: &mut [u8],
) -> Result<(), ScanError> {
    let len = dst.len() / 4;
    if !NEW_RLE_LENGTHS.contains(&len) {
        return read_old(r, dst, None, prev);
    }
    let mut head = [0u8; 4];
    r.read_exact(&mut head)?;
    if head[0] != 2 || head[1] != 2 || head[2] & 0x80 != 0 {
        // Not a new-RLE marker: the four bytes are the first pixel of an old/flat scanline.
        return read_old(r, dst, Some(head), prev);
    }
    if (usize::from(head[2]) << 8 | usize::from(head[3])) != len {
        return Err(ScanError::Corrupt(
            "scanline length in RLE marker does not match the picture width",
        ));
    }
    // Each component is decoded into its own contiguous plane (literals are then plain
    // copies, runs plain fills), and the planes interleaved at the end.
    let planar = &mut planar[..4 * len];
    for plane in planar.chunks_exact_mut(len) {
        let mut j = 0;
        while j < len {
            let code = usize::from(byte(r)?);
            let (n, run) = if code > 128 { (code - 128, true) } else { (code, false) };
            let out = plane
                .get_mut(j..j + n)
                .ok_or(ScanError::Corrupt("run-length code overruns the scanline"))?;
            // A literal of length 0 (code 0) reads nothing: RADIANCE takes it as a no-op too.
            if run {
                out.fill(byte(r)?);
            } else {
                r.read_exact(out)?;
            }
            j += n;
        }
    }
    let (r_, rest) = planar.split_at(len);
    let (g_, rest) = rest.split_at(len);
    let (b_, e_) = rest.split_at(len);
    for (((px, &r), (&g, &b)), &e) in dst.chunks_exact_mut(4).zip(r_).zip(g_.iter().zip(b_)).zip(e_)
    {
        px.copy_from_slice(&[r, g, b, e]);
    }
    Ok(())
}

/// Flat pixels with old-style repeat records; `first` is a pixel already read.
fn read_old<R: BufRead>(
    r: &mut R,
    dst: &mut [u8],
    mut first: Option<[u8; 4]>,
    prev: Option<[u8; 4]>,
) -> Result<(), ScanError> {
    let len = dst.len() / 4;
    let (mut j, mut shift, mut last) = (0usize, 0u32, prev);
    while j < len {
        let px = match first.take() {
            Some(p) => p,
            None => {
                let mut p = [0u8; 4];
                r.read_exact(&mut p)?;
                p
            }
        };
        if px[..3] == [1, 1, 1] {
            // Consecutive repeat records are successive base-256 digits of one count.
            let count = match (px[3], shift) {
                (0, _) => 0,
                (n, s) if s < 56 => u64::from(n) << s,
                _ => u64::MAX,
            };
            let src = last.ok_or(ScanError::Corrupt("old-style repeat before the first pixel"))?;
            let Some(count) = usize::try_from(count).ok().filter(|&c| c <= len - j) else {
                return Err(ScanError::Corrupt("old-style repeat overruns the scanline"));
            };
            dst[4 * j..4 * (j + count)].chunks_exact_mut(4).for_each(|d| d.copy_from_slice(&src));
            j += count;
            shift = shift.saturating_add(8);
        } else {
            dst[4 * j..4 * j + 4].copy_from_slice(&px);
            j += 1;
            last = Some(px);
            shift = 0;
        }
    }
    Ok(())
}

/// Finds where one scanline of `len` pixels ends in `data` without decoding it: the number of
/// bytes it takes and its last pixel (which an old-RLE repeat at the start of the next scanline
/// refers to). `prev` is the pixel before the scanline, as for [`read_scanline`].
///
/// This is the sequential part of reading a picture: new-RLE scanlines have no length field, so
/// their boundaries are found by walking the run and literal codes, skipping over the data;
/// the scanlines are then decoded in parallel. It checks exactly what [`read_scanline`] checks,
/// in the same order, so a bad file gives the same error (a test compares the two on random
/// bytes); `Truncated` means `data` ends inside the scanline.
pub(crate) fn skip_scanline(
    data: &[u8],
    len: usize,
    prev: Option<[u8; 4]>,
) -> Result<(usize, [u8; 4]), ScanError> {
    if !NEW_RLE_LENGTHS.contains(&len) {
        return skip_old(data, 0, len, prev);
    }
    let head = data.get(..4).ok_or(ScanError::Truncated)?;
    if head[0] != 2 || head[1] != 2 || head[2] & 0x80 != 0 {
        return skip_old(data, 0, len, prev);
    }
    if (usize::from(head[2]) << 8 | usize::from(head[3])) != len {
        return Err(ScanError::Corrupt(
            "scanline length in RLE marker does not match the picture width",
        ));
    }
    let mut pos = 4;
    let mut last = [0u8; 4];
    for value in &mut last {
        let mut j = 0;
        while j < len {
            let code = usize::from(*data.get(pos).ok_or(ScanError::Truncated)?);
            let (n, run) = if code > 128 { (code - 128, true) } else { (code, false) };
            if j + n > len {
                return Err(ScanError::Corrupt("run-length code overruns the scanline"));
            }
            // A run is its code and one value; a literal its code and `n` values.
            let end = pos + 1 + if run { 1 } else { n };
            let stretch = data.get(pos + 1..end).ok_or(ScanError::Truncated)?;
            if let Some(&v) = stretch.last() {
                *value = v;
            }
            pos = end;
            j += n;
        }
    }
    Ok((pos, last))
}

/// [`skip_scanline`] for flat pixels with old-style repeat records, starting at `pos`.
fn skip_old(
    data: &[u8],
    mut pos: usize,
    len: usize,
    prev: Option<[u8; 4]>,
) -> Result<(usize, [u8; 4]), ScanError> {
    let (mut j, mut shift, mut last) = (0usize, 0u32, prev);
    while j < len {
        let p = data.get(pos..pos + 4).ok_or(ScanError::Truncated)?;
        let px = [p[0], p[1], p[2], p[3]];
        pos += 4;
        if px[..3] == [1, 1, 1] {
            let count = match (px[3], shift) {
                (0, _) => 0,
                (n, s) if s < 56 => u64::from(n) << s,
                _ => u64::MAX,
            };
            if last.is_none() {
                return Err(ScanError::Corrupt("old-style repeat before the first pixel"));
            }
            let Some(count) = usize::try_from(count).ok().filter(|&c| c <= len - j) else {
                return Err(ScanError::Corrupt("old-style repeat overruns the scanline"));
            };
            j += count;
            shift = shift.saturating_add(8);
        } else {
            j += 1;
            last = Some(px);
            shift = 0;
        }
    }
    // `len` ≥ 1 pixels were stored, so there is a last one (a repeat needs one before it).
    Ok((pos, last.unwrap_or_default()))
}

/// Appends one scanline as RADIANCE writes it: new RLE for lengths 8..=0x7fff, flat otherwise.
#[cfg(test)]
pub(crate) fn write_scanline(px: &[[u8; 4]], out: &mut Vec<u8>) {
    let len = px.len();
    let planes: Vec<u8> = (0..4).flat_map(|c| px.iter().map(move |p| p[c])).collect();
    write_planes(&planes, len, out);
}

/// Encodes one row of RGB `f32` triples with [`encode_pixel`] and appends it as RADIANCE
/// writes it. `planes` is scratch space, reused across rows so that a row costs no allocation.
pub(crate) fn write_row(row: &[f32], planes: &mut Vec<u8>, out: &mut Vec<u8>) {
    let len = row.len() / 3;
    planes.clear();
    planes.resize(4 * len, 0);
    // Component-major, so the run search below reads contiguous bytes.
    let (r, rest) = planes.split_at_mut(len);
    let (g, rest) = rest.split_at_mut(len);
    let (b, e) = rest.split_at_mut(len);
    for ((((c, r), g), b), e) in row.chunks_exact(3).zip(r).zip(g).zip(b).zip(e) {
        [*r, *g, *b, *e] = encode_pixel([c[0], c[1], c[2]]);
    }
    write_planes(planes, len, out);
}

/// Where the next run of at least [`MIN_RUN`] equal bytes at or after `from` starts, and its
/// length (at most 127); `(plane.len(), 0)` if there is none.
///
/// RADIANCE steps from run to run (`fwritecolrs`); the first run of [`MIN_RUN`] or more that
/// this meets is where the first window of [`MIN_RUN`] equal bytes starts, which is found here
/// by a plain scan instead of one run measurement per position (a test compares the two).
#[inline]
fn next_run(plane: &[u8], from: usize) -> (usize, usize) {
    // `same` counts the equal neighbours in a row: MIN_RUN − 1 of them make a run.
    let mut same = 0;
    let pairs = plane[from..].iter().zip(&plane[from + 1..]);
    for (k, (a, b)) in pairs.enumerate() {
        // Without a branch on the comparison: in literal data it is unpredictable.
        same = (same + 1) * usize::from(a == b);
        if same == MIN_RUN - 1 {
            // Pair k ends at from + k + 1, the run's last byte so far.
            let beg = from + k + 2 - MIN_RUN;
            let end = plane.len().min(beg + 127);
            return (beg, plane[beg..end].iter().take_while(|&&x| x == *a).count());
        }
    }
    (plane.len(), 0)
}

/// Appends a scanline of `len` pixels given as four component planes of `len` bytes each.
fn write_planes(planes: &[u8], len: usize, out: &mut Vec<u8>) {
    if !NEW_RLE_LENGTHS.contains(&len) {
        let (r, rest) = planes.split_at(len);
        let (g, rest) = rest.split_at(len);
        let (b, e) = rest.split_at(len);
        for (((&r, &g), &b), &e) in r.iter().zip(g).zip(b).zip(e) {
            out.extend([r, g, b, e]);
        }
        return;
    }
    out.extend([2, 2, high_byte(len), low_byte(len)]);
    for plane in planes.chunks_exact(len) {
        let mut j = 0;
        while j < len {
            // The next run worth encoding; everything before it goes out as literals.
            let (beg, run) = next_run(plane, j);
            while j < beg {
                let n = (beg - j).min(128);
                out.push(low_byte(n));
                out.extend_from_slice(&plane[j..j + n]);
                j += n;
            }
            if run >= MIN_RUN {
                out.extend([low_byte(128 + run), plane[beg]]);
                j = beg + run;
            }
        }
    }
}

#[inline]
fn high_byte(v: usize) -> u8 {
    u8::try_from((v >> 8) & 0xff).unwrap_or(0)
}

#[inline]
fn low_byte(v: usize) -> u8 {
    u8::try_from(v & 0xff).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_follows_radiance_convention() {
        assert_eq!(decode_pixel([0, 0, 0, 0]), [0.0; 3], "exponent 0 is black");
        assert_eq!(
            decode_pixel([128, 0, 255, 129]),
            [1.003_906_3, 0.003_906_25, 1.996_093_8],
            "e=129"
        );
        assert_eq!(decode_pixel([128, 128, 128, 128]), [0.501_953_1; 3], "e=128");
    }

    /// RADIANCE's `setcolr` in double precision, as the writer computed it before.
    fn encode_pixel_f64(rgb: [f32; 3]) -> [u8; 4] {
        let c = rgb.map(|v| if v.is_finite() && v > 0.0 { f64::from(v) } else { 0.0 });
        let max = c[0].max(c[1]).max(c[2]);
        if max <= 1e-32 {
            return [0; 4];
        }
        let e = i32::try_from((max.to_bits() >> 52) & 0x7ff).unwrap_or(0) - 1022;
        let Ok(exponent) = u8::try_from(e + 128) else {
            return [255; 4];
        };
        let scale = 2f64.powi(8 - e);
        #[expect(clippy::cast_possible_truncation, reason = "in [0, 256)")]
        let m = c.map(|v| (v * scale) as u8);
        [m[0], m[1], m[2], exponent]
    }

    #[test]
    fn f32_encoding_equals_double_precision() {
        let mut v = f32::from_bits(1);
        while v.is_finite() {
            for rgb in [[v, v * 0.3, v * 0.007], [v * 0.5, v, 1e-38], [1.0, 0.99, v], [v, 0.0, -v]]
            {
                assert_eq!(encode_pixel(rgb), encode_pixel_f64(rgb), "{rgb:?}");
            }
            v = f32::from_bits(v.to_bits() + 7919);
        }
        for rgb in
            [[f32::MAX; 3], [f32::MIN_POSITIVE; 3], [1e-32, 2e-32, 0.0], [f32::NAN, 1.0, 2.0]]
        {
            assert_eq!(encode_pixel(rgb), encode_pixel_f64(rgb), "{rgb:?}");
        }
    }

    #[test]
    fn encode_matches_setcolr() {
        assert_eq!(encode_pixel([1.0, 0.0, 0.5]), [128, 0, 64, 129], "1.0 → 0.5·2^1");
        assert_eq!(encode_pixel([0.0; 3]), [0; 4], "black");
        assert_eq!(encode_pixel([1e-33, 0.0, 0.0]), [0; 4], "below RADIANCE's 1e-32 floor");
        assert_eq!(encode_pixel([f32::NAN, -1.0, f32::INFINITY]), [0; 4], "non-finite/negative");
        assert_eq!(encode_pixel([f32::MAX, 1.0, 0.0]), [255; 4], "saturates beyond 2^127");
        let p = encode_pixel([3.0e5, 2.0, 1.0e-3]);
        let back = decode_pixel(p);
        assert!(
            (back[0] / 3.0e5 - 1.0).abs() < 1.0 / 256.0,
            "max component within 1/256: {back:?}"
        );
    }

    #[test]
    fn relative_error_of_largest_component_is_bounded() {
        let mut v = 1e-30_f32;
        while v < 1e37 {
            let back = decode_pixel(encode_pixel([v, v * 0.3, 0.0]))[0];
            assert!((back / v - 1.0).abs() <= 0.5 / 128.0 + 1e-7, "{v} → {back}");
            v *= 1.37;
        }
    }

    fn roundtrip(px: &[[u8; 4]]) -> Vec<u8> {
        let mut enc = Vec::new();
        write_scanline(px, &mut enc);
        let mut dst = vec![0u8; px.len() * 4];
        let mut planar = dst.clone();
        read_scanline(&mut enc.as_slice(), &mut dst, None, &mut planar).expect("decodes");
        dst
    }

    #[test]
    fn rle_round_trips_runs_and_literals() {
        let mut px: Vec<[u8; 4]> = (0..300u32)
            .map(|i| [low_byte(i as usize), 7, low_byte((i / 50) as usize), 130])
            .collect();
        px.extend(std::iter::repeat_n([9, 9, 9, 9], 400));
        px.extend([[1, 2, 3, 4], [1, 2, 3, 4], [5, 6, 7, 8]]);
        let flat: Vec<u8> = px.iter().flatten().copied().collect();
        assert_eq!(roundtrip(&px), flat, "new RLE");
        assert_eq!(roundtrip(&px[..5]), flat[..20], "short scanline is flat");
        let mut enc = Vec::new();
        write_scanline(&px, &mut enc);
        assert!(enc.len() < flat.len() / 2, "runs compress: {} vs {}", enc.len(), flat.len());
    }

    #[test]
    fn old_style_repeats_multiply() {
        // pixel, repeat 2, repeat 1 (·256) → 1 + 2 + 256 pixels.
        let data = [10, 20, 30, 130, 1, 1, 1, 2, 1, 1, 1, 1];
        let mut dst = vec![0u8; 259 * 4];
        read_scanline(&mut &data[..], &mut dst, None, &mut [0; 259 * 4]).expect("decodes");
        assert!(dst.chunks(4).all(|p| p == [10, 20, 30, 130]), "all copies");
        let mut short = vec![0u8; 258 * 4];
        assert!(
            matches!(
                read_scanline(&mut &data[..], &mut short, None, &mut [0; 258 * 4]),
                Err(ScanError::Corrupt(_))
            ),
            "overrun is corrupt"
        );
    }

    #[test]
    fn bad_rle_is_reported() {
        let mut dst = vec![0u8; 10 * 4];
        let wrong_len = [2, 2, 0, 9];
        assert!(
            matches!(
                read_scanline(&mut &wrong_len[..], &mut dst, None, &mut [0; 40]),
                Err(ScanError::Corrupt(_))
            ),
            "length"
        );
        let overrun = [2, 2, 0, 10, 128 + 11, 5];
        assert!(
            matches!(
                read_scanline(&mut &overrun[..], &mut dst, None, &mut [0; 40]),
                Err(ScanError::Corrupt(_))
            ),
            "overrun"
        );
        let cut = [2, 2, 0, 10, 128 + 10];
        assert!(
            matches!(
                read_scanline(&mut &cut[..], &mut dst, None, &mut [0; 40]),
                Err(ScanError::Truncated)
            ),
            "truncated"
        );
        let repeat_first = [1, 1, 1, 3];
        assert!(
            matches!(
                read_scanline(&mut &repeat_first[..], &mut dst, None, &mut [0; 40]),
                Err(ScanError::Corrupt(_))
            ),
            "repeat with nothing before"
        );
    }

    /// What `read_scanline` makes of `data`: bytes consumed and the last pixel, or the error.
    fn by_reading(
        data: &[u8],
        len: usize,
        prev: Option<[u8; 4]>,
    ) -> Result<(usize, [u8; 4]), String> {
        let mut rest = data;
        let mut dst = vec![0u8; len * 4];
        let mut planar = dst.clone();
        match read_scanline(&mut rest, &mut dst, prev, &mut planar) {
            Ok(()) => {
                let last = [dst[4 * len - 4], dst[4 * len - 3], dst[4 * len - 2], dst[4 * len - 1]];
                Ok((data.len() - rest.len(), last))
            }
            Err(e) => Err(format!("{e:?}")),
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(4000))]
        /// The skip pass agrees with the decoder on every input: the same length and last
        /// pixel for a good scanline, the same error for a bad one.
        #[test]
        fn skipping_agrees_with_reading(
            len in 1usize..40,
            marker in proptest::bool::ANY,
            body in proptest::collection::vec(
                proptest::prop_oneof![proptest::num::u8::ANY, 0u8..4, 126u8..=136],
                0..400,
            ),
            prev in proptest::option::of(proptest::array::uniform4(proptest::num::u8::ANY)),
        ) {
            let mut data = if marker { vec![2, 2, 0, low_byte(len)] } else { Vec::new() };
            data.extend(body);
            let skipped = skip_scanline(&data, len, prev).map_err(|e| format!("{e:?}"));
            proptest::prop_assert_eq!(skipped, by_reading(&data, len, prev), "len {}", len);
        }
    }

    use proptest::strategy::Strategy as _;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// The same on real encoded scanlines (runs and literals), damaged by a changed byte and
        /// a cut.
        #[test]
        fn skipping_agrees_with_reading_damaged_lines(
            // Even values only: a flat pixel 1, 1, 1, n would read as an old-style repeat.
            px in proptest::collection::vec(proptest::array::uniform4((0u8..3).prop_map(|v| 2 * v)), 1..300),
            at in proptest::num::usize::ANY,
            to in proptest::num::u8::ANY,
            cut in proptest::num::usize::ANY,
        ) {
            let mut data = Vec::new();
            write_scanline(&px, &mut data);
            let intact = by_reading(&data, px.len(), None);
            proptest::prop_assert!(intact.is_ok(), "intact line decodes: {:?}", intact);
            proptest::prop_assert_eq!(skip_scanline(&data, px.len(), None).map_err(|e| format!("{e:?}")), intact, "intact");
            let i = at % data.len();
            data[i] = to;
            data.truncate(data.len() - cut % (data.len() / 4 + 1));
            let skipped = skip_scanline(&data, px.len(), None).map_err(|e| format!("{e:?}"));
            proptest::prop_assert_eq!(skipped, by_reading(&data, px.len(), None), "damaged");
        }
    }

    /// RADIANCE's search: measure the run at each step, move past it if it is too short.
    fn next_run_by_steps(plane: &[u8], from: usize) -> (usize, usize) {
        let run_at = |k: usize| {
            plane[k..plane.len().min(k + 127)].iter().take_while(|&&b| b == plane[k]).count()
        };
        let mut beg = from;
        while beg < plane.len() {
            let run = run_at(beg);
            if run >= MIN_RUN {
                return (beg, run);
            }
            beg += run;
        }
        (plane.len(), 0)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
        #[test]
        fn run_search_matches_radiance_stepping(
            plane in proptest::collection::vec(0u8..3, 1..400),
            from in proptest::num::usize::ANY,
        ) {
            let from = from % plane.len();
            let found = next_run(&plane, from);
            let expected = next_run_by_steps(&plane, from);
            // Without a run both end at the plane's end; the run length then does not matter.
            proptest::prop_assert_eq!(found.0, expected.0, "start");
            if found.0 < plane.len() {
                proptest::prop_assert_eq!(found.1, expected.1, "length");
            }
        }
    }

    #[test]
    fn skipping_finds_encoded_scanlines() {
        let px: Vec<[u8; 4]> = (0..300u32).map(|i| [low_byte(i as usize / 7), 7, 1, 130]).collect();
        let mut enc = Vec::new();
        write_scanline(&px, &mut enc);
        let end = enc.len();
        enc.extend([9, 9, 9]);
        assert_eq!(skip_scanline(&enc, 300, None).ok(), Some((end, px[299])), "RLE line");
        assert!(
            matches!(skip_scanline(&enc[..end - 1], 300, None), Err(ScanError::Truncated)),
            "cut short"
        );
    }
}
