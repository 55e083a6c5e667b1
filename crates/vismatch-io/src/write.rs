//! Writing a picture to a file atomically, in the format asked for.

use std::io::{Cursor, Seek, Write};
use std::path::Path;

use ndarray::ArrayView3;

use crate::atomic::write_atomically;
use crate::error::{invalid_argument, IoError};
use crate::options::{check_shape, OutputFormat, WriteOptions};
use crate::{ldr, openexr, pfm, png_data, radiance};

/// Writes `pixels` (`(height, width, 3)`, top row first) to `path` in `format`.
///
/// PNG, JPEG and TIFF take **linear** values in sRGB primaries: NaN and negatives become 0,
/// values are clamped to [0, 1], sRGB-encoded (IEC 61966-2-1) and rounded to the nearest code.
/// RADIANCE, OpenEXR and PFM store the values as given (non-finite → 0; negatives → 0 in
/// RADIANCE only, which cannot hold them).
///
/// The write is atomic: the data go to a temporary file in the same directory, renamed over
/// `path` only when complete, so a failed write leaves an existing `path` untouched. Options
/// are checked before anything is created.
///
/// ```
/// use vismatch_io::{read_picture, write_picture, IoError, Limits, OutputFormat, WriteOptions};
///
/// let dir = tempfile::tempdir()?;
/// let ramp = |(y, x, c): (usize, usize, usize)| (y * 9 + x * 3 + c) as f32 / 4.0;
/// let pixels = ndarray::Array3::from_shape_fn((2, 3, 3), ramp);
/// let pfm = dir.path().join("ramp.pfm");
/// write_picture(&pfm, pixels.view(), OutputFormat::Pfm, &WriteOptions::default())?;
/// assert_eq!(read_picture(&pfm, &Limits::default())?.pixels, pixels); // f32 kept exactly
/// // Options are checked before anything is created.
/// let png = dir.path().join("ramp.png");
/// let opts = WriteOptions { depth: Some(12), ..WriteOptions::default() };
/// let refused = write_picture(&png, pixels.view(), OutputFormat::Png, &opts);
/// assert!(matches!(refused, Err(IoError::InvalidArgument(_))));
/// assert!(!png.exists());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_picture(
    path: &Path,
    pixels: ArrayView3<f32>,
    format: OutputFormat,
    opts: &WriteOptions,
) -> Result<(), IoError> {
    let job = Job::new(pixels, format, opts)?;
    write_atomically(path, |w| job.encode(w))
}

/// Writes `pixels` in `format` to a stream that need not be a file (standard output, a
/// socket), as [`write_picture`] encodes them to a file.
///
/// The whole encoded file is built in memory first and written in one go: OpenEXR and TIFF
/// encoders seek, which a pipe cannot, and a picture that fails to encode then writes nothing
/// at all (the stream's counterpart of the file's atomic replacement).
///
/// ```
/// use vismatch_io::{read_picture_from, write_picture_to, OutputFormat, ReadOptions, WriteOptions};
///
/// let pixels = ndarray::Array3::from_elem((2, 3, 3), 0.5f32);
/// let mut piped = Vec::new();
/// write_picture_to(&mut piped, pixels.view(), OutputFormat::Exr, &WriteOptions::default())?;
/// let back = read_picture_from(std::io::Cursor::new(piped), &ReadOptions::default())?;
/// assert_eq!(back.pixels, pixels);
/// # Ok::<(), vismatch_io::IoError>(())
/// ```
pub fn write_picture_to<W: Write>(
    mut w: W,
    pixels: ArrayView3<f32>,
    format: OutputFormat,
    opts: &WriteOptions,
) -> Result<(), IoError> {
    let job = Job::new(pixels, format, opts)?;
    let mut encoded = Cursor::new(Vec::new());
    job.encode(&mut encoded)?;
    w.write_all(encoded.get_ref())?;
    w.flush()?;
    Ok(())
}

/// A checked write: the pixels in standard layout, the format and its options.
struct Job<'a> {
    pixels: ArrayView3<'a, f32>,
    format: OutputFormat,
    opts: &'a WriteOptions,
    depth: u8,
    hdr: Option<crate::transfer::HdrSignal>,
}

impl<'a> Job<'a> {
    /// Checks everything that can be checked before a byte is written.
    fn new(
        pixels: ArrayView3<'a, f32>,
        format: OutputFormat,
        opts: &'a WriteOptions,
    ) -> Result<Self, IoError> {
        check_shape(&pixels)?;
        let depth = opts.validate(format)?;
        // sRGB in sRGB primaries is the SDR writer's (sRGB, gAMA and cHRM chunks); anything
        // else is named by cICP.
        let sdr = |h: &crate::transfer::HdrSignal| {
            h.transfer == crate::transfer::Transfer::Srgb
                && crate::transfer::primaries_code_point(h.primaries) == Some(1)
        };
        let hdr = opts.hdr.filter(|h| !sdr(h));
        if let (Some(h), OutputFormat::Jpeg | OutputFormat::Tiff) = (hdr, format) {
            return Err(crate::error::unsupported(format!(
                "{} in non-sRGB primaries or {} output in {format:?}, which has no standard way \
                 to say so (use .png or .exr)",
                h.transfer.name(),
                h.transfer.name()
            )));
        }
        Ok(Job { pixels, format, opts, depth, hdr })
    }

    /// Encodes the picture into `w`.
    fn encode<W: Write + Seek>(&self, w: &mut W) -> Result<(), IoError> {
        let (opts, depth) = (self.opts, self.depth);
        let standard = self.pixels.as_standard_layout();
        let (height, width) = check_shape(&standard.view())?;
        let flat =
            standard.as_slice().ok_or_else(|| invalid_argument("pixel array not contiguous"))?;
        match self.format {
            OutputFormat::Png => match &self.hdr {
                Some(h) => png_data::write_hdr_png(
                    w,
                    flat,
                    (width, height),
                    depth,
                    opts.png_compression,
                    h,
                ),
                None => png_data::write_png(w, flat, width, height, depth, opts.png_compression),
            },
            OutputFormat::Jpeg => ldr::write_jpeg(w, flat, width, height, opts.jpeg_quality),
            OutputFormat::Tiff => ldr::write_tiff(w, flat, width, height, depth),
            OutputFormat::Radiance => radiance::write_radiance(w, standard.view(), opts),
            OutputFormat::Exr => {
                openexr::write_exr(w, standard.view(), opts.primaries, self.hdr.map(|h| h.peak))
            }
            OutputFormat::Pfm => pfm::write_pfm(w, standard.view()),
        }
    }
}
