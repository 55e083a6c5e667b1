//! The loss of acuity (paper §5.3, eq 15) on a real picture, with vismatch-acuity alone: the
//! finest grating the eye resolves at an adaptation luminance, against the detail the picture
//! shows per degree (from vismatch-view), and the picture blurred to what the eye would see.
//!
//! ```sh
//! cargo run -p vismatch-acuity --example acuity_blur -- [IN.hdr] [OUT.hdr] [LA]
//! ```
//!
//! Reads IN (default: the shipped `tests/data/valid/sunny-office.hdr`) and blurs it to the acuity
//! of LA cd/m² everywhere, or of the picture's own foveal adaptation luminances when LA is not
//! given (without the veil, which vismatch-glare's `adapt` would add, eq 12); writes OUT
//! (default `blurred.hdr`, any output format). Try `LA = 0.001` for moonlight.

#[path = "../../vismatch-view/examples/support/geometry.rs"]
mod geometry;
#[path = "../../vismatch-io/examples/support/picture.rs"]
mod picture;

use std::path::PathBuf;
use std::process::ExitCode;

use geometry::{describe, fovea_of, view_of};
use picture::{
    default_input, luminance_coefficients, output_format, positional, positive, read, same_header,
    sig, write, Failure, Spread,
};
use vismatch_acuity::{acuity, blur_sizes, blur_to_acuity, AcuityError};
use vismatch_view::fovea::pixels_per_degree;

const USAGE: &str = "usage: acuity_blur [IN.hdr|IN.exr|IN.pfm] [OUT] [LA]
  IN   default tests/data/valid/sunny-office.hdr
  OUT  the blurred picture, any output format, default blurred.hdr
  LA   adaptation luminance in cd/m² (e.g. 0.001); default the picture's own foveal samples";

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    /// Eq 15 at the least and the greatest adaptation, cycles per degree.
    acuity: (f64, f64),
    /// The widest blur of any pixel, pixels (1 or less: none).
    widest_blur: f64,
    /// The share of the foveal squares with a pixel to blur.
    blurred_share: f64,
    /// Pixels the filter changed.
    changed: usize,
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

