//! PNG, JPEG and TIFF: exact sRGB code values, bit depths, colour-space chunks.

use std::path::Path;

use ndarray::Array3;
use vismatch_io::{
    srgb_encode, write_picture, IoError, OutputFormat, PngCompression, WriteOptions,
};

/// Linear inputs and their sRGB codes, from IEC 61966-2-1 evaluated independently (Python,
/// f64): round(encode(x) · 255) and round(encode(x) · 65535).
const KNOWN: [(f32, u8, u16); 8] = [
    (0.0, 0, 0),
    (1.0, 255, 65535),
    (0.5, 188, 48192),
    (0.2, 124, 31754),
    (0.001, 3, 847),
    (0.018, 36, 9360),
    (-0.5, 0, 0),
    (4.0, 255, 65535),
];

/// One row holding the known values, each as a grey pixel, plus NaN.
fn known_row() -> Array3<f32> {
    let mut v: Vec<f32> = KNOWN.iter().map(|k| k.0).collect();
    v.push(f32::NAN);
    Array3::from_shape_fn((1, v.len(), 3), |(_, c, _)| v[c])
}

fn expected_8() -> Vec<u8> {
    KNOWN.iter().map(|k| k.1).chain([0]).flat_map(|c| [c; 3]).collect()
}

fn expected_16() -> Vec<u16> {
    KNOWN.iter().map(|k| k.2).chain([0]).flat_map(|c| [c; 3]).collect()
}

fn save(dir: &Path, name: &str, format: OutputFormat, depth: Option<u8>) -> std::path::PathBuf {
    let path = dir.join(name);
    let opts = WriteOptions { depth, ..WriteOptions::default() };
    write_picture(&path, known_row().view(), format, &opts).expect("writes");
    path
}

/// The code an independent evaluation of [`srgb_encode`] gives.
#[expect(clippy::cast_possible_truncation, reason = "test oracle: the value is in [0, max]")]
fn oracle(x: f32, max: f64) -> u16 {
    (f64::from(srgb_encode(x)) * max).round() as u16
}

#[test]
fn known_values_have_known_codes() {
    for (x, c8, c16) in KNOWN {
        assert_eq!(oracle(x, 255.0), u16::from(c8), "8-bit transfer function at {x}");
        assert_eq!(oracle(x, 65535.0), c16, "16-bit transfer function at {x}");
    }
}

#[test]
fn png_compression_settings_change_the_size_not_the_pixels() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A textured picture, so that the settings compress it differently.
    let pixels = Array3::from_shape_fn((64, 200, 3), |(r, c, ch)| {
        let t = (r * 200 + c) as f32;
        0.5 * (1.0 + (t * 0.011 + ch as f32).sin()) * ((r % 7) as f32 / 7.0)
    });
    let mut seen = Vec::new();
    for png_compression in [PngCompression::Fast, PngCompression::Balanced, PngCompression::Best] {
        let path = dir.path().join(format!("{png_compression:?}.png"));
        let opts = WriteOptions { png_compression, ..WriteOptions::default() };
        write_picture(&path, pixels.view(), OutputFormat::Png, &opts).expect("writes");
        let size = std::fs::metadata(&path).expect("written").len();
        let decoded = image::open(&path).expect("decodes").into_rgb8().into_raw();
        seen.push((png_compression, size, decoded));
    }
    for (setting, _, decoded) in &seen[1..] {
        assert!(decoded == &seen[0].2, "{setting:?} decodes to the same pixels as Fast");
    }
    let sizes: Vec<u64> = seen.iter().map(|s| s.1).collect();
    assert!(sizes[1] < sizes[0] && sizes[2] <= sizes[1], "more effort, smaller file: {sizes:?}");
}

