//! `--fixations FILE` and `--fixation-share F` in the main command: the fixations take exactly
//! their share of the histogram (checked against a histogram counted by hand), the same file
//! gives the same mapping through `vismatch pcond -i`, and bad files and shares are refused.

use crate::util::*;
use ndarray::Array3;
use std::path::{Path, PathBuf};
use vismatch::io::{write_picture, OutputFormat, WriteOptions};

/// The picture of [`regions`]: 48×32 pixels, and a 12°×8° view that makes its foveal grid
/// 12×8 cells of 4×4 pixels each (one sample a degree, eq 1).
const W: usize = 48;
const H: usize = 32;
const CELL: usize = 4;
const REGIONS_VIEW: &str = "-vtv -vh 12 -vv 8";

/// The three luminances, cd/m²: the dark third of the picture, the rest, and a bright
/// top-right block. The middle one sits in the middle of bin 40 of the paper's 100 bins
/// (ln 41.7 is 40.5 % of the way from ln 1 to ln 10⁴), far from a bin edge.
const DARK: f64 = 1.0;
const BRIGHT: f64 = 1e4;
fn middle() -> f64 {
    BRIGHT.powf(0.405)
}

/// Which region foveal cell (column `cx`, row `cy` from the top) is in: 0 dark (columns
/// 0..4), 2 bright (columns 8..12, rows 0..4), 1 the rest.
fn region(cx: usize, cy: usize) -> usize {
    match (cx, cy) {
        (0..4, _) => 0,
        (8.., 0..4) => 2,
        _ => 1,
    }
}

/// A 48×32 picture, constant over each foveal cell, at its region's luminance (grey, raw
/// value = cd/m² / 179), as PFM so the values are exact.
fn regions(dir: &Path) -> PathBuf {
    let lum = [DARK, middle(), BRIGHT];
    #[allow(clippy::cast_possible_truncation, reason = "luminances well inside f32")]
    let p = Array3::from_shape_fn((H, W, 3), |(y, x, _)| {
        (lum[region(x / CELL, y / CELL)] / f64::from(K)) as f32
    });
    let path = dir.join("regions.pfm");
    write_picture(&path, p.view(), OutputFormat::Pfm, &WriteOptions::default()).expect("pfm");
    path
}

/// The fixation file of the key test, in RADIANCE's convention (x from the left, y from the
/// BOTTOM), with what each line covers on the 12×8 foveal grid.
const FIXATIONS: &str = "\
# x y, RADIANCE pixel positions (y from the bottom)
41 26   # column 41, row 5 from the top: cell (10, 1), in the bright block

33 14   # row 17: cell (8, 4), across the bright block's lower edge
34 13   # row 18: the same cell again (each cell counts once)
0 0     # the bottom-left pixel: cell (0, 7), a corner, so 4 cells
48 10   # x = width: outside, dropped
5 32    # y = height: outside, dropped
-3 4    # outside, dropped
";

/// The fixations' cells by hand: each point's cell and its in-grid neighbours, once each.
/// Cell (10, 1): columns 9..=11, rows 0..=2, all bright (9). Cell (8, 4): columns 7..=9,
/// rows 3..=5: column 7 middle (3), columns 8 and 9 row 3 bright (2), rows 4 and 5 middle
/// (4). Cell (0, 7): columns 0..=1, rows 6..=7, dark (4). Per region: 4 dark, 7 middle, 11
/// bright; 22 in all.
const FIXATION_CELLS: [f64; 3] = [4.0, 7.0, 11.0];

/// The foveal samples per region: 4 columns × 8 rows dark, 4×8 + 4×4 middle, 4×4 bright.
const FOVEAL_CELLS: [f64; 3] = [32.0, 48.0, 16.0];

/// The bins the regions fall in: the darkest sample is the bottom edge (bin 0), the brightest
/// the top edge (the last bin); the middle by where its logarithm lies.
fn region_bins(bins: usize) -> [usize; 3] {
    let t = (middle() / DARK).ln() / (BRIGHT / DARK).ln() * bins as f64;
    assert!((t - t.floor() - 0.5).abs() < 0.1, "the middle region mid-bin: {t}");
    #[allow(clippy::cast_possible_truncation, reason = "a bin index below 100")]
    let mid = t.floor() as usize;
    [0, mid, bins - 1]
}

