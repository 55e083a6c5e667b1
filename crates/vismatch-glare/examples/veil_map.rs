//! The veil of light scattered in the eye (paper §5.1, eq 9-12) on a real picture, with
//! vismatch-glare alone: the veiling luminance at each foveal sample from the directions and
//! colours of all the others (the geometry from vismatch-view), and how much of each sample's
//! adaptation luminance it is.
//!
//! ```sh
//! cargo run -p vismatch-glare --example veil_map -- [IN.hdr] [VEIL.pfm] [VEILED.hdr]
//! ```
//!
//! Reads IN (default: the shipped `tests/data/valid/sunny-office.hdr`), prints the veil's range
//! and its share of the adaptation, and writes the veil in cd/m², one pixel per foveal sample,
//! to VEIL (default `veil.pfm`); with VEILED, also the picture with the veil added (eq 11).

#[path = "../../vismatch-view/examples/support/geometry.rs"]
mod geometry;
#[path = "../../vismatch-io/examples/support/picture.rs"]
mod picture;

use std::path::PathBuf;
use std::process::ExitCode;

use geometry::{describe, fovea_of, view_of};
use picture::{
    default_input, luminance, luminance_coefficients, map_output, output_format, positional, read,
    same_header, write, write_map, Failure, Spread,
};
use vismatch_glare::{adapt, apply_to_picture, veil, GlareError, VeilParams};

const USAGE: &str = "usage: veil_map [IN.hdr|IN.exr|IN.pfm] [VEIL.pfm|.hdr|.exr] [VEILED]
  IN      default tests/data/valid/sunny-office.hdr
  VEIL    the veiling luminance of each foveal sample (cd/m²), default veil.pfm
  VEILED  if given, the picture with the veil added (eq 11), any output format";

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    grid: (usize, usize),
    /// Each sample's luminance, its veil (eq 9) and its adaptation (eq 12), cd/m².
    foveal: Vec<f64>,
    veil: Vec<f64>,
    adaptation: Vec<f64>,
    /// The veil of the top-left sample, in the picture's raw units.
    corner_veil: [f32; 3],
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

