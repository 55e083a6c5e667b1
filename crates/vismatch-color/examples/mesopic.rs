//! Mesopic colour loss (paper §5.2, eq 13) on a real picture, with vismatch-color alone: the
//! picture's scotopic (rod) luminance, and its colours as an eye adapted to the scene at
//! `--scale` times its luminance would see them (dusk at the default 0.001).
//!
//! ```sh
//! cargo run -p vismatch-color --example mesopic -- [IN.hdr] [OUT.hdr] [--scale K]
//! ```
//!
//! Reads IN (default: the shipped `tests/data/valid/sunny-office.hdr`), prints the scotopic
//! luminance and how much of the view is scotopic, mesopic or photopic at K times its
//! luminance, and writes OUT (default `mesopic.hdr`, any output format): the picture with the
//! colour loss of the dimmed scene, kept at its own exposure so it compares with IN side by
//! side (the loss mixes each pixel with a grey proportional to it, so it does not depend on
//! the exposure it is shown at).

#[path = "../../vismatch-view/examples/support/geometry.rs"]
mod geometry;
#[path = "../../vismatch-io/examples/support/picture.rs"]
mod picture;

use std::path::PathBuf;
use std::process::ExitCode;

use geometry::{fovea_of, view_of};
use picture::{
    default_input, output_format, positional, positive, read, same_header, sig, write, Failure,
    Spread, WHITE_EFFICACY,
};
use vismatch_color::{apply_mesopic, rgb_to_xyz, ColorError, Mat3, Mesopic, ScotopicModel};
use vismatch_core::mat3::IDENTITY;
use vismatch_core::Primaries;
use vismatch_io::{ColorEncoding, PictureInfo};

const USAGE: &str = "usage: mesopic [IN.hdr|IN.exr|IN.pfm] [OUT] [--scale K]
  IN         default tests/data/valid/sunny-office.hdr
  OUT        the picture with the colour loss, any output format, default mesopic.hdr
  --scale K  simulate the scene at K times its luminance (default 0.001, dusk)";

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    /// Foveal samples below, inside and above the mesopic range.
    scotopic: usize,
    mesopic: usize,
    photopic: usize,
    /// Pixels the colour loss changed.
    changed: usize,
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

fn color_failure(e: ColorError) -> Failure {
    Failure::Input(format!("colour: {e}"))
}

