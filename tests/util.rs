//! Pictures the tests build, and helpers to run the binary.

use ndarray::Array3;
use std::path::{Path, PathBuf};
use vismatch::io::{write_picture, ColorEncoding, OutputFormat, WriteOptions};

/// RADIANCE's white efficacy: raw value = cd/m² / 179.
pub(crate) const K: f32 = 179.0;

/// A picture of constant luminance `l` cd/m² (grey).
pub(crate) fn constant(w: usize, h: usize, l: f32) -> Array3<f32> {
    Array3::from_elem((h, w, 3), l / K)
}

/// A window scene: a wall around `wall` cd/m² (brighter toward the window,
/// ×0.3…×2) with a window around `window` cd/m² in its upper right (a sky
/// gradient, ×0.5…×1.5), plus a ±20% checker texture on both so detail can
/// be checked. The smooth variation fills the histogram between the levels,
/// as in a real room; a bare two-level scene needs no compression.
pub(crate) fn window_scene(w: usize, h: usize, wall: f32, window: f32) -> Array3<f32> {
    let mut p = Array3::<f32>::zeros((h, w, 3));
    for y in 0..h {
        for x in 0..w {
            let in_window = x > w / 2 && x < w * 9 / 10 && y > h / 8 && y < h / 2;
            let base = if in_window {
                window * (0.5 + y as f32 / (h as f32 / 2.0))
            } else {
                wall * (0.3 + 1.7 * x as f32 / w as f32)
            };
            // ±20% checker texture, 8-pixel squares.
            let tex = if ((x / 8) + (y / 8)) % 2 == 0 { 1.2 } else { 0.8 };
            for c in 0..3 {
                p[[y, x, c]] = base * tex / K;
            }
        }
    }
    p
}

/// A horizontal log gradient from `lo` to `hi` cd/m².
pub(crate) fn gradient(w: usize, h: usize, lo: f32, hi: f32) -> Array3<f32> {
    let mut p = Array3::<f32>::zeros((h, w, 3));
    for x in 0..w {
        let t = x as f32 / (w.max(2) - 1) as f32;
        let l = lo * (hi / lo).powf(t);
        for y in 0..h {
            for c in 0..3 {
                p[[y, x, c]] = l / K;
            }
        }
    }
    p
}

/// Write `p` as a RADIANCE picture with a perspective view header.
pub(crate) fn write_hdr(dir: &Path, name: &str, p: &Array3<f32>, view: Option<&str>) -> PathBuf {
    let path = dir.join(name);
    let opts = WriteOptions {
        header_lines: view.map(|v| vec![format!("VIEW= {v}")]).unwrap_or_default(),
        encoding: ColorEncoding::Rgb,
        ..WriteOptions::default()
    };
    write_picture(&path, p.view(), OutputFormat::Radiance, &opts).expect("write test picture");
    path
}

/// stderr of a failed run: exactly one line, `vismatch: error: ...`.
pub(crate) fn one_line_error(out: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "one line: {err:?}");
    assert!(err.starts_with("vismatch: error: "), "prefix: {err:?}");
    err
}

/// The `vismatch` binary as a command.
pub(crate) fn vismatch() -> assert_cmd::Command {
    assert_cmd::Command::new(env!("CARGO_BIN_EXE_vismatch"))
}

/// Read the (world, display) pairs of a `--map` file.
pub(crate) fn read_map(path: &Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(path)
        .expect("map file")
        .lines()
        .map(|l| {
            let mut it = l.split_whitespace().map(|t| t.parse::<f64>().expect("number"));
            (it.next().expect("world"), it.next().expect("display"))
        })
        .collect()
}

/// Says on the terminal that `test` did not run and why, or fails it under CI (`CI` set),
/// where everything it needs is installed by `.ci/run`. libtest captures `eprintln!` from a
/// passing test, so a skipped test would read as passed; a write to the stderr handle itself
/// is not captured and shows in `cargo test`'s output.
pub(crate) fn not_run(test: &str, why: &str) {
    use std::io::Write;
    assert!(std::env::var_os("CI").is_none(), "CI: {test} cannot run: {why}");
    let _ = writeln!(
        std::io::stderr(),
        "{test}: NOT RUN: {why} (install it with `bash tests/scenes/render.sh`; README.md, \
         \"Conformance with pcond\")"
    );
}

/// The venv that holds pyradiance: `$VISMATCH_VENV`, else `<repo>/.venv` (as `.ci/run` and
/// `tests/scenes/render.sh` make it).
pub(crate) fn venv() -> PathBuf {
    std::env::var_os("VISMATCH_VENV")
        .map_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv"), PathBuf::from)
}

/// RADIANCE's binaries (pcond and pfilt): `$VISMATCH_RADIANCE_BIN`, else pyradiance's in
/// [`venv`]; `None` after [`not_run`] when neither has them.
pub(crate) fn radiance_bin(test: &str) -> Option<PathBuf> {
    let from_venv = std::fs::read_dir(venv().join("lib")).ok().and_then(|d| {
        d.filter_map(Result::ok)
            .map(|e| e.path().join("site-packages/pyradiance/bin"))
            .find(|p| p.join("pcond").is_file())
    });
    let found = std::env::var_os("VISMATCH_RADIANCE_BIN")
        .map(PathBuf::from)
        .into_iter()
        .chain(from_venv)
        .find(|d| d.join("pcond").is_file() && d.join("pfilt").is_file());
    if found.is_none() {
        not_run(test, "RADIANCE's pcond not found (set VISMATCH_RADIANCE_BIN or VISMATCH_VENV)");
    }
    found
}
