//! What every stage crate's example needs of a real picture, written once: the picture read
//! with vismatch-io, its luminance in cd/m², the outputs, and the conventions of arguments and
//! exit codes. Only vismatch-io and vismatch-core, so an example shows its stage crate used
//! without the pipeline. Each example includes it with
//! `#[path = "../../vismatch-io/examples/support/picture.rs"] mod picture;`.

#![allow(dead_code, reason = "each example uses a part of this file")]

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use ndarray::{Array3, ArrayView3};
use vismatch_core::cast::{floor_index, to_f32_saturating};
use vismatch_core::Primaries;
use vismatch_io::{
    read_picture, ColorEncoding, HdrPicture, Limits, OutputFormat, PictureInfo, WriteOptions,
};

/// RADIANCE's white efficacy, lm/W: a pixel's luminance is 179 · Y / EXPOSURE cd/m²
/// (DESIGN §1.1).
pub(crate) const WHITE_EFFICACY: f64 = 179.0;

/// The Y row of the RGB→XYZ matrix of RADIANCE's standard primaries (`CIE_rf`, `CIE_gf`,
/// `CIE_bf` in RADIANCE's `color.h`); vismatch-color's `rgb_to_xyz` gives it for any primaries.
pub(crate) const RADIANCE_LUMINANCE: [f64; 3] = [0.265_074_126, 0.670_114_631, 0.064_811_243];

/// The picture an example reads when given none: the sunny office of the README, shipped in
/// `tests/data/valid` (every stage crate sits two levels below the workspace root).
pub(crate) fn default_input() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    root.canonicalize().unwrap_or(root).join("tests/data/valid/sunny-office.hdr")
}

/// Why an example stopped, with the exit code the `vismatch` command uses for the same failure.
#[derive(Debug)]
pub(crate) enum Failure {
    /// Bad arguments (exit 1); the usage is printed after the message.
    Usage(String),
    /// Unreadable or unusable input (exit 2).
    Input(String),
    /// The output could not be written (exit 3).
    Output(String),
}

impl Failure {
    fn code(&self) -> u8 {
        match self {
            Self::Usage(_) => 1,
            Self::Input(_) => 2,
            Self::Output(_) => 3,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Usage(m) | Self::Input(m) | Self::Output(m) => f.write_str(m),
        }
    }
}

/// The whole `main` of an example: `run` on the command line's arguments; `-h` prints the
/// usage; a failure is one line on stderr (and the usage, for bad arguments), never a panic.
pub(crate) fn main_with<T>(
    usage: &str,
    run: impl FnOnce(&[String]) -> Result<T, Failure>,
) -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{usage}");
        return ExitCode::SUCCESS;
    }
    match run(&args) {
        Ok(_) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {failure}");
            if let Failure::Usage(_) = failure {
                eprintln!("{usage}");
            }
            ExitCode::from(failure.code())
        }
    }
}

/// The positional arguments, at most `max`; anything that looks like an option is refused.
pub(crate) fn positional(args: &[String], max: usize) -> Result<Vec<&str>, Failure> {
    if let Some(opt) = args.iter().find(|a| a.starts_with('-') && a.parse::<f64>().is_err()) {
        return Err(Failure::Usage(format!("unknown option {opt}")));
    }
    if args.len() > max {
        return Err(Failure::Usage(format!("{} arguments (at most {max})", args.len())));
    }
    Ok(args.iter().map(String::as_str).collect())
}

/// A finite, positive number given as `what`.
pub(crate) fn positive(arg: &str, what: &str) -> Result<f64, Failure> {
    match arg.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(Failure::Usage(format!("{what} {arg:?} is not a positive number"))),
    }
}

/// Reads any picture vismatch-io reads (RADIANCE, OpenEXR, PFM), with the default limits.
pub(crate) fn read(path: &Path) -> Result<HdrPicture, Failure> {
    read_picture(path, &Limits::default())
        .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))
}

/// The output format named by `path`'s extension.
pub(crate) fn output_format(path: &Path) -> Result<OutputFormat, Failure> {
    OutputFormat::from_path(path).ok_or_else(|| {
        Failure::Usage(format!(
            "{}: unknown output extension (.png .jpg .tif .hdr .exr .pfm)",
            path.display()
        ))
    })
}

/// Writes `pixels` to `path` in the format its extension names.
pub(crate) fn write(
    path: &Path,
    pixels: ArrayView3<f32>,
    opts: &WriteOptions,
) -> Result<(), Failure> {
    let format = output_format(path)?;
    vismatch_io::write_picture(path, pixels, format, opts)
        .map_err(|e| Failure::Output(format!("{}: {e}", path.display())))
}

