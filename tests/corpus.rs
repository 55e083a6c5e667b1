//! The committed corpus of hard and bad files, sorted by expected outcome: `tests/data/valid/`
//! (vismatch maps them, exit 0) and `tests/data/invalid/` (vismatch refuses them, exit 2).
//!
//! Every file except the RADIANCE render `sunny-office.hdr` is built by [`corpus`], so each has
//! a documented origin. `corpus_files_are_current` checks that the committed bytes are what this
//! code builds; after changing a builder, rewrite the files with
//!
//! ```sh
//! REGENERATE=1 cargo test --test integration corpus_files_are_current
//! ```
//!
//! `tests/data/cases.tsv` says, for each file and argument set, the exit code and the message
//! (or behaviour) expected; `tests/robustness.py` runs both vismatch and pcond on it to write
//! docs/robustness.md.

use crate::util::K;
use ndarray::Array3;
use std::path::{Path, PathBuf};
use vismatch::io::{write_pfm, write_picture, write_radiance, OutputFormat, WriteOptions};

/// `tests/data` in the source tree.
pub(crate) fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("data")
}

/// A RADIANCE picture of `p` (cd/m² / 179) with `header` lines, as bytes.
fn hdr(p: &Array3<f32>, header: &[&str]) -> Vec<u8> {
    let opts = WriteOptions {
        header_lines: header.iter().map(|s| (*s).to_string()).collect(),
        ..WriteOptions::default()
    };
    let mut out = Vec::new();
    write_radiance(&mut out, p.view(), &opts).expect("corpus picture encodes");
    out
}

/// A picture `w`×`h` whose luminance at (row, column) is `f(row, column)` cd/m² (grey).
fn grey(w: usize, h: usize, f: impl Fn(usize, usize) -> f32) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, _)| f(y, x) / K)
}

/// An OpenEXR file written by the `exr` crate from `image`, as bytes.
fn exr_bytes(write: impl FnOnce(&Path)) -> Vec<u8> {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("p.exr");
    write(&path);
    std::fs::read(&path).expect("reads back")
}

/// A small RGB OpenEXR picture.
fn exr_rgb(w: usize, h: usize) -> Vec<u8> {
    let p = grey(w, h, |y, x| 1.0 + (x + y) as f32);
    exr_bytes(|path| {
        write_picture(path, p.view(), OutputFormat::Exr, &WriteOptions::default())
            .expect("writes exr");
    })
}

/// An OpenEXR depth map: one `Z` channel and no colour.
fn exr_depth_only() -> Vec<u8> {
    use exr::prelude::*;
    exr_bytes(|path| {
        let layer = Layer::new(
            (4, 4),
            LayerAttributes::default(),
            Encoding::default(),
            AnyChannels::sort(vec![AnyChannel::new("Z", FlatSamples::F32(vec![1.5; 16]))].into()),
        );
        Image::from_layer(layer).write().to_file(path).expect("writes exr");
    })
}

/// An OpenEXR luminance picture whose Y channel is declared subsampled 2×2 (a layout for
/// chroma, not for the luminance the operator needs). The `exr` crate cannot write one, so a
/// 4×4 Y picture's channel list is patched: after `Y\0` come the pixel type (4 bytes),
/// pLinear and 3 reserved bytes, then xSampling and ySampling (little-endian i32).
fn exr_subsampled() -> Vec<u8> {
    use exr::prelude::*;
    let mut bytes = exr_bytes(|path| {
        let y = AnyChannel::new("Y", FlatSamples::F32(vec![1.5; 16]));
        let channels = AnyChannels::sort(vec![y].into());
        let layer =
            Layer::new((4, 4), LayerAttributes::default(), Encoding::UNCOMPRESSED, channels);
        Image::from_layer(layer).write().to_file(path).expect("writes exr");
    });
    let list = &b"channels\0chlist\0"[..];
    let at = bytes.windows(list.len()).position(|w| w == list).expect("channel list") + list.len();
    // Attribute size (4 bytes), then the first channel's name.
    let name = at + 4;
    assert_eq!(&bytes[name..name + 2], b"Y\0", "the one channel is Y");
    let sampling = name + 2 + 4 + 4;
    bytes[sampling..sampling + 4].copy_from_slice(&2i32.to_le_bytes());
    bytes[sampling + 4..sampling + 8].copy_from_slice(&2i32.to_le_bytes());
    bytes
}

