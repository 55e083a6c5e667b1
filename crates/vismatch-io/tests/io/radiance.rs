//! RADIANCE reading and writing: round trips, orientations, encodings, header handling.

use ndarray::Array3;
use vismatch_io::{
    read_picture, read_radiance, write_picture, write_radiance, ColorEncoding, IoError, Limits,
    OutputFormat, PictureFormat, Primaries, WriteOptions,
};

use crate::common::{byte, hdr_file, new_rle_literals, ramp, rgbe_close};

fn read(bytes: &[u8]) -> Result<vismatch_io::HdrPicture, IoError> {
    read_radiance(bytes, &Limits::default())
}

/// The RGBE pixel whose red channel decodes to `idx + 0.5` (exponent 136 → scale 1).
fn marker(idx: usize) -> [u8; 4] {
    [byte(idx), 0, 0, 136]
}

#[test]
fn round_trip_within_rgbe_precision() {
    // Widths below, inside and above the new-RLE range 8..=32767 (flat outside it).
    for (h, w) in [(3, 1), (2, 7), (5, 8), (17, 100), (2, 32_767), (1, 32_768), (1, 40_000)] {
        let pic = ramp(h, w);
        let mut bytes = Vec::new();
        write_radiance(&mut bytes, pic.view(), &WriteOptions::default()).expect("writes");
        let back = read(&bytes).expect("reads");
        assert_eq!(back.pixels.dim(), (h, w, 3), "shape for {h}x{w}");
        assert!(rgbe_close(&pic, &back.pixels), "{h}x{w}: RGBE precision");
        assert_eq!(back.info.format, PictureFormat::RadianceRgbe, "format");
    }
}

#[test]
fn writes_rle_for_rle_widths_and_flat_otherwise() {
    let opts = WriteOptions::default();
    let flat_pic = Array3::from_elem((2, 7, 3), 1.0f32);
    let mut bytes = Vec::new();
    write_radiance(&mut bytes, flat_pic.view(), &opts).expect("writes");
    let res = b"-Y 2 +X 7\n";
    let start = bytes.windows(res.len()).position(|w| w == res).expect("standard resolution line")
        + res.len();
    assert_eq!(bytes.len(), start + 2 * 7 * 4, "flat: 4 bytes a pixel");

    let rle_pic = Array3::from_elem((2, 300, 3), 1.0f32);
    let mut bytes = Vec::new();
    write_radiance(&mut bytes, rle_pic.view(), &opts).expect("writes");
    let text = String::from_utf8_lossy(&bytes[..47]).into_owned();
    assert!(
        text.starts_with("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 300\n"),
        "header: {text:?}"
    );
    // A constant scanline of 300: the marker, then runs of 127, 127 and 46 for each component
    // of 1.0 = (128, 128, 128, 129).
    let mut line = vec![2, 2, 1, 44];
    for v in [128, 128, 128, 129] {
        line.extend([128 + 127, v, 128 + 127, v, 128 + 46, v]);
    }
    assert_eq!(&bytes[47..], [line.clone(), line].concat(), "two RLE scanlines");
}

/// Pixel (row from top, column from left) of a `w`×`h` picture gets marker `row·w + col + 1`;
/// the file stores them in the order its resolution line says, in RADIANCE's coordinates
/// (x from the left, y from the bottom).
fn oriented_file(resolution: &str, w: usize, h: usize, rle: bool) -> Vec<u8> {
    let t: Vec<&str> = resolution.split_whitespace().collect();
    let (major, minor) = (t[0], t[2]);
    let (scans, scan_len) = if major.ends_with('Y') { (h, w) } else { (w, h) };
    let mut body = Vec::new();
    for k in 0..scans {
        let line: Vec<[u8; 4]> = (0..scan_len)
            .map(|i| {
                let along = |sign: &str, n: usize, pos: usize| {
                    if sign.starts_with('-') {
                        n - 1 - pos
                    } else {
                        pos
                    }
                };
                let (x, y) = if major.ends_with('Y') {
                    (along(minor, w, i), along(major, h, k))
                } else {
                    (along(major, w, k), along(minor, h, i))
                };
                let row = h - 1 - y;
                marker(row * w + x + 1)
            })
            .collect();
        if rle {
            body.extend(new_rle_literals(&line));
        } else {
            body.extend(line.iter().flatten());
        }
    }
    hdr_file(
        &["FORMAT=32-bit_rle_rgbe"],
        &resolution.replace('W', &w.to_string()).replace('H', &h.to_string()),
        &body,
    )
}

#[test]
fn all_eight_orientations_come_out_top_left_first() {
    let orientations = [
        "-Y H +X W",
        "-Y H -X W",
        "+Y H +X W",
        "+Y H -X W",
        "+X W +Y H",
        "+X W -Y H",
        "-X W +Y H",
        "-X W -Y H",
    ];
    // 3×2 (flat scanlines) and 9×10 (new RLE for both scanline lengths).
    for (w, h, rle) in [(3, 2, false), (9, 10, true)] {
        for o in orientations {
            let pic = read(&oriented_file(o, w, h, rle)).unwrap_or_else(|e| panic!("{o}: {e}"));
            assert_eq!((pic.width(), pic.height()), (w, h), "{o}: size");
            for row in 0..h {
                for col in 0..w {
                    let want = (row * w + col + 1) as f32 + 0.5;
                    assert_eq!(
                        pic.pixels[[row, col, 0]],
                        want,
                        "{o} ({w}x{h}): pixel at row {row} col {col}"
                    );
                }
            }
        }
    }
}

