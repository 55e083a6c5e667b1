//! The binary as a process: outputs, exit codes, messages, and that a failed
//! run writes nothing and damages nothing (DESIGN §3).

use crate::util::*;
use predicates::prelude::*;

const VIEW: &str = "-vtv -vh 60 -vv 45";

fn scene(dir: &std::path::Path) -> std::path::PathBuf {
    write_hdr(dir, "window.hdr", &window_scene(160, 120, 20.0, 5000.0), Some(VIEW))
}

/// The largest luminance of the scene, cd/m².
fn scene_max() -> f64 {
    let p = window_scene(160, 120, 20.0, 5000.0);
    f64::from(p.iter().cloned().fold(0.0f32, f32::max) * K)
}

#[test]
fn writes_every_output_format() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    for ext in ["png", "jpg", "tif", "hdr", "exr", "pfm"] {
        let out = d.path().join(format!("out.{ext}"));
        vismatch().arg(&input).arg("-o").arg(&out).assert().success();
        let pic = std::fs::metadata(&out).expect("output exists");
        assert!(pic.len() > 100, "{ext} output has content");
        if matches!(ext, "hdr" | "exr" | "pfm") {
            let p = vismatch::io::read_picture(&out, &Default::default()).expect("reads back");
            assert_eq!((p.width(), p.height()), (160, 120), "{ext} size");
            let max = p.pixels.iter().cloned().fold(0.0f32, f32::max);
            assert!(max > 0.5 && max <= 1.05, "{ext}: display-relative values, max {max}");
        }
    }
    // No temporary files left beside the outputs.
    let stray: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(stray.is_empty(), "temporary files left: {stray:?}");
}

#[test]
fn png_depth_16_and_tiff_default_16() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let png = d.path().join("o16.png");
    vismatch().arg(&input).arg("-o").arg(&png).args(["--depth", "16"]).assert().success();
    let img = image::open(&png).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgb16, "16-bit PNG");
    let tif = d.path().join("o.tif");
    vismatch().arg(&input).arg("-o").arg(&tif).assert().success();
    assert_eq!(image::open(&tif).unwrap().color(), image::ColorType::Rgb16, "16-bit TIFF");
    let png8 = d.path().join("o8.png");
    vismatch().arg(&input).arg("-o").arg(&png8).assert().success();
    assert_eq!(image::open(&png8).unwrap().color(), image::ColorType::Rgb8, "8-bit PNG default");
}

#[test]
fn map_and_json_reports() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let (map, json) = (d.path().join("m.txt"), d.path().join("r.json"));
    vismatch()
        .arg(&input)
        .arg("-o")
        .arg(d.path().join("o.png"))
        .arg("--map")
        .arg(&map)
        .arg("--json")
        .arg(&json)
        .assert()
        .success();
    let m = read_map(&map);
    assert_eq!(m.len(), 100, "one line per bin");
    for w in m.windows(2) {
        assert!(w[1].0 > w[0].0, "world luminance increases");
        assert!(w[1].1 >= w[0].1, "mapping is monotonic");
    }
    assert!(m.iter().all(|&(_, ld)| (1.0..=100.0 + 1e-9).contains(&ld)), "within display");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["input"]["width"], 160, "width");
    assert_eq!(r["input"]["projection"], "perspective", "projection");
    assert_eq!(r["input"]["fov_deg"][0], 60.0, "fov from header");
    assert_eq!(r["contrast"]["ceiling"], "human", "default ceiling");
    assert_eq!(r["contrast"]["linear_fallback"], false, "needs compression");
    assert_eq!(r["display"]["max"], 100.0, "display");
    assert_eq!(r["mapping"].as_array().unwrap().len(), 100, "mapping in report");
    let lum = &r["luminance"];
    let max = lum["max"].as_f64().unwrap();
    let expect = scene_max();
    assert!((max - expect).abs() / expect < 0.01, "max luminance {max} vs {expect} (RGBE ~1%)");
    assert_eq!(lum["nonfinite_pixels"], 0, "clean input");
    for stage in ["read", "fovea", "histogram", "map", "write", "total"] {
        assert!(r["timings_ms"][stage].as_f64().is_some(), "timing for {stage}");
    }
    // Effects: the window scene spans over 90:1 (veil) and is photopic.
    assert_eq!(r["effects"]["veil"]["applied"], true, "glare: {}", r["effects"]["veil"]);
    assert_eq!(r["effects"]["acuity"]["applied"], false, "bright: no acuity loss");
    assert_eq!(r["effects"]["color"]["applied"], false, "photopic: colour kept");
    assert_eq!(r["effects"]["color"]["requested"], "auto", "requested");
    assert!(r["effects"]["color"]["reason"].as_str().unwrap().contains("photopic"), "reason");
    assert!(r["timings_ms"]["veil"].as_f64().is_some(), "timing for the veil that ran");
    assert!(r["timings_ms"].get("acuity").is_none(), "no timing for a stage that did not run");
    assert!(r["timings_ms"].get("color").is_none(), "no timing for a stage that did not run");
    // fovea: 2 tan(30°)/1° ≈ 66 columns, capped by nothing here.
    assert_eq!(r["fovea"]["width"], 66, "eq 1 foveal width");
}

