//! Picture input and output for vismatch: RADIANCE, OpenEXR and PFM in;
//! PNG, JPEG, TIFF, RADIANCE, OpenEXR and PFM out.
//!
//! # Where do I start
//!
//! [`read_picture`] opens any supported high-dynamic-range file (the format is recognised by
//! its first bytes, not its name) and returns an [`HdrPicture`]: linear `f32` RGB (or XYZ)
//! pixels, top row first, plus the [`PictureInfo`] a tone-mapping operator needs (RADIANCE's
//! `EXPOSURE=`, `PRIMARIES=`, `VIEW=`, ...). [`write_picture`] writes a result, choosing the
//! encoding with [`OutputFormat`] and [`WriteOptions`]; it replaces the target atomically.
//!
//! ```
//! use vismatch_io::{read_picture, write_picture, Limits, OutputFormat, WriteOptions};
//!
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("scene.hdr");
//! // A 2×3 picture: the top row bright, the bottom row dim.
//! let pixels = ndarray::Array3::from_shape_fn((2, 3, 3), |(row, _, _)| if row == 0 { 100.0 } else { 0.5 });
//! let opts = WriteOptions { header_lines: vec!["EXPOSURE=2".into()], ..WriteOptions::default() };
//! write_picture(&path, pixels.view(), OutputFormat::Radiance, &opts)?;
//!
//! let picture = read_picture(&path, &Limits::default())?;
//! assert_eq!((picture.width(), picture.height()), (3, 2));
//! assert_eq!(picture.info.exposure, 2.0);
//! assert!((picture.pixels[[0, 0, 0]] / 100.0 - 1.0).abs() < 0.01); // RGBE keeps ~1%
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Hostile input
//!
//! Readers never panic on bad data: they return [`IoError::Invalid`] (corrupt, truncated,
//! garbage), [`IoError::Unsupported`] (well-formed but not handled) or [`IoError::Limits`]
//! (the header declares more pixels or memory than [`Limits`] allow; checked before anything
//! is allocated).
//!
//! # Wording
//!
//! - *Orientation*: RADIANCE stores scanlines in any of eight orders (`-Y N +X M` is top to
//!   bottom, left to right); this crate always returns row 0 = top, column 0 = left.
//! - *Raw values*: pixels as stored. RADIANCE's `EXPOSURE=` is reported, not divided out.

mod atomic;
mod error;
mod ldr;
mod limits;
mod openexr;
mod options;
mod pfm;
mod png_data;
mod primaries;
mod radiance;
mod rgbe;
pub mod transfer;
mod write;

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek};
use std::path::Path;

pub use atomic::write_file_atomically;
pub use error::{IoError, LimitKind};
pub use ldr::{srgb8_codes, srgb_encode};
pub use limits::Limits;
pub use openexr::read_exr;
pub use options::{OutputFormat, PngCompression, ReadOptions, WriteOptions};
pub use pfm::{read_pfm, write_pfm};
pub use primaries::Primaries;
pub use radiance::{read_radiance, write_radiance};
pub use write::{write_picture, write_picture_to};

/// The file format a picture was read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PictureFormat {
    /// RADIANCE `FORMAT=32-bit_rle_rgbe` (also assumed when there is no FORMAT= line).
    RadianceRgbe,
    /// RADIANCE `FORMAT=32-bit_rle_xyze`: the pixels are CIE XYZ.
    RadianceXyze,
    /// OpenEXR.
    OpenExr,
    /// Portable float map.
    Pfm,
}

impl PictureFormat {
    /// A short stable name for reports: `radiance-rgbe`, `radiance-xyze`, `openexr`, `pfm`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::RadianceRgbe => "radiance-rgbe",
            Self::RadianceXyze => "radiance-xyze",
            Self::OpenExr => "openexr",
            Self::Pfm => "pfm",
        }
    }
}

/// What the three channels of a picture hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ColorEncoding {
    /// Linear RGB in the picture's [`Primaries`] (RADIANCE's when none are given).
    #[default]
    Rgb,
    /// CIE XYZ.
    Xyz,
}