/// The picture's RGB→XYZ matrix: its `PRIMARIES=` (RADIANCE's when it has none), or the
/// identity for an XYZE picture.
fn rgb_to_xyz_of(info: &PictureInfo) -> Result<Mat3, Failure> {
    if info.encoding == ColorEncoding::Xyz {
        return Ok(IDENTITY);
    }
    rgb_to_xyz(&info.primaries.unwrap_or(Primaries::RADIANCE)).map_err(color_failure)
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let (mut scale, mut rest) = (0.001, Vec::new());
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--scale" {
            let k = it.next().ok_or_else(|| Failure::Usage("--scale needs a value".into()))?;
            scale = positive(k, "--scale")?;
        } else {
            rest.push(a.clone());
        }
    }
    let args = positional(&rest, 2)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let output = PathBuf::from(args.get(1).copied().unwrap_or("mesopic.hdr"));
    output_format(&output)?;
    let picture = read(&input)?;
    let m = rgb_to_xyz_of(&picture.info)?;
    let exposure = picture.info.exposure;
    let exposure = if exposure.is_finite() && exposure > 0.0 { exposure } else { 1.0 };
    // cd/m² per raw unit in the dimmed scene: the Y row of the matrix (DESIGN §1.1).
    let per_unit = WHITE_EFFICACY / exposure * scale;
    let coef = m[1].map(|y| y * per_unit);

    // Eq 13 at every pixel: Yscot = Y·(1.33·(1 + (Y+Z)/X) − 1.68), and its ratio to Y.
    let (mut scot, mut ratio) = (Vec::new(), Vec::new());
    for p in picture.pixels.rows() {
        let rgb = [p[0], p[1], p[2]].map(f64::from);
        let s = ScotopicModel::Xyz.scotopic(rgb, &m);
        let y = m[1][0] * rgb[0] + m[1][1] * rgb[1] + m[1][2] * rgb[2];
        scot.push(s * per_unit);
        if y > 0.0 {
            ratio.push(s / y);
        }
    }
    let none = || Failure::Input(format!("{}: no pixels", input.display()));
    let scot = Spread::of(scot).ok_or_else(none)?;
    println!("{} at {} × its luminance", input.display(), sig(scale));
    println!("scotopic luminance (eq 13): {scot} cd/m²");
    if let Some(r) = Spread::of(ratio) {
        println!("scotopic / photopic: median {:.2} (2.31 for an equal-energy white)", r.median);
    }

    // The paper's ramp follows the eye's adaptation, La of the foveal samples (§5.2).
    let (view, _) = view_of(&picture);
    let fovea = fovea_of(&picture, &view, coef);
    let ramp = Mesopic::paper();
    let n = fovea.luminance.len();
    let scotopic = fovea.luminance.iter().filter(|&&l| l <= ramp.bottom).count();
    let photopic = fovea.luminance.iter().filter(|&&l| l >= ramp.top).count();
    let mesopic = n - scotopic - photopic;
    let pct = |k: usize| 100.0 * k as f64 / n as f64;
    println!(
        "adaptation of the {n} foveal samples: {:.1}% scotopic (grey, ≤ {} cd/m²), {:.1}% \
         mesopic, {:.1}% photopic (all colour, ≥ {} cd/m²)",
        pct(scotopic),
        ramp.bottom,
        pct(mesopic),
        pct(photopic),
        ramp.top
    );

    let mut pixels = picture.pixels.clone();
    let grid = (fovea.luminance.as_slice(), fovea.width, fovea.height);
    apply_mesopic(&mut pixels, coef, &m, Some(grid), &ramp).map_err(color_failure)?;
    let saturation = |p: ndarray::ArrayView1<f32>| {
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        if hi > 0.0 {
            f64::from((hi - lo) / hi)
        } else {
            0.0
        }
    };
    let (mut changed, mut before, mut after) = (0, 0.0, 0.0);
    for (a, b) in picture.pixels.rows().into_iter().zip(pixels.rows()) {
        changed += usize::from(a != b);
        before += saturation(a);
        after += saturation(b);
    }
    if before > 0.0 {
        println!(
            "pixels changed: {changed} of {}; saturation kept: {:.0}%",
            picture.pixels.len() / 3,
            100.0 * after / before
        );
    }
    write(&output, pixels.view(), &same_header(&picture.info))?;
    println!("wrote {} (at the input's exposure)", output.display());
    Ok(Summary { scotopic, mesopic, photopic, changed })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_io::{read_picture, Limits};

    fn office() -> String {
        default_input().display().to_string()
    }

    fn at(scale: &str, out: &std::path::Path) -> Summary {
        run(&[office(), out.display().to_string(), "--scale".into(), scale.into()]).expect("runs")
    }

    #[test]
    fn dusk_fades_the_office() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        // The default --scale 0.001: foveal samples from 0.0048 to 5.8 cd/m², mostly mesopic.
        let s = run(&[office(), dir.path().join("dusk.hdr").display().to_string()]).expect("runs");
        assert!(s.mesopic > 10 * (s.scotopic + s.photopic), "mostly mesopic: {}", s.mesopic);
        assert!(s.scotopic > 0 && s.photopic > 0, "the darkest and brightest outside the ramp");
        assert!(s.changed > 0, "colour lost");
    }

    #[test]
    fn daylight_keeps_and_starlight_removes_every_colour() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        // ×100: every sample above 5.6 cd/m², so every pixel is copied bit for bit.
        let day = at("100", &dir.path().join("day.hdr"));
        assert_eq!((day.photopic, day.changed), (62 * 83, 0), "photopic everywhere");
        // ×10⁻⁷: every sample below 0.0056 cd/m², so every pixel turns grey (R = G = B).
        let out = dir.path().join("night.hdr");
        let night = at("1e-7", &out);
        assert_eq!(night.scotopic, 62 * 83, "scotopic everywhere");
        let grey = read_picture(&out, &Limits::default()).expect("the output reads back");
        for p in grey.pixels.rows() {
            assert!(p[0] == p[1] && p[1] == p[2], "grey: {p:?}");
        }
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[default_input().with_file_name("none.hdr").display().to_string()]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        for bad in [vec!["--scale"], vec!["--scale", "0"], vec!["--scale", "dim"], vec!["-x"]] {
            let args: Vec<String> = bad.iter().map(|s| s.to_string()).collect();
            assert!(matches!(run(&args), Err(Failure::Usage(_))), "{bad:?}");
        }
    }
}
