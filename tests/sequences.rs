//! Sequences (docs/sequences.md): temporal adaptation against each frame mapped on its own, and
//! the command forms: many pictures in one command, `--sequence`, and the three farm steps,
//! which must give the same bytes.

use crate::sequence_scenes::*;
use crate::util::{vismatch, write_hdr};
use std::path::{Path, PathBuf};
use vismatch::pipeline::temporal::TemporalModel;
use vismatch::pipeline::{Config, Effect};

/// The discrimination threshold of a tone curve's change, log10 (Mantiuk et al. 2008).
const THRESHOLD: f64 = 0.0043;

fn effects_off() -> Config {
    Config { veil: Effect::Off, acuity: Effect::Off, color: Effect::Off, ..Config::default() }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

#[test]
fn render_noise_no_longer_flickers_the_tone_curve() {
    let mut rng = Lcg::new(1);
    let frames: Vec<_> = (0..24).map(|_| office(1.0, 0.0, 0.08, &mut rng)).collect();
    let config = Config::default();
    let own = curve_changes(&map_frames(frames.clone(), &config, None));
    let seq = curve_changes(&map_frames(frames, &config, Some(TemporalModel::default())));
    assert!(median(&own) > THRESHOLD, "each frame on its own flickers: {own:?}");
    // After the first step away from the first frame's own noise, every change is below it.
    let later = seq[1..].iter().copied().fold(0.0, f64::max);
    assert!(later < THRESHOLD, "the sequence's tone curve is steady: {seq:?}");
    assert!(seq[0] < 2.0 * THRESHOLD, "even the first step is small: {}", seq[0]);
}

#[test]
fn a_blinking_lamp_no_longer_pulses_the_rest_of_the_picture() {
    let mut rng = Lcg::new(2);
    let frames: Vec<_> = (0..24)
        .map(|i| office(1.0, if i % 2 == 0 { 5000.0 } else { 0.0 }, 0.0, &mut rng))
        .collect();
    let config = effects_off();
    let own = pulse_outside_lamp(&map_frames(frames.clone(), &config, None)[8..]);
    let seq = pulse_outside_lamp(&map_frames(frames, &config, Some(TemporalModel::default()))[8..]);
    assert!(median(&own) > 4.0, "on its own the rest moves with the lamp: {own:?}");
    let worst = seq.iter().copied().fold(0.0, f64::max);
    assert!(worst < 1.0, "in a sequence under a code value a frame: {seq:?}");
}

/// The mean code of a sequence of `n` frames whose light switches from `from` to `to` after
/// 10, and the steady state of the last frame on its own.
fn step(from: f32, to: f32, n: usize) -> (Vec<f64>, f64) {
    let mut rng = Lcg::new(3);
    let frames: Vec<_> =
        (0..10 + n).map(|i| office(if i < 10 { from } else { to }, 0.0, 0.0, &mut rng)).collect();
    let config = Config::default();
    let steady = mean_code(&map_frames(vec![frames[frames.len() - 1].clone()], &config, None)[0]);
    let run = map_frames(frames, &config, Some(TemporalModel::default()));
    (run.iter().map(mean_code).collect(), steady)
}

#[test]
fn darkness_is_adapted_to_gradually_and_settles_in_the_documented_time() {
    // docs/sequences.md: the light switched off settles within 1.5 s (45 frames) at 30 fps.
    let (means, steady) = step(1.0, 0.001, 75);
    assert!((means[9] - means[0]).abs() < 1.0, "the first frames start adapted: {means:?}");
    assert!(means[10] < steady - 10.0, "just after the switch the eye is not yet adapted");
    let rising = means[10..25].windows(2).all(|w| w[1] >= w[0] - 0.5);
    assert!(rising, "then the picture brightens as the eye adapts: {:?}", &means[10..25]);
    let settled = settled_at(&means, steady, 10).expect("settles") - 10;
    assert!((30..=50).contains(&settled), "settled after {settled} frames: {means:?}");
}

#[test]
fn light_is_adapted_to_fast() {
    // docs/sequences.md: the light switched on settles within about half a second.
    let (means, steady) = step(0.001, 1.0, 40);
    assert!(means[10] > steady + 10.0, "dazzled just after the switch: {means:?}");
    let settled = settled_at(&means, steady, 10).expect("settles") - 10;
    assert!((5..=20).contains(&settled), "settled after {settled} frames: {means:?}");
    let (down, steady_down) = step(1.0, 0.001, 75);
    let down = settled_at(&down, steady_down, 10).expect("settles") - 10;
    assert!(settled * 2 < down, "faster to light ({settled}) than to the dark ({down})");
}

/// Frames of a small sequence on disk: a bright office, then the light switched off.
fn frames_on_disk(dir: &Path, n: usize) -> Vec<PathBuf> {
    let mut rng = Lcg::new(4);
    (0..n)
        .map(|i| {
            let p = office(if i < 2 { 1.0 } else { 0.01 }, 0.0, 0.04, &mut rng);
            write_hdr(dir, &format!("f{i:02}.hdr"), &p, Some(VIEW))
        })
        .collect()
}

fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_corrupt_frame_costs_one_line_and_the_others_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut frames = frames_on_disk(dir.path(), 5);
    std::fs::write(&frames[2], b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 10 +X 10\n").unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for seq in [false, true] {
        let mut cmd = vismatch();
        cmd.args(&frames).arg("--out-dir").arg(&out);
        if seq {
            cmd.args(["--sequence", "--force"]);
        }
        let o = cmd.output().unwrap();
        assert_eq!(o.status.code(), Some(2), "a failed input exits 2: {}", stderr_of(&o));
        let err = stderr_of(&o);
        let errors: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(errors.len(), 1, "one line for the bad frame: {err}");
        assert!(errors[0].contains("f02.hdr"), "the line names the file: {err}");
        assert!(err.contains("4 written, 1 failed"), "the summary: {err}");
        for (i, _) in frames.iter().enumerate() {
            let png = out.join(format!("f{i:02}.png"));
            assert_eq!(png.exists(), i != 2, "{}", png.display());
        }
        let stray: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| !e.file_name().to_string_lossy().ends_with(".png"))
            .collect();
        assert!(stray.is_empty(), "no temporary files left: {stray:?}");
    }
    // --fail-fast: one picture at a time, nothing after the bad one is started.
    frames.truncate(4);
    let ff = dir.path().join("ff");
    std::fs::create_dir(&ff).unwrap();
    let o = vismatch()
        .args(&frames)
        .arg("--out-dir")
        .arg(&ff)
        .args(["--fail-fast", "--jobs", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr_of(&o));
    assert!(ff.join("f01.png").exists() && !ff.join("f03.png").exists(), "stopped at f02");
    assert!(stderr_of(&o).contains("not run (--fail-fast)"), "{}", stderr_of(&o));
}

