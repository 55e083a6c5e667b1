//! Golden outputs: a hash of every file the `vismatch` binary writes for the test corpus and
//! the rendered scenes, against the table `tests/data/golden/hashes.tsv` recorded from main.
//!
//! A change not meant to change outputs must leave every output byte-identical; this
//! test is how that is shown. It runs the binary over every picture of tests/data/valid/ with
//! the main CLI's option sets ([`CORPUS_SETS`]), and, when RADIANCE is found, over every scene
//! of tests/scenes with the conformance [`OPTION_SETS`] through `vismatch pcond` and with
//! [`SCENE_SETS`] through the main CLI. Each output (picture, `--map` / `-x` file) is one case:
//! `source | options | file`, and its SHA-256 is compared with the table's; so is each rendered
//! scene's own (`scene/<name> | (render.sh) | input.hdr`). The JSON report holds timings and is
//! not hashed.
//!
//! A RADIANCE output's header carries the command line (with the binary's absolute path and
//! the input's) and the input's `CAPDATE=` / `GMT=` times: those lines are left out of the
//! hash, the rest of the header and all the pixels are in, so the hash is the same on any
//! machine, checkout and thread count.
//!
//! The runs go in parallel; a third of their CPU time is pcond's every-pair veil on the 180°
//! fisheyes (`--compat pcond`, `pcond -h`, `-v`). The test prints its own run time;
//! docs/pcond-compat.md, "Design notes", has a measured one.
//!
//! With `REGENERATE=1` the table is rewritten instead of compared. Do that only when a change
//! is *meant* to change outputs, with `tests/scenes/record-golden.sh` (which finds RADIANCE,
//! so the scene cases are recorded too), and say so in the commit. Without RADIANCE the scene
//! cases are skipped (under CI that fails, as in the conformance test); the corpus cases run
//! regardless.

use crate::oracle::{self, repo};
use crate::OPTION_SETS;
use rayon::prelude::*;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// The committed table, relative to the repository root.
const TABLE: &str = "tests/data/golden/hashes.tsv";

/// Main-CLI option sets run on every corpus picture: options, output file. The default run
/// also writes `--map`.
const CORPUS_SETS: [(&str, &str); 15] = [
    ("", "out.png"),
    ("", "out.hdr"),
    ("", "out.tif"),
    ("", "out.pfm"),
    ("", "out.exr"),
    ("--depth 16", "out.png"),
    ("--contrast linear", "out.png"),
    ("--contrast none", "out.png"),
    ("--veil on --acuity on --color on", "out.png"),
    ("--veil off --acuity off --color off", "out.png"),
    ("--compat pcond", "out.png"),
    ("--linear", "out.png"),
    ("--veil-exact --veil-opening 0", "out.png"),
    ("--map-exact", "out.png"),
    // The exact blur, affordable here because every corpus picture is small (512×384 at most).
    ("--acuity-exact --acuity on", "out.png"),
];

/// Options a corpus picture gets on every run, written into its cases' source: the panorama
/// has no `VIEW=` saying it is equirectangular (tests/data/cases.tsv passes the same).
fn picture_options(name: &str) -> &'static str {
    match name {
        "panorama.hdr" => "--projection equirect",
        _ => "",
    }
}

/// Main-CLI option sets run on every scene, each also writing `--map`.
const SCENE_SETS: [(&str, &str); 4] = [
    ("", "out.png"),
    ("--veil on --acuity on --color on", "out.png"),
    ("", "out.hdr"),
    ("--compat pcond", "out.png"),
];

/// The map file every run that writes one names (`--map` or `-x`).
const MAP: &str = "map.txt";

/// One run of the binary and the files of it that are hashed.
struct Run {
    /// `valid/<file>` or `scene/<name>`.
    source: String,
    input: PathBuf,
    /// Through `vismatch pcond` (pcond's syntax) rather than the main CLI.
    pcond: bool,
    /// The case's options as written in its id.
    opts: String,
    /// Options passed before [`Run::opts`] that the id gives in its source
    /// ([`picture_options`]).
    extra: &'static str,
    /// The picture written, a file name in the run's directory.
    out: &'static str,
    /// Whether the run also writes [`MAP`].
    map: bool,
}

impl Run {
    fn main_cli(source: String, input: PathBuf, opts: &str, out: &'static str, map: bool) -> Self {
        Self { source, input, pcond: false, opts: opts.to_string(), extra: "", out, map }
    }

