//! The accuracy knobs from the command line: each accepts only meaningful values,
//! and the fast default stays visually identical to the slow reference.

use crate::util::*;
use vismatch_pipeline::DEFAULT_VEIL_OPENING;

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
    let (direct, grouped) = (run("0"), run(&DEFAULT_VEIL_OPENING.to_string()));
    assert_eq!(direct.len(), grouped.len(), "same size");
    let worst = direct.iter().zip(&grouped).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    // The visibility contract of `auto` (docs/auto-effects.md) is at most 1 code value on
    // 99.9% of the values and 2 anywhere; the grouped sum keeps to 1 everywhere.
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

/// A dark wall, 10⁻⁴ to 10⁻¹ cd/m² from left to right (a log gradient), textured with ±50%
/// vertical bars of period 6 pixels in the top half and a ±50% checker of 2-pixel squares in
/// the bottom half, seen 10° across: about 25 pixels per degree, so the acuity blur spans
/// from ≈ 7 pixels on the left (R ≈ 1.9 cycles/degree) to ≈ 1 on the right.
fn dark_texture(w: usize, h: usize) -> ndarray::Array3<f32> {
    let mut p = gradient(w, h, 1e-4, 1e-1);
    for ((y, x, _), v) in p.indexed_iter_mut() {
        let bright = if y < h / 2 { (x / 3) % 2 == 0 } else { (x / 2 + y / 2) % 2 == 0 };
        *v *= if bright { 1.5 } else { 0.5 };
    }
    p
}

#[test]
fn exact_gaussian_acuity_matches_the_mip_map_within_the_measured_bound() {
    let dir = tempfile::tempdir().expect("dir");
    let view = Some("-vtv -vh 10 -vv 7.5");
    let input = write_hdr(dir.path(), "dark.hdr", &dark_texture(256, 192), view);
    // The dim texture fits the display; the bounds below were measured with Ward's factor
    // (`--ceiling-rule paper`), which shows it brightly enough for the filters to differ by many
    // code values. The default JND curve shows it as faint as the eye sees it.
    let run = |acuity: &str, extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        vismatch()
            .arg(&input)
            .arg("-o")
            .arg(&out)
            .args(["--acuity", acuity, "--ceiling-rule", "paper"])
            .args(extra)
            .assert()
            .success();
        codes(&out)
    };
    let exact = run("on", &["--acuity-exact"], "exact.png");
    let mip = run("on", &[], "mip.png");
    let sharp = run("off", &[], "sharp.png");
    assert_eq!(exact.len(), mip.len(), "same size");
    let sorted = |a: &[u8], b: &[u8]| {
        let mut d: Vec<u8> = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).collect();
        d.sort_unstable();
        d
    };
    let (diff, effect) = (sorted(&exact, &mip), sorted(&sharp, &exact));
    let (p99, worst) = (diff[diff.len() * 99 / 100], diff[diff.len() - 1]);
    // Measured on this scene (147 456 code values): the mip-map differs from the exact
    // Gaussian by 0 on 34% of them and by at most 1 on 51%; p99 9, max 13 code values (mean
    // 2.2). The acuity loss itself is p99 10, max 11 with the exact Gaussian (against
    // --acuity off) and p99 14, max 17 with the mip-map. The mip-map is the paper's
    // approximation, not a rounding of the reference: its kernel has about √3 times the box's
    // σ and depends on each pixel's place on the level grid
    // (crates/vismatch-acuity/tests/exact.rs), so on texture at the resolution limit it
    // removes more contrast than the reference, by up to about as much again. The bounds are
    // the measured figures plus one.
    assert!(p99 <= 10, "99th percentile difference {p99} code values");
    assert!(worst <= 14, "largest difference {worst} code values");
    assert!(worst > 0, "--acuity-exact reaches the filter");
    assert!(effect[effect.len() * 99 / 100] >= 8, "the scene does lose acuity");
}