#[test]
fn old_style_rle_and_mixed_scanlines() {
    // Width 300: scanline 0 is old RLE (a pixel, a repeat of 43, then ×256 for 256 more),
    // scanline 1 is new RLE, scanline 2 is old RLE starting with a repeat of the pixel before
    // it (the end of scanline 1) and continuing flat.
    let w = 300;
    let mut body = vec![10, 20, 30, 130, 1, 1, 1, 43, 1, 1, 1, 1];
    let line1: Vec<[u8; 4]> = (0..w).map(|i| marker(i % 200)).collect();
    body.extend(new_rle_literals(&line1));
    body.extend([1, 1, 1, 150]);
    for i in 0..150 {
        body.extend(marker(i));
    }
    let pic = read(&hdr_file(&[], "-Y 3 +X 300", &body)).expect("reads");
    let decoded = |p: [u8; 4]| vismatch_io_decode(p);
    for c in 0..w {
        assert_eq!(pic.pixels[[0, c, 1]], decoded([10, 20, 30, 130])[1], "row 0 col {c}");
        assert_eq!(pic.pixels[[1, c, 0]], (c % 200) as f32 + 0.5, "row 1 col {c}");
        let want = if c < 150 { ((w - 1) % 200) as f32 + 0.5 } else { (c - 150) as f32 + 0.5 };
        assert_eq!(pic.pixels[[2, c, 0]], want, "row 2 col {c}");
    }
}

/// RADIANCE's decoding, written out independently for the test.
#[expect(clippy::cast_possible_truncation, reason = "test oracle rounds to f32 like the reader")]
fn vismatch_io_decode(p: [u8; 4]) -> [f32; 3] {
    let f = 2f64.powi(i32::from(p[3]) - 136);
    [p[0], p[1], p[2]].map(|m| ((f64::from(m) + 0.5) * f) as f32)
}

#[test]
fn stored_values_follow_radiance_convention() {
    let body: Vec<u8> =
        [[0, 0, 0, 0], [128, 64, 0, 129], [255, 1, 2, 200]].into_iter().flatten().collect();
    let pic = read(&hdr_file(&[], "-Y 1 +X 3", &body)).expect("reads");
    assert_eq!(
        pic.pixels.iter().copied().collect::<Vec<f32>>(),
        {
            let v: Vec<f32> = [
                [0.0; 3],
                vismatch_io_decode([128, 64, 0, 129]),
                vismatch_io_decode([255, 1, 2, 200]),
            ]
            .into_iter()
            .flatten()
            .collect();
            v
        },
        "(m + 0.5)·2^(e−136), e = 0 black"
    );
}

#[test]
fn exposure_lines_multiply_and_header_is_kept() {
    let header = [
        "rpict -vf view.vf -x 4 -y 2 scene.oct",
        "SOFTWARE= RADIANCE 5.4",
        "EXPOSURE=2",
        "VIEW= -vtv -vp 0 0 0 -vh 40",
        "pfilt -e 1.5",
        "EXPOSURE=1.5",
        "VIEW= -vh 60",
        "FORMAT=32-bit_rle_rgbe",
        "PRIMARIES= 0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329",
        "COLORCORR= 1 0.5 2",
        "PIXASPECT= 1.25",
    ];
    let pic = read(&hdr_file(&header, "-Y 1 +X 1", &[128, 128, 128, 129])).expect("reads");
    let info = &pic.info;
    assert_eq!(info.exposure, 3.0, "2 × 1.5");
    assert_eq!(info.view.as_deref(), Some("-vtv -vp 0 0 0 -vh 40 -vh 60"), "views in order");
    assert_eq!(info.primaries, Some(Primaries::SRGB), "primaries");
    assert_eq!(info.color_correction, [1.0, 0.5, 2.0], "colorcorr");
    assert_eq!(info.pixel_aspect, 1.25, "aspect");
    assert_eq!(
        info.other_lines,
        ["rpict -vf view.vf -x 4 -y 2 scene.oct", "SOFTWARE= RADIANCE 5.4", "pfilt -e 1.5"],
        "everything else, in order"
    );
    assert_eq!(pic.pixels[[0, 0, 0]], 1.003_906_3, "values are raw, exposure not divided out");
}

