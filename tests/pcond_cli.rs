//! `vismatch pcond ...` as a process: pcond's syntax, its outputs (a RADIANCE
//! picture to a file or standard output, the `-x` mapping), its standard
//! input (`-i`, `-I`), exit codes and one-line errors; and, when RADIANCE's
//! own pcond is installed, the mapping against pcond's.

use crate::util::*;
use std::path::{Path, PathBuf};
use vismatch::io::{read_picture, read_radiance, HdrPicture, Limits};

const VIEW: &str = "-vtv -vh 60 -vv 45";

/// A 160×120 window scene (20 / 5000 cd/m²) that needs compression.
fn scene(dir: &Path) -> PathBuf {
    write_hdr(dir, "window.hdr", &window_scene(160, 120, 20.0, 5000.0), Some(VIEW))
}

fn read(path: &Path) -> HdrPicture {
    read_picture(path, &Limits::default()).expect("a readable RADIANCE picture")
}

/// The header lines of a RADIANCE file.
fn header(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).expect("output");
    let end = bytes.windows(2).position(|w| w == b"\n\n").expect("end of header");
    String::from_utf8_lossy(&bytes[..end]).lines().map(str::to_owned).collect()
}

#[test]
fn pcond_writes_a_radiance_picture_with_its_command_line() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let out = d.path().join("out.pic");
    // -s: the human ceiling compresses this scene (with pcond's default
    // linear ceiling it needs no compression and goes linear, in pcond too).
    vismatch().args(["pcond", "-s"]).arg(&input).arg(&out).assert().success().stdout("");
    let pic = read(&out);
    assert_eq!((pic.width(), pic.height()), (160, 120), "size");
    let max = pic.pixels.iter().cloned().fold(0.0f32, f32::max);
    assert!(max > 0.5 && max <= 1.05, "display-relative values, max {max}");
    let h = header(&out);
    let cmd = format!(" pcond -s {} {}", input.display(), out.display());
    assert!(
        h.iter().any(|l| l.contains("vismatch pcond") && l.ends_with(&cmd)),
        "command line in the header: {h:?}"
    );
    assert!(h.iter().any(|l| l == &format!("VIEW= {VIEW}")), "the input's view: {h:?}");
    assert!(!h.iter().any(|l| l.starts_with("EXPOSURE=")), "no EXPOSURE for the histogram");
    assert!(!h.iter().any(|l| l.starts_with("PRIMARIES=")), "standard primaries unnamed");
}

#[test]
fn pcond_writes_standard_output_without_an_output_name() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let run = vismatch().arg("pcond").arg("-s").arg(&input).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let from_stdout = read_radiance(&run.stdout[..], &Limits::default()).expect("a picture");
    let file = d.path().join("o.hdr");
    vismatch().arg("pcond").arg("-s").arg(&input).arg(&file).assert().success();
    assert_eq!(from_stdout.pixels, read(&file).pixels, "stdout and file pictures agree");
}

#[test]
fn pcond_stops_quietly_when_its_reader_closes_the_pipe() {
    use std::io::Read;
    let d = tempfile::tempdir().unwrap();
    // 1.4 MB of output: far more than a pipe holds, so the writer sees the reader go.
    let input = write_hdr(d.path(), "big.hdr", &window_scene(640, 480, 20.0, 5000.0), Some(VIEW));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_vismatch"))
        .arg("pcond")
        .arg(&input)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut head = [0u8; 10];
    child.stdout.take().expect("stdout").read_exact(&mut head).expect("the start of the header");
    // stdout dropped here: the pipe closes, as `| head -c 10` does.
    let out = child.wait_with_output().expect("wait");
    assert_eq!(&head, b"#?RADIANCE", "a RADIANCE picture was being written");
    assert!(out.status.success(), "exit status {:?}", out.status);
    assert_eq!(String::from_utf8_lossy(&out.stderr), "", "nothing on stderr");
}

#[test]
fn pcond_x_writes_the_mapping_within_the_display() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let map = d.path().join("map.txt");
    let out = d.path().join("o.hdr");
    let args = ["pcond", "-u", "200", "-d", "50", "-x"];
    vismatch().args(args).arg(&map).arg(&input).arg(&out).assert().success();
    let m = read_map(&map);
    assert_eq!(m.len(), 100, "one line per bin");
    for w in m.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 >= w[0].1, "monotonic: {w:?}");
    }
    for &(_, ld) in &m {
        assert!((4.0 * 0.999..=200.0 * 1.001).contains(&ld), "within [Ldmin, Ldmax]: {ld}");
    }
    assert!(m[99].1 > 150.0 && m[0].1 < 10.0, "uses the display: {:?} {:?}", m[0], m[99]);
}