#[test]
fn explain_prints_decisions() {
    let d = tempfile::tempdir().unwrap();
    let input = write_hdr(d.path(), "flat.hdr", &constant(32, 32, 50.0), None);
    vismatch()
        .arg(&input)
        .arg("-o")
        .arg(d.path().join("o.png"))
        .arg("--explain")
        .assert()
        .success()
        .stderr(predicate::str::contains("pcond's rule"))
        .stderr(predicate::str::contains("fits the display"))
        .stderr(predicate::str::contains("keeps every level's JND count"));
}

#[test]
fn bad_arguments_exit_1_with_one_line() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let out = d.path().join("o.png");
    for args in [
        vec!["--display-range", "0.5"],
        vec!["--display-max", "-3"],
        vec!["--contrast", "fancy"],
        vec!["--fov", "wide"],
        vec!["--depth", "12"],
        vec!["--view", "-vtq"],
    ] {
        let a = vismatch().arg(&input).arg("-o").arg(&out).args(&args).assert().code(1);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert_eq!(err.lines().count(), 1, "{args:?}: one line: {err}");
        assert!(err.starts_with("vismatch: error: "), "{args:?}: prefix: {err}");
    }
    let a = vismatch().arg(&input).arg("-o").arg(d.path().join("o.gif")).assert().code(1);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("o.gif: unknown output format"), "names the file: {err}");
    assert!(!out.exists(), "nothing written");
}

/// Every way clap refuses a command line keeps its facts when folded to one line (issue 19):
/// what is missing, which argument is unknown, which value is bad and what it may be.
#[test]
fn argument_errors_name_what_is_wrong_on_one_line() {
    let cases: [(&[&str], &str); 6] = [
        (&["-o", "x.png"], "the following required arguments were not provided: <INPUTS>..."),
        (&["in.hdr"], "no output: give -o OUTPUT or --out-dir DIR"),
        (&["in.hdr", "-o", "x.png", "--bogus"], "unexpected argument '--bogus' found"),
        (
            &["in.hdr", "-o", "x.png", "--veil", "maybe"],
            "invalid value 'maybe' for '--veil <VEIL>' [possible values: auto, on, off]",
        ),
        (&["in.hdr", "-o", "x.png", "--fov"], "a value is required for '--fov <H[xV]>'"),
        (&["pcond", "-q", "x.hdr"], "pcond: unknown option -q; usage: vismatch pcond"),
    ];
    for (args, want) in cases {
        let a = vismatch().args(args).assert().code(1);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert_eq!(err.lines().count(), 1, "{args:?}: one line: {err}");
        assert!(err.starts_with(&format!("vismatch: error: {want}")), "{args:?}: {err}");
    }
}

#[test]
fn display_range_message_names_value_and_range() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    vismatch()
        .arg(&input)
        .args(["-o", "x.png", "--display-range", "0.5"])
        .assert()
        .code(1)
        .stderr("vismatch: error: invalid display range 0.5 (expected 1 < range <= 1e8)\n");
}