/// Everything a picture's header says besides its pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct PictureInfo {
    /// The format the picture was read from.
    pub format: PictureFormat,
    /// Whether the pixels are RGB or XYZ.
    pub encoding: ColorEncoding,
    /// The product of every `EXPOSURE=` line (1.0 if none): the stored values are the
    /// original ones times this.
    pub exposure: f64,
    /// The product of every `COLORCORR=` line ([1, 1, 1] if none).
    pub color_correction: [f64; 3],
    /// The `PRIMARIES=` line or OpenEXR `chromaticities` attribute, if any.
    pub primaries: Option<Primaries>,
    /// The product of every `PIXASPECT=` line (height/width of a pixel; 1.0 if none).
    pub pixel_aspect: f64,
    /// The `VIEW=` option strings concatenated in order (later options override earlier
    /// ones, as in RADIANCE), if any.
    pub view: Option<String>,
    /// Every other header line in order (not the `#?` magic, `FORMAT=`, `EXPOSURE=`,
    /// `COLORCORR=`, `PRIMARIES=`, `PIXASPECT=` or `VIEW=`), without its newline, so it can be
    /// echoed into an output header.
    pub other_lines: Vec<String>,
    /// The order the pixels were stored in the file (RADIANCE's resolution line; the standard
    /// order for every other format). The pixels themselves are always in standard layout; this
    /// is kept because a reader that walks the file, as pcond's point sampler does, sees them
    /// in this order.
    pub scan_order: ScanOrder,
    /// OpenEXR's `envmap` attribute: the picture is an environment map (a panorama).
    pub envmap: Option<EnvMap>,
    /// The OpenEXR layer the picture was read from and why that one, when the file has more
    /// than its one unnamed layer (`None` for every other format).
    pub layer: Option<ChosenLayer>,
}

/// The layer of a layered OpenEXR file that became the picture, and the rule that chose it:
/// a decision recorded as data, so reports can say which pass was mapped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChosenLayer {
    /// The layer's name (`ViewLayer.Combined`; empty for the unnamed layer).
    pub name: String,
    /// Why this layer.
    pub rule: LayerRule,
}

/// Why a layer was chosen ([`read_exr`] gives the whole rule).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerRule {
    /// It was asked for by name ([`ReadOptions::layer`]).
    Asked,
    /// The unnamed layer holds the picture's channels.
    Unnamed,
    /// It is the only layer with the picture's channels.
    Only,
    /// It is the only layer with the picture's channels named like a beauty pass
    /// (`Combined`, `beauty`, `rgba`).
    Beauty,
}

impl LayerRule {
    /// A short stable name for reports: `asked`, `unnamed`, `only`, `beauty`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Asked => "asked",
            Self::Unnamed => "unnamed",
            Self::Only => "only",
            Self::Beauty => "beauty",
        }
    }

    /// The rule in words, for explanations.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Asked => "asked for by name",
            Self::Unnamed => "the unnamed layer",
            Self::Only => "the only layer of R, G, B (or Y) channels",
            Self::Beauty => "the one named like a beauty pass",
        }
    }
}

/// How an environment map is laid out (OpenEXR's `envmap` attribute).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvMap {
    /// Latitude-longitude: an equirectangular 360°×180° panorama.
    LatLong,
    /// The six faces of a cube.
    Cube,
}

/// The order of a RADIANCE picture's pixels in its file, from the resolution line
/// (`resolu.h`): scanlines are rows or columns, each run in either direction. The default is
/// the standard `-Y N +X M`: rows from the top, each from the left.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScanOrder {
    /// Scanlines are columns (`±X M ±Y N`) rather than rows.
    pub columns: bool,
    /// X decreases along the file: columns (or pixels in a row) run right to left.
    pub right_to_left: bool,
    /// Y increases along the file: rows (or pixels in a column) run bottom to top.
    pub bottom_to_top: bool,
}