#[test]
fn header_echo_round_trips() {
    let opts = WriteOptions {
        header_lines: vec![
            "rpict -x 4 -y 2 scene.oct".into(),
            "EXPOSURE=4".into(),
            "vismatch --display-max 100".into(),
        ],
        primaries: Some(Primaries::RADIANCE),
        ..WriteOptions::default()
    };
    let mut bytes = Vec::new();
    write_radiance(&mut bytes, ramp(2, 4).view(), &opts).expect("writes");
    let back = read(&bytes).expect("reads");
    assert_eq!(
        back.info.other_lines,
        ["rpict -x 4 -y 2 scene.oct", "vismatch --display-max 100"],
        "echo"
    );
    assert_eq!(back.info.exposure, 4.0, "exposure line echoed");
    assert_eq!(back.info.primaries, Some(Primaries::RADIANCE), "primaries survive exactly");

    // Echo the read header into a second file: the same header comes back.
    let again =
        WriteOptions { header_lines: back.info.other_lines.clone(), ..WriteOptions::default() };
    let mut bytes2 = Vec::new();
    write_radiance(&mut bytes2, back.pixels.view(), &again).expect("writes");
    assert_eq!(
        read(&bytes2).expect("reads").info.other_lines,
        back.info.other_lines,
        "second echo"
    );
}

#[test]
fn xyze_encoding_round_trips() {
    let opts = WriteOptions { encoding: ColorEncoding::Xyz, ..WriteOptions::default() };
    let mut bytes = Vec::new();
    write_radiance(&mut bytes, ramp(3, 9).view(), &opts).expect("writes");
    assert!(String::from_utf8_lossy(&bytes).contains("FORMAT=32-bit_rle_xyze\n"), "format line");
    let back = read(&bytes).expect("reads");
    assert_eq!(back.info.format, PictureFormat::RadianceXyze, "format");
    assert_eq!(back.info.encoding, ColorEncoding::Xyz, "encoding");
    assert!(rgbe_close(&ramp(3, 9), &back.pixels), "values");
}

#[test]
fn bad_header_lines_are_refused() {
    for line in ["", "two\nlines", "FORMAT=32-bit_rle_xyze", "\r"] {
        let opts = WriteOptions { header_lines: vec![line.to_owned()], ..WriteOptions::default() };
        let mut bytes = Vec::new();
        let err = write_radiance(&mut bytes, ramp(1, 1).view(), &opts).expect_err("refused");
        assert!(matches!(err, IoError::InvalidArgument(_)), "{line:?}: {err}");
    }
}

#[test]
fn negative_and_non_finite_values_are_written_as_zero() {
    let mut pic = Array3::from_elem((1, 4, 3), 2.0f32);
    pic[[0, 0, 0]] = -1.0;
    pic[[0, 1, 1]] = f32::NAN;
    pic[[0, 2, 2]] = f32::INFINITY;
    let mut bytes = Vec::new();
    write_radiance(&mut bytes, pic.view(), &WriteOptions::default()).expect("writes");
    let back = read(&bytes).expect("reads").pixels;
    assert!(back.iter().all(|v| v.is_finite() && *v >= 0.0), "finite and non-negative");
    assert!(
        back[[0, 0, 0]] < 0.01 && back[[0, 1, 1]] < 0.01 && back[[0, 2, 2]] < 0.01,
        "zeroed: {back:?}"
    );
    assert!((back[[0, 3, 0]] - 2.0).abs() < 0.02, "others kept");
}

#[test]
fn reads_exactly_the_picture_from_a_stream() {
    let mut bytes = Vec::new();
    write_radiance(&mut bytes, ramp(4, 10).view(), &WriteOptions::default()).expect("writes");
    bytes.extend_from_slice(b"TRAILER");
    let mut cursor = std::io::Cursor::new(bytes);
    read_radiance(&mut cursor, &Limits::default()).expect("reads");
    let pos = usize::try_from(cursor.position()).expect("small");
    assert_eq!(&cursor.get_ref()[pos..], b"TRAILER", "stops after the last scanline");
}

#[test]
fn file_round_trip_and_detection_by_content() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["a.hdr", "a.pic", "misnamed.exr"] {
        let path = dir.path().join(name);
        let mut bytes = Vec::new();
        write_radiance(&mut bytes, ramp(5, 12).view(), &WriteOptions::default()).expect("writes");
        std::fs::write(&path, bytes).expect("saves");
        let pic = read_picture(&path, &Limits::default()).expect("detected by content");
        assert_eq!(pic.info.format, PictureFormat::RadianceRgbe, "{name}");
    }
    let path = dir.path().join("w.hdr");
    write_picture(&path, ramp(6, 20).view(), OutputFormat::Radiance, &WriteOptions::default())
        .expect("writes");
    let pic = read_picture(&path, &Limits::default()).expect("reads");
    assert!(rgbe_close(&ramp(6, 20), &pic.pixels), "write_picture round trip");
}

#[test]
fn crlf_headers_are_accepted() {
    let mut bytes =
        b"#?RADIANCE\r\nEXPOSURE=2\r\nFORMAT=32-bit_rle_rgbe\r\n\r\n-Y 1 +X 1\r\n".to_vec();
    bytes.extend([128, 128, 128, 129]);
    let pic = read(&bytes).expect("reads");
    assert_eq!(pic.info.exposure, 2.0, "exposure");
    assert!(pic.info.other_lines.is_empty(), "no stray lines");
}
