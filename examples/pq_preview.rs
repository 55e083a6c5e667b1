//! An SDR preview of a PQ PNG, for pages and viewers that cannot show HDR (docs/hdr-display.md):
//! the PQ signal decoded to absolute luminance (SMPTE ST 2084), BT.2020 converted to sRGB
//! primaries, scaled so that BT.2408's reference white, 203 cd/m², is the preview's white
//! (brighter light clips, toward grey at constant luminance as the SDR output does), and
//! encoded as sRGB.
//!
//! `cargo run --release --example pq_preview -- IN.png OUT.png`

use std::path::Path;
use vismatch::io::transfer::pq_decode;
use vismatch::io::{write_picture, OutputFormat, Primaries, WriteOptions};
use vismatch::pipeline::display::{clip_toward_grey, conversion, luminance_weights};

/// BT.2408's reference (diffuse) white on an HDR display, cd/m².
const REFERENCE_WHITE: f64 = 203.0;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (input, output) = (Path::new(&args[1]), Path::new(&args[2]));
    let d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(input).expect("open")));
    let mut r = d.read_info().expect("a PNG");
    let mut buf = vec![0; r.output_buffer_size().expect("size")];
    let frame = r.next_frame(&mut buf).expect("decode");
    let size = |v: u32| usize::try_from(v).expect("fits");
    let (w, h) = (size(frame.width), size(frame.height));
    let m = conversion(vismatch::io::ColorEncoding::Rgb, Primaries::BT2020, Primaries::SRGB)
        .expect("BT.2020 to sRGB");
    let y = luminance_weights(Primaries::SRGB).expect("sRGB").map(vismatch::core::cast::to_f32);
    let mut pixels = ndarray::Array3::<f32>::zeros((h, w, 3));
    for yy in 0..h {
        for x in 0..w {
            let i = (yy * w + x) * 6;
            let s = |k: usize| {
                f64::from(u16::from_be_bytes([buf[i + 2 * k], buf[i + 2 * k + 1]])) / 65535.0
            };
            let rgb = [0, 1, 2].map(|k| pq_decode(s(k)) / REFERENCE_WHITE);
            let srgb = [0, 1, 2].map(|r| (0..3).map(|c| m[r][c] * rgb[c]).sum::<f64>());
            let out = clip_toward_grey(srgb.map(vismatch::core::cast::to_f32), y);
            for k in 0..3 {
                pixels[[yy, x, k]] = out[k];
            }
        }
    }
    write_picture(output, pixels.view(), OutputFormat::Png, &WriteOptions::default())
        .expect("write");
}