/// Checks that `path` names a floating-point format, the only ones that hold a map of cd/m²
/// (an 8-bit file would clip the luminances): before the work, so a typo costs nothing.
pub(crate) fn map_output(path: &Path) -> Result<(), Failure> {
    if output_format(path)?.is_hdr() {
        Ok(())
    } else {
        Err(Failure::Usage(format!(
            "{}: a map of cd/m² needs a floating-point output (.pfm, .hdr, .exr)",
            path.display()
        )))
    }
}

/// Writes a map of values in cd/m² (`width` × `height`, row-major from the top) as a grey
/// picture in a floating-point format ([`map_output`]).
pub(crate) fn write_map(
    path: &Path,
    values: &[f64],
    width: usize,
    height: usize,
) -> Result<(), Failure> {
    map_output(path)?;
    let map = Array3::from_shape_fn((height, width, 3), |(y, x, _)| {
        to_f32_saturating(values[y * width + x])
    });
    write(path, map.view(), &WriteOptions::default())
}

/// Options that keep a picture's header facts in a RADIANCE or OpenEXR output: its view,
/// exposure, primaries and colour encoding, so the output is read with the same luminance.
pub(crate) fn same_header(info: &PictureInfo) -> WriteOptions {
    let mut header_lines = Vec::new();
    if let Some(v) = &info.view {
        header_lines.push(format!("VIEW= {v}"));
    }
    if info.exposure != 1.0 && info.exposure.is_finite() {
        header_lines.push(format!("EXPOSURE={}", info.exposure));
    }
    WriteOptions {
        header_lines,
        encoding: info.encoding,
        primaries: info.primaries,
        ..WriteOptions::default()
    }
}

/// cd/m² per raw unit of each channel (DESIGN §1.1): 179 · Y row / EXPOSURE for RGB; Y / EXPOSURE
/// for XYZE, as `pcond`'s `cielum` takes it.
///
/// The Y row is RADIANCE's standard one; a picture whose `PRIMARIES=` differ gets a warning,
/// since its own row needs vismatch-color's `rgb_to_xyz` (not a dependency of these examples).
pub(crate) fn luminance_coefficients(info: &PictureInfo) -> [f64; 3] {
    let exposure =
        if info.exposure.is_finite() && info.exposure > 0.0 { info.exposure } else { 1.0 };
    if info.encoding == ColorEncoding::Xyz {
        return [0.0, 1.0 / exposure, 0.0];
    }
    if let Some(p) = info.primaries {
        if !near(p, Primaries::RADIANCE) {
            eprintln!(
                "warning: PRIMARIES= {p:?} are not RADIANCE's; luminance uses RADIANCE's weights"
            );
        }
    }
    RADIANCE_LUMINANCE.map(|y| y * WHITE_EFFICACY / exposure)
}

/// Whether two sets of primaries agree to the four digits a `PRIMARIES=` line usually keeps.
fn near(a: Primaries, b: Primaries) -> bool {
    let (a, b) =
        ([a.red, a.green, a.blue, a.white].concat(), [b.red, b.green, b.blue, b.white].concat());
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 5e-4)
}

/// A pixel's luminance in cd/m² (`coef` from [`luminance_coefficients`]); non-finite and
/// negative values count as no light.
pub(crate) fn luminance(coef: [f64; 3], rgb: [f32; 3]) -> f64 {
    let l = coef[0] * f64::from(rgb[0]) + coef[1] * f64::from(rgb[1]) + coef[2] * f64::from(rgb[2]);
    if l.is_finite() {
        l.max(0.0)
    } else {
        0.0
    }
}

/// The luminance of every pixel, row-major.
pub(crate) fn pixel_luminances(picture: &HdrPicture, coef: [f64; 3]) -> Vec<f64> {
    picture.pixels.rows().into_iter().map(|p| luminance(coef, [p[0], p[1], p[2]])).collect()
}

/// The least, middle and largest of some values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Spread {
    pub(crate) min: f64,
    pub(crate) median: f64,
    pub(crate) max: f64,
}

impl Spread {
    /// The spread of the finite values, or `None` when there are none.
    pub(crate) fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        Some(Self { min: *v.first()?, median: v[v.len() / 2], max: *v.last()? })
    }
}

impl fmt::Display for Spread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} – {} (median {})", sig(self.min), sig(self.max), sig(self.median))
    }
}

/// `v` to three significant digits, for luminances that span many decades.
pub(crate) fn sig(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() {
        format!("{v}")
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.2e}")
    } else {
        let decimals = floor_index((2.0 - a.log10().floor()).max(0.0));
        format!("{v:.decimals$}")
    }
}
