//! Cross-checks against RADIANCE's own tools (pvalue, pfilt, ra_xyze, rpict, getinfo).
//! Each test skips with a note when pyradiance is not installed (see `common::radiance_tool`).

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use vismatch_io::{
    read_picture, write_picture, ColorEncoding, HdrPicture, Limits, OutputFormat, PictureFormat,
    Primaries, WriteOptions,
};

use crate::common::{radiance_tool, ramp};

/// Runs a RADIANCE tool with RAYPATH set, feeding `stdin`; returns stdout.
fn run(tool: &Path, args: &[&str], stdin: &[u8]) -> Vec<u8> {
    let lib = tool.parent().and_then(Path::parent).expect("pyradiance dir").join("lib");
    let mut child = Command::new(tool)
        .args(args)
        .env("RAYPATH", format!(".:{}", lib.display()))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawns");
    child.stdin.take().expect("stdin").write_all(stdin).expect("feeds");
    let out = child.wait_with_output().expect("runs");
    assert!(
        out.status.success(),
        "{} {args:?} failed: {}",
        tool.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn numbers(text: &[u8]) -> Vec<Vec<f64>> {
    String::from_utf8_lossy(text)
        .lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().expect("number")).collect::<Vec<f64>>())
        .filter(|v| !v.is_empty())
        .collect()
}

/// `pvalue -h -H` prints `x y r g b` per pixel, x from the left and y from the bottom, with
/// four significant digits; every pixel must match ours.
fn assert_matches_pvalue(pvalue: &Path, file: &Path, pic: &HdrPicture, what: &str) {
    let out = run(pvalue, &["-h", "-H", file.to_str().expect("utf-8 path")], b"");
    let rows = numbers(&out);
    assert_eq!(rows.len(), pic.width() * pic.height(), "{what}: pixel count");
    for v in rows {
        let coord = |v: f64| format!("{v}").parse::<usize>().expect("integer coordinate");
        let (x, y) = (coord(v[0]), coord(v[1]));
        let row = pic.height() - 1 - y;
        for c in 0..3 {
            let ours = f64::from(pic.pixels[[row, x, c]]);
            assert!(
                (ours - v[2 + c]).abs() <= 6e-4 * v[2 + c].abs() + 1e-30,
                "{what}: x {x} y {y} channel {c}: {ours} vs {}",
                v[2 + c]
            );
        }
    }
}

#[test]
fn all_orientations_agree_with_pvalue() {
    let Some(pvalue) = radiance_tool("pvalue") else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    // 9×10 so that both scanline lengths use new RLE; values 1..=90 in scanline order.
    let input: String = (1..=90).map(|i| format!("{i} {} 0.5\n", 100 - i)).collect();
    let orders = [
        ["-y", "10", "+x", "9"],
        ["-y", "10", "-x", "9"],
        ["+y", "10", "+x", "9"],
        ["+y", "10", "-x", "9"],
        ["+x", "9", "+y", "10"],
        ["+x", "9", "-y", "10"],
        ["-x", "9", "+y", "10"],
        ["-x", "9", "-y", "10"],
    ];
    for order in orders {
        let mut args = vec!["-r", "-h", "-H", "-d"];
        args.extend(order);
        let bytes = run(&pvalue, &args, input.as_bytes());
        let path = dir.path().join("o.hdr");
        std::fs::write(&path, bytes).expect("saves");
        let pic = read_picture(&path, &Limits::default()).expect("reads");
        assert_eq!((pic.width(), pic.height()), (9, 10), "{order:?}: size");
        assert_matches_pvalue(&pvalue, &path, &pic, &order.join(" "));
    }
}

