//! Layered OpenEXR through the binary (`--layer`): Blender's one-part multi-layer files, the
//! default choice, choosing by name, and the errors that list the layers.

use crate::util::*;
use exr::prelude::*;
use std::path::{Path, PathBuf};

/// A channel's value at pixel (x, y).
type Values = fn(usize, usize) -> f32;

/// A one-part file with `channels` (name, value at pixel (x, y)), `w`×`h`, as Blender writes
/// its passes.
fn write_exr(dir: &Path, name: &str, channels: &[(&str, Values)]) -> PathBuf {
    let (w, h) = (48, 32);
    let list: Vec<AnyChannel<FlatSamples>> = channels
        .iter()
        .map(|&(n, f)| {
            let v: Vec<f32> = (0..w * h).map(|i| f(i % w, i / w)).collect();
            AnyChannel::new(n, FlatSamples::F32(v))
        })
        .collect();
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        Encoding::default(),
        AnyChannels::sort(list.into()),
    );
    let path = dir.join(name);
    Image::from_layer(layer).write().to_file(&path).expect("writes");
    path
}

/// A render's Combined pass: a log gradient 0.1…10⁴ cd/m² (raw units of 1/179 cd/m²).
fn combined(x: usize, _: usize) -> f32 {
    0.1 * 1e5f32.powf(x as f32 / 47.0) / K
}

fn blender(dir: &Path) -> PathBuf {
    write_exr(
        dir,
        "blender.exr",
        &[
            ("ViewLayer.Combined.R", combined),
            ("ViewLayer.Combined.G", combined),
            ("ViewLayer.Combined.B", combined),
            ("ViewLayer.Combined.A", |_, _| 1.0),
            ("ViewLayer.Depth.Z", |x, y| (x + y) as f32),
            ("ViewLayer.Normal.X", |_, y| y as f32 / 31.0),
            ("ViewLayer.Normal.Y", |_, _| 0.5),
            ("ViewLayer.Normal.Z", |x, _| x as f32 / 47.0),
        ],
    )
}

/// Runs vismatch and returns (exit code, stderr, the JSON report when it succeeded).
fn run(input: &Path, dir: &Path, args: &[&str]) -> (Option<i32>, String, serde_json::Value) {
    let json = dir.join("r.json");
    let _ = std::fs::remove_file(&json);
    let o = vismatch()
        .arg(input)
        .arg("-o")
        .arg(dir.join("out.pfm"))
        .arg("--json")
        .arg(&json)
        .args(args)
        .output()
        .expect("runs");
    let report = std::fs::read_to_string(&json)
        .map(|t| serde_json::from_str(&t).expect("JSON"))
        .unwrap_or(serde_json::Value::Null);
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned(), report)
}

#[test]
fn blender_multilayer_maps_the_combined_pass_or_the_layer_named() {
    let d = tempfile::tempdir().unwrap();
    let input = blender(d.path());
    let (code, err, r) = run(&input, d.path(), &["--explain"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(r["input"]["layer"]["name"], "ViewLayer.Combined", "recorded: {}", r["input"]);
    assert_eq!(r["input"]["layer"]["rule"], "only", "the only RGB layer");
    assert_eq!(r["input"]["format"], "openexr", "format");
    assert!(err.contains("layer ViewLayer.Combined (the only layer"), "--explain: {err}");
    // Luminances of the Combined pass: 0.1…10⁴ cd/m².
    let max = r["luminance"]["max"].as_f64().unwrap();
    assert!((max / 1e4 - 1.0).abs() < 0.01, "the Combined pass's luminance, max {max}");
    let combined = std::fs::read(d.path().join("out.pfm")).unwrap();

    let (code, err, r) = run(&input, d.path(), &["--layer", "ViewLayer.Normal"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(r["input"]["layer"]["name"], "ViewLayer.Normal", "the layer asked for");
    assert_eq!(r["input"]["layer"]["rule"], "asked", "and why");
    let max = r["luminance"]["max"].as_f64().unwrap();
    assert!(max < 179.0, "the normals' values (at most 1 a channel), max {max} cd/m²");
    assert!(std::fs::read(d.path().join("out.pfm")).unwrap() != combined, "another picture");

    // pcond's front end takes the same option.
    let out = d.path().join("p.hdr");
    vismatch()
        .args(["pcond", "--layer", "ViewLayer.Normal"])
        .arg(&input)
        .arg(&out)
        .assert()
        .success();
    assert!(out.is_file(), "pcond --layer wrote its picture");
}

#[test]
fn layer_errors_list_the_layers_on_one_line() {
    let d = tempfile::tempdir().unwrap();
    let input = blender(d.path());
    let (code, err, _) = run(&input, d.path(), &["--layer", "nope"]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    let named = format!("vismatch: error: {}: ", input.display());
    assert!(err.starts_with(&named), "names the file: {err}");
    for part in [
        "\"nope\"",
        "ViewLayer.Combined (A, B, G, R)",
        "ViewLayer.Depth (Z)",
        "ViewLayer.Normal (X, Y, Z)",
    ] {
        assert!(err.contains(part), "{part} in {err}");
    }
    let (code, err, _) = run(&input, d.path(), &["--layer", "ViewLayer.Depth"]);
    assert_eq!(code, Some(2), "a depth pass is no picture: {err}");
    assert!(err.contains("ViewLayer.Depth (Z)"), "{err}");

    // Two RGB passes, neither the beauty: the reader will not guess.
    let grey = |_: usize, _: usize| 0.5;
    let passes = write_exr(
        d.path(),
        "passes.exr",
        &[
            ("diffuse.R", grey),
            ("diffuse.G", grey),
            ("diffuse.B", grey),
            ("specular.R", grey),
            ("specular.G", grey),
            ("specular.B", grey),
        ],
    );
    let (code, err, _) = run(&passes, d.path(), &[]);
    assert_eq!(code, Some(2), "{err}");
    let out = d.path().join("out.pfm");
    assert!(!out.exists(), "the refused runs (every one so far) wrote nothing");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains("diffuse (B, G, R), specular (B, G, R)"), "lists both: {err}");
    assert!(err.contains("--layer"), "says how to choose: {err}");
    let (code, err, r) = run(&passes, d.path(), &["--layer", "specular"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(r["input"]["layer"]["name"], "specular", "chosen by name");

    // A RADIANCE picture has no layers: asking for one is not silently ignored.
    let hdr = write_hdr(d.path(), "flat.hdr", &constant(8, 8, 50.0), None);
    let (code, err, _) = run(&hdr, d.path(), &["--layer", "beauty"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("has no layers"), "{err}");
    let (code, _, r) = run(&hdr, d.path(), &[]);
    assert_eq!(code, Some(0), "without --layer");
    assert!(r["input"].get("layer").is_none(), "no layer in a RADIANCE report: {}", r["input"]);
}
