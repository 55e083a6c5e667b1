//! HDR displays (docs/hdr-display.md): PQ and HLG 16-bit PNGs whose chunks a decoder reads back
//! and whose decoded absolute luminance is the mapping's, within the encoding's step.

use crate::util::vismatch;
use ndarray::Array3;
use std::path::Path;
use vismatch::io::transfer::{hlg_inverse_oetf, pq_decode, pq_encode, HdrSignal, Transfer};
use vismatch::io::{
    write_pfm, write_picture, HdrPicture, OutputFormat, PictureFormat, PictureInfo, Primaries,
    WriteOptions,
};
use vismatch::pipeline::{run, Config, Effect, RunOptions, Target};

/// A grey log ramp of 1 to 10 000 cd/m² across 256 columns, 8 rows.
fn ramp() -> Array3<f32> {
    Array3::from_shape_fn((8, 256, 3), |(_, x, _)| 10f32.powf(4.0 * x as f32 / 255.0) / 179.0)
}

/// The 16-bit RGB samples of a PNG and its cICP, mDCV and cLLI chunks.
fn decode(path: &Path) -> (Vec<u16>, png::Info<'static>) {
    let d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = d.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    r.next_frame(&mut buf).unwrap();
    let info = r.info().clone();
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen, "16 bits");
    let samples = buf.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect();
    (samples, info)
}

#[test]
fn a_pq_png_holds_the_mapping_in_absolute_luminance() {
    let dir = tempfile::tempdir().unwrap();
    let config = Config {
        display_max: 1000.0,
        display_range: 2e5,
        veil: Effect::Off,
        acuity: Effect::Off,
        color: Effect::Off,
        map_exact: true,
        ..Config::default()
    };
    let pic = HdrPicture { pixels: ramp(), info: PictureInfo::new(PictureFormat::Pfm) };
    let target = Target::Display(Primaries::BT2020);
    let r = run(pic, &config, target, RunOptions::default()).unwrap();
    let hdr = HdrSignal {
        transfer: Transfer::Pq,
        peak: 1000.0,
        black: 0.005,
        primaries: Primaries::BT2020,
        luminance: [0.2627, 0.6780, 0.0593],
    };
    let path = dir.path().join("pq.png");
    let opts = WriteOptions { depth: Some(16), hdr: Some(hdr), ..WriteOptions::default() };
    write_picture(&path, r.pixels.view(), OutputFormat::Png, &opts).unwrap();
    let (samples, info) = decode(&path);
    let cicp = info.coding_independent_code_points.expect("cICP");
    assert_eq!(
        (cicp.color_primaries, cicp.transfer_function, cicp.matrix_coefficients),
        (9, 16, 0),
        "BT.2020, PQ, RGB"
    );
    assert!(cicp.is_video_full_range_image, "full range");
    let mdcv = info.mastering_display_color_volume.expect("mDCV");
    assert_eq!((mdcv.max_luminance, mdcv.min_luminance), (10_000_000, 50), "1000 and 0.005 cd/m²");
    let clli = info.content_light_level.expect("cLLI");
    assert!(clli.max_content_light_level > 0, "{clli:?}");
    // Each column's decoded luminance is the mapping's, within one step of the 16-bit signal.
    for x in 0..256 {
        let lw = 10f64.powf(4.0 * x as f64 / 255.0);
        let want = r.mapping.display_luminance(lw);
        let code = samples[x * 3 + 1];
        let got = pq_decode(f64::from(code) / 65535.0);
        let step = pq_decode((f64::from(code) + 1.0) / 65535.0) - got;
        assert!(
            (got - want).abs() <= step.max(1e-9),
            "{lw} cd/m²: {got} against {want} (step {step})"
        );
        assert!(
            (pq_encode(want) * 65535.0 - f64::from(code)).abs() <= 0.5 + 1e-6,
            "the code of {want}"
        );
    }
}

