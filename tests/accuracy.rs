//! The accuracy knobs (issue 7) from the command line: each accepts only meaningful values,
//! and the fast default stays visually identical to the slow reference.

use crate::util::*;

/// 8-bit sRGB code values of a PNG.
fn codes(path: &std::path::Path) -> Vec<u8> {
    image::open(path).expect("png").to_rgb8().into_raw()
}

#[test]
fn veil_opening_out_of_range_is_refused_with_the_range() {
    let dir = tempfile::tempdir().expect("dir");
    let input = "tests/data/valid/sunny-office.hdr";
    for bad in ["1", "1.5", "-0.1", "nan"] {
        let out = vismatch()
            .args([input, "-o"])
            .arg(dir.path().join("x.png"))
            .args(["--veil", "on", &format!("--veil-opening={bad}")])
            .output()
            .expect("runs");
        assert_eq!(out.status.code(), Some(1), "--veil-opening {bad}: exit 1");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("veil opening ratio") && err.contains("0 < ratio < 1"), "{err}");
        assert!(!dir.path().join("x.png").exists(), "no output for a bad option");
    }
}

#[test]
fn grouped_veil_sum_matches_every_pair_to_one_code_value() {
    let dir = tempfile::tempdir().expect("dir");
    let input = "tests/data/valid/sunny-office.hdr";
    let run = |opening: &str| {
        let out = dir.path().join(format!("o{opening}.png"));
        vismatch()
            .args([input, "-o"])
            .arg(&out)
            .args(["--veil", "on", "--veil-opening", opening])
            .assert()
            .success();
        codes(&out)
    };
    let (direct, grouped) = (run("0"), run("0.15"));
    assert_eq!(direct.len(), grouped.len(), "same size");
    let worst = direct.iter().zip(&grouped).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    // The visibility contract of `auto` (issue 5) is at most 1 code value on 99.9% of the
    // values and 2 anywhere; the grouped sum keeps to 1 everywhere.
    assert!(worst <= 1, "largest difference {worst} code values");
}

#[test]
fn tabulated_mapping_matches_the_exact_one_to_one_code_value() {
    let dir = tempfile::tempdir().expect("dir");
    let input = "tests/data/valid/sunny-office.hdr";
    let run = |extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        vismatch().args([input, "-o"]).arg(&out).args(extra).assert().success();
        codes(&out)
    };
    let (exact, table) = (run(&["--map-exact"], "exact.png"), run(&[], "table.png"));
    let worst = exact.iter().zip(&table).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    let differing = exact.iter().zip(&table).filter(|(a, b)| a != b).count();
    assert!(worst <= 1, "largest difference {worst} code values");
    // A 1e-5 relative error moves a value across a rounding boundary only rarely.
    assert!(differing * 1000 <= exact.len(), "{differing} of {} values differ", exact.len());
}
