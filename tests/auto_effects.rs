//! Issue 5 (r5): `auto` simulates only the effects a scene calls for, decided by the change each
//! would make to the 8-bit sRGB output. The contract, on the PNG path itself:
//!
//! - wherever `auto` skips an effect, forcing it on (the other effects as `auto` decided them)
//!   changes the output by at most 1 code value on 99.9% of the pixels and 2 anywhere;
//! - on scenes built to need an effect, `auto` applies it, and forcing it off changes the
//!   output by more than 3 code values on at least 1% of the pixels.
//!
//! The synthetic scenes are in absolute cd/m²: some sit just under a threshold, some are ones
//! pcond's `check2do` rules get wrong (checked against `--compat pcond`, which decides by
//! them). The rendered RADIANCE scenes of `tests/scenes` are checked too when
//! `tests/scenes/render.sh` can provide them.

use crate::util::{vismatch, write_hdr, K};
use ndarray::Array3;
use std::path::{Path, PathBuf};

const EFFECTS: [&str; 3] = ["veil", "acuity", "color"];

/// A grey picture from a luminance function of (x, y), cd/m².
fn grey(w: usize, h: usize, f: impl Fn(usize, usize) -> f32) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, _)| f(x, y) / K)
}

/// Decoded 8-bit RGB output and the JSON report of one run.
fn run(dir: &Path, input: &Path, tag: &str, args: &[&str]) -> (Vec<u8>, serde_json::Value) {
    let (png, json) = (dir.join(format!("{tag}.png")), dir.join(format!("{tag}.json")));
    vismatch()
        .arg(input)
        .arg("-o")
        .arg(&png)
        .arg("--json")
        .arg(&json)
        .args(args)
        .assert()
        .success();
    let img = image::open(&png).expect("decode the PNG").to_rgb8().into_raw();
    let report =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("report")).expect("json");
    (img, report)
}

fn applied(report: &serde_json::Value, effect: &str) -> bool {
    report["effects"][effect]["applied"].as_bool().expect("applied is a bool")
}

/// Share of pixels with some channel changed by more than 1 and by more than 3 code values,
/// and the largest change.
fn difference(a: &[u8], b: &[u8]) -> (f64, f64, u8) {
    assert_eq!(a.len(), b.len(), "same size");
    let (mut over1, mut over3, mut max) = (0usize, 0usize, 0u8);
    for (pa, pb) in a.chunks_exact(3).zip(b.chunks_exact(3)) {
        let d = pa.iter().zip(pb).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        over1 += usize::from(d > 1);
        over3 += usize::from(d > 3);
        max = max.max(d);
    }
    let n = (a.len() / 3) as f64;
    (over1 as f64 / n, over3 as f64 / n, max)
}

/// What a scene is expected to show: `auto`'s decision for some effects, pcond's rules' for
/// some, and the effects it was built to need (forcing those off must change the picture).
#[derive(Default)]
struct Expect {
    auto: [Option<bool>; 3],
    pcond: [Option<bool>; 3],
    needs: [bool; 3],
}

