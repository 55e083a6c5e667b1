//! Picture conversion with vismatch-io alone: reads a RADIANCE (RGBE or XYZE, any orientation),
//! OpenEXR or PFM picture, prints what its header says, and writes it as PNG, JPEG, TIFF,
//! RADIANCE, OpenEXR or PFM.
//!
//! ```sh
//! cargo run -p vismatch-io --example convert -- [IN] [OUT] [SCALE]
//! ```
//!
//! IN defaults to the shipped `tests/data/valid/sunny-office.hdr`, OUT to `converted.exr`; the
//! format of each follows its first bytes (IN) or its extension (OUT). SCALE multiplies the
//! values (a RADIANCE output records it in `EXPOSURE=`); for 8- and 16-bit outputs, which hold
//! [0, 1], it defaults to what brings 99% of the pixels within range: a plain exposure, not tone
//! mapping (that is `vismatch`), and without converting to sRGB primaries (vismatch-color's).

#[path = "support/picture.rs"]
mod picture;

use std::path::PathBuf;
use std::process::ExitCode;

use picture::{
    default_input, output_format, positional, positive, read, same_header, sig, write, Failure,
};
use vismatch_core::cast::{floor_index, to_f32};
use vismatch_io::{HdrPicture, OutputFormat};

const USAGE: &str = "usage: convert [IN.hdr|IN.exr|IN.pfm] [OUT] [SCALE]
  IN     default tests/data/valid/sunny-office.hdr
  OUT    .png .jpg .tif .hdr .exr .pfm, default converted.exr
  SCALE  multiplies the values (default 1; 8/16-bit outputs: 99% of the pixels within [0, 1])";

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    /// The factor the values were multiplied by.
    scale: f64,
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

/// Prints what the header says, one fact a line.
fn print_header(picture: &HdrPicture) {
    let info = &picture.info;
    println!("format: {} ({:?})", info.format.name(), info.encoding);
    println!(
        "size: {} × {} pixels, pixel aspect {}",
        picture.width(),
        picture.height(),
        info.pixel_aspect
    );
    println!("exposure: {} (stored values are the original times this)", info.exposure);
    if info.color_correction != [1.0; 3] {
        println!("colour correction: {:?}", info.color_correction);
    }
    match info.primaries {
        Some(p) => {
            println!("primaries: r {:?} g {:?} b {:?} white {:?}", p.red, p.green, p.blue, p.white)
        }
        None => println!("primaries: none given (RADIANCE's standard ones for RGB)"),
    }
    println!("view: {}", info.view.as_deref().unwrap_or("none"));
    let o = info.scan_order;
    if o != Default::default() {
        println!(
            "stored {} {}, {}",
            if o.columns { "column by column" } else { "row by row" },
            if o.bottom_to_top { "from the bottom" } else { "from the top" },
            if o.right_to_left { "right to left" } else { "left to right" }
        );
    }
    for line in &info.other_lines {
        println!("header: {line}");
    }
    let values = picture.pixels.iter();
    let bad = values.clone().filter(|v| !v.is_finite()).count();
    let negative = values.clone().filter(|&&v| v < 0.0).count();
    let max = values.filter(|v| v.is_finite()).fold(0.0f32, |m, &v| m.max(v));
    println!("values: largest {}, {bad} not finite, {negative} negative", sig(f64::from(max)));
}