    /// The case id of one of its files.
    fn id(&self, file: &str) -> String {
        let opts = match (self.pcond, self.opts.is_empty()) {
            (true, true) => "pcond".to_string(),
            (true, false) => format!("pcond {}", self.opts),
            (false, true) => "(defaults)".to_string(),
            (false, false) => self.opts.clone(),
        };
        // A main-CLI map names its run's picture: the same options write it with each format.
        let file = match (file == MAP, self.pcond) {
            (true, true) => format!("-x {MAP}"),
            (true, false) => format!("--map {MAP}, with {}", self.out),
            (false, _) => file.to_string(),
        };
        format!("{} | {opts} | {file}", self.source)
    }

    /// Runs the binary in a fresh directory (outputs named relative to it, so no command line
    /// names a temporary path) and hashes its files: `(id, hash or what went wrong)`.
    fn hashes(&self) -> Vec<(String, Result<String, String>)> {
        let files: Vec<&str> = std::iter::once(self.out).chain(self.map.then_some(MAP)).collect();
        let ids = files.iter().map(|f| self.id(f));
        let fail = |why: String| -> Vec<(String, Result<String, String>)> {
            ids.clone().map(|id| (id, Err(why.clone()))).collect()
        };
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => return fail(format!("temporary directory: {e}")),
        };
        let bin = env!("CARGO_BIN_EXE_vismatch");
        let mut cmd = Command::new(bin);
        cmd.current_dir(dir.path());
        let opts = self.extra.split_whitespace().chain(self.opts.split_whitespace());
        if self.pcond {
            cmd.arg("pcond").args(opts).args(["-x", MAP]).arg(&self.input).arg(self.out);
        } else {
            cmd.arg(&self.input).args(["-o", self.out]).args(opts);
            if self.map {
                cmd.args(["--map", MAP]);
            }
        }
        let out = match cmd.output() {
            Ok(o) => o,
            Err(e) => return fail(format!("{bin}: {e}")),
        };
        if !out.status.success() {
            return fail(format!(
                "{}: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        // Header lines naming these machine-dependent paths are left out of the hash.
        let paths = [bin.to_string(), self.input.display().to_string()];
        ids.zip(&files)
            .map(|(id, f)| {
                let hash = std::fs::read(dir.path().join(f))
                    .map_err(|e| format!("{f}: {e}"))
                    .and_then(|bytes| digest(f, &bytes, &paths));
                (id, hash)
            })
            .collect()
    }
}

/// The SHA-256 of a file, in hex. For a RADIANCE picture (`.hdr`) the header's lines that
/// name one of `paths` (the command line) or give a time (`CAPDATE=`, `GMT=`, echoed from the
/// input) are left out; the rest of the header and everything after it are hashed.
fn digest(name: &str, bytes: &[u8], paths: &[String]) -> Result<String, String> {
    let mut h = Sha256::new();
    if name.ends_with(".hdr") {
        let end = bytes
            .windows(2)
            .position(|w| w == b"\n\n")
            .ok_or_else(|| format!("{name}: no end of header"))?;
        let header = std::str::from_utf8(&bytes[..end])
            .map_err(|e| format!("{name}: header not UTF-8: {e}"))?;
        for line in header.lines() {
            let timed = line.starts_with("CAPDATE=") || line.starts_with("GMT=");
            if !timed && !paths.iter().any(|p| line.contains(p.as_str())) {
                h.update(line.as_bytes());
                h.update(b"\n");
            }
        }
        h.update(&bytes[end..]);
    } else {
        h.update(bytes);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// A run of every main-CLI option set on every corpus picture.
fn corpus_runs() -> Vec<Run> {
    let dir = repo().join("tests/data/valid");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/data/valid")
        .filter_map(Result::ok)
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    names.sort();
    names
        .iter()
        .flat_map(|name| {
            let dir = &dir;
            let extra = picture_options(name);
            let source = match extra {
                "" => format!("valid/{name}"),
                _ => format!("valid/{name} {extra}"),
            };
            CORPUS_SETS.iter().map(move |&(opts, out)| {
                let map = opts.is_empty() && out == "out.png";
                Run { extra, ..Run::main_cli(source.clone(), dir.join(name), opts, out, map) }
            })
        })
        .collect()
}

/// The pcond option sets and [`SCENE_SETS`] on every scene.
fn scene_runs(scenes: &[(String, PathBuf)]) -> Vec<Run> {
    scenes
        .iter()
        .flat_map(|(name, pic)| {
            let source = format!("scene/{name}");
            let pcond = OPTION_SETS.iter().map({
                let (source, pic) = (source.clone(), pic.clone());
                move |o| Run {
                    pcond: true,
                    ..Run::main_cli(source.clone(), pic.clone(), o, "out.hdr", true)
                }
            });
            let main = SCENE_SETS
                .iter()
                .map(move |&(o, out)| Run::main_cli(source.clone(), pic.clone(), o, out, true));
            pcond.chain(main)
        })
        .collect()
}

/// Parses the table: id → hash.
fn read_table(text: &str) -> BTreeMap<String, String> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let (id, hash) =
                l.split_once('\t').unwrap_or_else(|| panic!("{TABLE}: no tab in `{l}`"));
            (id.to_string(), hash.to_string())
        })
        .collect()
}

#[test]
fn every_output_matches_its_recorded_hash() {
    let t0 = Instant::now();
    let regenerate = std::env::var_os("REGENERATE").is_some();
    let mut runs = corpus_runs();
    let scenes = oracle::Radiance::find().map(|tools| oracle::render_scenes(&tools));
    let rendered = t0.elapsed();
    if let Some(scenes) = &scenes {
        runs.extend(scene_runs(scenes));
    }
    let t1 = Instant::now();
    let mut results: Vec<(String, Result<String, String>)> =
        runs.par_iter().flat_map_iter(Run::hashes).collect();
    // The rendered scenes themselves, so that a render that came out differently (render.sh
    // says it is repeatable, but it runs outside this repository) shows as such, not as a
    // change of every scene output.
    for (name, pic) in scenes.iter().flatten() {
        let hash = std::fs::read(pic)
            .map_err(|e| format!("{}: {e}", pic.display()))
            .and_then(|bytes| digest("input.hdr", &bytes, &[]));
        results.push((format!("scene/{name} | (render.sh) | input.hdr"), hash));
    }
    eprintln!(
        "golden: {} cases from {} runs in {:.1} s (finding or rendering the scenes: {:.1} s){}",
        results.len(),
        runs.len(),
        t1.elapsed().as_secs_f64(),
        rendered.as_secs_f64(),
        if scenes.is_none() { "; scene cases skipped, RADIANCE not found" } else { "" }
    );
    let errors: Vec<String> = results
        .iter()
        .filter_map(|(id, r)| r.as_ref().err().map(|e| format!("{id}: {e}")))
        .collect();
    assert!(errors.is_empty(), "{} run(s) failed:\n{}", errors.len(), errors.join("\n"));
    let n = results.len();
    let made: BTreeMap<String, String> =
        results.into_iter().map(|(id, r)| (id, r.expect("no errors, checked above"))).collect();
    assert_eq!(made.len(), n, "two cases with one id");
    let path = repo().join(TABLE);
    if regenerate {
        assert!(scenes.is_some(), "REGENERATE=1 needs RADIANCE to record the scene cases");
        let text: String = made.iter().map(|(id, h)| format!("{id}\t{h}\n")).collect();
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("creates the folder");
        std::fs::write(&path, text).expect("writes the table");
        eprintln!("golden: wrote {} hashes to {}", made.len(), path.display());
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{TABLE}: {e}"));
    let table = read_table(&text);
    let mut diffs: Vec<String> = made
        .iter()
        .filter_map(|(id, h)| match table.get(id) {
            Some(t) if t == h => None,
            Some(t) => Some(format!("{id}: {h}, recorded {t}")),
            None => Some(format!("{id}: not in the table")),
        })
        .collect();
    diffs.extend(
        table
            .keys()
            .filter(|id| !made.contains_key(*id) && (scenes.is_some() || id.starts_with("valid/")))
            .map(|id| format!("{id}: in the table but not made")),
    );
    assert!(
        diffs.is_empty(),
        "{} of {} outputs differ from {TABLE} (if the change is meant to change outputs, \
         re-record with tests/scenes/record-golden.sh and say so in the commit):\n{}",
        diffs.len(),
        made.len(),
        diffs.join("\n")
    );
}