/// Run `auto`, then force each effect the other way with the rest fixed as `auto` chose, and
/// check the contract; `extra` options go to every run.
fn check_scene(dir: &Path, input: &Path, name: &str, expect: &Expect, extra: &[&str]) {
    let (auto, report) = run(dir, input, &format!("{name}-auto"), extra);
    let decided: Vec<bool> = EFFECTS.iter().map(|e| applied(&report, e)).collect();
    let fixed = |e: &str| extra.contains(&format!("--{e}").as_str());
    for (i, effect) in EFFECTS.iter().enumerate() {
        if fixed(effect) {
            continue;
        }
        let reason = report["effects"][effect]["reason"].as_str().unwrap_or("").to_string();
        if let Some(want) = expect.auto[i] {
            assert_eq!(decided[i], want, "{name}: auto {effect}: {reason}");
        }
        let mut args: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        for (j, other) in EFFECTS.iter().enumerate().filter(|(_, o)| !fixed(o)) {
            let on = if i == j { !decided[j] } else { decided[j] };
            args.extend([format!("--{other}"), (if on { "on" } else { "off" }).to_string()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (forced, _) = run(dir, input, &format!("{name}-{effect}"), &args);
        let (over1, over3, max) = difference(&auto, &forced);
        eprintln!(
            "{name}: {effect} {}: forcing it {} changes >1 code on {:.3}% of pixels, >3 on \
             {:.3}%, max {max}",
            if decided[i] { "applied" } else { "skipped" },
            if decided[i] { "off" } else { "on" },
            100.0 * over1,
            100.0 * over3
        );
        if decided[i] {
            if expect.needs[i] {
                assert!(over3 >= 0.01, "{name}: {effect} needed: >3 codes on {over3} ({reason})");
            }
        } else {
            assert!(
                over1 <= 0.001 && max <= 2,
                "{name}: {effect} skipped but forcing it on changes >1 code on {over1}, max \
                 {max} ({reason})"
            );
        }
    }
    if expect.pcond.iter().any(Option::is_some) {
        let mut args = vec!["--compat", "pcond"];
        args.extend_from_slice(extra);
        let (_, pc) = run(dir, input, &format!("{name}-pcond"), &args);
        for (i, effect) in EFFECTS.iter().enumerate() {
            if let Some(want) = expect.pcond[i] {
                assert_eq!(applied(&pc, effect), want, "{name}: pcond's rules for {effect}");
            }
        }
    }
}

/// A wall at about 2 cd/m² with a 120 cd/m² panel: 60:1, under pcond's 90:1 veil threshold,
/// yet the panel's glare visibly lifts the wall around it. Grey, so pcond's colour rule (its
/// 5th percentile is mesopic) simulates a colour loss that changes nothing.
#[test]
fn r5_veil_needed_under_pcond_range_and_grey_mesopic_scene() {
    let d = tempfile::tempdir().unwrap();
    let p = grey(160, 120, |x, y| {
        let tex = if (x / 4 + y / 4) % 2 == 0 { 1.1 } else { 0.9 };
        let panel = x > 60 && x < 100 && y > 30 && y < 70;
        if panel {
            120.0
        } else {
            2.0 * tex * (0.8 + 0.4 * x as f32 / 160.0)
        }
    });
    let input = write_hdr(d.path(), "panel.hdr", &p, Some("-vtv -vh 40 -vv 30"));
    let expect = Expect {
        auto: [Some(true), None, Some(false)],
        pcond: [Some(false), None, Some(true)],
        needs: [true, false, false],
    };
    check_scene(d.path(), &input, "panel", &expect, &[]);
}

/// A smooth 100:1 ramp across a 170° view: over pcond's 90:1, but the veil of a ramp raises
/// every sample by nearly the same fraction, which the histogram adjustment maps away. The
/// predicted change (0.88 codes when written) sits just under the threshold.
#[test]
fn r5_veil_skipped_over_pcond_range_just_under_threshold() {
    let d = tempfile::tempdir().unwrap();
    let (w, h) = (340, 40);
    let p = grey(w, h, |x, _| 10.0 * 100f32.powf(x as f32 / (w - 1) as f32));
    let input = write_hdr(d.path(), "ramp.hdr", &p, Some("-vta -vh 170 -vv 20"));
    let expect = Expect {
        auto: [Some(false), None, None],
        pcond: [Some(true), None, None],
        ..Expect::default()
    };
    check_scene(d.path(), &input, "ramp", &expect, &[]);
}

/// A dark 1000:1 ramp (10⁻⁴ to 0.1 cd/m²) at 4.4 pixels/°: pcond blurs because the eye's
/// acuity at its 5th percentile is under the picture's pixels per degree, but the eye still
/// resolves the picture's Nyquist limit (2.2 cycles/°) everywhere, so the paper's filter would
/// not touch a pixel. Grey, so no colour loss shows either.
#[test]
fn r5_acuity_and_colour_skipped_where_pcond_applies_them() {
    let d = tempfile::tempdir().unwrap();
    let p = grey(160, 120, |x, y| {
        let tex = if (x / 4 + y / 4) % 2 == 0 { 1.1 } else { 0.9 };
        tex * 1e-4 * 1000f32.powf(x as f32 / 160.0)
    });
    let input = write_hdr(d.path(), "night.hdr", &p, Some("-vtv -vh 40 -vv 30"));
    let expect = Expect {
        auto: [None, Some(false), Some(false)],
        pcond: [None, Some(true), Some(true)],
        ..Expect::default()
    };
    check_scene(d.path(), &input, "night", &expect, &[]);
}

/// A bright grey room (27-33 cd/m²) with a small dark corner (4% of the view) of saturated red
/// and blue stripes at 0.4 cd/m²: pcond's 5th percentile is photopic, so it keeps the colour;
/// the eye adapted to that corner is mesopic and loses most of it.
#[test]
fn r5_colour_needed_in_a_small_dark_region() {
    let d = tempfile::tempdir().unwrap();
    let (w, h) = (160usize, 120usize);
    let red = [1.0f32, 0.15, 0.1];
    let blue = [0.1f32, 0.2, 1.0];
    let p = Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        if x < 32 && y >= h - 24 {
            let col = if (x / 4) % 2 == 0 { red } else { blue };
            let lum = 0.265 * col[0] + 0.670 * col[1] + 0.065 * col[2];
            0.4 * col[c] / lum / K
        } else {
            let tex = if (x / 4 + y / 4) % 2 == 0 { 1.1 } else { 0.9 };
            30.0 * tex / K
        }
    });
    let input = write_hdr(d.path(), "corner.hdr", &p, Some("-vtv -vh 40 -vv 30"));
    let expect = Expect {
        auto: [None, None, Some(true)],
        pcond: [None, None, Some(false)],
        needs: [false, false, true],
    };
    check_scene(d.path(), &input, "corner", &expect, &[]);
}

/// A 1-pixel checkerboard at 20 pixels/° in a 0.0015-0.0045 cd/m² room, with contrast
/// ±`k`: the eye resolves about 3 cycles/° there, so the checks merge.
fn dark_checker(k: f32) -> Array3<f32> {
    grey(240, 160, |x, y| {
        let c = if (x + y) % 2 == 0 { 1.0 + k } else { 1.0 - k };
        0.003 * c * (0.5 + x as f32 / 240.0)
    })
}

#[test]
fn r5_acuity_needed_for_dark_detail() {
    let d = tempfile::tempdir().unwrap();
    let input = write_hdr(d.path(), "checker.hdr", &dark_checker(0.6), Some("-vtv -vh 12 -vv 8"));
    let expect =
        Expect { auto: [None, Some(true), None], needs: [false, true, false], ..Expect::default() };
    check_scene(d.path(), &input, "checker", &expect, &[]);
}

/// The same checkerboard at ±4%: the blur's change (0.88 codes when written) sits just under
/// the threshold.
#[test]
fn r5_acuity_skipped_just_under_threshold() {
    let d = tempfile::tempdir().unwrap();
    let input = write_hdr(d.path(), "faint.hdr", &dark_checker(0.04), Some("-vtv -vh 12 -vv 8"));
    let expect = Expect { auto: [None, Some(false), None], ..Expect::default() };
    check_scene(d.path(), &input, "faint", &expect, &[]);
}

/// A dim (0.5-1.5 cd/m², mesopic) wall with a faint warm tint (R and B ±2%): the colour loss
/// (0.89 codes when written) sits just under the threshold.
#[test]
fn r5_colour_skipped_just_under_threshold() {
    let d = tempfile::tempdir().unwrap();
    let p = Array3::from_shape_fn((120, 160, 3), |(_, x, c)| {
        let tint = [1.02f32, 1.0, 0.98][c];
        tint * (0.5 + x as f32 / 160.0) / K
    });
    let input = write_hdr(d.path(), "tint.hdr", &p, Some("-vtv -vh 40 -vv 30"));
    let expect = Expect { auto: [None, None, Some(false)], ..Expect::default() };
    check_scene(d.path(), &input, "tint", &expect, &[]);
}

/// The rendered scenes, from RADIANCE's cache via `tests/scenes/render.sh` (which renders only
/// what is missing), or `None` with a notice when RADIANCE (pyradiance) is not available.
fn rendered_scenes() -> Option<Vec<PathBuf>> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/render.sh");
    let venv = std::env::var_os("VISMATCH_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv"));
    let has_radiance = std::process::Command::new(venv.join("bin/python"))
        .args(["-c", "import pyradiance"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_radiance {
        eprintln!(
            "skipped: pyradiance not installed in {} (see tests/scenes/render.sh)",
            venv.display()
        );
        return None;
    }
    let out = std::process::Command::new("bash")
        .arg(&script)
        .env("VISMATCH_VENV", &venv)
        .output()
        .expect("run render.sh");
    assert!(out.status.success(), "render.sh: {}", String::from_utf8_lossy(&out.stderr));
    Some(String::from_utf8_lossy(&out.stdout).lines().map(PathBuf::from).collect())
}

/// Every rendered scene: wherever `auto` skips an effect, forcing it on is invisible. The
/// fisheye's 180×180 foveal grid makes its veil sum slow at the test profile's opt-level, so
/// its acuity and colour are checked with the veil off in every run (still `auto` decisions).
#[test]
fn r5_rendered_scenes_keep_the_skip_contract() {
    let Some(scenes) = rendered_scenes() else { return };
    let d = tempfile::tempdir().unwrap();
    for path in &scenes {
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene").to_string();
        let extra: &[&str] =
            if name.starts_with("office-fisheye") { &["--veil", "off"] } else { &[] };
        check_scene(d.path(), path, &name, &Expect::default(), extra);
    }
}