#[test]
fn png_8_and_16_bit_carry_exact_codes_and_srgb_chunks() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (depth, name) in [(None, "a.png"), (Some(8), "b.png"), (Some(16), "c.png")] {
        let path = save(dir.path(), name, OutputFormat::Png, depth);
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).expect("open")));
        let mut reader = decoder.read_info().expect("png header");
        let info = reader.info();
        assert!(info.srgb.is_some(), "{name}: sRGB chunk");
        assert!(info.gamma().is_some(), "{name}: gAMA chunk");
        let bits = info.bit_depth;
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let frame = reader.next_frame(&mut buf).expect("pixels");
        let data = &buf[..frame.buffer_size()];
        if depth == Some(16) {
            assert_eq!(bits, png::BitDepth::Sixteen, "depth");
            let codes: Vec<u16> =
                data.chunks(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect();
            assert_eq!(codes, expected_16(), "16-bit codes");
        } else {
            assert_eq!(bits, png::BitDepth::Eight, "depth");
            assert_eq!(data, expected_8(), "8-bit codes");
        }
    }
}

#[test]
fn tiff_16_default_and_8_bit_exact() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = save(dir.path(), "a.tif", OutputFormat::Tiff, None);
    let img = image::open(&path).expect("decodes");
    assert_eq!(img.color(), image::ColorType::Rgb16, "16 bits by default");
    assert_eq!(img.to_rgb16().into_raw(), expected_16(), "16-bit codes");
    let path = save(dir.path(), "b.tiff", OutputFormat::Tiff, Some(8));
    let img = image::open(&path).expect("decodes");
    assert_eq!(img.color(), image::ColorType::Rgb8, "8 bits on request");
    assert_eq!(img.to_rgb8().into_raw(), expected_8(), "8-bit codes");
}

#[test]
fn jpeg_is_close_to_the_codes() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Flat 16×16 blocks so that JPEG's DCT reproduces them closely.
    let pic = Array3::from_shape_fn((16, 64, 3), |(_, c, ch)| {
        [0.5f32, 0.2, 0.018, 1.0][c / 16] * [1.0, 0.9, 0.8][ch]
    });
    let path = dir.path().join("x.jpg");
    write_picture(&path, pic.view(), OutputFormat::Jpeg, &WriteOptions::default()).expect("writes");
    let img = image::open(&path).expect("decodes").to_rgb8();
    for (i, lin) in [0.5f32, 0.2, 0.018, 1.0].into_iter().enumerate() {
        let want = f32::from(oracle(lin * 0.9, 255.0));
        let got = f32::from(img.get_pixel(u32::try_from(i * 16 + 8).expect("small"), 8)[1]);
        assert!((got - want).abs() <= 3.0, "block {i}: {got} vs {want}");
    }
}

#[test]
fn invalid_options_are_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let pic = known_row();
    let cases = [
        (OutputFormat::Png, WriteOptions { depth: Some(12), ..WriteOptions::default() }),
        (OutputFormat::Tiff, WriteOptions { depth: Some(32), ..WriteOptions::default() }),
        (OutputFormat::Jpeg, WriteOptions { jpeg_quality: 0, ..WriteOptions::default() }),
        (OutputFormat::Jpeg, WriteOptions { jpeg_quality: 101, ..WriteOptions::default() }),
    ];
    for (format, opts) in cases {
        let path = dir.path().join("never");
        let err = write_picture(&path, pic.view(), format, &opts).expect_err("refused");
        assert!(matches!(err, IoError::InvalidArgument(_)), "{format:?}: {err}");
        assert!(!path.exists(), "nothing written");
    }
    // Depth is ignored for formats without a choice.
    let opts = WriteOptions { depth: Some(16), ..WriteOptions::default() };
    write_picture(&dir.path().join("x.jpg"), pic.view(), OutputFormat::Jpeg, &opts)
        .expect("jpeg ignores depth");
    let bad_shape = Array3::<f32>::zeros((2, 2, 4));
    let err = write_picture(
        &dir.path().join("y.png"),
        bad_shape.view(),
        OutputFormat::Png,
        &WriteOptions::default(),
    )
    .expect_err("4 channels");
    assert!(matches!(err, IoError::InvalidArgument(_)), "{err}");
    let empty = Array3::<f32>::zeros((0, 2, 3));
    assert!(
        write_picture(
            &dir.path().join("z.pfm"),
            empty.view(),
            OutputFormat::Pfm,
            &WriteOptions::default()
        )
        .is_err(),
        "empty"
    );
}

