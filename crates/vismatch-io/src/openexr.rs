//! OpenEXR through the `exr` crate: one layer of a (possibly layered, possibly multi-part) file
//! in, float RGB out.
//!
//! # Layers
//!
//! A *layer* is a group of channels: those of one part (header) whose names share the prefix
//! before their last dot. Blender and Cycles write every render pass into one part, with
//! channels `ViewLayer.Combined.R`, `ViewLayer.Depth.Z`, `ViewLayer.Normal.X`, ...: layers
//! `ViewLayer.Combined`, `ViewLayer.Depth` and `ViewLayer.Normal`. Other tools write one part
//! per pass, each with a `name` attribute: the layer is then named by the part (`diffuse`),
//! followed by the channels' prefix when they have one the part's name does not already end
//! with (`diffuse.R` in part `diffuse` is layer `diffuse`; `left.R` in part `main` is layer
//! `main.left`). Channels without a prefix in a part without a name form the *unnamed* layer,
//! the plain RGB(A) picture of a simple file.

use std::io::{Read, Seek, SeekFrom, Write};

use exr::block::chunk::TileCoordinates;
use exr::block::{BlockIndex, UncompressedBlock};
use exr::image::read::image::{LayersReader, ReadLayers};
use exr::image::read::layers::{ChannelsReader, ReadChannels};
use exr::meta::header::Header;
use exr::meta::MetaData;
use exr::prelude::{self as x, ReadSpecificChannel, WritableImage};
use ndarray::{Array3, ArrayView3};

use crate::error::{invalid, invalid_argument, unsupported, IoError};
use crate::options::{check_shape, ReadOptions};
use crate::{ChosenLayer, HdrPicture, LayerRule, PictureFormat, PictureInfo, Primaries};

/// Which channels of the chosen layer become the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Channels {
    /// `R`, `G`, `B`.
    Rgb,
    /// `X`, `Y`, `Z` (normals, positions, motion) taken as R, G, B, as a viewer shows them;
    /// only when the layer is asked for by name.
    Vector,
    /// `Y` alone, replicated to three channels.
    Luminance,
}

/// One layer of the file: a part and a channel-name prefix.
struct ExrLayer<'h> {
    /// The index of its part (header).
    part: usize,
    header: &'h Header,
    /// Its name (empty for the unnamed layer).
    name: String,
    /// The channels' common prefix, with its dot (`ViewLayer.Combined.`), or empty.
    prefix: String,
    /// The channels' names after the prefix, in the file's order.
    suffixes: Vec<String>,
}

impl ExrLayer<'_> {
    fn has(&self, suffix: &str) -> bool {
        self.suffixes.iter().any(|s| s == suffix)
    }

    /// What it holds that can become a picture, in order of preference.
    fn channels(&self) -> Option<Channels> {
        if self.has("R") && self.has("G") && self.has("B") {
            Some(Channels::Rgb)
        } else if self.has("X") && self.has("Y") && self.has("Z") {
            Some(Channels::Vector)
        } else {
            self.has("Y").then_some(Channels::Luminance)
        }
    }

    /// The full channel names read for `channels`, in picture order.
    fn names(&self, channels: Channels) -> Vec<String> {
        let suffixes: &[&str] = match channels {
            Channels::Rgb => &["R", "G", "B"],
            Channels::Vector => &["X", "Y", "Z"],
            Channels::Luminance => &["Y"],
        };
        suffixes.iter().map(|s| format!("{}{s}", self.prefix)).collect()
    }

    /// `name (R, G, B, A)`, or `unnamed (Z)`, for error messages.
    fn describe(&self) -> String {
        let name = if self.name.is_empty() { "unnamed" } else { &self.name };
        format!("{name} ({})", self.suffixes.join(", "))
    }
}