/// The mapping eq 4 gives for region counts `counts` (no ceiling, `--contrast none`), on the
/// default display (Ldmin 1, Ldmax 100 cd/m²): at bin i's centre P is the count below it plus
/// half its own, over the total, and Ld = Ldmin (Ldmax/Ldmin)^P.
fn eq4_at_bin_centres(counts: [f64; 3], bins: usize) -> Vec<f64> {
    let at = region_bins(bins);
    let total: f64 = counts.iter().sum();
    (0..bins)
        .map(|i| {
            let below: f64 = (0..3).filter(|&r| at[r] < i).map(|r| counts[r]).sum();
            let own: f64 = (0..3).filter(|&r| at[r] == i).map(|r| counts[r]).sum();
            100f64.powf((below + 0.5 * own) / total)
        })
        .collect()
}

/// The histogram by hand with fixations at `share`: the foveal samples once each, and the
/// fixation cells weighted so they make up `share` of the total (1: the fixations alone, each
/// once).
fn counts_with(share: Option<f64>) -> [f64; 3] {
    let n: f64 = FIXATION_CELLS.iter().sum();
    let t: f64 = FOVEAL_CELLS.iter().sum();
    match share {
        None => FOVEAL_CELLS,
        Some(s) if s >= 1.0 => FIXATION_CELLS,
        // Fixations total w·n = s·(t + w·n): w = s/(1−s)·t/n.
        Some(s) => {
            let w = s / (1.0 - s) * t / n;
            [0, 1, 2].map(|r| FOVEAL_CELLS[r] + w * FIXATION_CELLS[r])
        }
    }
}

/// A run of the regions picture with `extra` options: its report.
fn regions_report(dir: &Path, input: &Path, extra: &[&str]) -> serde_json::Value {
    let json = dir.join("r.json");
    vismatch()
        .arg(input)
        .arg("-o")
        .arg(dir.join("r.png"))
        .args(["--view", REGIONS_VIEW, "--contrast", "none"])
        .args(["--veil", "off", "--acuity", "off", "--color", "off"])
        .arg("--json")
        .arg(&json)
        .args(extra)
        .assert()
        .success();
    serde_json::from_str(&std::fs::read_to_string(&json).expect("report")).expect("json")
}

/// The report's mapping, `[world, display]` pairs.
fn mapping(report: &serde_json::Value) -> Vec<(f64, f64)> {
    report["mapping"]
        .as_array()
        .expect("mapping")
        .iter()
        .map(|p| (p[0].as_f64().expect("world"), p[1].as_f64().expect("display")))
        .collect()
}

fn assert_maps_as(got: &[(f64, f64)], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: one entry a bin");
    let bw = (BRIGHT / DARK).ln() / want.len() as f64;
    for (i, (&(lw, ld), &expected)) in got.iter().zip(want).enumerate() {
        let centre = DARK * ((i as f64 + 0.5) * bw).exp();
        assert!((lw / centre - 1.0).abs() < 1e-5, "{what}: bin {i} centre {lw}, not {centre}");
        assert!((ld / expected - 1.0).abs() < 1e-6, "{what}: bin {i}: Ld {ld}, by hand {expected}");
    }
}