#[test]
fn outputs_newer_than_their_input_are_skipped_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_on_disk(dir.path(), 3);
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let run = |extra: &[&str]| {
        let o = vismatch().args(&frames).arg("--out-dir").arg(&out).args(extra).output().unwrap();
        assert!(o.status.success(), "{}", stderr_of(&o));
        stderr_of(&o)
    };
    assert!(run(&["--ext", "hdr"]).contains("3 written"), "first run");
    let modified = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let before = modified(&out.join("f01.hdr"));
    assert!(run(&["--ext", "hdr"]).contains("0 written, 3 skipped"), "second run");
    assert_eq!(modified(&out.join("f01.hdr")), before, "not rewritten");
    assert!(run(&["--ext", "hdr", "--force"]).contains("3 written"), "forced");
    assert!(run(&["--ext", "hdr", "--quiet"]).is_empty(), "--quiet prints nothing");
}

#[test]
fn many_pictures_refuse_what_cannot_work() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_on_disk(dir.path(), 2);
    let d = dir.path().to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["-o", "x.png"], "give --out-dir"),
        (&["--out-dir", d, "--json", "r.json"], "use --reports"),
        (&["--out-dir", d, "--ext", "gif"], "unknown output format"),
        (&["-o", "x.png", "--out-dir", d], "not both"),
        (&["--out-dir", d, "--jobs", "0"], "invalid jobs"),
        (&["--out-dir", d, "--sequence", "--fps", "0"], "invalid frame rate"),
    ];
    for (args, why) in cases {
        let o = vismatch().args(&frames).args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(stderr_of(&o).contains(why), "{args:?}: {}", stderr_of(&o));
    }
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let twin = write_hdr(&sub, "f00.hdr", &office(1.0, 0.0, 0.0, &mut Lcg::new(1)), None);
    let o = vismatch().arg(&frames[0]).args(["-o", "x.png", "--sequence"]).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "a sequence needs --out-dir");
    assert!(stderr_of(&o).contains("into --out-dir"), "{}", stderr_of(&o));
    let o = vismatch().arg(&frames[0]).arg(&twin).args(["--out-dir", d]).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "two inputs, one output name");
    assert!(stderr_of(&o).contains("would both be written"), "{}", stderr_of(&o));
}