/// The layers of every flat (not deep) part, in file order.
fn layers(meta: &MetaData) -> Vec<ExrLayer<'_>> {
    let mut out: Vec<ExrLayer<'_>> = Vec::new();
    for (part, header) in meta.headers.iter().enumerate().filter(|(_, h)| !h.deep) {
        let part_name = header.own_attributes.layer_name.as_ref().map(ToString::to_string);
        let first = out.len();
        for channel in &header.channels.list {
            let full = channel.name.to_string();
            let (prefix, suffix) = match full.rfind('.') {
                Some(dot) => full.split_at(dot + 1),
                None => ("", full.as_str()),
            };
            if let Some(layer) = out[first..].iter_mut().find(|l| l.prefix == prefix) {
                layer.suffixes.push(suffix.to_string());
                continue;
            }
            let stem = prefix.trim_end_matches('.');
            let name = match (&part_name, stem) {
                (None, stem) => stem.to_string(),
                (Some(p), "") => p.clone(),
                (Some(p), stem) if p == stem || p.ends_with(&format!(".{stem}")) => p.clone(),
                (Some(p), stem) => format!("{p}.{stem}"),
            };
            out.push(ExrLayer {
                part,
                header,
                name,
                prefix: prefix.to_string(),
                suffixes: vec![suffix.to_string()],
            });
        }
    }
    out
}

/// The last dot-separated component of a layer's name names a beauty pass: the composited
/// picture, as Blender (`Combined`), Arnold and V-Ray (`beauty`, `RGBA`) call it.
fn is_beauty(name: &str) -> bool {
    let last = name.rsplit('.').next().unwrap_or(name);
    ["combined", "beauty", "rgba"].iter().any(|b| last.eq_ignore_ascii_case(b))
}

/// Picks the layer to read (the rule is documented on [`read_exr`]).
fn choose<'a, 'h>(
    layers: &'a [ExrLayer<'h>],
    asked: Option<&str>,
) -> Result<(&'a ExrLayer<'h>, Channels, LayerRule), IoError> {
    let list = || layers.iter().map(ExrLayer::describe).collect::<Vec<_>>().join(", ");
    if let Some(name) = asked {
        let exact = layers.iter().find(|l| l.name == name);
        let folded = || {
            let mut same = layers.iter().filter(|l| l.name.eq_ignore_ascii_case(name));
            same.next().filter(|_| same.next().is_none())
        };
        let Some(layer) = exact.or_else(folded) else {
            return Err(invalid_argument(format!(
                "no OpenEXR layer named {name:?} (layers: {})",
                list()
            )));
        };
        let Some(channels) = layer.channels() else {
            return Err(unsupported(format!(
                "OpenEXR layer {} has no R, G, B, no X, Y, Z and no Y channels",
                layer.describe()
            )));
        };
        return Ok((layer, channels, LayerRule::Asked));
    }
    for kind in [Channels::Rgb, Channels::Luminance] {
        // A vector layer (X, Y, Z) counts as neither: its Y is no luminance.
        let holding: Vec<&ExrLayer<'h>> =
            layers.iter().filter(|l| l.channels() == Some(kind)).collect();
        if holding.is_empty() {
            continue;
        }
        if let Some(l) = holding.iter().find(|l| l.name.is_empty()) {
            return Ok((l, kind, LayerRule::Unnamed));
        }
        if let [only] = holding[..] {
            return Ok((only, kind, LayerRule::Only));
        }
        let beauty: Vec<_> = holding.iter().filter(|l| is_beauty(&l.name)).collect();
        if let [only] = beauty[..] {
            return Ok((only, kind, LayerRule::Beauty));
        }
        let what = if kind == Channels::Rgb { "R, G, B" } else { "Y" };
        return Err(unsupported(format!(
            "OpenEXR with {} layers of {what} channels and no unnamed one or single beauty pass \
             (Combined, beauty, rgba); choose one by name (--layer) (layers: {})",
            holding.len(),
            list()
        )));
    }
    Err(unsupported(format!(
        "OpenEXR without a layer of R, G, B or Y channels (layers: {})",
        list()
    )))
}