#[test]
fn fixations_take_exactly_their_share_of_the_histogram() {
    let d = tempfile::tempdir().unwrap();
    let input = regions(d.path());
    let fix = d.path().join("fix.txt");
    std::fs::write(&fix, FIXATIONS).unwrap();
    let bins = 100;

    let none = regions_report(d.path(), &input, &[]);
    let fovea = (none["fovea"]["width"].as_u64(), none["fovea"]["height"].as_u64());
    assert_eq!(fovea, (Some(12), Some(8)), "the foveal grid the counts assume");
    assert!(none.get("fixations").is_none(), "no fixations, no \"fixations\": {none}");
    assert_maps_as(&mapping(&none), &eq4_at_bin_centres(counts_with(None), bins), "no fixations");

    for share in [0.3, 0.75, 1.0] {
        let s = share.to_string();
        let r = regions_report(
            d.path(),
            &input,
            &["--fixations", fix.to_str().unwrap(), "--fixation-share", &s],
        );
        let f = &r["fixations"];
        assert_eq!((f["points"].as_u64(), f["cells"].as_u64()), (Some(4), Some(22)), "{f}");
        assert_eq!(f["share"].as_f64(), Some(share), "the share reported");
        let want = eq4_at_bin_centres(counts_with(Some(share)), bins);
        assert_maps_as(&mapping(&r), &want, &format!("share {share}"));
        // The test can tell: the share changes the curve well beyond the tolerance, and so
        // would a wrong rule (fixations weighing share × the foveal total instead).
        let ignored = eq4_at_bin_centres(counts_with(None), bins);
        let wrong = {
            let w = share * 96.0 / 22.0;
            eq4_at_bin_centres([0, 1, 2].map(|r| FOVEAL_CELLS[r] + w * FIXATION_CELLS[r]), bins)
        };
        for other in [ignored, wrong] {
            let gap = want.iter().zip(&other).map(|(a, b)| (a / b).ln().abs()).fold(0.0, f64::max);
            assert!(gap > 0.05, "share {share}: the alternative is {gap} away in ln Ld");
        }
    }

    // --fixations alone: the default share, one half.
    let r = regions_report(d.path(), &input, &["--fixations", fix.to_str().unwrap(), "--explain"]);
    assert_eq!(r["fixations"]["share"].as_f64(), Some(0.5), "the default share");
    assert_maps_as(&mapping(&r), &eq4_at_bin_centres(counts_with(Some(0.5)), bins), "default");
}

#[test]
fn explain_says_what_the_fixations_were() {
    let d = tempfile::tempdir().unwrap();
    let input = regions(d.path());
    let fix = d.path().join("fix.txt");
    std::fs::write(&fix, FIXATIONS).unwrap();
    let run = |file: &Path| {
        let out = vismatch()
            .arg(&input)
            .arg("-o")
            .arg(d.path().join("e.png"))
            .args(["--view", REGIONS_VIEW, "--explain", "--fixation-share", "0.25", "--fixations"])
            .arg(file)
            .output()
            .unwrap();
        assert!(out.status.success(), "runs: {out:?}");
        String::from_utf8(out.stderr).unwrap()
    };
    let err = run(&fix);
    let line: Vec<&str> = err.lines().filter(|l| l.contains("fixations")).collect();
    assert_eq!(
        line,
        ["vismatch: fixations: 4 points in the picture (22 foveal samples with their neighbours), \
          share 0.25 of the histogram"],
        "one line: {err}"
    );
    // A file whose points all lie outside: the picture's histogram alone, said twice (a
    // warning, and the explanation).
    let outside = d.path().join("outside.txt");
    std::fs::write(&outside, "48 0\n0 32\n").unwrap();
    let err = run(&outside);
    assert!(
        err.contains("vismatch: warning: ") && err.contains("none of the 2 fixations"),
        "{err}"
    );
    assert!(err.contains("fixations: none inside the picture"), "{err}");
}

/// The scene of tests/pcond_cli.rs: a 160×120 window scene (20 / 5000 cd/m²) with a view.
fn window(dir: &Path) -> PathBuf {
    write_hdr(dir, "window.hdr", &window_scene(160, 120, 20.0, 5000.0), Some("-vtv -vh 60 -vv 45"))
}

/// Fixations on the window (upper right), in RADIANCE's coordinates, and one on the wall.
fn window_fixations() -> String {
    let mut fix = String::from("# on the window\n");
    for x in (90..140).step_by(10) {
        for y in (70..100).step_by(10) {
            fix.push_str(&format!("{x} {y}\n"));
        }
    }
    fix + "# and the wall\n10 10\n"
}

