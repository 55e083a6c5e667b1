//! OpenEXR: layouts written with the exr crate (RGB, RGBA, Y, u32, offsets, compressions).

use std::fs::File;
use std::io::{BufReader, Cursor};
use std::path::Path;

use exr::prelude::*;
use vismatch_io::{
    read_exr, read_picture, read_picture_from, write_picture, ChosenLayer, HdrPicture, IoError,
    LayerRule, Limits, OutputFormat, Primaries, ReadOptions, WriteOptions,
};

use crate::common::{pixel, ramp};

/// The OpenEXR reader on a file, with `limits` and the reader's own choice of layer.
fn exr(path: &Path, limits: &Limits) -> std::result::Result<HdrPicture, IoError> {
    read_exr(BufReader::new(File::open(path)?), &ReadOptions::from(*limits))
}

/// Any picture, with the layer `layer`.
fn with_layer(path: &Path, layer: Option<&str>) -> std::result::Result<HdrPicture, IoError> {
    let opts = ReadOptions { layer: layer.map(Into::into), ..ReadOptions::default() };
    read_picture_from(BufReader::new(File::open(path)?), &opts)
}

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
        let pic = exr(&path, &Limits::default()).unwrap_or_else(|e| panic!("{compression:?}: {e}"));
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
        let pic = exr(&path, &Limits::default()).unwrap_or_else(|e| panic!("{compression:?}: {e}"));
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
    let pic = exr(&path, &Limits::default()).expect("reads");
    assert_eq!(pixel(&pic.pixels, 1, 2), [2.0, 1.0, 7.0], "u32 samples");
}

/// A flat layer (part) of `w`×`h` pixels named `name` (none when `None`) whose channels are
/// the constants `channels`.
fn part(
    name: Option<&str>,
    (w, h): (usize, usize),
    channels: &[(&str, f32)],
) -> Layer<AnyChannels<FlatSamples>> {
    let attrs = name.map_or_else(LayerAttributes::default, LayerAttributes::named);
    let list = channels
        .iter()
        .map(|&(n, v)| AnyChannel::new(n, FlatSamples::F32(vec![v; w * h])))
        .collect::<Vec<_>>();
    Layer::new((w, h), attrs, Encoding::default(), AnyChannels::sort(list.into()))
}

/// Writes the parts `parts` as one file.
fn write_parts(path: &Path, parts: Vec<Layer<AnyChannels<FlatSamples>>>) {
    let size = parts[0].size;
    Image::from_layers(ImageAttributes::new(IntegerBounds::from_dimensions(size)), parts)
        .write()
        .to_file(path)
        .expect("writes");
}

/// Blender/Cycles' multi-layer file: every pass in one part, named by its channels' prefixes.
fn write_blender(path: &Path) {
    let channels = [
        ("ViewLayer.Combined.R", 1.0),
        ("ViewLayer.Combined.G", 2.0),
        ("ViewLayer.Combined.B", 3.0),
        ("ViewLayer.Combined.A", 1.0),
        ("ViewLayer.Depth.Z", 40.0),
        ("ViewLayer.Normal.X", 0.25),
        ("ViewLayer.Normal.Y", 0.5),
        ("ViewLayer.Normal.Z", 0.75),
    ];
    write_parts(path, vec![part(None, (6, 4), &channels)]);
}

fn colour(pic: &HdrPicture) -> [f32; 3] {
    let p = &pic.pixels;
    assert!(
        p.outer_iter().all(|row| row.outer_iter().all(|px| px == p.slice(ndarray::s![0, 0, ..]))),
        "uniform picture"
    );
    [p[[0, 0, 0]], p[[0, 0, 1]], p[[0, 0, 2]]]
}

#[test]
fn blender_layers_beauty_by_default_any_by_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("blender.exr");
    write_blender(&path);
    let pic = with_layer(&path, None).expect("reads");
    assert_eq!(pic.pixels.dim(), (4, 6, 3), "size");
    assert_eq!(colour(&pic), [1.0, 2.0, 3.0], "the Combined pass, alpha dropped");
    let chosen = ChosenLayer { name: "ViewLayer.Combined".into(), rule: LayerRule::Only };
    assert_eq!(pic.info.layer, Some(chosen), "the only RGB layer, recorded");

    let normal = with_layer(&path, Some("ViewLayer.Normal")).expect("reads the normals");
    assert_eq!(colour(&normal), [0.25, 0.5, 0.75], "X, Y, Z as R, G, B (not Y as luminance)");
    assert_eq!(normal.info.layer.map(|l| l.rule), Some(LayerRule::Asked), "asked for");
    let folded = with_layer(&path, Some("viewlayer.normal")).expect("case is forgiven");
    assert_eq!(colour(&folded), [0.25, 0.5, 0.75], "the same layer");

    let depth = with_layer(&path, Some("ViewLayer.Depth")).expect_err("depth is no picture");
    assert!(matches!(depth, IoError::Unsupported(_)), "{depth:?}");
    assert!(depth.to_string().contains("ViewLayer.Depth (Z)"), "names it: {depth}");

    let nope = with_layer(&path, Some("nope")).expect_err("no such layer");
    assert!(matches!(nope, IoError::InvalidArgument(_)), "{nope:?}");
    let msg = nope.to_string();
    for layer in [
        "\"nope\"",
        "ViewLayer.Combined (A, B, G, R)",
        "ViewLayer.Depth (Z)",
        "ViewLayer.Normal (X, Y, Z)",
    ] {
        assert!(msg.contains(layer), "{layer} in: {msg}");
    }
    assert!(!msg.contains('\n'), "one line: {msg}");

    // The same bytes through a pipe (a cursor) read the same.
    let bytes = std::fs::read(&path).expect("bytes");
    let piped = read_picture_from(Cursor::new(bytes), &ReadOptions::default()).expect("reads");
    assert_eq!(piped.pixels, pic.pixels, "from memory");
}