/// Reads one layer of an OpenEXR file as a picture (alpha and every other channel ignored).
///
/// The layer (see the module's "Layers") is [`ReadOptions::layer`] when given: matched
/// exactly, or ignoring case when that names one layer; the empty name is the unnamed layer.
/// A named layer is read from its `R`, `G`, `B` channels, else its `X`, `Y`, `Z` channels
/// (as R, G, B: a normal or position pass shown as a viewer shows it), else its `Y` channel
/// (replicated to three). Without a name, the rule runs over the layers with `R`, `G`, `B`
/// channels (or, when there are none, those with `Y`): the unnamed one; else the only one;
/// else the only one whose name's last component is `Combined`, `beauty` or `rgba` (any
/// case); else [`IoError::Unsupported`] listing the layers. A name no layer has is
/// [`IoError::InvalidArgument`], also listing them. The choice is recorded in
/// [`PictureInfo::layer`].
///
/// Samples may be f16, f32 or u32, in any compression the `exr` crate decodes (all but HTJ2K,
/// including lossy DWAA/DWAB, B44 and PXR24). The picture is the layer's data window,
/// wherever that window lies; mip-mapped files give their largest level. Deep parts are
/// skipped.
pub fn read_exr<R: Read + Seek>(mut reader: R, opts: &ReadOptions) -> Result<HdrPicture, IoError> {
    let start = reader.stream_position()?;
    let meta = MetaData::read_from_buffered(&mut reader, false).map_err(from_exr)?;
    let all = layers(&meta);
    let (layer, channels, rule) = choose(&all, opts.layer.as_deref())?;
    let names = layer.names(channels);
    for c in layer.header.channels.list.iter().filter(|c| names.iter().any(|n| c.name.eq(n))) {
        if c.sampling != x::Vec2(1, 1) {
            return Err(unsupported(format!(
                "OpenEXR channel {} is subsampled {}x{}",
                c.name, c.sampling.0, c.sampling.1
            )));
        }
    }
    let header = layer.header;
    let (width, height) = (header.layer_size.width(), header.layer_size.height());
    // The decoded f32 RGB picture; the exr crate's block buffers are bounded by the file.
    let npix = opts.limits.check(width as u64, height as u64, 12)?;
    reader.seek(SeekFrom::Start(start))?;
    let part = layer.part;
    let (storage, attributes) = match &names[..] {
        [r, g, b] => {
            let read = x::read()
                .no_deep_data()
                .largest_resolution_level()
                .specific_channels()
                .required(r.as_str())
                .required(g.as_str())
                .required(b.as_str())
                .collect_pixels(
                    new_storage,
                    |s: &mut Storage, p: x::Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                        s.set(p, [r, g, b]);
                    },
                );
            let image = ReadPart { part, channels: read }
                .all_attributes()
                .from_buffered(&mut reader)
                .map_err(from_exr)?;
            (image.layer_data.pixels, image.attributes)
        }
        [y] => {
            let read = x::read()
                .no_deep_data()
                .largest_resolution_level()
                .specific_channels()
                .required(y.as_str())
                .collect_pixels(new_storage, |s: &mut Storage, p: x::Vec2<usize>, (y,): (f32,)| {
                    s.set(p, [y; 3]);
                });
            let image = ReadPart { part, channels: read }
                .all_attributes()
                .from_buffered(&mut reader)
                .map_err(from_exr)?;
            (image.layer_data.pixels, image.attributes)
        }
        _ => return Err(invalid("internal error: OpenEXR layer channels")),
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
    // A file of one unnamed layer has nothing worth recording.
    if !(layer.name.is_empty() && all.len() == 1) {
        info.layer = Some(ChosenLayer { name: layer.name.clone(), rule });
    }
    Ok(HdrPicture { pixels, info })
}

/// Reads the channels `channels` asks for from part `part` alone: the `exr` crate reads either
/// every part or the first that has the channels, and a layered file may have the same
/// channel names in several parts.
struct ReadPart<C> {
    part: usize,
    channels: C,
}

impl<'s, C: ReadChannels<'s>> ReadLayers<'s> for ReadPart<C> {
    type Layers = <C::Reader as ChannelsReader>::Channels;
    type Reader = PartReader<C::Reader>;

    fn create_layers_reader(&'s self, headers: &[Header]) -> exr::error::Result<Self::Reader> {
        let header = headers
            .get(self.part)
            .ok_or_else(|| exr::error::Error::Invalid("part index".into()))?;
        Ok(PartReader { part: self.part, channels: self.channels.create_channels_reader(header)? })
    }
}

/// The blocks of one part, collected by that part's channel reader.
struct PartReader<R> {
    part: usize,
    channels: R,
}

impl<R: ChannelsReader> LayersReader for PartReader<R> {
    type Layers = R::Channels;

    fn filter_block(&self, _: &MetaData, tile: TileCoordinates, block: BlockIndex) -> bool {
        block.layer == self.part && self.channels.filter_block(tile)
    }

    fn read_block(
        &mut self,
        headers: &[Header],
        block: UncompressedBlock,
    ) -> exr::error::UnitResult {
        let header = headers
            .get(self.part)
            .ok_or_else(|| exr::error::Error::Invalid("part index".into()))?;
        self.channels.read_block(header, block)
    }

    fn into_layers(self) -> R::Channels {
        self.channels.into_channels()
    }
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
