//! OpenEXR: layouts written with the exr crate (RGB, RGBA, Y, u32, offsets, compressions).

use std::path::Path;

use exr::prelude::*;
use vismatch_io::{
    read_exr, read_picture, write_picture, IoError, Limits, OutputFormat, Primaries, WriteOptions,
};

use crate::common::{pixel, ramp};

fn value(x: usize, y: usize, c: usize) -> f32 {
    (x as f32 + 1.0) * 0.25 + (y as f32) * 8.0 + c as f32 * 100.0
}

#[test]
fn write_read_round_trip_is_exact_and_keeps_primaries() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("x.exr");
    let mut pic = ramp(13, 29);
    pic[[0, 0, 0]] = -0.25; // lossy EXR compressions produce small negatives: keep them
    let opts = WriteOptions { primaries: Some(Primaries::SRGB), ..WriteOptions::default() };
    write_picture(&path, pic.view(), OutputFormat::Exr, &opts).expect("writes");
    let back = read_picture(&path, &Limits::default()).expect("reads");
    assert_eq!(back.pixels, pic, "f32 ZIP is lossless");
    let p = back.info.primaries.expect("chromaticities attribute");
    for (got, want) in [p.red, p.green, p.blue, p.white].iter().flatten().zip(
        [Primaries::SRGB.red, Primaries::SRGB.green, Primaries::SRGB.blue, Primaries::SRGB.white]
            .iter()
            .flatten(),
    ) {
        assert!((got - want).abs() < 1e-6, "chromaticity {got} vs {want}");
    }
    let meta = MetaData::read_from_file(&path, false).expect("meta");
    assert_eq!(meta.headers[0].compression, Compression::ZIP16, "ZIP compression");
}

fn write_rgba_f16(path: &Path, compression: Compression, w: usize, h: usize) {
    let layer = Layer::new(
        (w, h),
        LayerAttributes::named("main"),
        Encoding { compression, ..Encoding::default() },
        SpecificChannels::rgba(|p: Vec2<usize>| {
            let v = |c| f16::from_f32(value(p.x(), p.y(), c));
            (v(0), v(1), v(2), f16::from_f32(0.5))
        }),
    );
    Image::from_layer(layer).write().to_file(path).expect("exr writes");
}

#[test]
fn reads_f16_rgba_in_every_lossless_compression() {
    let dir = tempfile::tempdir().expect("tempdir");
    for compression in [
        Compression::Uncompressed,
        Compression::RLE,
        Compression::ZIP1,
        Compression::ZIP16,
        Compression::PIZ,
    ] {
        let path = dir.path().join(format!("{compression:?}.exr"));
        write_rgba_f16(&path, compression, 37, 21);
        let pic =
            read_exr(&path, &Limits::default()).unwrap_or_else(|e| panic!("{compression:?}: {e}"));
        assert_eq!(pic.pixels.dim(), (21, 37, 3), "alpha dropped ({compression:?})");
        for (y, x, c) in [(0, 0, 0), (20, 36, 2), (5, 17, 1)] {
            let want = f16::from_f32(value(x, y, c)).to_f32();
            assert_eq!(pic.pixels[[y, x, c]], want, "{compression:?} at {y},{x},{c}");
        }
    }
}

#[test]
fn reads_lossy_compressions_approximately() {
    // exr 1.74 encodes DWAA/DWAB too (its docs say it cannot), so those get fixtures here.
    let dir = tempfile::tempdir().expect("tempdir");
    let lossy = [
        Compression::PXR24,
        Compression::B44,
        Compression::B44A,
        Compression::DWAA(None),
        Compression::DWAB(None),
    ];
    for compression in lossy {
        let path = dir.path().join(format!("{compression:?}.exr"));
        write_rgba_f16(&path, compression, 64, 40);
        let pic =
            read_exr(&path, &Limits::default()).unwrap_or_else(|e| panic!("{compression:?}: {e}"));
        assert_eq!(pic.pixels.dim(), (40, 64, 3), "{compression:?}: size");
        let want = ndarray::Array3::from_shape_fn((40, 64, 3), |(y, x, c)| value(x, y, c));
        let max = want.iter().fold(0f32, |m, &v| m.max(v));
        let worst = want.iter().zip(pic.pixels.iter()).fold(0f32, |m, (a, b)| m.max((a - b).abs()));
        assert!(worst <= 0.01 * max, "{compression:?}: error {worst} of {max}");
    }
}