#[test]
fn bad_inputs_exit_2_and_write_nothing() {
    let d = tempfile::tempdir().unwrap();
    let good = std::fs::read(scene(d.path())).unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty.hdr", vec![]),
        ("garbage.hdr", b"this is not a picture at all\n\x00\x01\x02".to_vec()),
        ("header-only.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n".to_vec()),
        ("zero.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 10\n".to_vec()),
        ("huge.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n".to_vec()),
        ("truncated.hdr", good[..good.len() / 2].to_vec()),
        ("truncated-header.hdr", good[..20].to_vec()),
    ];
    for (name, bytes) in cases {
        let input = d.path().join(name);
        std::fs::write(&input, &bytes).unwrap();
        let out = d.path().join(format!("{name}.png"));
        let a = vismatch().arg(&input).arg("-o").arg(&out).assert().code(2);
        let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
        assert_eq!(err.lines().count(), 1, "{name}: one line: {err}");
        assert!(
            err.starts_with(&format!("vismatch: error: {}: ", input.display())),
            "{name}: {err}"
        );
        assert!(!out.exists(), "{name}: no output file");
    }
    let a = vismatch()
        .arg(d.path().join("missing.hdr"))
        .arg("-o")
        .arg(d.path().join("m.png"))
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("missing.hdr"), "names file");
    vismatch().arg(d.path()).arg("-o").arg(d.path().join("dir.png")).assert().code(2);
}

#[test]
fn failed_run_leaves_existing_output_intact() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("precious.png");
    std::fs::write(&out, b"keep me").unwrap();
    let bad = d.path().join("bad.hdr");
    std::fs::write(&bad, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 10 +X 10\n\x02\x02").unwrap();
    vismatch().arg(&bad).arg("-o").arg(&out).assert().code(2);
    assert_eq!(std::fs::read(&out).unwrap(), b"keep me", "existing output untouched");
}

#[test]
fn unwritable_output_exits_3() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let out = d.path().join("no-such-dir").join("o.png");
    let a = vismatch().arg(&input).arg("-o").arg(&out).assert().code(3);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("o.png") && err.contains("does not exist"), "{err}");
    let a = vismatch().arg(&input).arg("-o").arg(d.path()).assert();
    assert!(matches!(a.get_output().status.code(), Some(1) | Some(3)), "directory as output");
}

#[test]
fn panoramas_are_recognised_or_named() {
    use exr::prelude::{self as x, WritableImage};
    let dir = tempfile::tempdir().unwrap();
    // An equirectangular OpenEXR with its envmap attribute: mapped as a 360°×180° panorama.
    let (w, h) = (128usize, 64usize);
    let write = |path: &std::path::Path, envmap: bool| {
        let channels = x::SpecificChannels::rgb(|p: x::Vec2<usize>| {
            let l = if p.y() < h / 2 { 2.0f32 } else { 0.1 };
            (l, l, l)
        });
        let attributes = x::LayerAttributes {
            environment_map: envmap
                .then_some(exr::meta::attribute::EnvironmentMap::LatitudeLongitude),
            ..x::LayerAttributes::default()
        };
        let layer = x::Layer::new((w, h), attributes, x::Encoding::SMALL_LOSSLESS, channels);
        x::Image::from_layer(layer).write().to_file(path).unwrap();
    };
    let (pano, plain) = (dir.path().join("pano.exr"), dir.path().join("plain.exr"));
    write(&pano, true);
    write(&plain, false);
    let json = dir.path().join("r.json");
    let o = vismatch()
        .arg(&pano)
        .arg("-o")
        .arg(dir.path().join("o.png"))
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("warning"),
        "no warning for a named panorama"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["input"]["projection"], "equirect", "{}", r["input"]);
    assert_eq!(r["input"]["fov_deg"][0], 360.0, "{}", r["input"]);
    // Without the attribute: a warning on stderr that names the option.
    let o = vismatch().arg(&plain).arg("-o").arg(dir.path().join("o.png")).output().unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning") && err.contains("--projection equirect"), "{err}");
}