#[test]
fn the_display_presets_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("ramp.pfm");
    let mut f = std::fs::File::create(&input).unwrap();
    write_pfm(&mut f, ramp().view()).unwrap();
    drop(f);
    let out = |name: &str, args: &[&str]| {
        let path = dir.path().join(name);
        let o = vismatch().arg(&input).arg("-o").arg(&path).args(args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        path
    };
    let map = dir.path().join("m.txt");
    let pq =
        out("pq.png", &["--display", "hdr-pq", "--veil", "off", "--map", map.to_str().unwrap()]);
    let (samples, info) = decode(&pq);
    let cicp = info.coding_independent_code_points.expect("cICP");
    assert_eq!((cicp.color_primaries, cicp.transfer_function), (9, 16), "PQ BT.2100");
    // The brightest column is the mapping's top (the map's last bin), within the LUT's 7e-4.
    let table = crate::util::read_map(&map);
    let top = table.last().unwrap().1;
    let got = pq_decode(f64::from(samples[255 * 3 + 1]) / 65535.0);
    assert!((got / top - 1.0).abs() < 2e-3, "{got} vs the map's {top}");
    assert!(top > 100.0, "an HDR display shows more than an SDR white: {top}");
    // HLG: the cICP code, and the signal of the nominal peak is at most 1.
    let hlg = out("hlg.png", &["--display", "hdr-hlg", "--veil", "off"]);
    let (samples, info) = decode(&hlg);
    assert_eq!(info.coding_independent_code_points.map(|c| c.transfer_function), Some(18), "HLG");
    assert!(info.mastering_display_color_volume.is_none(), "mDCV is PQ's");
    let bright = hlg_inverse_oetf(f64::from(samples[255 * 3 + 1]) / 65535.0);
    assert!(bright > 0.1 && bright <= 1.0 + 1e-6, "{bright}");
    // P3 in sRGB's transfer: cICP names P3 and sRGB.
    let p3 = out("p3.png", &["--primaries", "p3", "--depth", "16"]);
    let (_, info) = decode(&p3);
    let c = info.coding_independent_code_points.expect("cICP");
    assert_eq!((c.color_primaries, c.transfer_function), (12, 13), "P3 with sRGB's curve");
    // The SDR default keeps the sRGB chunks and no cICP.
    let sdr = out("sdr.png", &["--depth", "16"]);
    let (_, info) = decode(&sdr);
    assert!(info.coding_independent_code_points.is_none() && info.srgb.is_some(), "plain sRGB");
    // EXR: the display's white as whiteLuminance.
    let exr = out("pq.exr", &["--display", "hdr-pq"]);
    let meta = exr::meta::MetaData::read_from_file(&exr, false).unwrap();
    assert_eq!(meta.headers[0].own_attributes.white_luminance, Some(1000.0), "whiteLuminance");
    // JPEG and TIFF cannot say PQ: refused before any work.
    let o = vismatch()
        .arg(&input)
        .arg("-o")
        .arg(dir.path().join("x.jpg"))
        .args(["--display", "hdr-pq"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "refused");
    assert!(String::from_utf8_lossy(&o.stderr).contains("no standard way"), "says why");
}

#[test]
fn a_wider_display_range_compresses_less() {
    // The sunny office on the paper's display and on a 1 000 cd/m² HDR display.
    let pic = || {
        vismatch::io::read_picture(
            Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/valid/sunny-office.hdr")),
            &vismatch::io::Limits::default(),
        )
        .unwrap()
    };
    let sdr = run(pic(), &Config::default(), Target::Srgb, RunOptions::default()).unwrap();
    let hdr_config = Config { display_max: 1000.0, display_range: 2e5, ..Config::default() };
    let hdr =
        run(pic(), &hdr_config, Target::Display(Primaries::BT2020), RunOptions::default()).unwrap();
    let (s, h) = (&sdr.report.contrast, &hdr.report.contrast);
    assert!(
        !s.linear_fallback && h.linear_fallback,
        "11 500:1 needs compression on 100:1, not on 200 000:1"
    );
    assert!(h.iterations <= s.iterations, "{} vs {}", h.iterations, s.iterations);
}