#[test]
fn non_standard_layouts_are_written_correctly() {
    // A transposed view: the writer must not assume row-major memory.
    let dir = tempfile::tempdir().expect("tempdir");
    let base = Array3::from_shape_fn((3, 2, 3), |(r, c, _)| (r * 2 + c) as f32 / 5.0);
    let t = base.view().permuted_axes([1, 0, 2]);
    let path = dir.path().join("t.png");
    write_picture(&path, t, OutputFormat::Png, &WriteOptions::default()).expect("writes");
    let img = image::open(&path).expect("decodes").to_rgb8();
    assert_eq!(img.dimensions(), (3, 2), "transposed size");
    for r in 0..2u32 {
        for c in 0..3u32 {
            let lin = (c * 2 + r) as f32 / 5.0;
            assert_eq!(u16::from(img.get_pixel(c, r)[0]), oracle(lin, 255.0), "at {r},{c}");
        }
    }
}

#[test]
fn output_format_from_extension() {
    let cases = [
        ("a.png", Some(OutputFormat::Png)),
        ("a.JPG", Some(OutputFormat::Jpeg)),
        ("a.jpeg", Some(OutputFormat::Jpeg)),
        ("a.TIF", Some(OutputFormat::Tiff)),
        ("a.tiff", Some(OutputFormat::Tiff)),
        ("a.hdr", Some(OutputFormat::Radiance)),
        ("a.Pic", Some(OutputFormat::Radiance)),
        ("a.exr", Some(OutputFormat::Exr)),
        ("a.pfm", Some(OutputFormat::Pfm)),
        ("a.bmp", None),
        ("noext", None),
    ];
    for (name, want) in cases {
        assert_eq!(OutputFormat::from_path(Path::new(name)), want, "{name}");
    }
    assert!(
        OutputFormat::Exr.is_hdr() && OutputFormat::Radiance.is_hdr() && OutputFormat::Pfm.is_hdr(),
        "hdr"
    );
    assert!(
        !OutputFormat::Png.is_hdr() && !OutputFormat::Jpeg.is_hdr() && !OutputFormat::Tiff.is_hdr(),
        "ldr"
    );
}

#[test]
fn png_in_several_bands_decodes_to_the_tiff_pixels() {
    // 1100 x 700 pixels: 2.3 MB of 8-bit data, 4.6 MB of 16-bit, several of the PNG
    // writer's parallel bands; flat areas, ramps and noise, values past 1 and below 0.
    let dir = tempfile::tempdir().expect("tempdir");
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let pixels = Array3::from_shape_fn((700, 1100, 3), |(r, c, ch)| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        match (r / 100 + c / 150) % 4 {
            0 => 0.25,
            1 => (x >> 40) as f32 / (1u64 << 23) as f32 - 0.2,
            _ => (r * 1100 + c) as f32 / 770_000.0 * (1.0 + ch as f32 * 0.1),
        }
    });
    for depth in [8, 16] {
        let tiff = dir.path().join(format!("{depth}.tif"));
        let opts = WriteOptions { depth: Some(depth), ..WriteOptions::default() };
        write_picture(&tiff, pixels.view(), OutputFormat::Tiff, &opts).expect("writes TIFF");
        let want = image::open(&tiff).expect("decodes TIFF").into_rgb16().into_raw();
        for png_compression in
            [PngCompression::Fast, PngCompression::Balanced, PngCompression::Best]
        {
            let png = dir.path().join(format!("{depth}-{png_compression:?}.png"));
            let opts = WriteOptions { png_compression, ..opts.clone() };
            write_picture(&png, pixels.view(), OutputFormat::Png, &opts).expect("writes PNG");
            let got = image::open(&png).expect("decodes PNG").into_rgb16().into_raw();
            assert!(got == want, "{depth} bits, {png_compression:?}: the TIFF's pixels");
        }
    }
}
