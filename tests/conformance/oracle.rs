//! Finding RADIANCE, rendering the scenes, and running pcond and `vismatch pcond`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (this package's manifest directory).
pub(crate) fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Says once, on the terminal, that the suite did not run. libtest captures what a passing
/// test prints with `eprintln!`, so a skipped suite would read "passed … 0.00s"; a write to
/// the stderr handle itself is not captured and shows in `cargo test`'s output.
fn not_run() {
    use std::io::Write;
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = writeln!(
            std::io::stderr(),
            "conformance: NOT RUN: RADIANCE's pcond not found, so the tests against pcond pass \
             without checking anything. Install it with `bash tests/scenes/render.sh` (pyradiance \
             1.3.1 into .venv) or set VISMATCH_RADIANCE_BIN; README.md, \"Conformance with pcond\""
        );
    });
}

/// pyradiance's folder of RADIANCE binaries.
pub(crate) struct Radiance {
    pub(crate) bin: PathBuf,
}

impl Radiance {
    /// The binaries from `VISMATCH_RADIANCE_BIN` or the project's venv; `None` (with a
    /// notice) when neither has pcond, which under CI is a failure instead.
    pub(crate) fn find() -> Option<Self> {
        let from_env = std::env::var_os("VISMATCH_RADIANCE_BIN").map(PathBuf::from);
        let venv =
            std::env::var_os("VISMATCH_VENV").map_or_else(|| repo().join(".venv"), PathBuf::from);
        let from_venv = std::fs::read_dir(venv.join("lib")).ok().and_then(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.path().join("site-packages/pyradiance/bin"))
                .find(|p| p.join("pcond").is_file())
        });
        match from_env.filter(|p| p.join("pcond").is_file()).or(from_venv) {
            Some(bin) => Some(Self { bin }),
            None if std::env::var_os("CI").is_some() => {
                panic!("CI: pcond not found (set VISMATCH_RADIANCE_BIN or run .ci/run, which installs pyradiance)")
            }
            None => {
                not_run();
                None
            }
        }
    }

    /// A command for one of the binaries, with pfilt on PATH (pcond runs it by name) and
    /// RAYPATH set.
    pub(crate) fn command(&self, tool: &str) -> Command {
        let mut c = Command::new(self.bin.join(tool));
        let path = std::env::var_os("PATH").unwrap_or_default();
        let mut paths = vec![self.bin.clone()];
        paths.extend(std::env::split_paths(&path));
        c.env("PATH", std::env::join_paths(paths).expect("PATH"));
        if let Some(lib) = self.bin.parent().map(|p| p.join("lib")) {
            c.env("RAYPATH", format!(".:{}", lib.display()));
        }
        c
    }
}

/// Renders (or reuses from the cache) every scene of tests/scenes with render.sh:
/// `(name, picture)` pairs.
pub(crate) fn render_scenes(_tools: &Radiance) -> Vec<(String, PathBuf)> {
    let out = Command::new("bash")
        .arg(repo().join("tests/scenes/render.sh"))
        .output()
        .expect("runs tests/scenes/render.sh");
    assert!(
        out.status.success(),
        "tests/scenes/render.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let path = PathBuf::from(l.trim());
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            // `<scene>-<12 hex digits of hash>.hdr`
            let name = stem.rsplit_once('-').map_or(stem, |(n, _)| n).to_string();
            (name, path)
        })
        .collect()
}

/// The files one case produced, and what the options say about the display.
pub(crate) struct Run {
    _dir: tempfile::TempDir,
    pub(crate) pcond_map: PathBuf,
    pub(crate) vismatch_map: PathBuf,
    pub(crate) pcond_pic: PathBuf,
    pub(crate) vismatch_pic: PathBuf,
    /// How each tool's own command line starts in the header it writes (pcond prints its
    /// name as `pcond`, vismatch its full path).
    pub(crate) pcond_program: String,
    pub(crate) vismatch_program: String,
    /// Ldmax and Ldmin for these options (`-u`, `-d`).
    pub(crate) ld_max: f64,
    pub(crate) ld_min: f64,
}

fn check(what: &str, out: &Output) -> Result<(), String> {
    if out.status.success() {
        Ok(())
    } else {
        Err(format!("{what}: {} — {}", out.status, String::from_utf8_lossy(&out.stderr).trim()))
    }
}

/// Runs `pcond OPTS -x MAP PIC OUT` and `vismatch pcond OPTS -x MAP PIC OUT`.
pub(crate) fn run_both(tools: &Radiance, pic: &Path, opts: &str) -> Result<Run, String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let args: Vec<&str> = opts.split_whitespace().collect();
    let f = |n: &str| dir.path().join(n);
    let (pcond_map, vismatch_map, pcond_pic, vismatch_pic) =
        (f("pcond.x"), f("vismatch.x"), f("pcond.hdr"), f("vismatch.hdr"));
    let out = tools
        .command("pcond")
        .args(&args)
        .arg("-x")
        .arg(&pcond_map)
        .arg(pic)
        .arg(&pcond_pic)
        .output()
        .map_err(|e| e.to_string())?;
    check("pcond", &out)?;
    let vismatch = env!("CARGO_BIN_EXE_vismatch");
    let out = Command::new(vismatch)
        .arg("pcond")
        .args(&args)
        .arg("-x")
        .arg(&vismatch_map)
        .arg(pic)
        .arg(&vismatch_pic)
        .output()
        .map_err(|e| e.to_string())?;
    check("vismatch pcond", &out)?;
    let value = |flag: &str, default: f64| {
        args.iter()
            .position(|a| *a == flag)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(default)
    };
    let (ld_max, ld_dyn) = (value("-u", 100.0), value("-d", 100.0));
    Ok(Run {
        _dir: dir,
        pcond_map,
        vismatch_map,
        pcond_pic,
        vismatch_pic,
        pcond_program: "pcond ".to_string(),
        vismatch_program: vismatch.to_string(),
        ld_max,
        ld_min: ld_max / ld_dyn,
    })
}