/// `cat in.hdr | vismatch - -o - --format png > out.png`: the picture through both pipes is the
/// one the files give, byte for byte.
#[test]
fn pipes_in_and_out() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let bytes = std::fs::read(&input).unwrap();
    let json = d.path().join("r.json");
    let a = vismatch()
        .args(["-", "-o", "-", "--format", "png", "--json"])
        .arg(&json)
        .write_stdin(bytes.clone())
        .assert()
        .success();
    let piped = a.get_output().stdout.clone();
    let png = image::load_from_memory_with_format(&piped, image::ImageFormat::Png).expect("a PNG");
    assert_eq!((png.width(), png.height()), (160, 120), "the picture's size");
    let file = d.path().join("o.png");
    vismatch().arg(&input).arg("-o").arg(&file).assert().success();
    assert!(std::fs::read(&file).unwrap() == piped, "the same PNG as from the files");
    // The sidecar still goes to its file; the report names the source.
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["input"]["path"], "<stdin>", "the report names standard input");

    // Any reader's format from its signature, any writer's by --format.
    let pfm = d.path().join("in.pfm");
    vismatch().arg(&input).arg("-o").arg(&pfm).assert().success();
    for (source, format) in [(&pfm, "exr"), (&input, "pfm"), (&input, "hdr"), (&input, "tif")] {
        let a = vismatch()
            .args(["-", "-o", "-", "--format", format])
            .write_stdin(std::fs::read(source).unwrap())
            .assert()
            .success();
        let out = a.get_output().stdout.clone();
        if format == "tif" {
            let t = image::load_from_memory_with_format(&out, image::ImageFormat::Tiff).unwrap();
            assert_eq!((t.width(), t.height()), (160, 120), "TIFF size");
            continue;
        }
        let opts = vismatch::io::ReadOptions::default();
        let p = vismatch::io::read_picture_from(std::io::Cursor::new(out), &opts).expect(format);
        assert_eq!((p.width(), p.height()), (160, 120), "{format} through the pipes");
    }
    // --format also names a file's format whatever its name.
    let plain = d.path().join("picture");
    vismatch().arg(&input).arg("-o").arg(&plain).args(["--format", "png"]).assert().success();
    assert!(std::fs::read(&plain).unwrap() == piped, "--format png on an extensionless file");
}

#[test]
fn pipe_errors_are_one_line_and_name_the_stream() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let one_line = |a: &assert_cmd::assert::Assert| {
        let o = a.get_output();
        assert!(o.stdout.is_empty(), "nothing on standard output");
        let err = String::from_utf8(o.stderr.clone()).unwrap();
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        err
    };
    let bytes = std::fs::read(&input).unwrap();
    let a = vismatch().args(["-", "-o", "-"]).write_stdin(bytes.clone()).assert().code(1);
    assert!(one_line(&a).contains("name its format with --format"), "--format is needed");
    let a =
        vismatch().args(["-", "-o", "-", "--format", "gif"]).write_stdin(bytes).assert().code(1);
    assert!(one_line(&a).contains("gif"), "an unknown format is named");
    let a = vismatch().args(["-", "-o", "-", "--format", "png"]).write_stdin("").assert().code(2);
    assert_eq!(one_line(&a), "vismatch: error: <stdin>: invalid picture: empty file\n", "named");
    let a = vismatch()
        .args(["-", "-o", "-", "--format", "png"])
        .write_stdin(b"garbage, not a picture".to_vec())
        .assert()
        .code(2);
    assert!(one_line(&a).starts_with("vismatch: error: <stdin>: invalid picture"), "named");
    // Several inputs or --out-dir: standard input has no name to write under.
    let out = d.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for args in [vec!["-", "--out-dir"], vec![input.to_str().unwrap(), "-", "--out-dir"]] {
        let a = vismatch().args(&args).arg(&out).write_stdin("").assert().code(1);
        assert!(one_line(&a).contains("standard input (-) is one picture"), "{args:?}");
    }
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "nothing written");
    let a = vismatch().arg(&input).arg("--out-dir").arg(&out).args(["--format", "png"]).assert();
    assert!(one_line(&a.code(1)).contains("--ext"), "--out-dir names its format by --ext");
}

/// `vismatch pcond` keeps pcond's conventions (a RADIANCE picture, standard output without an
/// output name) and reads `-`, as the main command does.
#[test]
fn pcond_reads_standard_input() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let bytes = std::fs::read(&input).unwrap();
    let from_file = vismatch().args(["pcond", "-s"]).arg(&input).output().unwrap();
    assert!(from_file.status.success(), "{}", String::from_utf8_lossy(&from_file.stderr));
    for out in [&["-"][..], &[][..]] {
        let a = vismatch().args(["pcond", "-s", "-"]).args(out).write_stdin(bytes.clone()).assert();
        let piped = a.success().get_output().stdout.clone();
        let limits = vismatch::io::Limits::default();
        let (p, f) = (
            vismatch::io::read_radiance(&piped[..], &limits).expect("a picture"),
            vismatch::io::read_radiance(&from_file.stdout[..], &limits).expect("a picture"),
        );
        assert_eq!(p.pixels, f.pixels, "the same picture from a pipe ({out:?})");
    }
    // -i reads fixations from standard input: the picture cannot come from there too.
    let a = vismatch().args(["pcond", "-i", "0.5", "-"]).write_stdin(bytes).assert().code(1);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("-i reads its data from standard input"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}