/// `vismatch --sequence` on `frames` into `out`, with `extra` options.
fn sequence_run(frames: &[PathBuf], out: &Path, extra: &[&str]) -> std::process::Output {
    std::fs::create_dir_all(out).unwrap();
    let mut cmd = vismatch();
    cmd.args(frames).arg("--out-dir").arg(out).arg("--sequence").args(extra);
    cmd.output().unwrap()
}

/// The three farm steps on `frames` (a corrupt one among them fails its own steps only).
fn farm_steps(dir: &Path, frames: &[PathBuf], extra: &[&str], out: &Path) {
    let (m, s) = (dir.join("m"), dir.join("s"));
    for d in [&m, &s, &out.to_path_buf()] {
        std::fs::create_dir_all(d).unwrap();
    }
    let mut measured = Vec::new();
    for f in frames {
        let j = m.join(format!("{}.json", f.file_stem().unwrap().to_string_lossy()));
        let o = vismatch().arg("histogram").arg(f).arg("-o").arg(&j).args(extra).output().unwrap();
        if o.status.success() {
            measured.push(j);
        } else {
            assert_eq!(o.status.code(), Some(2), "a bad frame: {}", stderr_of(&o));
        }
    }
    let o = vismatch().arg("smooth").args(&measured).arg("--out-dir").arg(&s).output().unwrap();
    assert!(o.status.success(), "smooth: {}", stderr_of(&o));
    for j in &measured {
        let stem = j.file_stem().unwrap().to_string_lossy().into_owned();
        let input = frames.iter().find(|f| f.file_stem().unwrap().to_string_lossy() == stem);
        let o = vismatch()
            .arg(input.unwrap())
            .arg("-o")
            .arg(out.join(format!("{stem}.png")))
            .arg("--adaptation")
            .arg(s.join(format!("{stem}.json")))
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{stem}: {}", stderr_of(&o));
    }
}

fn same_pngs(a: &Path, b: &Path, n: usize, skip: Option<usize>) {
    for i in (0..n).filter(|i| Some(*i) != skip) {
        let name = format!("f{i:02}.png");
        let (x, y) = (std::fs::read(a.join(&name)).unwrap(), std::fs::read(b.join(&name)).unwrap());
        assert!(x == y, "{name} differs between --sequence and the farm steps");
    }
}

