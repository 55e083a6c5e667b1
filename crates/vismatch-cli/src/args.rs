//! Command-line syntax (clap, no I/O) and its resolution into a pipeline
//! configuration: the two layers of ripgrep's flags.

use clap::{Parser, ValueEnum};
use std::path::PathBuf;
use vismatch_io::{OutputFormat, PngCompression, ReadOptions};
use vismatch_pipeline::{CeilingRule, Compat, Config, Contrast, Effect, Projection, VeilNormRule};

/// Contrast ceiling names on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum ContrastArg {
    /// Human threshold-vs-intensity (JND) ceiling, eq 7.
    Human,
    /// Linear ceiling, eq 5.
    Linear,
    /// Naive histogram equalisation.
    None,
}

/// Whether to simulate a human-vision effect.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum EffectArg {
    /// When the scene calls for it (the reason is reported).
    Auto,
    /// Always.
    On,
    /// Never.
    Off,
}

impl EffectArg {
    fn effect(self) -> Effect {
        match self {
            EffectArg::Auto => Effect::Auto,
            EffectArg::On => Effect::On,
            EffectArg::Off => Effect::Off,
        }
    }
}

/// Rule set where the paper and pcond differ.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum CompatArg {
    /// The paper's constants and rules.
    Paper,
    /// pcond's constants and rules.
    Pcond,
}

/// How strictly the mapping keeps under its contrast ceiling.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum CeilingRuleArg {
    /// At every world luminance: the trimmed curve rebuilt under the ceiling, and a scene that
    /// fits the display mapped by the curve that keeps every level's JND count.
    Strict,
    /// As the paper publishes it (and pcond runs it): trimming stops at its tolerance, and a
    /// scene that fits the display gets Ward's factor.
    Paper,
}

/// How the veil's weighted mean is normalised (eq 9).
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum VeilNormArg {
    /// Where a sample has fewer neighbours than the view's centre (at the border), by the
    /// centre's weights: no edge is veiled more for being an edge, ramps stay monotone.
    Centre,
    /// By each sample's own weights inside the picture, as eq 9 is written (and pcond does).
    Eq9,
}

/// Display presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum DisplayArg {
    /// The paper's display: 100 cd/m², 100:1, sRGB.
    Sdr,
    /// An HDR display through PQ: 1 000 cd/m², black 0.005 cd/m², BT.2020.
    HdrPq,
    /// An HDR display through HLG: 1 000 cd/m² nominal peak, black 0.005 cd/m², BT.2020.
    HdrHlg,
}

/// Transfer functions of 8/16-bit outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum TransferArg {
    /// sRGB (IEC 61966-2-1).
    Srgb,
    /// PQ (SMPTE ST 2084).
    Pq,
    /// HLG (ITU-R BT.2100).
    Hlg,
}

/// Primaries of 8/16-bit outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum PrimariesArg {
    /// BT.709 / sRGB.
    Srgb,
    /// Display P3 (D65).
    P3,
    /// BT.2020 / BT.2100.
    Bt2020,
}

/// What a display preset implies: white, range, transfer, primaries.
pub(crate) fn preset(d: DisplayArg) -> (f64, f64, TransferArg, PrimariesArg) {
    match d {
        DisplayArg::Sdr => (100.0, 100.0, TransferArg::Srgb, PrimariesArg::Srgb),
        // A 1 000 cd/m² display with a 0.005 cd/m² black (BT.2100's reference PQ and HLG
        // display peak; BT.2408 places diffuse white at 203 cd/m² on it).
        DisplayArg::HdrPq => (1000.0, 2e5, TransferArg::Pq, PrimariesArg::Bt2020),
        DisplayArg::HdrHlg => (1000.0, 2e5, TransferArg::Hlg, PrimariesArg::Bt2020),
    }
}

/// The glare spread model.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum VeilModelArg {
    /// The paper's eq 9 (Stiles-Holladay 10/θ²).
    Paper,
    /// The CIE general disability glare equation.
    Cie,
}

/// How hard the PNG writer compresses (same pixels, different size and time).
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum PngCompressionArg {
    /// fdeflate with adaptive filters: the fastest write.
    Fast,
    /// zlib level 3: smaller files for a few times the write time.
    Balanced,
    /// zlib level 9: the smallest files, for many times the write time.
    Best,
}

/// Output formats by name (`--format`), for outputs whose name has no extension: standard
/// output above all.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum FormatArg {
    /// PNG, sRGB (or --transfer), 8 or 16 bits.
    Png,
    /// JPEG, sRGB, 8 bits.
    #[value(alias = "jpg")]
    Jpeg,
    /// TIFF, sRGB, 16 or 8 bits.
    #[value(alias = "tif")]
    Tiff,
    /// RADIANCE RGBE, display-relative linear values.
    #[value(alias = "pic")]
    Hdr,
    /// OpenEXR, f32, display-relative linear values.
    Exr,
    /// PFM, f32, display-relative linear values.
    Pfm,
}

