//! OpenEXR through the `exr` crate: RGB(A) and luminance-only layers in, float RGB out.

use std::io::{Seek, Write};
use std::path::Path;

use exr::prelude::{self as x, ReadChannels, ReadLayers, ReadSpecificChannel, WritableImage};
use ndarray::{Array3, ArrayView3};

use crate::error::{invalid, unsupported, IoError};
use crate::limits::Limits;
use crate::options::check_shape;
use crate::{HdrPicture, PictureFormat, PictureInfo, Primaries};

/// Which channels of the chosen layer become the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Channels {
    Rgb,
    Luminance,
}

/// Reads the first layer of an OpenEXR file that has R, G and B channels or a Y channel (RGB
/// preferred within that layer; Y is replicated to three; alpha and any other channels are
/// ignored). Channel names must be exactly `R`, `G`, `B` or `Y`. Samples may be
/// f16, f32 or u32, in any compression the `exr` crate decodes (all but HTJ2K, including
/// lossy DWAA/DWAB, B44 and PXR24). The picture is the layer's data window, wherever that
/// window lies; mip-mapped files give their largest level.
pub fn read_exr(path: &Path, limits: &Limits) -> Result<HdrPicture, IoError> {
    let meta = x::MetaData::read_from_file(path, false).map_err(from_exr)?;
    let has =
        |h: &exr::meta::header::Header, name: &str| h.channels.list.iter().any(|c| c.name.eq(name));
    let chosen = meta.headers.iter().filter(|h| !h.deep).find_map(|h| {
        if has(h, "R") && has(h, "G") && has(h, "B") {
            Some((h, Channels::Rgb))
        } else {
            has(h, "Y").then_some((h, Channels::Luminance))
        }
    });
    let Some((header, channels)) = chosen else {
        let names: Vec<String> = meta
            .headers
            .iter()
            .flat_map(|h| h.channels.list.iter().map(|c| c.name.to_string()))
            .collect();
        return Err(unsupported(format!(
            "OpenEXR without a layer of R, G, B or Y channels (channels: {})",
            names.join(", ")
        )));
    };
    let wanted: &[&str] = match channels {
        Channels::Rgb => &["R", "G", "B"],
        Channels::Luminance => &["Y"],
    };
    for c in header.channels.list.iter().filter(|c| wanted.iter().any(|w| c.name.eq(w))) {
        if c.sampling != x::Vec2(1, 1) {
            return Err(unsupported(format!(
                "OpenEXR channel {} is subsampled {}x{}",
                c.name, c.sampling.0, c.sampling.1
            )));
        }
    }
    let (width, height) = (header.layer_size.width(), header.layer_size.height());
    // The decoded f32 RGB picture; the exr crate's block buffers are bounded by the file.
    let npix = limits.check(width as u64, height as u64, 12)?;

    let (storage, attributes) = match channels {
        Channels::Rgb => {
            let image = x::read()
                .no_deep_data()
                .largest_resolution_level()
                .specific_channels()
                .required("R")
                .required("G")
                .required("B")
                .collect_pixels(
                    new_storage,
                    |s: &mut Storage, p: x::Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                        s.set(p, [r, g, b]);
                    },
                )
                .first_valid_layer()
                .all_attributes()
                .from_file(path)
                .map_err(from_exr)?;
            (image.layer_data.channel_data.pixels, image.attributes)
        }
        Channels::Luminance => {
            let image = x::read()
                .no_deep_data()
                .largest_resolution_level()
                .specific_channels()
                .required("Y")
                .collect_pixels(new_storage, |s: &mut Storage, p: x::Vec2<usize>, (y,): (f32,)| {
                    s.set(p, [y; 3]);
                })
                .first_valid_layer()
                .all_attributes()
                .from_file(path)
                .map_err(from_exr)?;
            (image.layer_data.channel_data.pixels, image.attributes)
        }
    };
    if storage.data.len() != npix * 3 {
        return Err(invalid("OpenEXR layer size differs between header and data"));
    }
    let pixels = Array3::from_shape_vec((height, width, 3), storage.data)
        .map_err(|e| invalid(format!("internal shape error: {e}")))?;
    let mut info = PictureInfo::new(PictureFormat::OpenExr);
    info.primaries = attributes.chromaticities.map(|c| {
        let xy = |v: x::Vec2<f32>| [f64::from(v.0), f64::from(v.1)];
        Primaries { red: xy(c.red), green: xy(c.green), blue: xy(c.blue), white: xy(c.white) }
    });
    info.envmap = header.own_attributes.environment_map.map(|e| match e {
        exr::meta::attribute::EnvironmentMap::LatitudeLongitude => crate::EnvMap::LatLong,
        exr::meta::attribute::EnvironmentMap::Cube => crate::EnvMap::Cube,
    });
    let aspect = f64::from(attributes.pixel_aspect);
    info.pixel_aspect = if aspect.is_finite() && aspect > 0.0 { aspect } else { 1.0 };
    Ok(HdrPicture { pixels, info })
}

