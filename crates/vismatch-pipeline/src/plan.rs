//! The scene facts of one run, resolved once from the picture's header, the configuration and
//! the rules: the view, the luminance coefficients, the encodings, the foveal grid and the
//! output colour space. Every stage reads them; none recomputes them.

use crate::config::Config;
use crate::display::{self, ColorError, Mat3, IDENTITY};
use crate::error::PipelineError;
use crate::fovea::foveal_size_at;
use crate::rules::Rules;
use crate::view::{default_view, View, ViewError, ViewOptions, ViewSource};
use vismatch_core::cast::to_f32;
use vismatch_histogram::DisplayRange;
use vismatch_io::{ColorEncoding, PictureInfo, Primaries, ScanOrder};

/// RADIANCE's luminous efficacy of its white, lm/W (`WHTEFFICACY`).
pub const WHITE_EFFICACY: f64 = 179.0;

/// Where the mapped picture goes, which decides its colour space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// 8/16-bit sRGB files: linear sRGB primaries, gamut-clipped to [0, 1]
    /// (the writer applies the transfer function).
    Srgb,
    /// Floating-point files (.hdr, .exr, .pfm): display-relative values in the
    /// picture's own RGB primaries, or RADIANCE's for XYZ pictures, like pcond.
    Native,
    /// A display of these primaries (HDR, wide gamut: BT.2020, P3): linear display-relative
    /// values, gamut-clipped toward grey to [0, 1] like [`Target::Srgb`] (the writer applies
    /// the transfer, PQ, HLG or sRGB).
    Display(Primaries),
}

/// How the map pass ([`crate::map_pass::map_picture`]) brings output colours into the
/// display's gamut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GamutClip {
    /// Not at all: floating-point outputs keep values above 1 and below 0.
    None,
    /// [`display::clip_toward_grey`] with these output luminance weights (sRGB files).
    TowardGrey([f32; 3]),
    /// pcond's `clipgamut` toward its `greypoint` ([`display::clip_like_pcond`]).
    PcondGreypoint,
}

/// Where the mapped picture's values go: the matrix from picture values, its primaries and how
/// out-of-gamut colours are brought in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputSpace {
    /// Picture values → output values.
    pub matrix: Mat3,
    /// The output's primaries.
    pub primaries: Primaries,
    /// How colours outside [0, 1] are brought in.
    pub clip: GamutClip,
}

/// The facts of one run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Picture columns and rows.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The input format's name.
    pub format: &'static str,
    /// The OpenEXR layer the picture came from, when the file had several.
    pub layer: Option<vismatch_io::ChosenLayer>,
    /// RGB or XYZ values.
    pub encoding: ColorEncoding,
    /// The picture's primaries (RADIANCE's when it names none).
    pub src_primaries: Primaries,
    /// The order of the picture's scanlines in its file (pcond's point samples follow it).
    pub scan_order: ScanOrder,
    /// cd/m² per raw unit of R, G, B ([`luminance_coefficients`]).
    pub coef: [f64; 3],
    /// The view.
    pub view: View,
    /// Where the view came from.
    pub view_source: ViewSource,
    /// The display.
    pub display: DisplayRange,
    /// Foveal grid, columns and rows (eq 1).
    pub fovea_size: (usize, usize),
    /// The run's output colour space.
    pub output: OutputSpace,
    /// The 8-bit sRGB output path (what `auto` predicts its changes through, whatever the
    /// run's own target): picture values → linear sRGB.
    pub srgb: OutputSpace,
}

impl Plan {
    /// Resolves the facts of a `width` × `height` picture with header `info`.
    pub fn new(
        info: &PictureInfo,
        (width, height): (usize, usize),
        config: &Config,
        rules: &Rules,
        target: Target,
    ) -> Result<Self, PipelineError> {
        let display = DisplayRange::new(config.display_max, config.display_range)?;
        let coef = luminance_coefficients(info, config);
        let (view, view_source) = resolve_view(info, (width, height), config)?;
        let fovea_size = foveal_size_at(&view, width, height, rules.fovea_rule, config.fovea_deg);
        let encoding = info.encoding;
        let src_primaries = info.primaries.unwrap_or(Primaries::RADIANCE);
        let pcond_matscan = rules.pcond_matscan
            && target == Target::Native
            && (info.primaries.is_some()
                || encoding == ColorEncoding::Xyz
                || config.output_primaries.is_some());
        let output = match (target, config.output_primaries) {
            (Target::Native, Some(dest)) => {
                let matrix = display::conversion(encoding, src_primaries, dest)?;
                display::luminance_weights(dest).ok_or(ColorError::Degenerate(dest))?;
                let clip = if pcond_matscan { GamutClip::PcondGreypoint } else { GamutClip::None };
                OutputSpace { matrix, primaries: dest, clip }
            }
            (Target::Native, None) if pcond_matscan => {
                let dest = Primaries::RADIANCE;
                let matrix = display::conversion(encoding, src_primaries, dest)?;
                OutputSpace { matrix, primaries: dest, clip: GamutClip::PcondGreypoint }
            }
            _ => output_space(encoding, src_primaries, target)?,
        };
        let srgb = output_space(encoding, src_primaries, Target::Srgb)?;
        Ok(Plan {
            width,
            height,
            format: info.format.name(),
            layer: info.layer.clone(),
            encoding,
            src_primaries,
            scan_order: info.scan_order,
            coef,
            view,
            view_source,
            display,
            fovea_size,
            output,
            srgb,
        })
    }