impl FormatArg {
    fn format(self) -> OutputFormat {
        match self {
            FormatArg::Png => OutputFormat::Png,
            FormatArg::Jpeg => OutputFormat::Jpeg,
            FormatArg::Tiff => OutputFormat::Tiff,
            FormatArg::Hdr => OutputFormat::Radiance,
            FormatArg::Exr => OutputFormat::Exr,
            FormatArg::Pfm => OutputFormat::Pfm,
        }
    }
}

/// The path `-`: standard input as an input, standard output as `-o`.
pub(crate) fn is_std_stream(path: &std::path::Path) -> bool {
    path.as_os_str() == "-"
}

/// How the input pictures are read (shared by the main command and `vismatch histogram`,
/// which must read the same picture).
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct InputArgs {
    /// The OpenEXR layer to map, by name: `ViewLayer.Combined` (Blender: the channels'
    /// prefix), a part's name, or both (`part.prefix`); case is forgiven. Default: the
    /// unnamed RGB layer, else the only RGB layer, else the one named Combined, beauty or rgba
    /// (docs/robustness.md, "Layers and pipes").
    #[arg(long, value_name = "NAME")]
    pub(crate) layer: Option<String>,
}

impl InputArgs {
    /// The readers' options.
    pub(crate) fn read_options(&self) -> ReadOptions {
        ReadOptions { layer: self.layer.clone(), ..ReadOptions::default() }
    }
}