#[test]
fn pcond_linear_records_its_exposure_like_pcond() {
    let d = tempfile::tempdir().unwrap();
    // 10..50 cd/m² fits a 100:1 display: the linear operator.
    let input = write_hdr(d.path(), "g.hdr", &gradient(64, 8, 10.0, 50.0), Some(VIEW));
    let out = d.path().join("o.hdr");
    vismatch().arg("pcond").arg(&input).arg(&out).assert().success();
    let (src, dst) = (read(&input), read(&out));
    let exposure = dst.info.exposure;
    assert!(exposure != 1.0, "an EXPOSURE line: {:?}", header(&out));
    // EXPOSURE is the factor from the original values to the output's.
    for x in [0, 31, 63] {
        let ratio = f64::from(dst.pixels[[4, x, 1]] / src.pixels[[4, x, 1]]);
        assert!((ratio / exposure - 1.0).abs() < 0.02, "x {x}: {ratio} vs {exposure}");
    }
    // -e: stops with a sign, a multiplier without; both recorded.
    let (a, b) = (d.path().join("a.hdr"), d.path().join("b.hdr"));
    vismatch().args(["pcond", "-e", "+1"]).arg(&input).arg(&a).assert().success();
    vismatch().args(["pcond", "-e", "2"]).arg(&input).arg(&b).assert().success();
    let (a, b) = (read(&a), read(&b));
    assert_eq!(a.pixels, b.pixels, "-e +1 = -e 2");
    assert!((a.info.exposure - 2.0).abs() < 1e-4, "EXPOSURE=2: {}", a.info.exposure);
    let ratio = f64::from(a.pixels[[4, 10, 1]] / src.pixels[[4, 10, 1]]);
    assert!((ratio - 2.0).abs() < 0.03, "values doubled: {ratio}");
}

#[test]
fn pcond_refuses_a_display_range_below_one() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let out = d.path().join("o.hdr");
    let run = vismatch().args(["pcond", "-d", "0.5"]).arg(&input).arg(&out).output().unwrap();
    assert_eq!(run.status.code(), Some(1), "bad argument");
    let err = one_line_error(&run);
    assert!(err.contains("display range 0.5") && err.contains("expected 1 < range"), "{err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn pcond_usage_errors_are_one_line() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    for args in [&["-q"][..], &["-i"], &["-f", "mb.cal"], &["-I", "-i", "0.5"]] {
        let run = vismatch().arg("pcond").args(args).arg(&input).output().unwrap();
        assert_eq!(run.status.code(), Some(1), "{args:?}");
        let err = one_line_error(&run);
        if args[0] == "-q" {
            assert!(err.contains("unknown option -q"), "{err}");
            assert!(err.contains("usage: vismatch pcond [-{h|a|v|s|c|l|w}[+-]]"), "{err}");
        }
        if args[0] == "-f" {
            assert!(err.contains("not supported"), "{err}");
        }
    }
    let run = vismatch().arg("pcond").output().unwrap();
    assert_eq!(run.status.code(), Some(1), "no input");
    assert!(one_line_error(&run).contains("usage:"), "usage");
}

#[test]
fn pcond_missing_input_and_unwritable_output() {
    let d = tempfile::tempdir().unwrap();
    let missing = d.path().join("missing.hdr");
    let run = vismatch().arg("pcond").arg(&missing).output().unwrap();
    assert_eq!(run.status.code(), Some(2), "unreadable input");
    assert!(one_line_error(&run).contains("missing.hdr"), "names the file");
    let input = scene(d.path());
    let out = d.path().join("no/such/dir/o.hdr");
    let run = vismatch().arg("pcond").arg(&input).arg(&out).output().unwrap();
    assert_eq!(run.status.code(), Some(3), "unwritable output");
    one_line_error(&run);
}

/// The mapping of a run with `args`, `stdin` on standard input.
fn mapping(dir: &Path, input: &Path, args: &[&str], stdin: &str) -> Vec<(f64, f64)> {
    let map = dir.join("m.txt");
    vismatch()
        .arg("pcond")
        .args(args)
        .arg("-x")
        .arg(&map)
        .arg(input)
        .arg(dir.join("o.hdr"))
        .write_stdin(stdin)
        .assert()
        .success();
    read_map(&map)
}