#[test]
fn the_farm_steps_give_the_same_bytes_as_one_sequence() {
    for extra in [&[][..], &["--compat", "pcond"][..]] {
        let dir = tempfile::tempdir().unwrap();
        let frames = frames_on_disk(dir.path(), 6);
        std::fs::write(&frames[3], b"not a picture").unwrap();
        let seq = dir.path().join("seq");
        let o = sequence_run(&frames, &seq, &[&["--jobs", "3"][..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr_of(&o));
        let farm = dir.path().join("farm");
        farm_steps(dir.path(), &frames, extra, &farm);
        same_pngs(&seq, &farm, 6, Some(3));
        // The same bytes for one job and for three.
        let one = dir.path().join("one");
        let _ = sequence_run(&frames, &one, &[&["--jobs", "1"][..], extra].concat());
        same_pngs(&seq, &one, 6, Some(3));
        // And the sequence is not each frame on its own: the dark frames adapt.
        let own = dir.path().join("own");
        std::fs::create_dir_all(&own).unwrap();
        let _ = vismatch().args(&frames).arg("--out-dir").arg(&own).args(extra).output().unwrap();
        let differ =
            |n: &str| std::fs::read(seq.join(n)).unwrap() != std::fs::read(own.join(n)).unwrap();
        assert!(differ("f02.png"), "{extra:?}: the first dark frame is still adapting");
    }
}

#[test]
fn an_adaptation_state_must_fit_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let frames = frames_on_disk(dir.path(), 2);
    let (m, s) = (dir.path().join("m.json"), dir.path().join("s"));
    std::fs::create_dir(&s).unwrap();
    let ok = |args: &[&std::ffi::OsStr]| {
        let o = vismatch().args(args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", stderr_of(&o));
    };
    ok(&["histogram".as_ref(), frames[0].as_os_str(), "-o".as_ref(), m.as_os_str()]);
    ok(&["smooth".as_ref(), m.as_os_str(), "--out-dir".as_ref(), s.as_os_str()]);
    let state = s.join("f00.json");
    let out = dir.path().join("o.png");
    let run = |extra: &[&str], state: &Path| {
        let mut c = vismatch();
        c.arg(&frames[0]).arg("-o").arg(&out).arg("--adaptation").arg(state).args(extra);
        c.output().unwrap()
    };
    // Measured at 1° spacing: a run on a ½° grid does not fit.
    let o = run(&["--fovea-deg", "0.5"], &state);
    assert_eq!(o.status.code(), Some(2), "{}", stderr_of(&o));
    assert!(stderr_of(&o).contains("foveal grid"), "{}", stderr_of(&o));
    let o = run(&["--compat", "pcond"], &state);
    assert_eq!(o.status.code(), Some(1), "{}", stderr_of(&o));
    assert!(stderr_of(&o).contains("same --compat"), "{}", stderr_of(&o));
    // A measurement is not a state, and a damaged file is named.
    let o = run(&[], &m);
    assert_eq!(o.status.code(), Some(2), "{}", stderr_of(&o));
    assert!(stderr_of(&o).contains("expected a state"), "{}", stderr_of(&o));
    let text = std::fs::read_to_string(&state).unwrap().replacen(
        "\"luminance\":[",
        "\"luminance\":[-1,",
        1,
    );
    std::fs::write(&state, text).unwrap();
    let o = run(&[], &state);
    assert_eq!(o.status.code(), Some(2), "{}", stderr_of(&o));
    assert!(stderr_of(&o).contains("f00.json"), "{}", stderr_of(&o));
    assert!(!out.exists(), "nothing written");
}

/// The text of docs/sequences.md between its `KEY` markers, code fences dropped.
fn doc_block(key: &str) -> String {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/sequences.md"))
        .expect("docs/sequences.md");
    let block = doc
        .split(&format!("<!-- {key} START -->"))
        .nth(1)
        .and_then(|r| r.split(&format!("<!-- {key} END -->")).next())
        .unwrap_or_else(|| panic!("the {key} block of docs/sequences.md"));
    block.lines().filter(|l| !l.starts_with("```")).collect::<Vec<_>>().join("\n")
}

/// Runs `script` with bash in `dir`, the built `vismatch` first on PATH, with `env`.
fn bash_run(dir: &Path, script: &str, env: &[(&str, String)]) -> std::process::Output {
    let exe = Path::new(env!("CARGO_BIN_EXE_vismatch"));
    let path = std::env::var("PATH").unwrap_or_default();
    std::process::Command::new("bash")
        .args(["-euo", "pipefail", "-c", script])
        .current_dir(dir)
        .env("PATH", format!("{}:{path}", exe.parent().unwrap().display()))
        .envs(env.iter().map(|(k, v)| (*k, v)))
        .output()
        .unwrap()
}

/// [`bash_run`], which must succeed.
fn bash(dir: &Path, script: &str, env: &[(&str, String)]) {
    let o = bash_run(dir, script, env);
    assert!(o.status.success(), "{script}\n{}", stderr_of(&o));
}

/// The farm recipes of docs/sequences.md, run as written there, give the bytes of
/// `--sequence`: the GNU parallel lines (`parallel` comes from apt, which `.ci/run` installs;
/// without it that part says so, and fails under CI), and the two Slurm scripts run as Slurm
/// runs them, every array task with its `SLURM_ARRAY_TASK_ID` and `STEP`.
#[test]
fn the_farm_recipes_give_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let frames_dir = dir.path().join("frames");
    std::fs::create_dir(&frames_dir).unwrap();
    let frames = frames_on_disk(&frames_dir, 5);
    let seq = dir.path().join("seq");
    let o = sequence_run(&frames, &seq, &[]);
    assert!(o.status.success(), "{}", stderr_of(&o));

    let slurm = dir.path().join("slurm");
    std::fs::create_dir(&slurm).unwrap();
    for d in ["measure", "state", "out"] {
        std::fs::create_dir(slurm.join(d)).unwrap();
    }
    let list: String = frames.iter().map(|f| format!("{}\n", f.display())).collect();
    std::fs::write(slurm.join("frames.txt"), list).unwrap();
    let (array, smooth) = (doc_block("SLURM ARRAY"), doc_block("SLURM SMOOTH"));
    for step in ["measure", "map"] {
        if step == "map" {
            bash(&slurm, &smooth, &[]);
        }
        for task in 1..=frames.len() {
            let env = [("STEP", step.to_string()), ("SLURM_ARRAY_TASK_ID", task.to_string())];
            bash(&slurm, &array, &env);
        }
    }
    same_pngs(&seq, &slurm.join("out"), 5, None);

    if std::process::Command::new("parallel").arg("--version").output().is_err() {
        assert!(std::env::var_os("CI").is_none(), "CI must install GNU parallel");
        eprintln!("SKIPPED: the GNU parallel recipe (apt-get install parallel)");
        return;
    }
    bash(dir.path(), &doc_block("PARALLEL"), &[]);
    same_pngs(&seq, &dir.path().join("out"), 5, None);
}

/// `tests/slurm/cluster.sh`, which starts and stops a private one-node Slurm cluster.
const CLUSTER_SH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/slurm/cluster.sh");

/// How long the jobs of the Slurm recipe may take, all together.
const SLURM_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(120);

/// A private one-node Slurm cluster (munged, slurmctld, slurmd), started by
/// `tests/slurm/cluster.sh` in a temporary folder, stopped when dropped (a failing test too).
struct SlurmCluster {
    dir: tempfile::TempDir,
}

impl SlurmCluster {
    fn start() -> SlurmCluster {
        // Under /tmp with a short name: the folder holds munged's unix socket (108 bytes at most).
        let dir = tempfile::Builder::new().prefix("vslurm").tempdir_in("/tmp").unwrap();
        let cluster = SlurmCluster { dir };
        let o = cluster.script("start").unwrap();
        assert!(o.status.success(), "tests/slurm/cluster.sh start: {}", stderr_of(&o));
        cluster
    }

    /// `tests/slurm/cluster.sh VERB DIR` on this cluster's folder.
    fn script(&self, verb: &str) -> std::io::Result<std::process::Output> {
        std::process::Command::new("bash").arg(CLUSTER_SH).arg(verb).arg(self.dir.path()).output()
    }

    fn conf(&self) -> String {
        self.dir.path().join("slurm.conf").display().to_string()
    }

    /// A Slurm client command (`squeue`, `scontrol`, ...) on this cluster: its standard output,
    /// or what went wrong.
    fn client(&self, args: &[&str]) -> Result<String, String> {
        let o = std::process::Command::new(args[0])
            .args(&args[1..])
            .env("SLURM_CONF", self.conf())
            .output()
            .map_err(|e| format!("{args:?}: {e}"))?;
        if !o.status.success() {
            return Err(format!("{args:?}: {}", stderr_of(&o)));
        }
        Ok(String::from_utf8_lossy(&o.stdout).into_owned())
    }

    /// The daemons' logs, the queue, every job's record, and the jobs' output files in `work`.
    fn report(&self, work: &Path) -> String {
        let o = self.script("logs").unwrap();
        let mut text = String::from_utf8_lossy(&o.stdout).into_owned();
        for args in [&["squeue"][..], &["scontrol", "show", "job", "-o"][..]] {
            let out = self.client(args).unwrap_or_else(|e| e);
            text += &format!("----- {}\n{out}\n", args.join(" "));
        }
        let mut outs: Vec<_> = std::fs::read_dir(work)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "out"))
            .collect();
        outs.sort();
        for p in outs {
            let body = std::fs::read_to_string(&p).unwrap_or_default();
            text += &format!("----- {}\n{body}\n", p.display());
        }
        text
    }
}