/// Map a high-dynamic-range picture in absolute units (cd/m²) to a display so
/// that what a person could see in the scene is what they can see on the
/// screen (Ward Larson, Rushmeier & Piatko 1997).
///
/// Also: `vismatch pcond ...` (pcond's own syntax), and the render-farm steps of a sequence,
/// `vismatch histogram IN -o F.json` and `vismatch smooth F.json... --out-dir S`
/// (docs/sequences.md); `vismatch completions SHELL` and `vismatch man`.
#[derive(Debug, Parser)]
#[command(
    name = "vismatch",
    version,
    about = "Map a high-dynamic-range picture in absolute units (cd/m²) to a display so that what \
             a person could see in the scene is what they can see on the screen (Ward Larson, \
             Rushmeier & Piatko 1997, the operator behind RADIANCE's pcond).",
    max_term_width = 100
)]
pub(crate) struct LowArgs {
    /// Input pictures: RADIANCE .hdr/.pic (RGBE or XYZE), OpenEXR .exr or .pfm, recognised by
    /// their first bytes; `-` reads one from standard input. More than one needs --out-dir.
    #[arg(required = true, num_args = 1..)]
    pub(crate) inputs: Vec<PathBuf>,
    /// Output picture; the format follows the extension
    /// (.png .jpg .jpeg .tif .tiff .hdr .exr .pfm) or --format. `-` writes standard output
    /// (with --format).
    #[arg(short, long, value_name = "OUTPUT", allow_hyphen_values = true)]
    pub(crate) output: Option<PathBuf>,
    /// The output's format, whatever its name: png, jpeg (jpg), tiff (tif), hdr (pic), exr or
    /// pfm. Needed with -o -.
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub(crate) format: Option<FormatArg>,
    #[command(flatten)]
    pub(crate) input: InputArgs,
    /// Write each input to DIR/<stem>.<ext> (many pictures, a few at a time); DIR and its
    /// parents are made when missing.
    #[arg(long, value_name = "DIR")]
    pub(crate) out_dir: Option<PathBuf>,
    /// The extension, so the format, of --out-dir's outputs.
    #[arg(long, value_name = "EXT", default_value = "png")]
    pub(crate) ext: String,
    /// With --out-dir: write every output, even one newer than its input.
    #[arg(long)]
    pub(crate) force: bool,
    /// With --out-dir: stop at the first input that fails (the default goes on with the others).
    #[arg(long)]
    pub(crate) fail_fast: bool,
    /// With --out-dir: no progress bar and no summary (errors are still printed).
    #[arg(long, short)]
    pub(crate) quiet: bool,
    /// With --out-dir: pictures in flight at once (memory grows with it).
    #[arg(long, value_name = "N", default_value_t = 2)]
    pub(crate) jobs: usize,
    /// With --out-dir: also write each run's report as DIR/<stem>.json.
    #[arg(long)]
    pub(crate) reports: bool,
    /// The inputs are frames of a sequence, in the order given: the eye's adaptation follows
    /// them over time (docs/sequences.md).
    #[arg(long)]
    pub(crate) sequence: bool,
    #[command(flatten)]
    pub(crate) temporal: TemporalArgs,
    /// Map with a sequence's adaptation state for this frame (`vismatch smooth`'s
    /// S/<stem>.json) instead of the picture's own.
    #[arg(long, value_name = "STATE.json")]
    pub(crate) adaptation: Option<PathBuf>,
    /// Write the mapping: one `world_cd_m2 display_cd_m2` pair a line at each
    /// histogram bin centre (pcond -x).
    #[arg(long, value_name = "PATH")]
    pub(crate) map: Option<PathBuf>,
    /// Write the run's report as JSON.
    #[arg(long, value_name = "PATH")]
    pub(crate) json: Option<PathBuf>,
    /// Print the decisions and their reasons on stderr.
    #[arg(long)]
    pub(crate) explain: bool,
    /// Write the scene's local contrast in JNDs at the eye's adaptation, per pixel: a
    /// false-colour picture with a legend (.png .jpg .tif) or the numbers (.pfm .exr .hdr).
    #[arg(long, value_name = "PATH")]
    pub(crate) visibility: Option<PathBuf>,
    /// Write where the display shows less visible contrast than the scene: scene JNDs less
    /// display JNDs, per pixel (formats as --visibility).
    #[arg(long, value_name = "PATH")]
    pub(crate) visibility_loss: Option<PathBuf>,
    /// Write the scene's luminance in cd/m² in false colour on a log scale with a legend
    /// (falsecolor -log), or the numbers (.pfm .exr .hdr).
    #[arg(long, value_name = "PATH")]
    pub(crate) falsecolor: Option<PathBuf>,
    /// Write a self-contained HTML report of the run: input and output, the histogram and its
    /// ceiling, the tone curve, each effect's decision and map, timings, and the JSON report.
    #[arg(long, value_name = "PATH.html")]
    pub(crate) report: Option<PathBuf>,
    /// Write the effects' maps on the foveal grid (adaptation, veil, acuity, colour) into DIR
    /// (made when missing), each as PFM (the numbers) and PNG (false colour with a legend).
    #[arg(long, value_name = "DIR")]
    pub(crate) effect_maps: Option<PathBuf>,
    /// Report on named targets: a JSON list of {"name": ..., "rect": [x, y, width, height]}
    /// in pixels from the top-left corner (their luminance, surround, contrast in JNDs and
    /// whether they are visible, in --explain and the report's "targets").
    #[arg(long, value_name = "FILE.json")]
    pub(crate) targets: Option<PathBuf>,
    /// Where the viewer looked: a text file of `x y` picture positions, one a line, integers
    /// in RADIANCE's pixel convention (x from the left, y from the BOTTOM), as `vismatch pcond
    /// -i SHARE < FILE` reads them; blank lines and # comments are skipped. Each point's
    /// foveal sample and its eight neighbours join the histogram, --fixation-share of it;
    /// points outside the picture are dropped.
    #[arg(long, value_name = "FILE")]
    pub(crate) fixations: Option<PathBuf>,
    /// The share of the histogram the --fixations make up, 0 < F <= 1 (1: the fixations
    /// alone). Default 0.5: where the viewer looked weighs as much as the whole view, so the
    /// mapping favours it while the rest of the scene still shapes the curve (pcond -i has no
    /// default).
    #[arg(long, value_name = "F", requires = "fixations", allow_negative_numbers = true)]
    pub(crate) fixation_share: Option<f64>,
    /// Bits per channel for PNG (default 8) and TIFF (default 16).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(["8", "16"]))]
    pub(crate) depth: Option<String>,
    /// PNG compression effort: fast (default), balanced (smaller files, slower writes) or best
    /// (smallest, slowest); the pixels are the same (sizes and times: docs/performance.md).
    #[arg(long, value_enum, default_value = "fast", value_name = "LEVEL")]
    pub(crate) png_compression: PngCompressionArg,
    #[command(flatten)]
    pub(crate) op: OperatorArgs,
}

/// The time course of a sequence's adaptation (`--sequence`, `vismatch smooth`).
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct TemporalArgs {
    /// Frames a second of the sequence.
    #[arg(long, value_name = "F", default_value_t = vismatch_pipeline::temporal::DEFAULT_FPS)]
    pub(crate) fps: f64,
    /// Cone time constant of adaptation, seconds (Krawczyk et al. 2005).
    #[arg(long, value_name = "S", default_value_t = vismatch_pipeline::temporal::TAU_CONE_S)]
    pub(crate) tau_cone: f64,
    /// Rod time constant of adaptation, seconds (Krawczyk et al. 2005; larger for the slow
    /// phase of dark adaptation).
    #[arg(long, value_name = "S", default_value_t = vismatch_pipeline::temporal::TAU_ROD_S)]
    pub(crate) tau_rod: f64,
    /// With --compat pcond: the previous frames' weight in ran2tiff's moving histogram (its -W).
    #[arg(long, value_name = "W", default_value_t = vismatch_pipeline::temporal::RAN2TIFF_WEIGHT)]
    pub(crate) history_weight: f64,
}