/// The stderr of a failed run, and its exit code.
fn failure(cmd: &mut assert_cmd::Command) -> (Option<i32>, String) {
    let o = cmd.output().expect("runs");
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// r26: `--out-dir` (the main command and `vismatch smooth`) and `--effect-maps` make their
/// folder and its parents, as README's own `vismatch frames/*.hdr --out-dir out` expects; a
/// file in the way is named, and nothing is written.
#[test]
fn r26_output_folders_are_made_when_missing() {
    let d = tempfile::tempdir().unwrap();
    let a = write_hdr(d.path(), "a.hdr", &window_scene(48, 36, 20.0, 5000.0), Some(VIEW));
    let b = write_hdr(d.path(), "b.hdr", &window_scene(48, 36, 2.0, 800.0), Some(VIEW));
    let out = d.path().join("new/sub");
    vismatch().arg(&a).arg(&b).arg("--out-dir").arg(&out).arg("--quiet").assert().success();
    for stem in ["a", "b"] {
        let png = out.join(format!("{stem}.png"));
        assert!(std::fs::metadata(&png).is_ok_and(|m| m.len() > 100), "{} written", png.display());
    }
    let maps = d.path().join("maps/of/a");
    vismatch()
        .arg(&a)
        .arg("-o")
        .arg(d.path().join("a.png"))
        .arg("--effect-maps")
        .arg(&maps)
        .assert()
        .success();
    assert!(std::fs::read_dir(&maps).unwrap().count() > 0, "the effect maps are written");
    let measured = d.path().join("a.json");
    vismatch().arg("histogram").arg(&a).arg("-o").arg(&measured).assert().success();
    let state = d.path().join("new2");
    vismatch().arg("smooth").arg(&measured).arg("--out-dir").arg(&state).assert().success();
    assert!(state.join("a.json").is_file(), "smooth writes its state into the new folder");

    // A file where the folder should be, or where one of its parents should be.
    let blocker = d.path().join("blocker");
    std::fs::write(&blocker, "kept").unwrap();
    let inside = blocker.join("sub");
    let c = d.path().join("c.png");
    let runs: [(&str, Vec<&std::ffi::OsStr>); 4] = [
        ("--out-dir", vec![a.as_os_str(), b.as_os_str(), "--out-dir".as_ref(), blocker.as_ref()]),
        ("a parent", vec![a.as_os_str(), b.as_os_str(), "--out-dir".as_ref(), inside.as_ref()]),
        (
            "smooth",
            vec!["smooth".as_ref(), measured.as_ref(), "--out-dir".as_ref(), blocker.as_ref()],
        ),
        (
            "--effect-maps",
            vec![
                a.as_os_str(),
                "-o".as_ref(),
                c.as_ref(),
                "--effect-maps".as_ref(),
                blocker.as_ref(),
            ],
        ),
    ];
    for (what, args) in runs {
        let (code, err) = failure(vismatch().args(&args));
        assert_eq!(code, Some(3), "{what}: an output error: {err}");
        assert_eq!(
            err,
            format!("vismatch: error: {}: exists and is not a directory\n", blocker.display()),
            "{what}: the file in the way is named"
        );
    }
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "kept", "the file is untouched");
    assert!(!c.exists(), "no picture before the folder is made");

    // A folder the system will not make says why (here, /sys takes no new entries; run as a
    // user, a folder without write permission does the same).
    let denied = if std::path::Path::new("/sys/kernel").is_dir() {
        std::path::PathBuf::from("/sys/vismatch-r26/out")
    } else {
        return;
    };
    let (code, err) = failure(vismatch().arg(&a).arg("--out-dir").arg(&denied));
    assert_eq!(code, Some(3), "an output error: {err}");
    let start = format!("vismatch: error: {}: cannot create the directory: ", denied.display());
    assert!(err.starts_with(&start) && err.lines().count() == 1, "says why, on one line: {err}");
}