impl Drop for SlurmCluster {
    fn drop(&mut self) {
        match self.script("stop") {
            Ok(o) if o.status.success() => {}
            Ok(o) => eprintln!("tests/slurm/cluster.sh stop: {}", stderr_of(&o)),
            Err(e) => eprintln!("tests/slurm/cluster.sh stop: {e}"),
        }
    }
}

/// The Slurm recipe of docs/sequences.md on a real Slurm: `tests/slurm/cluster.sh` starts a
/// one-node cluster, the two scripts are written from the docs, the submission lines run as
/// written (the built `vismatch` on PATH, which `--export=ALL` hands the jobs), every job and
/// array task must complete with exit code 0, and the PNGs are `--sequence`'s bytes. Slurm
/// comes from apt (slurm-wlm, munge); without it the test says so, and fails under CI.
#[test]
fn the_slurm_recipe_runs_on_a_real_slurm() {
    let check = std::process::Command::new("bash").arg(CLUSTER_SH).arg("check").output().unwrap();
    if !check.status.success() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install slurm-wlm and munge (apt-get install slurm-wlm munge) for the Slurm \
             recipe of docs/sequences.md: {}",
            stderr_of(&check)
        );
        eprintln!("SKIPPED: the Slurm recipe on a real Slurm (apt-get install slurm-wlm munge)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path();
    std::fs::create_dir(work.join("frames")).unwrap();
    let frames = frames_on_disk(&work.join("frames"), 5);
    let seq = work.join("seq");
    let o = sequence_run(&frames, &seq, &[]);
    assert!(o.status.success(), "{}", stderr_of(&o));
    // frames.txt names the frames relative to the folder the jobs are submitted from.
    let list: String = frames
        .iter()
        .map(|f| format!("frames/{}\n", f.file_name().unwrap().to_string_lossy()))
        .collect();
    std::fs::write(work.join("frames.txt"), list).unwrap();
    // The scripts as a user copies them from the page: `#!` on their first line, or sbatch
    // refuses them.
    for (name, key) in [("frames.sbatch", "SLURM ARRAY"), ("smooth.sbatch", "SLURM SMOOTH")] {
        let script = doc_block(key).trim().to_string() + "\n";
        assert!(script.starts_with("#!/bin/bash\n"), "the {key} block starts with #!");
        std::fs::write(work.join(name), script).unwrap();
    }

    let started = std::time::Instant::now();
    let cluster = SlurmCluster::start();
    let up = started.elapsed();
    let submit = doc_block("SLURM SUBMIT");
    let o = bash_run(work, &submit, &[("SLURM_CONF", cluster.conf())]);
    let submitted = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && submitted.contains("Submitted batch job"),
        "{submit}\n{submitted}{}\n{}",
        stderr_of(&o),
        cluster.report(work)
    );
    let client = |args: &[&str]| {
        cluster.client(args).unwrap_or_else(|e| panic!("{e}\n{}", cluster.report(work)))
    };
    while !client(&["squeue", "-h"]).trim().is_empty() {
        assert!(
            started.elapsed() < SLURM_TIMEOUT,
            "the Slurm recipe's jobs have not ended after {SLURM_TIMEOUT:?}\n{}",
            cluster.report(work)
        );
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
    // Every job stays in slurmctld's memory (MinJobAge): n measure tasks, smooth, n map tasks.
    let jobs = client(&["scontrol", "show", "job", "-o"]);
    let jobs: Vec<&str> = jobs.lines().filter(|l| l.starts_with("JobId=")).collect();
    assert!(
        jobs.len() == 2 * frames.len() + 1
            && jobs
                .iter()
                .all(|j| j.contains(" JobState=COMPLETED ") && j.contains(" ExitCode=0:0 ")),
        "every job of the recipe completes with exit code 0\n{}",
        cluster.report(work)
    );
    eprintln!(
        "the Slurm recipe: cluster up in {:.1} s, {} jobs done in {:.1} s",
        up.as_secs_f64(),
        jobs.len(),
        (started.elapsed() - up).as_secs_f64()
    );
    same_pngs(&seq, &work.join("out"), 5, None);
}
