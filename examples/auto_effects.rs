//! The table of `docs/auto-effects.md`: for each scene, the decisions of vismatch's `auto` and of
//! pcond's rules (`--compat pcond`), the time of `auto` against all three effects on, and how far
//! apart the two 8-bit PNG outputs are.
//!
//! Run by `tests/scenes/update-auto-doc.sh`, or by hand:
//! `cargo run --release --example auto_effects -- [RENDERED.hdr ...]`. The synthetic scenes of
//! `tests/auto_scenes.rs` come first, then the pictures given. It runs the release `vismatch`
//! binary beside it (`target/release/vismatch`), each timed configuration `RUNS` times (the
//! shortest counts), and
//! prints the Markdown rows on standard output.

#[path = "../tests/auto_scenes.rs"]
mod auto_scenes;

use std::path::{Path, PathBuf};
use std::process::Command;
use vismatch::io::{write_picture, ColorEncoding, OutputFormat, WriteOptions};

/// Runs of each timed configuration; the table takes the shortest total, the best estimate of
/// the work itself on a machine shared with other jobs.
const RUNS: usize = 5;

const EFFECTS: [&str; 3] = ["veil", "acuity", "color"];

/// One run's decoded 8-bit output and report.
struct Run {
    rgb: Vec<u8>,
    report: serde_json::Value,
}

fn run(exe: &Path, input: &Path, out: &Path, args: &[&str]) -> Run {
    let (png, json) = (out.with_extension("png"), out.with_extension("json"));
    let status = Command::new(exe)
        .arg(input)
        .arg("-o")
        .arg(&png)
        .arg("--json")
        .arg(&json)
        .args(args)
        .status()
        .expect("run vismatch");
    assert!(status.success(), "vismatch {} {args:?}", input.display());
    let rgb = image::open(&png).expect("decode the PNG").to_rgb8().into_raw();
    let report =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("report")).expect("json");
    Run { rgb, report }
}

/// The run with the shortest `timings_ms.total` of `RUNS`, and that total.
fn timed(exe: &Path, input: &Path, out: &Path, args: &[&str]) -> (f64, Run) {
    let mut best: Option<(f64, Run)> = None;
    for _ in 0..RUNS {
        let r = run(exe, input, out, args);
        let t = r.report["timings_ms"]["total"].as_f64().expect("total time");
        if best.as_ref().is_none_or(|(b, _)| t < *b) {
            best = Some((t, r));
        }
    }
    best.expect("at least one run")
}

/// The command-line flag of an effect of the report.
fn flag(effect: &str) -> &'static str {
    match effect {
        "veil" => "--veil",
        "acuity" => "--acuity",
        _ => "--color",
    }
}

/// "on 32.1" / "off 0.72" for each effect of a paper-mode report; "on" / "off" for pcond's.
fn decisions(report: &serde_json::Value) -> String {
    EFFECTS
        .iter()
        .map(|e| {
            let d = &report["effects"][*e];
            let word = if d["applied"].as_bool().unwrap_or(false) { "**on**" } else { "off" };
            match d["prediction"]["max_codes"].as_f64() {
                Some(c) => format!("{word} {c:.2}"),
                None => word.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join(" · ")
}

/// Share of pixels (percent) with a channel more than 1 code value apart, and the largest gap.
fn difference(a: &[u8], b: &[u8]) -> (f64, u8) {
    let (mut over, mut max) = (0usize, 0u8);
    for (pa, pb) in a.chunks_exact(3).zip(b.chunks_exact(3)) {
        let d = pa.iter().zip(pb).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        over += usize::from(d > 1);
        max = max.max(d);
    }
    (100.0 * over as f64 / (a.len() / 3).max(1) as f64, max)
}

fn main() {
    let exe = std::env::current_exe()
        .ok()
        .and_then(|p| Some(p.parent()?.parent()?.join("vismatch")))
        .filter(|p| p.is_file())
        .expect("the vismatch binary beside target/*/examples (cargo build --release)");
    let dir = tempfile::tempdir().expect("temporary directory");
    let mut scenes: Vec<(String, String, PathBuf)> = Vec::new();
    for s in auto_scenes::all() {
        let path = dir.path().join(format!("{}.hdr", s.name));
        let opts = WriteOptions {
            header_lines: vec![format!("VIEW= {}", s.view)],
            encoding: ColorEncoding::Rgb,
            ..WriteOptions::default()
        };
        write_picture(&path, s.pixels.view(), OutputFormat::Radiance, &opts).expect("write scene");
        scenes.push((s.name.to_string(), format!("synthetic: {}", s.about), path));
    }
    for arg in std::env::args().skip(1) {
        let path = PathBuf::from(arg);
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
        // render.sh names pictures <scene>-<hash>.hdr.
        let name = stem.rsplit_once('-').map_or(stem, |(n, _)| n).to_string();
        scenes.push((name, "rendered (tests/scenes)".to_string(), path));
    }
    println!(
        "| scene | kind | vismatch `auto`: veil · acuity · colour (predicted codes) | pcond's rules \
         | `auto` ms (analysis) | its effects forced ms | `auto` ÷ forced | all on ms | saved \
         | pixels >1 code apart | max apart |"
    );
    println!("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for (name, kind, path) in &scenes {
        let out = dir.path().join(name);
        let (t_auto, auto) = timed(&exe, path, &out.with_file_name(format!("{name}-auto")), &[]);
        let on_args = ["--veil", "on", "--acuity", "on", "--color", "on"];
        let (t_on, on) = timed(&exe, path, &out.with_file_name(format!("{name}-on")), &on_args);
        let pcond =
            run(&exe, path, &out.with_file_name(format!("{name}-pcond")), &["--compat", "pcond"]);
        // The effects `auto` applied forced on, the others off: what `auto` costs beyond them.
        let forced_args: Vec<&str> = EFFECTS
            .iter()
            .flat_map(|e| {
                let on = auto.report["effects"][*e]["applied"].as_bool().unwrap_or(false);
                [flag(e), if on { "on" } else { "off" }]
            })
            .collect();
        let (t_forced, _) =
            timed(&exe, path, &out.with_file_name(format!("{name}-forced")), &forced_args);
        let (over, max) = difference(&auto.rgb, &on.rgb);
        let analysis = auto.report["timings_ms"]["analysis"].as_f64().unwrap_or(0.0);
        println!(
            "| {name} | {kind} | {} | {} | {t_auto:.1} ({analysis:.1}) | {t_forced:.1} | \
             {:.2} | {t_on:.1} | {:.0}% | {over:.3}% | {max} |",
            decisions(&auto.report),
            decisions(&pcond.report),
            t_auto / t_forced,
            100.0 * (t_on - t_auto) / t_on
        );
    }
}