/// What bash's completion function offers for the words typed so far (the last one being
/// completed), with `vismatch completions bash` loaded.
fn bash_completes(script: &std::path::Path, words: &[&str]) -> Vec<String> {
    let body = format!(
        "source {}\nCOMP_WORDS=({})\nCOMP_CWORD=$(( ${{#COMP_WORDS[@]}} - 1 ))\n\
         COMP_LINE=\"${{COMP_WORDS[*]}}\"\nCOMP_POINT=${{#COMP_LINE}}\n\
         _vismatch vismatch \"${{COMP_WORDS[COMP_CWORD]}}\" \"${{COMP_WORDS[COMP_CWORD-1]}}\" 2>/dev/null\n\
         printf '%s\\n' \"${{COMPREPLY[@]}}\"\n",
        script.display(),
        words.iter().map(|w| format!("'{w}'")).collect::<Vec<_>>().join(" ")
    );
    let o = std::process::Command::new("bash").arg("-c").arg(body).output().expect("bash runs");
    String::from_utf8_lossy(&o.stdout).lines().map(str::to_string).collect()
}

/// r26: completions for every shell and the man page come from the argument definitions, and
/// cover each subcommand.
#[test]
fn r26_completions_and_the_man_page_cover_every_subcommand() {
    let d = tempfile::tempdir().unwrap();
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let o = vismatch().args(["completions", shell]).output().unwrap();
        assert!(o.status.success(), "{shell}: {}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        for option in ["display-max", "fps", "veil-opening", "tau-cone"] {
            assert!(text.contains(option), "{shell}'s script knows --{option}");
        }
    }
    let (code, err) = failure(vismatch().args(["completions", "tcsh"]));
    assert_eq!(code, Some(1), "an unknown shell is a bad argument: {err}");
    assert!(err.starts_with("vismatch: error: ") && err.lines().count() == 1, "{err}");

    let script = d.path().join("vismatch.bash");
    std::fs::write(&script, vismatch().args(["completions", "bash"]).output().unwrap().stdout)
        .unwrap();
    for (words, expected) in [
        (&["vismatch", "in.hdr", "--display-m"][..], "--display-max"),
        (&["vismatch", "pcond", "--veil"][..], "--veil-opening"),
        (&["vismatch", "pcond", "-"][..], "-u"),
        (&["vismatch", "histogram", "--lay"][..], "--layer"),
        (&["vismatch", "smooth", "--tau-c"][..], "--tau-cone"),
        (&["vismatch", "complet"][..], "completions"),
        (&["vismatch", "completions", "fi"][..], "fish"),
    ] {
        let offered = bash_completes(&script, words);
        assert!(offered.iter().any(|w| w == expected), "{words:?} offers {expected}: {offered:?}");
    }

    let o = vismatch().arg("man").output().unwrap();
    assert!(o.status.success(), "man: {}", String::from_utf8_lossy(&o.stderr));
    let page = d.path().join("vismatch.1");
    std::fs::write(&page, &o.stdout).unwrap();
    let rendered = std::process::Command::new("man")
        .arg("-l")
        .arg(&page)
        .env("MANWIDTH", "100")
        .env("MANPAGER", "cat")
        .env("PAGER", "cat")
        .output();
    let Ok(rendered) = rendered else {
        assert!(std::env::var_os("CI").is_none(), "CI must have man (apt-get install man-db)");
        eprintln!("SKIPPED: rendering the man page (apt-get install man-db)");
        return;
    };
    assert!(
        rendered.status.success(),
        "man -l renders: {}",
        String::from_utf8_lossy(&rendered.stderr)
    );
    // Text for a terminal may carry overstrikes (`X\bX` bold, `_\bX` underlined): each
    // character followed by a backspace is dropped with it.
    let raw: Vec<char> = String::from_utf8_lossy(&rendered.stdout).chars().collect();
    let text: String = raw
        .iter()
        .enumerate()
        .filter(|&(i, &c)| c != '\u{8}' && raw.get(i + 1) != Some(&'\u{8}'))
        .map(|(_, &c)| c)
        .collect();
    for expected in [
        "VISMATCH PCOND",
        "VISMATCH HISTOGRAM",
        "VISMATCH SMOOTH",
        "VISMATCH COMPLETIONS",
        "--display-max",
        "--veil-opening",
        "--tau-cone",
    ] {
        assert!(text.contains(expected), "the page renders {expected}:\n{text}");
    }
}