impl ScanOrder {
    /// The number of pixels in one scanline of a `width` × `height` picture.
    pub fn scan_len(&self, width: usize, height: usize) -> usize {
        if self.columns {
            height
        } else {
            width
        }
    }

    /// The `(row, col)` in standard layout (row 0 at the top, column 0 at the left) of the
    /// pixel at `index` in file order of a `width` × `height` picture.
    pub fn pixel(&self, width: usize, height: usize, index: usize) -> (usize, usize) {
        let len = self.scan_len(width, height).max(1);
        let (scan, along) = (index / len, index % len);
        let (x, y) = if self.columns { (scan, along) } else { (along, scan) };
        let col = if self.right_to_left { width.saturating_sub(1 + x) } else { x };
        let row = if self.bottom_to_top { height.saturating_sub(1 + y) } else { y };
        (row, col)
    }
}

impl PictureInfo {
    /// The header of a picture in `format` that says nothing more: exposure 1, no primaries.
    pub fn new(format: PictureFormat) -> Self {
        Self {
            format,
            encoding: if format == PictureFormat::RadianceXyze {
                ColorEncoding::Xyz
            } else {
                ColorEncoding::Rgb
            },
            exposure: 1.0,
            color_correction: [1.0; 3],
            primaries: None,
            pixel_aspect: 1.0,
            view: None,
            other_lines: Vec::new(),
            scan_order: ScanOrder::default(),
            envmap: None,
            layer: None,
        }
    }
}

/// What a colour becomes when stored in a RADIANCE picture and read back: RGBE keeps 8 bits
/// of mantissa under a shared exponent. pcond reads its foveal image from `pfilt` through such
/// a picture, so a faithful imitation of pcond rounds the same way.
pub fn rgbe_round_trip(rgb: [f32; 3]) -> [f32; 3] {
    vismatch_core::rgbe::round_trip(rgb)
}

/// A decoded high-dynamic-range picture.
#[derive(Clone, Debug)]
pub struct HdrPicture {
    /// Shape `(height, width, 3)`, standard layout, row 0 = top, column 0 = left, values raw
    /// as stored. Luminance-only and grey inputs are replicated to three channels; alpha is
    /// dropped. OpenEXR and PFM values may be negative, infinite or NaN (RGBE ones cannot).
    pub pixels: ndarray::Array3<f32>,
    /// The header.
    pub info: PictureInfo,
}

impl HdrPicture {
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.pixels.dim().1
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.pixels.dim().0
    }
}

/// Reads a RADIANCE, OpenEXR or PFM picture, recognised by its first bytes (`#?`, the EXR
/// magic 76 2f 31 01, `PF`/`Pf`) whatever its extension, with the default [`ReadOptions`]
/// and these limits; [`read_picture_from`] reads any source with every option.
///
/// LDR files (PNG, JPEG, TIFF) are [`IoError::Unsupported`]: they carry no luminance.
///
/// ```
/// use std::path::Path;
/// use vismatch_io::{read_picture, IoError, Limits, PictureFormat};
///
/// // The sunny office the workspace ships: a RADIANCE picture with a VIEW= line.
/// let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
/// let office = read_picture(&root.join("tests/data/valid/sunny-office.hdr"), &Limits::default())?;
/// assert_eq!((office.width(), office.height()), (512, 384));
/// assert_eq!(office.info.format, PictureFormat::RadianceRgbe);
/// assert!(office.info.view.as_deref().is_some_and(|v| v.contains("-vh 72")));
/// // A file that is not a picture is an error that says so, never a panic.
/// let manifest = root.join("Cargo.toml");
/// assert!(matches!(read_picture(&manifest, &Limits::default()), Err(IoError::Invalid(_))));
/// # Ok::<(), IoError>(())
/// ```
pub fn read_picture(path: &Path, limits: &Limits) -> Result<HdrPicture, IoError> {
    // A large buffer: the RADIANCE reader takes its scanlines a buffer at a time.
    let reader = BufReader::with_capacity(1 << 20, File::open(path)?);
    read_picture_from(reader, &ReadOptions::from(*limits))
}