impl TemporalArgs {
    /// The paper mode's model, validated (errors are argument errors).
    pub(crate) fn model(&self) -> Result<vismatch_pipeline::temporal::TemporalModel, String> {
        let m = vismatch_pipeline::temporal::TemporalModel {
            fps: self.fps,
            tau_cone: self.tau_cone,
            tau_rod: self.tau_rod,
        };
        m.validate().map_err(|e| e.to_string())?;
        if !(self.history_weight.is_finite() && (0.0..1.0).contains(&self.history_weight)) {
            return Err(format!(
                "invalid history weight {} (expected 0 <= weight < 1)",
                self.history_weight
            ));
        }
        Ok(m)
    }
}

/// The options that decide how a picture is mapped (shared by the main command and
/// `vismatch histogram`, which must measure with the same ones).
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct OperatorArgs {
    /// Contrast ceiling of the histogram adjustment.
    #[arg(long, value_enum, default_value = "human")]
    pub(crate) contrast: ContrastArg,
    /// Veiling glare from bright sources (paper §5.1).
    #[arg(long, value_enum, default_value = "auto")]
    pub(crate) veil: EffectArg,
    /// Exact veil weights cos θ/θ² instead of the paper's eq 10 (slower).
    #[arg(long)]
    pub(crate) veil_exact: bool,
    /// Veil sum accuracy: group sources whose angular radius is under this fraction of their
    /// distance (0 < R < 1; smaller is slower and closer), or 0 to sum every pair. Default:
    /// 0.25 (also with --compat pcond; 0 there reproduces pcond's veil to its printed precision).
    #[arg(long, value_name = "R")]
    pub(crate) veil_opening: Option<f64>,
    /// How the veil's weighted mean is normalised: centre (the default; a border sample is
    /// normalised by the weights of the view's centre, docs/robustness.md) or eq9 (each
    /// sample by its own weights in the picture, as the paper writes it; the default with
    /// --compat pcond).
    #[arg(long, value_enum, value_name = "RULE")]
    pub(crate) veil_norm: Option<VeilNormArg>,
    /// Evaluate every pixel's tone mapping exactly instead of from a table (slower; the table's
    /// relative error is below 7e-4; a picture smaller than the table, 256 entries an octave of
    /// its range, is mapped exactly anyway).
    #[arg(long)]
    pub(crate) map_exact: bool,
    /// Loss of acuity in the dark (paper §5.3).
    #[arg(long, value_enum, default_value = "auto")]
    pub(crate) acuity: EffectArg,
    /// Blur to acuity with an exact spatially varying Gaussian instead of the paper's mip-map
    /// (the reference; far slower where the blur is wide).
    #[arg(long)]
    pub(crate) acuity_exact: bool,
    /// Mesopic colour loss (paper §5.2).
    #[arg(long, value_enum, default_value = "auto")]
    pub(crate) color: EffectArg,
    /// Use the linear operator alone.
    #[arg(long)]
    pub(crate) linear: bool,
    /// Exposure of the linear operator in stops: display value = picture
    /// value × 2^EV (pcond -e). Implies --linear.
    #[arg(long, value_name = "EV", allow_negative_numbers = true)]
    pub(crate) exposure: Option<f64>,
    /// The display: sdr (100 cd/m², 100:1, sRGB), hdr-pq (1 000 cd/m², 0.005 black, BT.2020,
    /// PQ) or hdr-hlg (the same, HLG); --display-max, --display-range, --transfer and
    /// --primaries override its parts (docs/hdr-display.md).
    #[arg(long, value_enum, default_value = "sdr", value_name = "DISPLAY")]
    pub(crate) display: DisplayArg,
    /// Display white, cd/m² (default: the --display preset's).
    #[arg(long, value_name = "CD")]
    pub(crate) display_max: Option<f64>,
    /// Display dynamic range, white to black (default: the --display preset's).
    #[arg(long, value_name = "R")]
    pub(crate) display_range: Option<f64>,
    /// The 8/16-bit outputs' transfer: srgb, pq (SMPTE ST 2084, absolute) or hlg (BT.2100)
    /// (default: the --display preset's).
    #[arg(long, value_enum, value_name = "TRANSFER")]
    pub(crate) transfer: Option<TransferArg>,
    /// The 8/16-bit outputs' primaries: srgb, p3 (D65) or bt2020 (default: the --display
    /// preset's).
    #[arg(long, value_enum, value_name = "PRIMARIES")]
    pub(crate) primaries: Option<PrimariesArg>,
    /// Field of view in degrees: H or HxV (V follows from the picture's
    /// shape when omitted).
    #[arg(long, value_name = "H[xV]", value_parser = parse_fov)]
    pub(crate) fov: Option<(f64, Option<f64>)>,
    /// Projection of the picture.
    #[arg(long, value_parser = parse_projection,
          value_name = "perspective|angular|hemispherical|cylindrical|planisphere|equirect")]
    pub(crate) projection: Option<Projection>,
    /// RADIANCE view options, applied over the picture's VIEW= header.
    #[arg(long, value_name = "OPTIONS", allow_hyphen_values = true)]
    pub(crate) view: Option<String>,
    /// cd/m² per unit of R,G,B at EXPOSURE 1 (default 179; 1 for XYZE).
    #[arg(long, value_name = "K")]
    pub(crate) luminance_scale: Option<f64>,
    /// Paper or pcond constants where they differ.
    #[arg(long, value_enum, default_value = "paper")]
    pub(crate) compat: CompatArg,
    /// Refuse pictures with NaN, infinite or negative pixels instead of
    /// repairing them.
    #[arg(long)]
    pub(crate) strict: bool,
    /// Histogram bins.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub(crate) bins: usize,
    /// Convergence tolerance of the histogram trimming: stop when a pass trims at most this
    /// fraction of the samples (the paper's 0.025).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.025)]
    pub(crate) tolerance: f64,
    /// How strictly the mapping keeps under its ceiling: strict (at every level; the default)
    /// or paper (the published stopping rule and Ward's factor; the default with --compat
    /// pcond).
    #[arg(long, value_enum, value_name = "RULE")]
    pub(crate) ceiling_rule: Option<CeilingRuleArg>,
    /// The observer's age in years: the veil grows with it (CIE 146:2002) and so do the
    /// thresholds of the visibility analysis (Adrian). Default: the paper's observer.
    #[arg(long, value_name = "YEARS")]
    pub(crate) age: Option<f64>,
    /// The glare spread model: the paper's eq 9 (Stiles-Holladay, aged by --age), or the CIE
    /// general disability glare equation (--age, default 25, and --pigment; summed pair by pair).
    #[arg(long, value_enum, default_value = "paper", value_name = "MODEL")]
    pub(crate) veil_model: VeilModelArg,
    /// The eye's pigmentation for --veil-model cie: 0 black, 0.5 brown, 1.0 light, 1.2 very
    /// light blue.
    #[arg(long, value_name = "P", default_value_t = 0.5)]
    pub(crate) pigment: f64,
    /// Spacing of the foveal (adaptation) samples in degrees: the paper's 1, or finer for
    /// accuracy (0.5, 0.25; the veil's cost grows with the square of the sample count).
    #[arg(long, value_name = "DEG", default_value_t = 1.0)]
    pub(crate) fovea_deg: f64,
}

