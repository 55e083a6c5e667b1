//! `auto` simulates only the effects a scene calls for, decided by the change each would make to
//! the 8-bit sRGB output. The contract the `r5_` tests guard (named, as ripgrep names its
//! regression tests, after the issue that set it), on the PNG path itself:
//!
//! - wherever `auto` skips an effect, forcing it on (the other effects as `auto` decided them)
//!   changes the output by at most 1 code value on 99.9% of the pixels and 2 anywhere;
//! - on scenes built to need an effect, `auto` applies it, and forcing it off changes the
//!   output by more than 3 code values on at least 1% of the pixels.
//!
//! The synthetic scenes are in absolute cd/m²: some sit just under a threshold, some are ones
//! pcond's `check2do` rules get wrong (checked against `--compat pcond`, which decides by
//! them). Their expected decisions were set under the published mapping
//! (`--ceiling-rule paper`: several of them fit the display, where Ward's factor and the
//! default JND curve show a dark corner differently), so those are asserted under it; the
//! contract itself is checked under the default rule as well. The rendered RADIANCE scenes of `tests/scenes` are checked too when
//! `tests/scenes/render.sh` can provide them.

use crate::auto_scenes::{self as scenes, Scene};
use crate::util::{not_run, venv, vismatch, write_hdr};
use std::path::{Path, PathBuf};

const EFFECTS: [&str; 3] = ["veil", "acuity", "color"];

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

/// Write a scene and check it.
fn check(scene: Scene, expect: &Expect) {
    let d = tempfile::tempdir().unwrap();
    eprintln!("{}: {}", scene.name, scene.about);
    let input =
        write_hdr(d.path(), &format!("{}.hdr", scene.name), &scene.pixels, Some(scene.view));
    check_scene(d.path(), &input, scene.name, expect, &PAPER_RULE);
    check_scene(d.path(), &input, scene.name, &Expect::default(), &[]);
}

/// The mapping the synthetic scenes' expected decisions were set under (module docs).
const PAPER_RULE: [&str; 2] = ["--ceiling-rule", "paper"];

#[test]
fn r5_veil_needed_under_pcond_range_and_grey_mesopic_scene() {
    let expect = Expect {
        auto: [Some(true), None, Some(false)],
        pcond: [Some(false), None, Some(true)],
        needs: [true, false, false],
    };
    check(scenes::panel(), &expect);
}

#[test]
fn r5_veil_skipped_over_pcond_range_just_under_threshold() {
    let expect = Expect {
        auto: [Some(false), None, None],
        pcond: [Some(true), None, None],
        ..Expect::default()
    };
    check(scenes::ramp(), &expect);
}

/// On a 130×130 foveal grid, with the exact O(n²) sum asked for (`--veil-opening 0`; the
/// default grouped sum decides directly), the estimate decides a plainly invisible veil without
/// the sum, and leaves a borderline one to it; both skips keep the contract, and so does the
/// default.
#[test]
fn r5_wide_views_decide_the_veil_from_the_estimate_when_they_can() {
    let d = tempfile::tempdir().unwrap();
    // The estimate is of eq 9's veil, so it decides only under eq 9's normalisation.
    let exact = ["--veil-opening", "0", "--ceiling-rule", "paper", "--veil-norm", "eq9"];
    for (scene, estimated) in [(scenes::wide3(), true), (scenes::wide10(), false)] {
        let input =
            write_hdr(d.path(), &format!("{}.hdr", scene.name), &scene.pixels, Some(scene.view));
        let (_, report) = run(d.path(), &input, &format!("{}-explain", scene.name), &exact);
        let reason = report["effects"]["veil"]["reason"].as_str().unwrap_or("");
        assert_eq!(reason.contains("the estimated veil"), estimated, "{}: {reason}", scene.name);
        let expect = Expect { auto: [Some(false), None, None], ..Expect::default() };
        check_scene(d.path(), &input, scene.name, &expect, &exact);
        check_scene(d.path(), &input, scene.name, &expect, &PAPER_RULE);
        check_scene(d.path(), &input, scene.name, &Expect::default(), &[]);
    }
}

#[test]
fn r5_acuity_and_colour_skipped_where_pcond_applies_them() {
    let expect = Expect {
        auto: [None, Some(false), Some(false)],
        pcond: [None, Some(true), Some(true)],
        ..Expect::default()
    };
    check(scenes::night(), &expect);
}

#[test]
fn r5_colour_needed_in_a_small_dark_region() {
    let expect = Expect {
        auto: [None, None, Some(true)],
        pcond: [None, None, Some(false)],
        needs: [false, false, true],
    };
    check(scenes::corner(), &expect);
}

