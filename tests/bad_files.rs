//! Every row of `tests/data/cases.tsv` through the binary (the corpus is data: a new file needs
//! a row, and the row says what must happen), and the bad paths that cannot be committed as
//! files: directories, missing and unreadable inputs, missing and read-only output directories.
//!
//! A refused run must exit with the code of DESIGN §3, print one line
//! `vismatch: error: <file>: <what>`, create no file, and leave existing outputs byte for byte.

use crate::corpus::{committed, data_dir};
use crate::util::vismatch;
use std::path::{Path, PathBuf};

/// One row of `tests/data/cases.tsv`.
#[derive(Debug)]
pub(crate) struct Case {
    /// Path under `tests/data`.
    pub(crate) file: String,
    /// Expected exit code.
    pub(crate) exit: i32,
    /// Exit 0: `json.path=value` checks on the report; otherwise a fragment of the message.
    pub(crate) expect: String,
    /// Extra vismatch arguments.
    pub(crate) args: Vec<String>,
    /// pcond's arguments for the same case (also `vismatch pcond`'s).
    pub(crate) pcond: Vec<String>,
}

/// The rows of `tests/data/cases.tsv` (tab-separated; `#` starts a comment; `-` is empty).
pub(crate) fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(data_dir().join("cases.tsv")).expect("cases.tsv");
    let words = |s: &str| -> Vec<String> {
        if s == "-" {
            Vec::new()
        } else {
            s.split_whitespace().map(str::to_string).collect()
        }
    };
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert!(f.len() >= 6, "cases.tsv: six tab-separated fields: {l:?}");
            Case {
                file: f[0].to_string(),
                exit: f[1].parse().expect("exit code"),
                expect: f[2].to_string(),
                args: words(f[3]),
                pcond: words(f[4]),
            }
        })
        .collect()
}

/// The files a run may write into `dir`: picture, map and report.
fn outputs(dir: &Path) -> [PathBuf; 3] {
    [dir.join("out.pfm"), dir.join("map.txt"), dir.join("report.json")]
}