/// Reads a RADIANCE, OpenEXR or PFM picture from any seekable source (a buffered file, the
/// bytes of a pipe in a [`std::io::Cursor`]), recognised by its first bytes as
/// [`read_picture`] does, with `opts`' limits and OpenEXR layer.
///
/// ```
/// use std::io::Cursor;
/// use vismatch_io::{read_picture_from, IoError, ReadOptions};
///
/// let pfm = b"Pf\n2 1\n-1\n\x00\x00\x80\x3f\x00\x00\x00\x40".to_vec(); // grey 1 and 2
/// let pic = read_picture_from(Cursor::new(pfm.clone()), &ReadOptions::default())?;
/// assert_eq!(pic.pixels[[0, 1, 0]], 2.0);
/// // A layer is an OpenEXR notion: asking a PFM for one is an error, not ignored.
/// let opts = ReadOptions { layer: Some("diffuse".into()), ..ReadOptions::default() };
/// assert!(matches!(read_picture_from(Cursor::new(pfm), &opts), Err(IoError::InvalidArgument(_))));
/// # Ok::<(), IoError>(())
/// ```
pub fn read_picture_from<R: BufRead + Seek>(
    mut reader: R,
    opts: &ReadOptions,
) -> Result<HdrPicture, IoError> {
    let head = reader.fill_buf()?;
    let starts = |magic: &[u8]| head.starts_with(magic);
    let no_layers = |format: &str| match &opts.layer {
        Some(name) => Err(IoError::InvalidArgument(format!(
            "layer {name:?} asked of a {format} picture, which has no layers"
        ))),
        None => Ok(()),
    };
    let limits = &opts.limits;
    if starts(b"#?") {
        no_layers("RADIANCE")?;
        read_radiance(reader, limits)
    } else if starts(&[0x76, 0x2f, 0x31, 0x01]) {
        read_exr(reader, opts)
    } else if starts(b"PF") || starts(b"Pf") {
        no_layers("PFM")?;
        read_pfm(reader, limits)
    } else if head.is_empty() {
        Err(IoError::Invalid("empty file".into()))
    } else {
        let ldr = [
            (&b"\x89PNG"[..], "PNG"),
            (&b"\xff\xd8\xff"[..], "JPEG"),
            (&b"II*\0"[..], "TIFF"),
            (&b"MM\0*"[..], "TIFF"),
        ];
        match ldr.iter().find(|(m, _)| starts(m)) {
            Some((_, name)) => Err(IoError::Unsupported(format!(
                "{name} input (8/16-bit, no luminance); use RADIANCE, OpenEXR or PFM"
            ))),
            None => Err(IoError::Invalid(
                "not a RADIANCE, OpenEXR or PFM picture (unknown signature)".into(),
            )),
        }
    }
}

/// Reads a whole stream (standard input, a socket) into memory, at most
/// [`Limits::max_alloc_bytes`] of it: a picture from a pipe must be held whole, as OpenEXR
/// readers seek, and an endless or huge stream must not exhaust memory.
/// [`IoError::InputTooLarge`] when there is more.
///
/// ```
/// use vismatch_io::{read_stream, IoError, Limits};
///
/// let small = Limits { max_alloc_bytes: 4, ..Limits::default() };
/// assert_eq!(read_stream(&b"#?RA"[..], &small)?, b"#?RA");
/// assert!(matches!(read_stream(&b"#?RADIANCE"[..], &small), Err(IoError::InputTooLarge { limit: 4 })));
/// # Ok::<(), IoError>(())
/// ```
pub fn read_stream<R: Read>(reader: R, limits: &Limits) -> Result<Vec<u8>, IoError> {
    let limit = limits.max_alloc_bytes;
    let mut bytes = Vec::new();
    reader.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(IoError::InputTooLarge { limit });
    }
    Ok(bytes)
}