fn parse_projection(s: &str) -> Result<Projection, String> {
    Projection::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Projection::ALL.iter().map(|p| p.name()).collect();
        format!("'{s}' is not a projection (expected one of {})", names.join(", "))
    })
}

fn parse_fov(s: &str) -> Result<(f64, Option<f64>), String> {
    let num = |t: &str| -> Result<f64, String> {
        t.trim().parse::<f64>().map_err(|_| format!("'{t}' is not a number of degrees"))
    };
    match s.split_once(['x', 'X']) {
        Some((h, v)) => Ok((num(h)?, Some(num(v)?))),
        None => Ok((num(s)?, None)),
    }
}

/// Where the outputs go.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Dest {
    /// One input, this output.
    File(PathBuf),
    /// One input, to standard output (`-o -`).
    Stdout,
    /// Each input to DIR/<stem>.<ext>.
    Dir(PathBuf),
}

/// How a run of many pictures behaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct BatchOptions {
    pub(crate) force: bool,
    pub(crate) fail_fast: bool,
    pub(crate) quiet: bool,
    pub(crate) jobs: usize,
    pub(crate) reports: bool,
}

/// A sequence's time course (`--sequence`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SequenceOptions {
    pub(crate) model: vismatch_pipeline::temporal::TemporalModel,
    pub(crate) history_weight: f64,
}

