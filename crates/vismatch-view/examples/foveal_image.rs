//! A picture's view and its foveal image (paper §4.1, eq 1) with vismatch-view alone: where the
//! picture's points look, the grid of about one sample per degree whose samples are the
//! luminances the eye adapts to, and the pixels per degree the acuity filter (eq 15) compares
//! with the eye's resolution.
//!
//! ```sh
//! cargo run -p vismatch-view --example foveal_image -- [IN.hdr] [FOVEA.pfm]
//! ```
//!
//! Reads IN (default: the shipped `tests/data/valid/sunny-office.hdr`), prints the view (its
//! `VIEW=` line, or pcond's 40° rule), the foveal grid and the pixels per degree, and writes
//! the foveal luminance in cd/m², one pixel per sample, to FOVEA (default `fovea.pfm`).

#[path = "support/geometry.rs"]
mod geometry;
#[path = "../../vismatch-io/examples/support/picture.rs"]
mod picture;

use std::path::PathBuf;
use std::process::ExitCode;

use geometry::{describe, fovea_of, view_of};
use picture::{
    default_input, luminance_coefficients, map_output, positional, read, write_map, Failure, Spread,
};
use vismatch_view::fovea::pixels_per_degree;
use vismatch_view::View;

const USAGE: &str = "usage: foveal_image [IN.hdr|IN.exr|IN.pfm] [FOVEA.pfm|.hdr|.exr]
  IN     default tests/data/valid/sunny-office.hdr
  FOVEA  the foveal luminance (cd/m²), default fovea.pfm";

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    view: View,
    grid: (usize, usize),
    pixels_per_degree: Spread,
    luminance: Spread,
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let args = positional(args, 2)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let output = PathBuf::from(args.get(1).copied().unwrap_or("fovea.pfm"));
    map_output(&output)?;
    let picture = read(&input)?;
    let (w, h) = (picture.width(), picture.height());
    println!("{}: {w} × {h} pixels, {}", input.display(), picture.info.format.name());

    let (view, source) = view_of(&picture);
    println!("view: {}", describe(&view, source));
    // Picture coordinates run from the left and from the BOTTOM, in [0, 1].
    if let Some(axis) = view.direction(0.5, 0.5) {
        match view.direction(0.0, 1.0) {
            Some(corner) => println!(
                "the top-left corner looks {:.1}° off the centre of the picture",
                corner.dot(axis).clamp(-1.0, 1.0).acos().to_degrees()
            ),
            None => println!("the top-left corner lies outside the projection"),
        }
    }

    let coef = luminance_coefficients(&picture.info);
    let fovea = fovea_of(&picture, &view, coef);
    let (fw, fh) = (fovea.width, fovea.height);
    println!(
        "foveal image (eq 1): {fw} × {fh} samples of about 1°, {:.1} × {:.1} pixels each",
        w as f64 / fw as f64,
        h as f64 / fh as f64
    );
    let outside = fovea.direction.iter().filter(|d| d.is_none()).count();
    if outside > 0 {
        println!("{outside} samples lie outside the projection: no direction, no veil");
    }
    let ppd = pixels_per_degree(&view, w, h, fw, fh);
    let ppd_spread = Spread::of(ppd.iter().copied())
        .ok_or_else(|| Failure::Input("no pixels per degree".into()))?;
    println!(
        "pixels per degree: {:.2} at the centre, {:.2} – {:.2} over the grid \
         (the picture shows detail up to half that, in cycles per degree)",
        ppd[(fh / 2) * fw + fw / 2],
        ppd_spread.min,
        ppd_spread.max
    );
    let luminance = Spread::of(fovea.luminance.iter().copied())
        .ok_or_else(|| Failure::Input("no foveal samples".into()))?;
    println!("adaptation luminance of the samples: {luminance} cd/m²");

    write_map(&output, &fovea.luminance, fw, fh)?;
    println!("wrote {} ({fw} × {fh}, cd/m²)", output.display());
    Ok(Summary { view, grid: (fw, fh), pixels_per_degree: ppd_spread, luminance })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_io::{read_picture, Limits};
    use vismatch_view::Projection;

    fn shipped(name: &str) -> String {
        default_input().with_file_name(name).display().to_string()
    }

    #[test]
    fn maps_the_fovea_of_the_sunny_office() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let out = dir.path().join("fovea.pfm");
        let s = run(&[shipped("sunny-office.hdr"), out.display().to_string()]).expect("runs");
        // VIEW= -vtv -vh 72 -vv 57.17: 2·tan(36°)/1° = 83.3 columns, 2·tan(28.6°)/1° = 62.5 rows.
        assert_eq!(s.view.projection, Projection::Perspective, "the header's view");
        assert_eq!(s.grid, (83, 62), "one sample per degree at the centre");
        // A perspective picture's pixels subtend less angle off axis: 512/83.3 = 6.15 per degree
        // at the centre, more towards the corners.
        assert!((6.1..6.2).contains(&s.pixels_per_degree.min), "{:?}", s.pixels_per_degree);
        assert!(s.pixels_per_degree.max > 1.3 * s.pixels_per_degree.min, "edges finer");
        // The room (a few cd/m²) and the sunlit view (thousands) are both in the samples.
        assert!(s.luminance.min < 20.0 && s.luminance.max > 1000.0, "{:?}", s.luminance);
        let map = read_picture(&out, &Limits::default()).expect("the map reads back");
        assert_eq!((map.width(), map.height()), s.grid, "one pixel per sample");
        let max = map.pixels.iter().fold(0.0f32, |m, &v| m.max(v));
        assert!((f64::from(max) / s.luminance.max - 1.0).abs() < 1e-6, "cd/m² as written");
    }

    #[test]
    fn reads_a_fisheye_from_its_header() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let out = dir.path().join("fovea.pfm");
        let s = run(&[shipped("fisheye.hdr"), out.display().to_string()]).expect("runs");
        // -vta -vh 180 on 64 × 64 pixels: 180 samples a side capped at the picture's 64.
        assert_eq!(s.view.projection, Projection::Angular, "the header's view");
        assert_eq!(s.grid, (64, 64), "capped at the picture's size");
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[shipped("no-such-picture.hdr")]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        let not_a_picture = run(&[env!("CARGO_MANIFEST_DIR").to_string() + "/Cargo.toml"]);
        assert!(matches!(not_a_picture, Err(Failure::Input(_))), "not a picture");
        assert!(matches!(run(&["--fast".into()]), Err(Failure::Usage(_))), "unknown option");
        let ldr = run(&[shipped("sunny-office.hdr"), "fovea.png".into()]);
        assert!(matches!(ldr, Err(Failure::Usage(_))), "a map needs a float format");
    }
}