#[test]
fn pfilt_exposure_and_rpict_view_are_read() {
    let (Some(pvalue), Some(pfilt), Some(oconv), Some(rpict)) = (
        radiance_tool("pvalue"),
        radiance_tool("pfilt"),
        radiance_tool("oconv"),
        radiance_tool("rpict"),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = "void light glow 0 0 3 100 80 60\nglow sphere lamp 0 0 4 0 0 5 1\n\
                 void plastic grey 0 0 5 .5 .5 .5 0 0\ngrey sphere ball 0 0 4 1.5 0 6 1\n";
    let oct = run(&oconv, &["-"], scene.as_bytes());
    let oct_path = dir.path().join("s.oct");
    std::fs::write(&oct_path, oct).expect("saves");
    let rendered = run(
        &rpict,
        &[
            "-vtv",
            "-vp",
            "0",
            "0",
            "0",
            "-vd",
            "0",
            "0",
            "1",
            "-vu",
            "0",
            "1",
            "0",
            "-vh",
            "40",
            "-vv",
            "30",
            "-x",
            "24",
            "-y",
            "18",
            "-ps",
            "1",
            oct_path.to_str().expect("utf-8"),
        ],
        b"",
    );
    let pic_path = dir.path().join("r.hdr");
    std::fs::write(&pic_path, &rendered).expect("saves");
    let pic = read_picture(&pic_path, &Limits::default()).expect("reads rpict output");
    let view = pic.info.view.clone().expect("rpict writes VIEW=");
    assert!(view.contains("-vtv") && view.contains("-vh 40"), "view {view:?}");
    assert_matches_pvalue(&pvalue, &pic_path, &pic, "rpict");

    let filtered = run(&pfilt, &["-1", "-e", "2", pic_path.to_str().expect("utf-8")], b"");
    let f_path = dir.path().join("f.hdr");
    std::fs::write(&f_path, filtered).expect("saves");
    let f = read_picture(&f_path, &Limits::default()).expect("reads pfilt output");
    assert!((f.info.exposure - 2.0).abs() < 1e-3, "EXPOSURE from pfilt: {}", f.info.exposure);
    assert!(
        f.info.other_lines.iter().any(|l| l.starts_with("pfilt")),
        "command lines kept: {:?}",
        f.info.other_lines
    );
    assert_matches_pvalue(&pvalue, &f_path, &f, "pfilt");
    // Raw values: pfilt doubled them and recorded it; we report, not undo.
    let (a, b) = (pic.pixels.sum(), f.pixels.sum());
    assert!((b / a - 2.0).abs() < 0.02, "raw values doubled: {a} → {b}");
}

#[test]
fn ra_xyze_output_is_xyz_of_radiance_primaries() {
    let (Some(pvalue), Some(ra_xyze)) = (radiance_tool("pvalue"), radiance_tool("ra_xyze")) else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let rgb_path = dir.path().join("rgb.hdr");
    write_picture(&rgb_path, ramp(6, 11).view(), OutputFormat::Radiance, &WriteOptions::default())
        .expect("writes");
    let xyz = run(&ra_xyze, &[rgb_path.to_str().expect("utf-8")], b"");
    let xyz_path = dir.path().join("xyz.hdr");
    std::fs::write(&xyz_path, xyz).expect("saves");
    let (rgb, xyz) = (
        read_picture(&rgb_path, &Limits::default()).expect("reads rgb"),
        read_picture(&xyz_path, &Limits::default()).expect("reads xyz"),
    );
    assert_eq!(xyz.info.format, PictureFormat::RadianceXyze, "format");
    assert_eq!(xyz.info.encoding, ColorEncoding::Xyz, "encoding");
    assert_matches_pvalue(&pvalue, &xyz_path, &xyz, "ra_xyze");
    // ra_xyze stores XYZ = M·RGB and records EXPOSURE = 1/179 (so that Y / EXPOSURE is cd/m²).
    assert!((xyz.info.exposure * 179.0 - 1.0).abs() < 1e-3, "exposure {}", xyz.info.exposure);
    // The Y row of RADIANCE's RGB→XYZ matrix (color.h: CIE_rf, CIE_gf, CIE_bf).
    let m = [[0.0; 3], [0.2651, 0.6701, 0.0648], [0.0; 3]];
    for r in 0..6 {
        for c in 0..11 {
            let p: Vec<f64> = (0..3).map(|k| f64::from(rgb.pixels[[r, c, k]])).collect();
            let want_y: f64 = (0..3).map(|k| m[1][k] * p[k]).sum();
            let got_y = f64::from(xyz.pixels[[r, c, 1]]);
            let max = p.iter().fold(0f64, |a, &b| a.max(b));
            assert!((got_y - want_y).abs() <= 0.01 * max, "Y at {r},{c}: {got_y} vs {want_y}");
        }
    }
}

#[test]
fn radiance_reads_what_we_write() {
    let (Some(pvalue), Some(getinfo)) = (radiance_tool("pvalue"), radiance_tool("getinfo")) else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    for (h, w) in [(4, 5), (7, 300)] {
        let path = dir.path().join(format!("ours{w}.hdr"));
        let opts = WriteOptions {
            header_lines: vec!["vismatch --test".into(), "VIEW= -vta -vh 180 -vv 180".into()],
            primaries: Some(Primaries::SRGB),
            ..WriteOptions::default()
        };
        write_picture(&path, ramp(h, w).view(), OutputFormat::Radiance, &opts).expect("writes");
        let pic = read_picture(&path, &Limits::default()).expect("reads");
        assert_matches_pvalue(&pvalue, &path, &pic, &format!("ours {w}"));
        let info = String::from_utf8_lossy(&run(&getinfo, &[path.to_str().expect("utf-8")], b""))
            .into_owned();
        assert!(
            info.contains("vismatch --test") && info.contains("PRIMARIES= 0.64 0.33"),
            "getinfo: {info}"
        );
    }
}