/// The resolved invocation.
#[derive(Debug, Clone)]
pub(crate) struct HiArgs {
    pub(crate) inputs: Vec<PathBuf>,
    /// How the inputs are read (limits, OpenEXR layer).
    pub(crate) read: ReadOptions,
    pub(crate) dest: Dest,
    pub(crate) format: OutputFormat,
    pub(crate) config: Config,
    pub(crate) map: Option<PathBuf>,
    pub(crate) json: Option<PathBuf>,
    pub(crate) explain: bool,
    pub(crate) depth: Option<u8>,
    pub(crate) png_compression: PngCompression,
    pub(crate) strict: bool,
    pub(crate) batch: BatchOptions,
    pub(crate) sequence: Option<SequenceOptions>,
    pub(crate) adaptation: Option<PathBuf>,
    /// --out-dir's extension, without the dot.
    pub(crate) ext: String,
    /// The visibility maps' paths.
    pub(crate) maps: MapPaths,
    /// The targets file.
    pub(crate) targets: Option<PathBuf>,
    /// The fixations file (`--fixations`); its share is `config.fixations`'s, its points are
    /// placed in each picture once it is read (`crate::with_fixations`).
    pub(crate) fixations: Option<FixationsFile>,
    /// The display 8/16-bit outputs are encoded for.
    pub(crate) output_display: OutputDisplay,
    /// The HTML report's path.
    pub(crate) report: Option<PathBuf>,
    /// The effect maps' folder.
    pub(crate) effect_maps: Option<PathBuf>,
}

/// `--fixations FILE`: the file, and its `x y` positions (RADIANCE's convention) once read,
/// before any work (`crate::execute`); empty until then.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FixationsFile {
    pub(crate) path: PathBuf,
    pub(crate) positions: Vec<(i64, i64)>,
}

/// `--fixation-share`'s default: see its help.
pub(crate) const DEFAULT_FIXATION_SHARE: f64 = 0.5;

/// Where the visibility maps go (`--visibility`, `--visibility-loss`, `--falsecolor`).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct MapPaths {
    pub(crate) visibility: Option<PathBuf>,
    pub(crate) loss: Option<PathBuf>,
    pub(crate) falsecolor: Option<PathBuf>,
}

impl MapPaths {
    /// Each path with its format.
    pub(crate) fn each(&self) -> impl Iterator<Item = &PathBuf> {
        self.visibility.iter().chain(self.loss.iter()).chain(self.falsecolor.iter())
    }
}

impl HiArgs {
    /// --out-dir's extension, without the dot.
    pub(crate) fn format_ext(&self) -> &str {
        &self.ext
    }
}

/// The output format named by `path`'s extension, or the argument error.
pub(crate) fn format_of(path: &std::path::Path) -> Result<OutputFormat, String> {
    OutputFormat::from_path(path).ok_or_else(|| {
        format!(
            "{}: unknown output format (expected .png .jpg .jpeg .tif .tiff .hdr .pic .exr .pfm)",
            path.display()
        )
    })
}

/// Where an 8/16-bit output's values go: the display's transfer, primaries, white and black.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OutputDisplay {
    pub(crate) transfer: vismatch_io::transfer::Transfer,
    pub(crate) primaries: vismatch_io::Primaries,
}

impl OperatorArgs {
    /// The output display: the preset's transfer and primaries, each overridden when given.
    pub(crate) fn output_display(&self) -> OutputDisplay {
        use vismatch_io::transfer::Transfer;
        let (_, _, t, p) = preset(self.display);
        OutputDisplay {
            transfer: match self.transfer.unwrap_or(t) {
                TransferArg::Srgb => Transfer::Srgb,
                TransferArg::Pq => Transfer::Pq,
                TransferArg::Hlg => Transfer::Hlg,
            },
            primaries: match self.primaries.unwrap_or(p) {
                PrimariesArg::Srgb => vismatch_io::Primaries::SRGB,
                PrimariesArg::P3 => vismatch_io::Primaries::P3_D65,
                PrimariesArg::Bt2020 => vismatch_io::Primaries::BT2020,
            },
        }
    }