fn glare_failure(e: GlareError) -> Failure {
    Failure::Input(format!("veil: {e}"))
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let args = positional(args, 3)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let output = PathBuf::from(args.get(1).copied().unwrap_or("veil.pfm"));
    let veiled = args.get(2).map(PathBuf::from);
    map_output(&output)?;
    if let Some(path) = &veiled {
        output_format(path)?;
    }
    let picture = read(&input)?;
    let coef = luminance_coefficients(&picture.info);
    let (view, source) = view_of(&picture);
    let fovea = fovea_of(&picture, &view, coef);
    let (fw, fh) = (fovea.width, fovea.height);
    println!("{}: view {}", input.display(), describe(&view, source));
    let sources = fovea.direction.iter().filter(|d| d.is_some()).count();
    println!("foveal image (eq 1): {fw} × {fh} samples, {sources} of them sources of glare");

    // Eq 9 with the exact glare spread cos θ/θ², 0.087 of the weighted surround, every pair
    // summed; eq 12 adds 0.913 of each sample's own light.
    let params = VeilParams::PAPER;
    let colors = fovea.colors();
    let veil_rgb = veil(&fovea.direction, &colors, &params).map_err(glare_failure)?;
    let adaptation_rgb = adapt(&colors, &veil_rgb, &params).map_err(glare_failure)?;
    let lum = |c: &[f32; 3]| luminance(coef, *c);
    let veil_l: Vec<f64> = veil_rgb.iter().map(lum).collect();
    let adaptation: Vec<f64> = adaptation_rgb.iter().map(lum).collect();
    let spread = Spread::of(veil_l.iter().copied())
        .ok_or_else(|| Failure::Input("no foveal samples".into()))?;
    println!(
        "veil (eq 9, w = cos θ/θ², {} of the weighted surround): {spread} cd/m²",
        params.veil_fraction
    );
    let shares: Vec<(usize, f64)> = veil_l
        .iter()
        .zip(&adaptation)
        .enumerate()
        .filter(|(_, (_, la))| **la > 0.0)
        .map(|(k, (lv, la))| (k, lv / la))
        .collect();
    if let Some(&(k, top)) = shares.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        let mean = shares.iter().map(|s| s.1).sum::<f64>() / shares.len() as f64;
        println!(
            "adaptation (eq 12, {} · L + Lv): the veil is {:.1}% of it on average, {:.1}% at \
             most (column {}, row {} of the foveal grid)",
            params.direct_fraction,
            100.0 * mean,
            100.0 * top,
            k % fw,
            k / fw
        );
    }
    write_map(&output, &veil_l, fw, fh)?;
    println!("wrote {} ({fw} × {fh}, cd/m²)", output.display());

    if let Some(path) = veiled {
        let opts = same_header(&picture.info);
        let mut pixels = picture.pixels;
        apply_to_picture(&mut pixels, &veil_rgb, fw, fh, &params).map_err(glare_failure)?;
        write(&path, pixels.view(), &opts)?;
        println!(
            "wrote {} (eq 11: {} · pixel + the veil interpolated between the samples)",
            path.display(),
            params.direct_fraction
        );
    }
    Ok(Summary {
        grid: (fw, fh),
        foveal: fovea.luminance,
        veil: veil_l,
        adaptation,
        corner_veil: veil_rgb[0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_io::{read_picture, Limits};

    fn shipped(name: &str) -> String {
        default_input().with_file_name(name).display().to_string()
    }

    #[test]
    fn veils_the_sunny_office() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let (map, veiled) = (dir.path().join("veil.pfm"), dir.path().join("veiled.hdr"));
        let args =
            [shipped("sunny-office.hdr"), map.display().to_string(), veiled.display().to_string()];
        let s = run(&args).expect("runs");
        assert_eq!(s.grid, (83, 62), "one sample per degree of the 72° × 57° view");
        // Eq 9 is 0.087 times a weighted mean of the other samples: within 0.087 × their range.
        let lo = s.foveal.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = s.foveal.iter().copied().fold(0.0, f64::max);
        for (k, (&lv, &la)) in s.veil.iter().zip(&s.adaptation).enumerate() {
            assert!(lv >= 0.087 * lo * 0.999 && lv <= 0.087 * hi * 1.001, "veil {lv} at {k}");
            let direct = 0.913 * s.foveal[k];
            assert!((la - (direct + lv)).abs() <= 1e-5 * la, "eq 12 at {k}: {la}");
        }
        // The dim room next to the sunlit window is veiled well above its own light.
        let most = s.veil.iter().zip(&s.foveal).map(|(v, l)| v / l).fold(0.0, f64::max);
        assert!(most > 0.5, "the veil outshines some sample by half: {most}");

        let written = read_picture(&map, &Limits::default()).expect("the map reads back");
        assert_eq!((written.width(), written.height()), s.grid, "one pixel per sample");
        let first = f64::from(written.pixels[[0, 0, 0]]);
        assert!((first / s.veil[0] - 1.0).abs() < 1e-6, "cd/m² as written: {first}");

        // Eq 11 at the top-left pixel, which takes the top-left sample's veil (edges hold).
        let before = read_picture(default_input().as_path(), &Limits::default()).expect("input");
        let after = read_picture(&veiled, &Limits::default()).expect("veiled picture");
        for c in 0..3 {
            let want = 0.913 * before.pixels[[0, 0, c]] + s.corner_veil[c];
            let got = after.pixels[[0, 0, c]];
            assert!((got / want - 1.0).abs() < 0.01, "channel {c}: {got} vs {want} (RGBE ~1%)");
        }
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[shipped("no-such-picture.hdr")]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        let too_many = run(&["a.hdr".into(), "b.pfm".into(), "c.hdr".into(), "d".into()]);
        assert!(matches!(too_many, Err(Failure::Usage(_))), "four arguments");
        let ldr_map = run(&[shipped("sunny-office.hdr"), "veil.png".into()]);
        assert!(matches!(ldr_map, Err(Failure::Usage(_))), "a map needs a float format");
    }
}