    /// The picture's pixel count, width × height.
    #[must_use]
    pub fn pixels(&self) -> usize {
        self.width * self.height
    }

    /// cd/m² per raw unit of a white (R = G = B) or Y value.
    pub fn white_luminance(&self) -> f64 {
        coef_norm(self.coef)
    }
}

/// cd/m² per raw unit of R, G, B for a picture with header `info`: 179 lm/W (or
/// `--luminance-scale`) times the Y row of its primaries' RGB→XYZ matrix, over its EXPOSURE;
/// for XYZ pictures the Y channel alone (DESIGN §1.1).
pub fn luminance_coefficients(info: &PictureInfo, config: &Config) -> [f64; 3] {
    let exposure =
        if info.exposure.is_finite() && info.exposure > 0.0 { info.exposure } else { 1.0 };
    match info.encoding {
        ColorEncoding::Xyz => {
            let k = config.luminance_scale.unwrap_or(1.0);
            [0.0, k / exposure, 0.0]
        }
        _ => {
            let k = config.luminance_scale.unwrap_or(WHITE_EFFICACY);
            let y = info
                .primaries
                .and_then(display::luminance_weights)
                .or_else(|| display::luminance_weights(Primaries::RADIANCE))
                .unwrap_or([0.265, 0.670, 0.065]);
            y.map(|c| c * k / exposure)
        }
    }
}

/// cd/m² per raw unit of a white (R = G = B) or Y value.
pub(crate) fn coef_norm(coef: [f64; 3]) -> f64 {
    coef[0] + coef[1] + coef[2]
}

/// The view of the picture from its header and the configuration.
fn resolve_view(
    info: &PictureInfo,
    (w, h): (usize, usize),
    config: &Config,
) -> Result<(View, ViewSource), ViewError> {
    let mut opts = ViewOptions::default();
    if let Some(v) = &info.view {
        // A header view RADIANCE itself could not parse is no view at all,
        // as in pcond (its `sscanview` skips what it does not know).
        if opts.merge(v).is_err() {
            opts = ViewOptions::default();
        }
    }
    if let Some(v) = &config.view {
        opts.merge(v)?;
    }
    let aspect = if info.pixel_aspect.is_finite() && info.pixel_aspect > 0.0 {
        info.pixel_aspect
    } else {
        1.0
    };
    // OpenEXR's envmap attribute names a latitude-longitude panorama: equirectangular, unless
    // the header's view or the options say otherwise.
    let given = info.view.is_some() || config.view.is_some() || config.projection.is_some();
    let projection = match (given, info.envmap) {
        (false, Some(vismatch_io::EnvMap::LatLong)) => Some(crate::view::Projection::Equirect),
        _ => config.projection,
    };
    Ok(match View::resolve(&opts, projection, config.fov, w, h, aspect)? {
        Some(v) => (v, ViewSource::Given),
        None => (default_view(w, h, aspect), ViewSource::Default40),
    })
}

/// The output space of `target` for a picture of `encoding` in `src` primaries: linear sRGB
/// clipped toward grey for 8/16-bit files; the picture's own primaries (RADIANCE's for XYZ),
/// unclipped, for floating-point files.
pub fn output_space(
    encoding: ColorEncoding,
    src: Primaries,
    target: Target,
) -> Result<OutputSpace, ColorError> {
    let dest = match (target, encoding) {
        (Target::Srgb, _) => Primaries::SRGB,
        (Target::Display(p), _) => p,
        (Target::Native, ColorEncoding::Xyz) => Primaries::RADIANCE,
        (Target::Native, _) => src,
    };
    let matrix = if target == Target::Native && encoding != ColorEncoding::Xyz {
        IDENTITY
    } else {
        display::conversion(encoding, src, dest)?
    };
    let y = display::luminance_weights(dest).ok_or(ColorError::Degenerate(dest))?;
    let clip = match target {
        Target::Srgb | Target::Display(_) => GamutClip::TowardGrey(y.map(to_f32)),
        Target::Native => GamutClip::None,
    };
    Ok(OutputSpace { matrix, primaries: dest, clip })
}