    /// The pipeline's configuration; errors are argument errors (exit 1).
    pub(crate) fn config(&self) -> Result<Config, String> {
        let config = Config {
            compat: match self.compat {
                CompatArg::Paper => Compat::Paper,
                CompatArg::Pcond => Compat::Pcond,
            },
            contrast: match self.contrast {
                ContrastArg::Human => Contrast::Human,
                ContrastArg::Linear => Contrast::Linear,
                ContrastArg::None => Contrast::None,
            },
            linear: self.linear || self.exposure.is_some(),
            exposure_ev: self.exposure,
            display_max: self.display_max.unwrap_or(preset(self.display).0),
            display_range: self.display_range.unwrap_or(preset(self.display).1),
            fov: self.fov,
            projection: self.projection,
            view: self.view.clone(),
            luminance_scale: self.luminance_scale,
            bins: self.bins,
            tolerance: self.tolerance,
            ceiling_rule: self.ceiling_rule.map(|r| match r {
                CeilingRuleArg::Strict => CeilingRule::Strict,
                CeilingRuleArg::Paper => CeilingRule::Paper,
            }),
            fovea_deg: self.fovea_deg,
            veil: self.veil.effect(),
            veil_exact: self.veil_exact,
            veil_opening: self.veil_opening,
            veil_norm: self.veil_norm.map(|r| match r {
                VeilNormArg::Centre => VeilNormRule::Centre,
                VeilNormArg::Eq9 => VeilNormRule::Eq9,
            }),
            map_exact: self.map_exact,
            acuity: self.acuity.effect(),
            acuity_exact: self.acuity_exact,
            color: self.color.effect(),
            age: self.age,
            veil_model: match self.veil_model {
                VeilModelArg::Paper => vismatch_pipeline::VeilModel::Paper,
                VeilModelArg::Cie => vismatch_pipeline::VeilModel::Cie,
            },
            pigment: self.pigment,
            ..Config::default()
        };
        config.validate().map_err(|e| e.to_string())?;
        if let Some(v) = &config.view {
            vismatch_pipeline::ViewOptions::parse(v).map_err(|e| format!("--view: {e}"))?;
        }
        Ok(config)
    }
}