#[test]
fn the_same_fixations_through_pcond_i_give_the_same_mapping() {
    let d = tempfile::tempdir().unwrap();
    let input = window(d.path());
    let fix = d.path().join("fix.txt");
    std::fs::write(&fix, window_fixations()).unwrap();
    // pcond's options and the main command's spelling of them (pcond.rs's translation: the
    // pcond rules, the linear ceiling without -s, no effects unless asked; -h is all four).
    let cases: [(&[&str], &[&str]); 2] = [
        (&[], &["--contrast", "linear", "--veil", "off", "--acuity", "off", "--color", "off"]),
        (
            &["-h"],
            &["--contrast", "human", "--veil", "auto", "--acuity", "auto", "--color", "auto"],
        ),
    ];
    for (pcond, main) in cases {
        let (pmap, vmap, plain) =
            (d.path().join("p.txt"), d.path().join("v.txt"), d.path().join("n.txt"));
        vismatch()
            .arg("pcond")
            .args(pcond)
            .args(["-i", "0.3", "-x"])
            .arg(&pmap)
            .arg(&input)
            .arg(d.path().join("p.hdr"))
            .write_stdin(window_fixations())
            .assert()
            .success();
        let main_run = |extra: &[&str], map: &Path| {
            vismatch()
                .arg(&input)
                .arg("-o")
                .arg(d.path().join("v.hdr"))
                .args(["--compat", "pcond"])
                .args(main)
                .arg("--map")
                .arg(map)
                .args(extra)
                .assert()
                .success();
            std::fs::read_to_string(map).expect("map")
        };
        let fixed =
            main_run(&["--fixations", fix.to_str().unwrap(), "--fixation-share", "0.3"], &vmap);
        let by_pcond = std::fs::read_to_string(&pmap).expect("-x map");
        assert_eq!(fixed, by_pcond, "pcond {pcond:?} -i 0.3 and --fixations: the same mapping");
        assert_ne!(main_run(&[], &plain), fixed, "{pcond:?}: the fixations change the mapping");
    }
}

#[test]
fn bad_fixation_files_and_shares_are_refused_before_any_work() {
    let d = tempfile::tempdir().unwrap();
    let input = regions(d.path());
    let out = d.path().join("o.png");
    let run = |extra: &[&str]| {
        let o = vismatch().arg(&input).arg("-o").arg(&out).args(extra).output().unwrap();
        assert!(!out.exists(), "{extra:?}: nothing written");
        o
    };
    let file = |name: &str, text: &[u8]| {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let cases = [
        (file("words.txt", b"1 2\n3 four\n"), "line 2: 'four' is not an integer"),
        (file("float.txt", b"# x y\n1 2.5\n"), "line 2: '2.5' is not an integer"),
        (file("odd.txt", b"1 2\n3 4\n\n5\n"), "line 4: 5 values, expected x y pairs"),
        (file("binary.txt", &[0xff, 0xfe, 0x00, 0x12]), "not text"),
        (d.path().join("missing.txt").to_str().unwrap().to_owned(), "cannot read"),
    ];
    for (path, why) in &cases {
        let o = run(&["--fixations", path]);
        assert_eq!(o.status.code(), Some(2), "{path}: an input error");
        let err = one_line_error(&o);
        assert!(err.starts_with(&format!("vismatch: error: {path}: {why}")), "{err}");
    }
    let good = file("good.txt", b"1 2\n");
    for share in ["0", "1.5", "-0.5", "nan"] {
        let o = run(&["--fixations", &good, "--fixation-share", share]);
        assert_eq!(o.status.code(), Some(1), "share {share}: an argument error");
        let err = one_line_error(&o);
        let err = err.to_lowercase();
        assert!(
            err.contains(&format!("fixation share {share}")) && err.contains("0 < share <= 1"),
            "the value and the range: {err}"
        );
    }
    let o = run(&["--fixation-share", "0.5"]);
    assert_eq!(o.status.code(), Some(1), "a share with no fixations");
    assert!(one_line_error(&o).contains("--fixations"), "names what is missing");
    let o = run(&["--fixations", &good, "--adaptation", "state.json"]);
    assert_eq!(o.status.code(), Some(1), "a sequence's adaptation has its own histogram");
    assert!(one_line_error(&o).contains("--adaptation"), "says why");
}