/// The scale that brings 99% of the pixels' largest channels within [0, 1].
fn fit_scale(picture: &HdrPicture) -> f64 {
    let mut peaks: Vec<f32> = picture
        .pixels
        .rows()
        .into_iter()
        .map(|p| p.iter().copied().filter(|v| v.is_finite()).fold(0.0, f32::max))
        .collect();
    peaks.sort_by(f32::total_cmp);
    let p99 = peaks.get(floor_index(0.99 * (peaks.len().saturating_sub(1)) as f64)).copied();
    match p99 {
        Some(v) if v > 0.0 => 1.0 / f64::from(v),
        _ => 1.0,
    }
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let args = positional(args, 3)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let output = PathBuf::from(args.get(1).copied().unwrap_or("converted.exr"));
    let given = args.get(2).map(|a| positive(a, "SCALE")).transpose()?;
    let format = output_format(&output)?;
    let mut picture = read(&input)?;
    println!("{}:", input.display());
    print_header(&picture);

    let scale = match given {
        Some(k) => k,
        None if !format.is_hdr() => fit_scale(&picture),
        None => 1.0,
    };
    if scale != 1.0 {
        picture.pixels.mapv_inplace(|v| v * to_f32(scale));
        println!("scaled by {}", sig(scale));
    }
    let mut info = picture.info.clone();
    info.exposure *= scale;
    let mut opts = same_header(&info);
    if format == OutputFormat::Radiance {
        // RADIANCE keeps a picture's history in its header: the commands that made it.
        opts.header_lines.splice(0..0, info.other_lines.iter().cloned());
    } else if info.view.is_some() || info.exposure != 1.0 {
        println!("note: {format:?} has no place for VIEW= or EXPOSURE=; they are not kept");
    }
    write(&output, picture.pixels.view(), &opts)?;
    println!("wrote {} ({format:?}, {} × {})", output.display(), picture.width(), picture.height());
    Ok(Summary { scale })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_io::{read_picture, Limits, PictureFormat};

    fn office() -> String {
        default_input().display().to_string()
    }

    #[test]
    fn floating_point_outputs_keep_every_value() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let original = read_picture(&default_input(), &Limits::default()).expect("input");
        for (name, format) in [
            ("office.exr", PictureFormat::OpenExr),
            ("office.pfm", PictureFormat::Pfm),
            ("office.hdr", PictureFormat::RadianceRgbe),
        ] {
            let out = dir.path().join(name);
            let s = run(&[office(), out.display().to_string()]).expect("runs");
            assert_eq!(s.scale, 1.0, "{name}: no scaling");
            let back = read_picture(&out, &Limits::default()).expect("reads back");
            assert_eq!(back.info.format, format, "{name}");
            // RGBE values decode and re-encode to the same bytes, f32 formats hold them as is.
            assert_eq!(back.pixels, original.pixels, "{name}: every value");
        }
        let hdr = read_picture(&dir.path().join("office.hdr"), &Limits::default()).expect("hdr");
        assert_eq!(hdr.info.view, original.info.view, "VIEW= kept");
        assert_eq!(hdr.info.primaries, original.info.primaries, "PRIMARIES= kept");
        assert_eq!(hdr.info.other_lines, original.info.other_lines, "history kept");
    }

    #[test]
    fn a_scaled_radiance_output_records_its_exposure() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let out = dir.path().join("half.hdr");
        run(&[office(), out.display().to_string(), "0.5".into()]).expect("runs");
        let back = read_picture(&out, &Limits::default()).expect("reads back");
        let original = read_picture(&default_input(), &Limits::default()).expect("input");
        assert_eq!(back.info.exposure, 0.5, "EXPOSURE=0.5");
        // Halving is exact in RGBE: the exponent drops by one.
        assert_eq!(back.pixels, original.pixels.mapv(|v| v * 0.5), "values halved");
    }

    #[test]
    fn an_8_bit_output_is_exposed_to_fit() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let out = dir.path().join("office.png");
        let s = run(&[office(), out.display().to_string()]).expect("runs");
        assert!(s.scale < 1.0, "the office's window is brighter than 1: {}", s.scale);
        let png = image::open(&out).expect("a PNG").to_rgb8();
        assert_eq!(png.dimensions(), (512, 384), "same size");
        let white = png.pixels().filter(|p| p.0.contains(&255)).count();
        assert!(white * 100 <= 2 * 512 * 384, "about 1% clipped: {white}");
        // PNG has no luminance: reading it back is unsupported, an error and not a panic.
        let again =
            run(&[out.display().to_string(), dir.path().join("x.exr").display().to_string()]);
        assert!(matches!(again, Err(Failure::Input(_))), "LDR input refused");
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[default_input().with_file_name("none.hdr").display().to_string()]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        let ext = run(&[office(), "office.bmp".into()]);
        assert!(matches!(ext, Err(Failure::Usage(_))), "unknown output format");
        let scale = run(&[office(), "office.exr".into(), "0".into()]);
        assert!(matches!(scale, Err(Failure::Usage(_))), "scale 0");
        let dir = tempfile::tempdir().expect("a temporary directory");
        let nowhere = dir.path().join("no/such/dir/office.exr");
        let unwritable = run(&[office(), nowhere.display().to_string()]);
        assert!(matches!(unwritable, Err(Failure::Output(_))), "output not written");
    }
}