#[test]
fn several_rgb_layers_need_a_name_unless_one_is_the_beauty() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("passes.exr");
    let rgb = |prefix: &str, v: f32| ["R", "G", "B"].map(|c| (format!("{prefix}.{c}"), v));
    let passes: Vec<(String, f32)> =
        rgb("diffuse", 1.0).into_iter().chain(rgb("specular", 2.0)).collect();
    let refs: Vec<(&str, f32)> = passes.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    write_parts(&path, vec![part(None, (3, 2), &refs)]);
    let err = with_layer(&path, None).expect_err("ambiguous");
    assert!(matches!(err, IoError::Unsupported(_)), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("diffuse (B, G, R)") && msg.contains("specular (B, G, R)"),
        "lists both: {msg}"
    );
    assert_eq!(colour(&with_layer(&path, Some("specular")).expect("named")), [2.0; 3], "by name");

    // A beauty pass among them is the picture (the name's last component, any case).
    let mut with_beauty = refs.clone();
    with_beauty.extend([
        ("RenderLayer.RGBA.R", 5.0),
        ("RenderLayer.RGBA.G", 5.0),
        ("RenderLayer.RGBA.B", 5.0),
    ]);
    write_parts(&path, vec![part(None, (3, 2), &with_beauty)]);
    let pic = with_layer(&path, None).expect("the beauty");
    assert_eq!(colour(&pic), [5.0; 3], "RGBA is a beauty name");
    assert_eq!(pic.info.layer.map(|l| l.rule), Some(LayerRule::Beauty), "and why");

    // So is the unnamed layer, before any other.
    with_beauty.extend([("R", 7.0), ("G", 7.0), ("B", 7.0)]);
    write_parts(&path, vec![part(None, (3, 2), &with_beauty)]);
    let pic = with_layer(&path, None).expect("the unnamed layer");
    assert_eq!(colour(&pic), [7.0; 3], "unnamed first");
    assert_eq!(pic.info.layer.map(|l| l.rule), Some(LayerRule::Unnamed), "and why");
}

#[test]
fn multi_part_files_name_layers_by_part() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("parts.exr");
    // Stereo: the same channel names in two parts. The reader must take the asked part's
    // blocks, not the first part that has the channels.
    let eye = |name, v| part(Some(name), (4, 3), &[("R", v), ("G", v), ("B", v)]);
    write_parts(&path, vec![eye("left", 1.0), eye("right", 2.0)]);
    let err = with_layer(&path, None).expect_err("two eyes, neither the beauty");
    assert!(err.to_string().contains("left (B, G, R), right (B, G, R)"), "lists the parts: {err}");
    assert_eq!(colour(&with_layer(&path, Some("right")).expect("right")), [2.0; 3], "second part");
    assert_eq!(colour(&with_layer(&path, Some("left")).expect("left")), [1.0; 3], "first part");

    // A part's own prefix is not repeated; another prefix is appended.
    let diffuse = part(
        Some("diffuse"),
        (4, 3),
        &[("diffuse.R", 3.0), ("diffuse.G", 3.0), ("diffuse.B", 3.0)],
    );
    let main = part(Some("main"), (4, 3), &[("cam.R", 4.0), ("cam.G", 4.0), ("cam.B", 4.0)]);
    write_parts(&path, vec![diffuse, main]);
    assert_eq!(
        colour(&with_layer(&path, Some("diffuse")).expect("diffuse")),
        [3.0; 3],
        "part name"
    );
    assert_eq!(
        colour(&with_layer(&path, Some("main.cam")).expect("main.cam")),
        [4.0; 3],
        "part.prefix"
    );

    // Depth, luminance and RGB parts: RGB is the picture; the luminance part by name.
    let parts = vec![
        part(Some("depth"), (4, 3), &[("Z", 9.0)]),
        part(Some("luma"), (4, 3), &[("Y", 2.0)]),
        part(Some("beauty"), (4, 3), &[("R", 3.0), ("G", 3.0), ("B", 3.0)]),
    ];
    write_parts(&path, parts);
    let pic = exr(&path, &Limits::default()).expect("reads");
    assert_eq!(colour(&pic), [3.0; 3], "the RGB part");
    assert_eq!(colour(&with_layer(&path, Some("luma")).expect("luma")), [2.0; 3], "Y replicated");
}

#[test]
fn a_layer_asked_of_a_format_without_layers_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("x.pfm");
    write_picture(&path, ramp(2, 2).view(), OutputFormat::Pfm, &WriteOptions::default())
        .expect("writes");
    let err = with_layer(&path, Some("beauty")).expect_err("PFM has no layers");
    assert!(matches!(err, IoError::InvalidArgument(_)), "{err:?}");
    assert!(with_layer(&path, None).is_ok(), "without a layer it reads");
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
    let err = exr(&path, &Limits::default()).expect_err("no colour");
    assert!(matches!(err, IoError::Unsupported(_)), "{err:?}");
    assert!(err.to_string().contains("(layers: unnamed (Z))"), "lists the layers: {err}");

    let path = dir.path().join("big.exr");
    write_rgba_f16(&path, Compression::ZIP16, 300, 200);
    let tight = Limits { max_pixels: 10_000, ..Limits::default() };
    assert!(matches!(exr(&path, &tight), Err(IoError::Limits { .. })), "limit from the header");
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
        match exr(&cut, &Limits::default()) {
            Err(IoError::Invalid(_) | IoError::Unsupported(_)) => {}
            other => panic!("EXR cut at {n} of {}: {other:?}", bytes.len()),
        }
    }
}