/// Pixels being decoded, row-major RGB.
struct Storage {
    width: usize,
    data: Vec<f32>,
}

/// Storage for a layer of `size`; its size was checked against the limits beforehand.
fn new_storage<C>(size: x::Vec2<usize>, _: &C) -> Storage {
    Storage { width: size.width(), data: vec![0.0; size.area() * 3] }
}

impl Storage {
    #[inline]
    fn set(&mut self, p: x::Vec2<usize>, rgb: [f32; 3]) {
        let i = (p.y() * self.width + p.x()) * 3;
        if let Some(px) = self.data.get_mut(i..i + 3) {
            px.copy_from_slice(&rgb);
        }
    }
}

/// Writes one RGB layer of f32 samples, ZIP-compressed in blocks of 16 scanlines.
///
/// ZIP is lossless, the OpenEXR library's own default, and readable everywhere. It is slow to
/// write and saves little on noise, but smooth or clamped regions (typical of tone-mapped
/// output) deflate well; the other codecs either decode far slower (PIZ) or save nothing (RLE)
/// (docs/performance.md, "Design notes"). Non-finite values become 0; negative values are kept.
pub(crate) fn write_exr<W: Write + Seek>(
    w: W,
    pixels: ArrayView3<f32>,
    primaries: Option<Primaries>,
    white_luminance: Option<f64>,
) -> Result<(), IoError> {
    let (height, width) = check_shape(&pixels)?;
    let clean = |v: f32| if v.is_finite() { v } else { 0.0 };
    let channels = x::SpecificChannels::rgb(|p: x::Vec2<usize>| {
        let px = |c| clean(pixels[[p.y(), p.x(), c]]);
        (px(0), px(1), px(2))
    });
    let attributes = x::LayerAttributes {
        // cd/m² of a value of 1: the display's white, so the absolute luminance survives.
        white_luminance: white_luminance.map(vismatch_core::cast::to_f32),
        ..x::LayerAttributes::default()
    };
    let layer = x::Layer::new((width, height), attributes, x::Encoding::SMALL_LOSSLESS, channels);
    let mut image = x::Image::from_layer(layer);
    if let Some(p) = primaries {
        #[expect(clippy::cast_possible_truncation, reason = "the attribute stores f32")]
        let xy = |v: [f64; 2]| x::Vec2(v[0] as f32, v[1] as f32);
        image.attributes.chromaticities = Some(x::attribute::Chromaticities {
            red: xy(p.red),
            green: xy(p.green),
            blue: xy(p.blue),
            white: xy(p.white),
        });
    }
    image.write().to_buffered(w).map_err(from_exr)
}

fn from_exr(e: exr::error::Error) -> IoError {
    match e {
        exr::error::Error::NotSupported(m) => unsupported(format!("OpenEXR {m}")),
        exr::error::Error::Invalid(m) => invalid(format!("OpenEXR {m}")),
        exr::error::Error::Io(e) => IoError::Io(e),
        exr::error::Error::Aborted => invalid("OpenEXR reading aborted"),
    }
}