fn acuity_failure(e: AcuityError) -> Failure {
    Failure::Input(format!("acuity: {e}"))
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let args = positional(args, 3)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let output = PathBuf::from(args.get(1).copied().unwrap_or("blurred.hdr"));
    let given = args.get(2).map(|a| positive(a, "adaptation luminance")).transpose()?;
    output_format(&output)?;
    let picture = read(&input)?;
    let (w, h) = (picture.width(), picture.height());
    let coef = luminance_coefficients(&picture.info);
    let (view, source) = view_of(&picture);
    let fovea = fovea_of(&picture, &view, coef);
    let (fw, fh) = (fovea.width, fovea.height);
    let ppd = pixels_per_degree(&view, w, h, fw, fh);
    let ppd_spread =
        Spread::of(ppd.iter().copied()).ok_or_else(|| Failure::Input("no grid".into()))?;
    println!("{}: {w} × {h} pixels, view {}", input.display(), describe(&view, source));
    println!(
        "the picture shows {:.2} – {:.2} pixels per degree, detail up to {:.2} cycles per degree",
        ppd_spread.min,
        ppd_spread.max,
        ppd_spread.max / 2.0
    );

    let la = match given {
        Some(l) => vec![l; fw * fh],
        None => fovea.luminance.clone(),
    };
    let la_spread =
        Spread::of(la.iter().copied()).ok_or_else(|| Failure::Input("no grid".into()))?;
    let r = (acuity(la_spread.min).get(), acuity(la_spread.max).get());
    match given {
        Some(l) => println!("adaptation: {} cd/m² at every foveal sample (given)", sig(l)),
        None => {
            println!("adaptation: the picture's own {fw} × {fh} foveal samples, {la_spread} cd/m²")
        }
    }
    if r.1 - r.0 < 1e-9 {
        println!("acuity (eq 15): the eye resolves {:.2} cycles per degree", r.0);
    } else {
        println!("acuity (eq 15): the eye resolves {:.2} – {:.2} cycles per degree", r.0, r.1);
    }

    // The paper's rule: a box of ppd/(2R) pixels, the Nyquist limit of what the eye resolves.
    let sizes = blur_sizes(&la, &ppd, fw, fh).map_err(acuity_failure)?;
    let widest_blur = sizes.iter().copied().fold(0.0, f64::max);
    let blurred_share = sizes.iter().filter(|&&s| s > 1.0).count() as f64 / sizes.len() as f64;
    if widest_blur <= 1.0 {
        println!("blur: none, the eye resolves all the picture shows (try LA = 0.001)");
    } else {
        println!(
            "blur: up to {} pixels wide, in {:.0}% of the picture",
            sig(widest_blur),
            100.0 * blurred_share
        );
    }
    let blurred =
        blur_to_acuity(picture.pixels.view(), &la, &ppd, fw, fh).map_err(acuity_failure)?;
    let changed =
        blurred.rows().into_iter().zip(picture.pixels.rows()).filter(|(a, b)| a != b).count();
    write(&output, blurred.view(), &same_header(&picture.info))?;
    println!("wrote {} ({changed} pixels changed)", output.display());
    Ok(Summary { acuity: r, widest_blur, blurred_share, changed })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_io::{read_picture, Limits};

    fn office() -> String {
        default_input().display().to_string()
    }

    /// Σ |difference of horizontal neighbours| of the green channel: what a blur lowers.
    fn detail(p: &ndarray::Array3<f32>) -> f64 {
        let (h, w, _) = p.dim();
        (0..h)
            .flat_map(|y| (1..w).map(move |x| (y, x)))
            .map(|(y, x)| f64::from((p[[y, x, 1]] - p[[y, x - 1, 1]]).abs()))
            .sum()
    }

    #[test]
    fn an_office_adapted_eye_sees_all_the_picture_shows() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let out = dir.path().join("same.hdr");
        let s = run(&[office(), out.display().to_string()]).expect("runs");
        // 4.8 cd/m² and up: eq 15 gives 40 cycles/degree or more, far above 9.4/2.
        assert!(s.acuity.0 > 35.0, "photopic acuity {:?}", s.acuity);
        assert!(s.widest_blur < 1.0, "no blur: {}", s.widest_blur);
        assert_eq!(s.changed, 0, "every pixel copied");
    }

    #[test]
    fn a_night_adapted_eye_loses_the_detail() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let out = dir.path().join("night.hdr");
        let s = run(&[office(), out.display().to_string(), "0.0001".into()]).expect("runs");
        // Eq 15 at 10⁻⁴ cd/m²: 17.25·atan(1.4·(−4) + 0.35) + 25.72 = 1.87 cycles/degree, so the
        // blur spans 6.15/(2·1.87) = 1.6 pixels at the centre, 9.37/(2·1.87) = 2.5 at the corners.
        assert!((s.acuity.0 - 1.869).abs() < 0.01, "eq 15: {:?}", s.acuity);
        assert!((s.widest_blur - 2.5).abs() < 0.1, "widest blur {}", s.widest_blur);
        assert_eq!(s.blurred_share, 1.0, "everywhere");
        let before = read_picture(default_input().as_path(), &Limits::default()).expect("input");
        let after = read_picture(&out, &Limits::default()).expect("output");
        assert!(s.changed > before.pixels.len() / 3 / 2, "most pixels: {}", s.changed);
        assert!(detail(&after.pixels) < 0.8 * detail(&before.pixels), "finer detail is gone");
        let mean = |p: &ndarray::Array3<f32>| p.iter().map(|&v| f64::from(v)).sum::<f64>();
        let drift = mean(&after.pixels) / mean(&before.pixels) - 1.0;
        assert!(drift.abs() < 0.02, "a blur keeps the light: {drift}");
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[default_input().with_file_name("none.hdr").display().to_string()]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        let la = run(&[office(), "out.hdr".into(), "dark".into()]);
        assert!(matches!(la, Err(Failure::Usage(_))), "LA not a number");
        let negative = run(&[office(), "out.hdr".into(), "-1".into()]);
        assert!(matches!(negative, Err(Failure::Usage(_))), "LA negative");
        let ext = run(&[office(), "out.bmp".into()]);
        assert!(matches!(ext, Err(Failure::Usage(_))), "unknown output format");
    }
}