#[test]
fn r5_acuity_needed_for_dark_detail() {
    let expect =
        Expect { auto: [None, Some(true), None], needs: [false, true, false], ..Expect::default() };
    check(scenes::checker(), &expect);
}

#[test]
fn r5_acuity_skipped_just_under_threshold() {
    check(scenes::faint(), &Expect { auto: [None, Some(false), None], ..Expect::default() });
}

#[test]
fn r5_colour_skipped_just_under_threshold() {
    check(scenes::tint(), &Expect { auto: [None, None, Some(false)], ..Expect::default() });
}

/// A 1×1 picture has a 2×2 foveal grid, three cells of which hold no pixel: they must not be
/// taken for black pixels the veil would light up.
#[test]
fn r5_tiny_picture_has_no_phantom_veil() {
    let d = tempfile::tempdir().unwrap();
    let p = ndarray::Array3::from_elem((1, 1, 3), 5.0 / 179.0);
    let input = write_hdr(d.path(), "one.hdr", &p, Some("-vtv -vh 40 -vv 30"));
    check_scene(
        d.path(),
        &input,
        "one",
        &Expect { auto: [Some(false), None, None], ..Expect::default() },
        &[],
    );
}

/// The analysis decides the same, and the output has the same bytes, on one thread as on many.
#[test]
fn r5_decisions_do_not_depend_on_the_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let s = scenes::corner();
    let input = write_hdr(d.path(), "corner.hdr", &s.pixels, Some(s.view));
    let mut outs = Vec::new();
    for threads in ["1", "3"] {
        let (png, json) =
            (d.path().join(format!("{threads}.png")), d.path().join(format!("{threads}.json")));
        vismatch()
            .env("RAYON_NUM_THREADS", threads)
            .arg(&input)
            .arg("-o")
            .arg(&png)
            .arg("--json")
            .arg(&json)
            .assert()
            .success();
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        outs.push((std::fs::read(&png).unwrap(), report["effects"].clone()));
    }
    assert_eq!(outs[0].1, outs[1].1, "same decisions and figures");
    assert!(outs[0].0 == outs[1].0, "same PNG bytes for 1 and 3 threads");
}

/// The plan in `--explain`, and the JSON timings: the analysis is timed, skipped stages are
/// absent, forced ones present.
#[test]
fn r5_explain_prints_the_plan_and_timings_show_the_analysis() {
    let d = tempfile::tempdir().unwrap();
    let s = scenes::ramp();
    let input = write_hdr(d.path(), "ramp.hdr", &s.pixels, Some(s.view));
    let out = vismatch()
        .arg(&input)
        .arg("-o")
        .arg(d.path().join("o.png"))
        .arg("--explain")
        .args(PAPER_RULE)
        .output()
        .expect("run");
    assert!(out.status.success(), "runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("plan: veil skipped (auto), acuity skipped (auto), colour skipped (auto)"),
        "plan line: {err}"
    );
    assert!(
        err.contains("veil: skipped: the largest predicted change is 0."),
        "veil reason: {err}"
    );
    assert!(err.contains("within the visibility threshold of 1 code value"), "threshold: {err}");
    let (_, auto) = run(d.path(), &input, "auto", &PAPER_RULE);
    let t = &auto["timings_ms"];
    assert!(t["analysis"].as_f64().is_some_and(|v| v > 0.0), "analysis timed: {t}");
    for stage in ["veil", "acuity", "color"] {
        assert!(t.get(stage).is_none(), "{stage} did not run, so it has no timing: {t}");
    }
    let p = &auto["effects"]["veil"]["prediction"];
    assert!(p["max_codes"].as_f64().is_some_and(|v| v < 1.0), "prediction in the report: {p}");
    assert_eq!(p["threshold_codes"].as_f64(), Some(1.0), "threshold in the report");
    let (_, on) = run(d.path(), &input, "on", &["--veil", "on"]);
    assert!(on["timings_ms"]["veil"].as_f64().is_some(), "forced veil is timed");
    assert_eq!(on["effects"]["veil"]["reason"], "requested", "forced reason");
}

/// The rendered scenes, from RADIANCE's cache via `tests/scenes/render.sh` (which renders only
/// what is missing), or `None` with a notice when RADIANCE (pyradiance) is not available.
fn rendered_scenes() -> Option<Vec<PathBuf>> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/render.sh");
    let venv = venv();
    let has_radiance = std::process::Command::new(venv.join("bin/python"))
        .args(["-c", "import pyradiance"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_radiance {
        not_run(
            "auto effects on the rendered scenes",
            &format!("pyradiance not installed in {}", venv.display()),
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