#[test]
fn luminance_only_u32_and_offset_data_windows() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("y.exr");
    let mut attrs = LayerAttributes::named("lum");
    attrs.layer_position = Vec2(-7, 12);
    let layer = Layer::new(
        (5, 4),
        attrs,
        Encoding::default(),
        SpecificChannels::build()
            .with_channel("Y")
            .with_pixel_fn(|p: Vec2<usize>| (value(p.x(), p.y(), 0),)),
    );
    Image::from_layer(layer).write().to_file(&path).expect("writes");
    let pic = read_picture(&path, &Limits::default()).expect("reads");
    assert_eq!(pic.pixels.dim(), (4, 5, 3), "the data window");
    assert_eq!(pixel(&pic.pixels, 3, 4), [value(4, 3, 0); 3], "Y replicated");

    let path = dir.path().join("u32.exr");
    let layer = Layer::new(
        (3, 2),
        LayerAttributes::default(),
        Encoding::default(),
        SpecificChannels::build()
            .with_channel("R")
            .with_channel("G")
            .with_channel("B")
            .with_pixel_fn(|p: Vec2<usize>| {
                let u = |v: usize| u32::try_from(v).expect("small");
                (u(p.x()), u(p.y()), 7u32)
            }),
    );
    Image::from_layer(layer).write().to_file(&path).expect("writes");
    let pic = read_exr(&path, &Limits::default()).expect("reads");
    assert_eq!(pixel(&pic.pixels, 1, 2), [2.0, 1.0, 7.0], "u32 samples");
}

#[test]
fn first_layer_with_rgb_or_y_is_chosen() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("layers.exr");
    let depth = Layer::new(
        (4, 3),
        LayerAttributes::named("depth"),
        Encoding::default(),
        AnyChannels::sort(vec![AnyChannel::new("Z", FlatSamples::F32(vec![9.0; 12]))].into()),
    );
    let luma = Layer::new(
        (4, 3),
        LayerAttributes::named("luma"),
        Encoding::default(),
        AnyChannels::sort(vec![AnyChannel::new("Y", FlatSamples::F32(vec![2.0; 12]))].into()),
    );
    let rgb = Layer::new(
        (4, 3),
        LayerAttributes::named("beauty"),
        Encoding::default(),
        AnyChannels::sort(
            vec![
                AnyChannel::new("R", FlatSamples::F32(vec![3.0; 12])),
                AnyChannel::new("G", FlatSamples::F32(vec![3.0; 12])),
                AnyChannel::new("B", FlatSamples::F32(vec![3.0; 12])),
            ]
            .into(),
        ),
    );
    Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions((4, 3))),
        vec![depth, luma, rgb],
    )
    .write()
    .to_file(&path)
    .expect("writes");
    let pic = read_exr(&path, &Limits::default()).expect("reads");
    assert!(pic.pixels.iter().all(|&v| v == 2.0), "the luminance layer comes first");
}

#[test]
fn no_colour_channels_is_unsupported_and_huge_is_limited() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("z.exr");
    let layer = Layer::new(
        (2, 2),
        LayerAttributes::default(),
        Encoding::default(),
        AnyChannels::sort(vec![AnyChannel::new("Z", FlatSamples::F32(vec![1.0; 4]))].into()),
    );
    Image::from_layer(layer).write().to_file(&path).expect("writes");
    let err = read_exr(&path, &Limits::default()).expect_err("no colour");
    assert!(matches!(err, IoError::Unsupported(_)), "{err:?}");
    assert!(err.to_string().contains('Z'), "lists the channels: {err}");

    let path = dir.path().join("big.exr");
    write_rgba_f16(&path, Compression::ZIP16, 300, 200);
    let tight = Limits { max_pixels: 10_000, ..Limits::default() };
    assert!(
        matches!(read_exr(&path, &tight), Err(IoError::Limits { .. })),
        "limit from the header"
    );
}

#[test]
fn truncated_exr_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = dir.path().join("good.exr");
    write_rgba_f16(&good, Compression::ZIP16, 40, 40);
    let bytes = std::fs::read(&good).expect("read");
    let cut = dir.path().join("cut.exr");
    for n in (0..bytes.len()).step_by(7) {
        std::fs::write(&cut, &bytes[..n]).expect("write");
        match read_exr(&cut, &Limits::default()) {
            Err(IoError::Invalid(_) | IoError::Unsupported(_)) => {}
            other => panic!("EXR cut at {n} of {}: {other:?}", bytes.len()),
        }
    }
}