/// Run vismatch on `input` writing every output into `dir`; returns (exit code, stderr).
fn run(input: &Path, dir: &Path, args: &[String]) -> (Option<i32>, String) {
    let [out, map, json] = outputs(dir);
    let a = vismatch()
        .arg(input)
        .arg("-o")
        .arg(out)
        .arg("--map")
        .arg(map)
        .arg("--json")
        .arg(json)
        .args(args)
        .assert();
    let o = a.get_output();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// The checks every refused run must pass.
fn assert_refused(what: &str, (code, err): &(Option<i32>, String), exit: i32, named: &str) {
    assert_eq!(*code, Some(exit), "{what}: exit code; stderr: {err}");
    assert_eq!(err.lines().count(), 1, "{what}: one line: {err:?}");
    let prefix = format!("vismatch: error: {named}");
    assert!(err.starts_with(&prefix), "{what}: {err:?} should start with {prefix:?}");
}

/// `value` at a dotted path of a JSON report, as text (strings without quotes).
fn json_at(report: &serde_json::Value, path: &str) -> String {
    let v = path.split('.').fold(report, |v, key| match key.parse::<usize>() {
        Ok(i) => &v[i],
        Err(_) => &v[key],
    });
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

#[test]
fn every_corpus_file_has_a_case() {
    let rows = cases();
    for file in committed() {
        assert!(rows.iter().any(|c| c.file == file), "{file} has no row in tests/data/cases.tsv");
    }
    for c in &rows {
        assert!(data_dir().join(&c.file).is_file(), "cases.tsv names a missing file {}", c.file);
        if c.file.starts_with("invalid/") {
            assert_eq!(c.exit, 2, "{}: files under invalid/ are refused as input", c.file);
        }
    }
}

#[test]
fn corpus_cases_exit_as_documented() {
    for case in cases() {
        let input = data_dir().join(&case.file);
        let what = format!("{} {}", case.file, case.args.join(" "));
        let d = tempfile::tempdir().expect("tempdir");
        let result = run(&input, d.path(), &case.args);
        if case.exit == 0 {
            assert_eq!(result.0, Some(0), "{what}: succeeds; stderr: {}", result.1);
            let [out, _, json] = outputs(d.path());
            let pic = vismatch::io::read_picture(&out, &Default::default()).expect("output reads");
            assert!(
                pic.pixels.iter().all(|v| v.is_finite() && *v >= 0.0),
                "{what}: output finite and non-negative"
            );
            let report: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(json).expect("report"))
                    .expect("json");
            for check in case.expect.split_whitespace() {
                let (path, want) = check.split_once('=').expect("path=value");
                let got = json_at(&report, path);
                let same = match (got.parse::<f64>(), want.parse::<f64>()) {
                    (Ok(a), Ok(b)) => a == b,
                    _ => got == want,
                };
                assert!(same, "{what}: report {path} is {got}, expected {want}");
            }
            continue;
        }
        // A file's problem names the file; an argument's problem is about the argument.
        let named = if case.exit == 2 { format!("{}: ", input.display()) } else { String::new() };
        assert_refused(&what, &result, case.exit, &named);
        assert!(
            result.1.contains(&case.expect),
            "{what}: {:?} should say {:?}",
            result.1,
            case.expect
        );
        let left: Vec<_> = std::fs::read_dir(d.path()).expect("dir").collect();
        assert!(left.is_empty(), "{what}: a refused run creates nothing: {left:?}");
        // Existing outputs survive a refused run byte for byte.
        for (i, p) in outputs(d.path()).iter().enumerate() {
            std::fs::write(p, format!("precious {i}")).expect("sentinel");
        }
        let again = run(&input, d.path(), &case.args);
        assert_eq!(again.0, Some(case.exit), "{what}: same refusal with existing outputs");
        for (i, p) in outputs(d.path()).iter().enumerate() {
            let kept = std::fs::read_to_string(p).expect("still there");
            assert_eq!(kept, format!("precious {i}"), "{what}: {} left intact", p.display());
        }
        assert_eq!(std::fs::read_dir(d.path()).expect("dir").count(), 3, "{what}: no stray file");
    }
}

#[test]
fn pcond_front_end_refuses_the_same_cases_the_same_way() {
    // `vismatch pcond` writes a RADIANCE picture to standard output or OUTPUT; on a refused
    // case it must write neither (pcond itself leaves a header fragment on stdout).
    for case in cases().into_iter().filter(|c| c.exit != 0 && c.args != ["--strict"]) {
        let input = data_dir().join(&case.file);
        let what = format!("pcond {} {}", case.pcond.join(" "), case.file);
        let a = vismatch().arg("pcond").args(&case.pcond).arg(&input).assert();
        let o = a.get_output();
        let r = (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned());
        let named = if case.exit == 2 { format!("{}: ", input.display()) } else { String::new() };
        assert_refused(&what, &r, case.exit, &named);
        assert!(o.stdout.is_empty(), "{what}: nothing on standard output");
        let d = tempfile::tempdir().expect("tempdir");
        let out = d.path().join("out.hdr");
        std::fs::write(&out, "precious").expect("sentinel");
        let a = vismatch().arg("pcond").args(&case.pcond).arg(&input).arg(&out).assert();
        assert_eq!(a.get_output().status.code(), Some(case.exit), "{what} OUTPUT: exit code");
        assert_eq!(std::fs::read_to_string(&out).expect("kept"), "precious", "{what}: intact");
    }
}

/// A small valid input for the path cases.
fn good_input(dir: &Path) -> PathBuf {
    let p = dir.join("good.hdr");
    std::fs::copy(data_dir().join("valid/constant.hdr"), &p).expect("copy");
    p
}

#[test]
fn bad_input_paths_exit_2_naming_the_path() {
    let d = tempfile::tempdir().expect("tempdir");
    let good = good_input(d.path());
    let dangling = d.path().join("dangling.hdr");
    std::os::unix::fs::symlink(d.path().join("gone.hdr"), &dangling).expect("symlink");
    let cases: [(&str, PathBuf, &str); 4] = [
        ("directory", d.path().to_path_buf(), "directory"),
        ("missing", d.path().join("missing.hdr"), "No such file"),
        ("through a file", good.join("x.hdr"), "Not a directory"),
        ("dangling symlink", dangling, "No such file"),
    ];
    for (what, input, says) in cases {
        let out = tempfile::tempdir().expect("tempdir");
        let r = run(&input, out.path(), &[]);
        assert_refused(what, &r, 2, &format!("{}: ", input.display()));
        assert!(r.1.contains(says), "{what}: {:?} should say {says:?}", r.1);
        assert_eq!(std::fs::read_dir(out.path()).expect("dir").count(), 0, "{what}: no output");
    }
}

/// Whether the current user can read a file despite mode 000: root can (CAP_DAC_OVERRIDE), so a
/// test that relies on permissions must check rather than assume.
fn permissions_bind_us(path: &Path) -> bool {
    std::fs::File::open(path).is_err()
}

#[test]
fn unreadable_input_exits_2_unless_permissions_do_not_apply() {
    use std::os::unix::fs::PermissionsExt;
    let d = tempfile::tempdir().expect("tempdir");
    let input = good_input(d.path());
    std::fs::set_permissions(&input, std::fs::Permissions::from_mode(0o000)).expect("chmod");
    let out = tempfile::tempdir().expect("tempdir");
    let r = run(&input, out.path(), &[]);
    if permissions_bind_us(&input) {
        assert_refused("mode 000", &r, 2, &format!("{}: ", input.display()));
        assert!(r.1.contains("Permission denied"), "{:?}", r.1);
        assert_eq!(std::fs::read_dir(out.path()).expect("dir").count(), 0, "no output");
    } else {
        // Root reads a mode-000 file: it is then not unreadable, and the run must succeed.
        eprintln!("note: running as a user permissions do not bind (root); mode 000 is readable");
        assert_eq!(r.0, Some(0), "a readable file maps: {}", r.1);
    }
}

#[test]
fn unwritable_output_directories_exit_3_before_any_work() {
    let d = tempfile::tempdir().expect("tempdir");
    let input = good_input(d.path());
    // /proc accepts no new files, even from root: a directory that exists but is not writable.
    let cases: [(&str, PathBuf); 2] =
        [("missing directory", d.path().join("no-such-dir")), ("read-only /proc", "/proc".into())];
    for (what, dir) in cases {
        for (i, target) in ["-o", "--map", "--json"].iter().enumerate() {
            let named = dir.join(["o.pfm", "m.txt", "r.json"][i]);
            let ok = tempfile::tempdir().expect("tempdir");
            let [mut out, mut map, mut json] = outputs(ok.path());
            match i {
                0 => out = named.clone(),
                1 => map = named.clone(),
                _ => json = named.clone(),
            }
            let a = vismatch()
                .arg(&input)
                .args(["-o".as_ref(), out.as_os_str()])
                .args(["--map".as_ref(), map.as_os_str()])
                .args(["--json".as_ref(), json.as_os_str()])
                .assert();
            let o = a.get_output();
            let r = (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned());
            let what = format!("{what} for {target}");
            assert_refused(&what, &r, 3, &format!("{}: ", named.display()));
            assert!(!r.1.contains(".vismatch-"), "{what}: no probe file name: {:?}", r.1);
            let made: Vec<_> = std::fs::read_dir(ok.path()).expect("dir").collect();
            assert!(made.is_empty(), "{what}: no other output written first: {made:?}");
        }
    }
}

#[test]
fn device_outputs_pass_the_directory_probe_and_stay_devices() {
    use std::os::unix::fs::FileTypeExt;
    // The writability probe creates a file beside each output; a device is written in place,
    // so only its own openability counts, and /dev/null must stay a device.
    let d = tempfile::tempdir().expect("tempdir");
    let input = good_input(d.path());
    let a = vismatch()
        .arg(&input)
        .arg("-o")
        .arg(d.path().join("o.png"))
        .args(["--map", "/dev/null", "--json", "/dev/null"])
        .assert();
    assert_eq!(a.get_output().status.code(), Some(0), "{:?}", a.get_output());
    let kind = std::fs::metadata("/dev/null").expect("/dev/null").file_type();
    assert!(kind.is_char_device(), "/dev/null is still a character device");
}