#[test]
fn pcond_i_fixations_on_stdin_change_the_mapping() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let none = mapping(d.path(), &input, &[], "");
    // Fixations on the window (upper right), in pcond's coordinates: x from
    // the left, y from the bottom (rows 20..50 from the top of 120).
    let mut fix = String::new();
    for x in (90..140).step_by(10) {
        for y in (70..100).step_by(5) {
            fix.push_str(&format!("{x} {y}\n"));
        }
    }
    let fixed = mapping(d.path(), &input, &["-i", "0.5"], &fix);
    let diff = none.iter().zip(&fixed).map(|(a, b)| (a.1 / b.1).log10().abs()).fold(0.0, f64::max);
    assert!(diff > 0.01, "fixations on the window change the mapping (max Δlog10 {diff})");
}

#[test]
fn pcond_capital_i_reads_a_histogram_from_stdin() {
    let d = tempfile::tempdir().unwrap();
    // The picture spans 0.01..100 cd/m²; the histogram 1..10⁴.
    let input = write_hdr(d.path(), "g.hdr", &gradient(200, 20, 0.01, 100.0), Some(VIEW));
    let own = mapping(d.path(), &input, &[], "");
    let hist: String =
        (0..=40).map(|i| format!("{} {}\n", f64::from(i) * 0.1, 1 + i % 7)).collect();
    let given = mapping(d.path(), &input, &["-I"], &hist);
    assert!(own[99].0 < 200.0, "the picture's own range: {:?}", own[99]);
    assert!(given[0].0 > 0.5 && given[99].0 > 5e3, "the histogram's range: {given:?}");
}

#[test]
fn pcond_bad_stdin_data_is_an_input_error() {
    let d = tempfile::tempdir().unwrap();
    let input = scene(d.path());
    let run = vismatch()
        .args(["pcond", "-i", "0.5"])
        .arg(&input)
        .arg(d.path().join("bad.hdr"))
        .write_stdin("10 twenty\n")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2), "corrupt stdin data");
    assert!(one_line_error(&run).contains("<stdin>: fixation data"), "names the source");
    let run = vismatch()
        .args(["pcond", "-I"])
        .arg(&input)
        .arg(d.path().join("bad.hdr"))
        .write_stdin("0 1\n1 2\n2.5 3\n")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2), "uneven steps are corrupt data");
    assert!(one_line_error(&run).contains("uneven step"), "says why");
    // Empty fixation data: the picture's histogram alone, as in pcond.
    let none = mapping(d.path(), &input, &[], "");
    assert_eq!(mapping(d.path(), &input, &["-i", "0.5"], ""), none, "no fixations");
}

#[test]
fn pcond_x_matches_radiance_pcond_on_the_sunny_office() {
    let Some(bin) = radiance_bin("pcond_x_matches_radiance_pcond_on_the_sunny_office") else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/valid/sunny-office.hdr");
    let (pmap, vmap) = (d.path().join("p.txt"), d.path().join("v.txt"));
    let path = std::env::join_paths(
        std::iter::once(bin.clone())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())),
    )
    .unwrap();
    let status = std::process::Command::new(bin.join("pcond"))
        .env("PATH", path)
        .arg("-x")
        .arg(&pmap)
        .arg(&input)
        .arg(d.path().join("p.hdr"))
        .status()
        .expect("run pcond");
    assert!(status.success(), "pcond ran");
    vismatch()
        .args(["pcond", "-x"])
        .arg(&vmap)
        .arg(&input)
        .arg(d.path().join("v.hdr"))
        .assert()
        .success();
    let (p, v) = (read_map(&pmap), read_map(&vmap));
    // pcond's histogram limits come from random point samples, so its bin
    // centres differ slightly: compare at vismatch's, interpolating pcond's
    // mapping in log-log.
    let log = |m: &[(f64, f64)]| -> Vec<(f64, f64)> {
        m.iter().map(|&(w, l)| (w.log10(), l.log10())).collect()
    };
    let (p, v) = (log(&p), log(&v));
    let mut worst = 0.0f64;
    let mut compared = 0;
    for &(x, y) in &v {
        let Some(k) = p.windows(2).position(|w| w[0].0 <= x && x <= w[1].0) else { continue };
        let (a, b) = (p[k], p[k + 1]);
        let yp = a.1 + (x - a.0) / (b.0 - a.0) * (b.1 - a.1);
        worst = worst.max((y - yp).abs());
        compared += 1;
    }
    eprintln!("sunny-office: max |Δlog10 Ld| = {worst:.4} over {compared} bin centres");
    assert!(compared >= 90, "ranges overlap: {compared}");
    assert!(worst <= 0.02, "within 0.02 of pcond: {worst}");
}