impl LowArgs {
    /// Resolve into a configuration; errors are argument errors (exit 1).
    pub(crate) fn resolve(self) -> Result<HiArgs, String> {
        let stdin = self.inputs.iter().any(|p| is_std_stream(p));
        if stdin && (self.inputs.len() > 1 || self.out_dir.is_some()) {
            return Err("standard input (-) is one picture with no name: map it alone with -o \
                        OUTPUT, not among several inputs or with --out-dir"
                .to_string());
        }
        let dest = match (&self.output, &self.out_dir) {
            (Some(_), Some(_)) => return Err("give -o or --out-dir, not both".to_string()),
            (None, None) => return Err("no output: give -o OUTPUT or --out-dir DIR".to_string()),
            (Some(o), None) if self.inputs.len() == 1 && is_std_stream(o) => Dest::Stdout,
            (Some(o), None) if self.inputs.len() == 1 => Dest::File(o.clone()),
            (Some(_), None) => {
                return Err(format!(
                    "{} inputs and one -o: give --out-dir DIR for many pictures",
                    self.inputs.len()
                ))
            }
            (None, Some(d)) => Dest::Dir(d.clone()),
        };
        let format = match (&dest, self.format) {
            (Dest::File(_) | Dest::Stdout, Some(f)) => f.format(),
            (Dest::File(o), None) => format_of(o)?,
            (Dest::Stdout, None) => {
                return Err("-o - writes the picture to standard output: name its format with \
                            --format (png, jpeg, tiff, hdr, exr, pfm)"
                    .to_string())
            }
            (Dest::Dir(_), Some(_)) => {
                return Err("--format names -o's format; --out-dir's outputs take --ext".to_string())
            }
            (Dest::Dir(_), None) => {
                let ext = self.ext.trim_start_matches('.');
                format_of(std::path::Path::new(&format!("x.{ext}")))
                    .map_err(|e| format!("--ext {}", e.trim_start_matches("x.")))?
            }
        };
        if !matches!(dest, Dest::Dir(_)) && (self.sequence || self.reports) {
            let what = if self.sequence { "--sequence maps frames" } else { "--reports writes" };
            return Err(format!("{what} into --out-dir DIR (one picture: -o OUTPUT --json PATH)"));
        }
        let maps = MapPaths {
            visibility: self.visibility.clone(),
            loss: self.visibility_loss.clone(),
            falsecolor: self.falsecolor.clone(),
        };
        for p in maps.each() {
            format_of(p)?;
        }
        if matches!(dest, Dest::Dir(_)) && (self.report.is_some() || self.effect_maps.is_some()) {
            return Err("--report and --effect-maps are for one picture (-o OUTPUT)".to_string());
        }
        if let Some(r) = &self.report {
            if r.extension().is_none_or(|e| !e.eq_ignore_ascii_case("html")) {
                return Err(format!("--report {}: the report is an .html file", r.display()));
            }
        }
        if matches!(dest, Dest::Dir(_)) && maps.each().next().is_some() {
            return Err("--visibility, --visibility-loss and --falsecolor name one file: map one \
                        picture with -o"
                .to_string());
        }
        if matches!(dest, Dest::Dir(_)) && (self.map.is_some() || self.json.is_some()) {
            return Err("--map and --json name one file: with --out-dir use --reports".to_string());
        }
        if !(1..=64).contains(&self.jobs) {
            return Err(format!("invalid jobs {} (expected 1 <= N <= 64)", self.jobs));
        }
        let model = self.temporal.model()?;
        let sequence = self
            .sequence
            .then_some(SequenceOptions { model, history_weight: self.temporal.history_weight });
        if self.adaptation.is_some() && (self.sequence || matches!(dest, Dest::Dir(_))) {
            return Err(
                "--adaptation maps one frame (-o OUTPUT); --sequence computes its own".to_string()
            );
        }
        let mut config = self.op.config()?;
        if let Some(path) = &self.fixations {
            if self.sequence || self.adaptation.is_some() {
                return Err("--fixations share a picture's own histogram: not with --sequence or \
                            --adaptation, whose histograms come from the sequence"
                    .to_string());
            }
            if is_std_stream(path) {
                return Err("--fixations names a file, not standard input (-)".to_string());
            }
            // The share is checked now, with its range; the points come with each picture.
            let share = self.fixation_share.unwrap_or(DEFAULT_FIXATION_SHARE);
            config.fixations = Some(vismatch_pipeline::Fixations { share, points: Vec::new() });
            config.validate().map_err(|e| format!("--fixation-share: {e}"))?;
        }
        let out = self.op.output_display();
        let hdr_signal = out.transfer != vismatch_io::transfer::Transfer::Srgb;
        if hdr_signal && matches!(format, OutputFormat::Jpeg | OutputFormat::Tiff) {
            return Err(format!(
                "--transfer {}: .jpg and .tif have no standard way to mark PQ or HLG (use .png, \
                 16-bit, or .exr)",
                out.transfer.name()
            ));
        }
        // PQ and HLG want 16 bits: 8 would band (PQ's 10-bit minimum already shows it).
        let depth = match (self.depth.as_deref(), hdr_signal) {
            (Some("16"), _) | (None, true) => Some(16),
            (Some(_), _) => Some(8),
            (None, false) => None,
        };
        Ok(HiArgs {
            read: self.input.read_options(),
            inputs: self.inputs,
            dest,
            format,
            config,
            map: self.map,
            json: self.json,
            explain: self.explain,
            depth,
            png_compression: match self.png_compression {
                PngCompressionArg::Fast => PngCompression::Fast,
                PngCompressionArg::Balanced => PngCompression::Balanced,
                PngCompressionArg::Best => PngCompression::Best,
            },
            strict: self.op.strict,
            batch: BatchOptions {
                force: self.force,
                fail_fast: self.fail_fast,
                quiet: self.quiet,
                jobs: self.jobs,
                reports: self.reports,
            },
            sequence,
            adaptation: self.adaptation,
            ext: self.ext.trim_start_matches('.').to_string(),
            maps,
            targets: self.targets,
            fixations: self.fixations.map(|path| FixationsFile { path, positions: Vec::new() }),
            output_display: self.op.output_display(),
            report: self.report,
            effect_maps: self.effect_maps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fov_syntax() {
        assert_eq!(parse_fov("60"), Ok((60.0, None)), "single");
        assert_eq!(parse_fov("360x180"), Ok((360.0, Some(180.0))), "pair");
        assert!(parse_fov("wide").is_err(), "not a number");
    }

    #[test]
    fn resolves_and_validates() {
        let low = LowArgs::parse_from(["vismatch", "in.hdr", "-o", "out.png", "--exposure", "-1"]);
        let hi = low.resolve().unwrap();
        assert!(hi.config.linear, "exposure implies linear");
        let low = LowArgs::parse_from(["vismatch", "in.hdr", "-o", "out.gif"]);
        assert!(low.resolve().unwrap_err().contains("unknown output format"), "bad extension");
        let low =
            LowArgs::parse_from(["vismatch", "in.hdr", "-o", "o.png", "--display-range", "1"]);
        assert!(low.resolve().unwrap_err().contains("expected 1 < range"), "range");
    }

    #[test]
    fn png_compression_option() {
        let hi = |extra: &[&str]| {
            let args = ["vismatch", "in.hdr", "-o", "out.png"].iter().chain(extra);
            LowArgs::parse_from(args).resolve().map(|h| h.png_compression)
        };
        assert_eq!(hi(&[]), Ok(PngCompression::Fast), "default");
        assert_eq!(hi(&["--png-compression", "balanced"]), Ok(PngCompression::Balanced), "mid");
        assert_eq!(hi(&["--png-compression", "best"]), Ok(PngCompression::Best), "best");
        let bad =
            LowArgs::try_parse_from(["vismatch", "i.hdr", "-o", "o.png", "--png-compression", "9"]);
        assert!(bad.is_err(), "unknown level refused");
    }
}