/// An OpenEXR picture whose header's data and display windows are rewritten to declare
/// 100000×100000 pixels (the offsets and pixels still describe 4×4).
fn exr_huge() -> Vec<u8> {
    let mut bytes = exr_rgb(4, 4);
    for name in [&b"dataWindow\0box2i\0"[..], &b"displayWindow\0box2i\0"[..]] {
        let at = bytes.windows(name.len()).position(|w| w == name).expect("window attribute");
        // Attribute size (4 bytes, 16), then xMin, yMin, xMax, yMax as little-endian i32.
        let values = at + name.len() + 4;
        for (k, v) in [0i32, 0, 99_999, 99_999].iter().enumerate() {
            bytes[values + 4 * k..values + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

/// A PFM picture, as bytes.
fn pfm(p: &Array3<f32>) -> Vec<u8> {
    let mut out = Vec::new();
    write_pfm(&mut out, p.view()).expect("corpus pfm encodes");
    out
}

/// A PFM picture with every value as given, NaN and infinities included (the writer, being an
/// output, turns them into 0): little-endian, rows bottom-up.
fn raw_pfm(p: &Array3<f32>) -> Vec<u8> {
    let (h, w, _) = p.dim();
    let mut out = format!("PF\n{w} {h}\n-1.0\n").into_bytes();
    for row in p.outer_iter().rev() {
        out.extend(row.iter().flat_map(|v| v.to_le_bytes()));
    }
    out
}

/// A textured dim room: `l` cd/m² with a ±20% checker of 8-pixel squares.
fn room(w: usize, h: usize, l: f32) -> Array3<f32> {
    grey(w, h, |y, x| if ((x / 8) + (y / 8)) % 2 == 0 { 1.2 * l } else { 0.8 * l })
}

/// Bytes `bytes` with its first `n` kept (a truncation).
fn cut(bytes: &[u8], n: usize) -> Vec<u8> {
    bytes[..n].to_vec()
}

/// Where the header ends: the index just past the blank line.
fn header_end(bytes: &[u8]) -> usize {
    bytes.windows(2).position(|w| w == b"\n\n").expect("blank line") + 2
}

/// Every generated file: path under `tests/data`, and its bytes.
pub(crate) fn corpus() -> Vec<(&'static str, Vec<u8>)> {
    let view = |v: &'static str| -> Vec<&'static str> { vec![v] };
    let persp = view("VIEW= -vtv -vh 40 -vv 30");
    let mut files: Vec<(&'static str, Vec<u8>)> = vec![
        ("valid/black.hdr", hdr(&grey(16, 12, |_, _| 0.0), &persp)),
        ("valid/constant.hdr", hdr(&grey(16, 12, |_, _| 50.0), &persp)),
        ("valid/one-pixel.hdr", hdr(&grey(1, 1, |_, _| 100.0), &[])),
        (
            "valid/three-by-two.hdr",
            hdr(&grey(3, 2, |y, x| [[0.1, 10.0, 1000.0], [5.0, 50.0, 500.0]][y][x]), &[]),
        ),
        // 4000 wide (run-length encoded) and 4000 tall (flat: RLE needs 8 or more columns),
        // forty steps of 100 pixels from 1 to 10⁴ cd/m².
        (
            "valid/wide-4000x1.hdr",
            hdr(&grey(4000, 1, |_, x| 10f32.powf((x / 100) as f32 / 10.0)), &[]),
        ),
        (
            "valid/tall-1x4000.hdr",
            hdr(&grey(1, 4000, |y, _| 10f32.powf((y / 100) as f32 / 10.0)), &[]),
        ),
        // Half a degree across: the whole picture is less than one foveal sample. A
        // one-pixel checker of 10 and 1000 cd/m².
        (
            "valid/smaller-than-fovea.hdr",
            hdr(
                &grey(4, 3, |y, x| if (x + y) % 2 == 0 { 1000.0 } else { 10.0 }),
                &view("VIEW= -vtv -vh 0.5 -vv 0.375"),
            ),
        ),
        (
            "valid/two-level.hdr",
            hdr(
                &grey(32, 16, |_, x| if x < 16 { 1e-3 } else { 1e5 }),
                &view("VIEW= -vtv -vh 60 -vv 30"),
            ),
        ),
        // A log ramp over 18 decades, 10⁻⁹ to 10⁹ cd/m², left to right.
        (
            "valid/extreme-range.hdr",
            hdr(
                &grey(64, 8, |_, x| 10f32.powf(-9.0 + 18.0 * x as f32 / 63.0)),
                &view("VIEW= -vtv -vh 60 -vv 8"),
            ),
        ),
        ("valid/hot-pixels.hdr", hot_pixels()),
        // 10 to 500 cd/m², 50:1, inside the display's 100:1.
        (
            "valid/fits-display.hdr",
            hdr(&grey(32, 24, |_, x| 10.0 * 50f32.powf(x as f32 / 31.0)), &persp),
        ),
        // Black left half, 200 cd/m² right half, one foveal sample per pixel (the view needs
        // more samples than there are pixels): every visible sample falls in the top bin.
        (
            "valid/single-bin.hdr",
            hdr(
                &grey(16, 8, |_, x| if x < 8 { 0.0 } else { 200.0 }),
                &view("VIEW= -vtv -vh 90 -vv 60"),
            ),
        ),
        // Everything at 10⁸ cd/m²: above pcond's 10⁷ cd/m² histogram top (LMAX).
        ("valid/all-sun.hdr", hdr(&grey(8, 6, |_, _| 1e8), &persp)),
        ("valid/bad-pixels.pfm", bad_pixels()),
        ("valid/panorama.hdr", hdr(&panorama(), &[])),
        ("valid/fisheye.hdr", hdr(&fisheye(), &view("VIEW= -vta -vh 180 -vv 180"))),
    ];
    files.extend(invalid());
    files
}

/// A dim room (0.5 cd/m², textured) with three isolated hot pixels of 10⁸ cd/m².
fn hot_pixels() -> Vec<u8> {
    let mut p = room(64, 48, 0.5);
    for (y, x) in HOT_PIXELS {
        p.slice_mut(ndarray::s![y, x, ..]).fill(1e8 / K);
    }
    hdr(&p, &["VIEW= -vtv -vh 60 -vv 45"])
}

/// Rows and columns of the hot pixels of `valid/hot-pixels.hdr`.
pub(crate) const HOT_PIXELS: [(usize, usize); 3] = [(10, 10), (30, 40), (5, 55)];

/// PFM at 50 cd/m² with bad pixels (row, column): NaN at (2, 3), +∞ at (5, 5), −∞ at (7, 9),
/// a negative channel at (9, 2) and a small negative one, as lossy EXR leaves, at (10, 10).
fn bad_pixels() -> Vec<u8> {
    let mut p = grey(16, 12, |_, _| 50.0);
    p.slice_mut(ndarray::s![2, 3, ..]).fill(f32::NAN);
    p.slice_mut(ndarray::s![5, 5, ..]).fill(f32::INFINITY);
    p.slice_mut(ndarray::s![7, 9, ..]).fill(f32::NEG_INFINITY);
    p[[9, 2, 1]] = -0.01;
    p[[10, 10, 0]] = -1e-4;
    raw_pfm(&p)
}

/// A 72×36 equirectangular panorama (5° a pixel): sky 2000 cd/m² above the horizon, ground
/// 30 cd/m² below, and a 10⁷ cd/m² sun just right of the seam (columns 0 and 1, rows 8 and 9),
/// so column 71, across the seam, is as close to it as column 2.
pub(crate) fn panorama() -> Array3<f32> {
    grey(72, 36, |y, x| {
        if (8..10).contains(&y) && x < 2 {
            1e7
        } else if y < 18 {
            2000.0
        } else {
            30.0
        }
    })
}

/// A 64×64 180° angular fisheye: a room at 40 cd/m² inside the image circle, with a window of
/// 8000 cd/m² in the upper left, and a black surround in the corners (directions beyond 90°).
fn fisheye() -> Array3<f32> {
    grey(64, 64, |y, x| {
        let (dx, dy) = (x as f32 + 0.5 - 32.0, y as f32 + 0.5 - 32.0);
        if dx * dx + dy * dy > 32.0 * 32.0 {
            0.0
        } else if (12..28).contains(&x) && (10..24).contains(&y) {
            8000.0
        } else {
            40.0
        }
    })
}

/// The bad files: each refused with exit 2 and the message in `tests/data/cases.tsv`.
fn invalid() -> Vec<(&'static str, Vec<u8>)> {
    let rle = hdr(&room(16, 8, 50.0), &["VIEW= -vtv -vh 40 -vv 20"]);
    let flat = hdr(&room(4, 4, 50.0), &[]);
    let h = header_end(&rle);
    let radiance =
        |body: &str| format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n{body}").into_bytes();
    let good_pfm = pfm(&room(4, 3, 50.0));
    // A scanline whose run (0x80 + 127) overflows the 16 columns of the resolution line.
    let mut overrun = radiance("-Y 2 +X 16\n");
    overrun.extend_from_slice(&[2, 2, 0, 16, 0x80 + 127, 1]);
    vec![
        ("invalid/empty.hdr", Vec::new()),
        ("invalid/garbage.hdr", b"this is not a picture\n\x00\x01\x02\xff".to_vec()),
        ("invalid/truncated-magic.hdr", b"#?RADI".to_vec()),
        ("invalid/truncated-header.hdr", cut(&rle, h - 12)),
        ("invalid/truncated-resolution.hdr", cut(&rle, h + 5)),
        ("invalid/truncated-scanline.hdr", cut(&rle, h + 11 + (rle.len() - h - 11) / 2)),
        ("invalid/truncated-flat-scanline.hdr", cut(&flat, flat.len() - 6)),
        ("invalid/bad-resolution.hdr", radiance("-Y 8 +Z 8\n")),
        ("invalid/zero-width.hdr", radiance("-Y 8 +X 0\n")),
        ("invalid/zero-height.hdr", radiance("-Y 0 +X 8\n")),
        ("invalid/huge-100000x100000.hdr", radiance("-Y 100000 +X 100000\n")),
        ("invalid/rle-overrun.hdr", overrun),
        ("invalid/bad-view-angle.hdr", hdr(&room(8, 4, 50.0), &["VIEW= -vtv -vh 200 -vv 30"])),
        ("invalid/zero-view-direction.hdr", hdr(&room(8, 4, 50.0), &["VIEW= -vtv -vd 0 0 0"])),
        (
            "invalid/unknown-format.hdr",
            b"#?RADIANCE\nFORMAT=Radiance_spectral\n\n-Y 1 +X 1\n\0\0\0\0".to_vec(),
        ),
        ("invalid/truncated.pfm", cut(&good_pfm, good_pfm.len() - 7)),
        ("invalid/zero-size.pfm", b"PF\n0 4\n-1.0\n".to_vec()),
        ("invalid/huge.pfm", b"PF\n100000 100000\n-1.0\n".to_vec()),
        ("invalid/zero-scale.pfm", b"PF\n1 1\n0\n\0\0\0\0\0\0\0\0\0\0\0\0".to_vec()),
        ("invalid/truncated.exr", {
            let e = exr_rgb(8, 8);
            cut(&e, e.len() / 2)
        }),
        ("invalid/depth-only.exr", exr_depth_only()),
        ("invalid/huge.exr", exr_huge()),
        ("invalid/subsampled-luminance.exr", exr_subsampled()),
        ("invalid/ldr-input.png", ldr_png()),
    ]
}

/// An 8-bit PNG: a picture without luminance units.
fn ldr_png() -> Vec<u8> {
    let img = image::RgbImage::from_pixel(2, 2, image::Rgb([128, 64, 32]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).expect("png encodes");
    out.into_inner()
}

/// The files under `tests/data/{valid,invalid}` as relative paths, sorted.
pub(crate) fn committed() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["valid", "invalid"] {
        let entries = std::fs::read_dir(data_dir().join(dir)).expect("corpus directory");
        for e in entries {
            let name = e.expect("entry").file_name().to_string_lossy().into_owned();
            out.push(format!("{dir}/{name}"));
        }
    }
    out.sort();
    out
}

#[test]
fn corpus_files_are_current() {
    let regenerate = std::env::var_os("REGENERATE").is_some();
    let files = corpus();
    for (name, bytes) in &files {
        let path = data_dir().join(name);
        assert!(bytes.len() <= 17_000, "{name}: {} bytes, keep corpus files small", bytes.len());
        if regenerate {
            std::fs::create_dir_all(path.parent().expect("parent")).expect("mkdir");
            std::fs::write(&path, bytes).expect("writes corpus file");
        }
        let on_disk = std::fs::read(&path).unwrap_or_default();
        assert!(
            &on_disk == bytes,
            "{name} differs from what tests/corpus.rs builds; run REGENERATE=1 cargo test \
             --test integration corpus_files_are_current"
        );
    }
    let mut expected: Vec<String> = files.iter().map(|(n, _)| (*n).to_string()).collect();
    expected.push("valid/sunny-office.hdr".to_string());
    expected.sort();
    assert_eq!(committed(), expected, "every committed corpus file is built here");
}
