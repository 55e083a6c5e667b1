//! What a reader is asked to read ([`ReadOptions`]) and a writer to produce: the output
//! formats, their options and the checks on them. Below every reader and writer and the
//! dispatch in `write.rs`, and importing none of them, so that they can share the checks
//! without a cycle among the modules.

use std::path::Path;

use ndarray::ArrayView3;

use crate::error::{invalid_argument, IoError};
use crate::{ColorEncoding, Limits, Primaries};

/// How [`read_picture_from`](crate::read_picture_from) reads: the bounds on what a file may
/// make it allocate, and which layer of a layered file to take.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The bounds checked against a header's declared size before anything is allocated.
    pub limits: Limits,
    /// The OpenEXR layer to read, by name (`ViewLayer.Combined`, `diffuse`; the empty name is
    /// the unnamed layer); `None` lets the reader choose ([`read_exr`](crate::read_exr) gives
    /// the rule). Other formats have no layers and refuse a name with
    /// [`IoError::InvalidArgument`], so that a misspelt intent is not silently ignored.
    pub layer: Option<String>,
}

impl From<Limits> for ReadOptions {
    fn from(limits: Limits) -> Self {
        Self { limits, layer: None }
    }
}

/// The file formats [`write_picture`](crate::write_picture) produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OutputFormat {
    /// PNG, sRGB, 8 (default) or 16 bits a channel.
    Png,
    /// Baseline JPEG, sRGB, 8 bits.
    Jpeg,
    /// Uncompressed TIFF, sRGB, 16 (default) or 8 bits a channel.
    Tiff,
    /// RADIANCE RGBE/XYZE, run-length encoded.
    Radiance,
    /// OpenEXR, f32 RGB, ZIP compression.
    Exr,
    /// Colour PFM, little-endian.
    Pfm,
}

impl OutputFormat {
    /// The format named by the path's extension (`.png .jpg .jpeg .tif .tiff .hdr .pic .exr
    /// .pfm`, any case), or `None`.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "png" => Self::Png,
            "jpg" | "jpeg" => Self::Jpeg,
            "tif" | "tiff" => Self::Tiff,
            "hdr" | "pic" => Self::Radiance,
            "exr" => Self::Exr,
            "pfm" => Self::Pfm,
            _ => return None,
        })
    }

    /// Whether the format stores linear floating-point values (RADIANCE, OpenEXR, PFM) rather
    /// than sRGB-encoded integers.
    pub fn is_hdr(self) -> bool {
        matches!(self, Self::Radiance | Self::Exr | Self::Pfm)
    }
}

/// How hard the PNG writer compresses: a trade of write time against file size.
///
/// The pixels are identical; only the DEFLATE effort differs: each step down the list gives a
/// smaller file for several times the write time (sizes and times in docs/performance.md,
/// "Design notes"). `Fast` is the default because the write is then a fraction of the whole
/// run, and a user who wants the smallest file can ask for it (or recompress with a PNG
/// optimiser).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PngCompression {
    /// The `png` crate's fdeflate path with adaptive row filters: the fastest setting that still
    /// compresses well, an order of magnitude faster than zlib's default level.
    #[default]
    Fast,
    /// zlib level 3 with adaptive filters: most of the gain of libpng's default level 6, in a
    /// fraction of its time.
    Balanced,
    /// zlib level 9 with adaptive filters.
    Best,
}

/// How [`write_picture`](crate::write_picture) encodes its output; each field applies only to
/// some formats.
#[derive(Clone, Debug, PartialEq)]
pub struct WriteOptions {
    /// Bits per channel: PNG 8 (default) or 16, TIFF 16 (default) or 8; ignored elsewhere.
    pub depth: Option<u8>,
    /// JPEG quality, 1..=100 (default 95).
    pub jpeg_quality: u8,
    /// PNG only: DEFLATE effort (default [`PngCompression::Fast`]).
    pub png_compression: PngCompression,
    /// RADIANCE only: header lines written after `#?RADIANCE`, in order (an echoed input
    /// header, the command line, `VIEW= ...`). Each must be one non-empty line.
    pub header_lines: Vec<String>,
    /// RADIANCE only: whether the values are RGB (`32-bit_rle_rgbe`) or CIE XYZ
    /// (`32-bit_rle_xyze`).
    pub encoding: ColorEncoding,
    /// RADIANCE: a `PRIMARIES=` line; OpenEXR: the `chromaticities` attribute.
    pub primaries: Option<Primaries>,
    /// PNG: store the pixels (display-relative linear light in these primaries) as this HDR
    /// signal, PQ or HLG, with its cICP (and for PQ mDCV and cLLI) chunks; OpenEXR: its peak
    /// as the `whiteLuminance` attribute (cd/m² of a value of 1). JPEG and TIFF refuse PQ and
    /// HLG (neither has a standard way to say so). `None`, or an sRGB transfer: SDR sRGB.
    pub hdr: Option<crate::transfer::HdrSignal>,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            depth: None,
            jpeg_quality: 95,
            png_compression: PngCompression::default(),
            header_lines: Vec::new(),
            encoding: ColorEncoding::Rgb,
            primaries: None,
            hdr: None,
        }
    }
}

impl WriteOptions {
    /// Checks the options that apply to `format`, returning the bit depth to use (8 for the
    /// formats without a choice).
    pub fn validate(&self, format: OutputFormat) -> Result<u8, IoError> {
        let depth = match (format, self.depth) {
            (OutputFormat::Png, None) => 8,
            (OutputFormat::Tiff, None) => 16,
            (OutputFormat::Png | OutputFormat::Tiff, Some(d @ (8 | 16))) => d,
            (OutputFormat::Png | OutputFormat::Tiff, Some(d)) => {
                return Err(invalid_argument(format!(
                    "bit depth {d} for {format:?} (expected 8 or 16)"
                )))
            }
            _ => 8,
        };
        if format == OutputFormat::Jpeg && !(1..=100).contains(&self.jpeg_quality) {
            return Err(invalid_argument(format!(
                "JPEG quality {} (expected 1 to 100)",
                self.jpeg_quality
            )));
        }
        if format == OutputFormat::Radiance {
            self.header_lines.iter().try_for_each(|l| check_header_line(l))?;
        }
        Ok(depth)
    }
}

/// `(height, width)` of a non-empty `(height, width, 3)` array.
pub(crate) fn check_shape(pixels: &ArrayView3<f32>) -> Result<(usize, usize), IoError> {
    match pixels.dim() {
        (h, w, 3) if h > 0 && w > 0 => Ok((h, w)),
        (h, w, c) => Err(invalid_argument(format!(
            "pixel array is {h}x{w}x{c} (expected height x width x 3, non-empty)"
        ))),
    }
}

/// A header line must stay one non-empty line, and FORMAT= is the writer's own.
pub(crate) fn check_header_line(line: &str) -> Result<(), IoError> {
    if line.contains('\n') || line.trim_end_matches('\r').is_empty() {
        return Err(invalid_argument(format!("header line {line:?} is empty or has a newline")));
    }
    if line.starts_with("FORMAT=") {
        return Err(invalid_argument(format!(
            "header line {line:?}: FORMAT= comes from WriteOptions::encoding"
        )));
    }
    Ok(())
}
