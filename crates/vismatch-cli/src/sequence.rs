//! A sequence on a render farm (docs/sequences.md): three steps any scheduler can run, whose
//! result is byte-identical to `vismatch --sequence` in one process.
//!
//! 1. `vismatch histogram IN -o F.json [options]`, per frame, in parallel: what the frame's
//!    adaptation measures (the paper mode: its foveal levels with the veil; the pcond mode:
//!    ran2tiff's log luminances).
//! 2. `vismatch smooth F1.json F2.json ... --out-dir S [--fps F]`, once, in frame order: each
//!    frame's adaptation state, written to `S/<stem>.json`. Milliseconds a frame.
//! 3. `vismatch IN -o OUT --adaptation S/<stem>.json [options]`, per frame, in parallel.
//!
//! Steps 1 and 3 must be given the same operator options. The files are JSON; numbers are
//! written in the shortest form that reads back to the same bits.

use crate::args::{InputArgs, OperatorArgs, TemporalArgs};
use crate::{chain, check_output_dir, ensure_dir, read_input, write_atomic, Failure};
use clap::Parser;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use vismatch_pipeline::temporal::{
    ran2tiff_measure, AdaptationStart, Adapter, FovealLevels, FrameState, MovingHistogram,
    SequenceHistogram, TemporalModel,
};
use vismatch_pipeline::{measure_levels, AdaptFn, Compat, Config};

/// The `format` field of every adaptation file.
const FORMAT: &str = "vismatch-adaptation";
/// The version of the files' layout.
const VERSION: u32 = 1;

/// What a file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Kind {
    /// One frame's measurement (`vismatch histogram`).
    Measure,
    /// One frame's adaptation state (`vismatch smooth`).
    State,
}

/// An adaptation file: a measurement or a state, of either rule set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct AdaptationFile {
    /// Always [`FORMAT`].
    format: String,
    /// Always [`VERSION`].
    version: u32,
    /// Measurement or state.
    kind: Kind,
    /// The rule set it was measured under.
    compat: Compat,
    /// The picture's file stem (the state's file name is `<stem>.json`).
    stem: String,
    /// A state's frame number in the sequence `smooth` was given, from 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    frame: Option<usize>,
    /// A state's note for the frame's report.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    note: Option<String>,
    /// The paper mode: the foveal levels (measured, or the state's), cd/m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    levels: Option<FovealLevels>,
    /// The paper mode's state: the adaptation histogram on fixed bins.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sequence_histogram: Option<SequenceHistogram>,
    /// The pcond mode's measurement: ran2tiff's log10 luminances.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    log10_luminances: Option<Vec<f64>>,
    /// The pcond mode's state: the moving histogram, `[log10 cd/m², count]` rows (pcond `-I`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    histogram: Option<Vec<[f64; 2]>>,
}

impl AdaptationFile {
    fn new(kind: Kind, compat: Compat, stem: String) -> Self {
        AdaptationFile {
            format: FORMAT.to_string(),
            version: VERSION,
            kind,
            compat,
            stem,
            frame: None,
            note: None,
            levels: None,
            sequence_histogram: None,
            log10_luminances: None,
            histogram: None,
        }
    }

    /// A state for frame `frame` of the paper mode.
    pub(crate) fn paper_state(
        stem: String,
        frame: usize,
        state: FrameState,
        start: AdaptationStart,
        model: &TemporalModel,
    ) -> Self {
        let mut f = AdaptationFile::new(Kind::State, Compat::Paper, stem);
        f.frame = Some(frame);
        f.note = Some(paper_note(start, model));
        f.levels = Some(state.levels);
        f.sequence_histogram = Some(state.histogram);
        f
    }

    /// Checks the file's header, kind and contents against what the reader expects.
    fn check(&self, path: &Path, kind: Kind) -> Result<(), Failure> {
        let bad = |why: String| Failure::Input(format!("{}: {why}", path.display()));
        if self.format != FORMAT || self.version != VERSION {
            return Err(bad(format!(
                "not a {FORMAT} file of version {VERSION} (format {:?}, version {})",
                self.format, self.version
            )));
        }
        if self.kind != kind {
            let (want, got) = (kind_name(kind), kind_name(self.kind));
            return Err(bad(format!("is a {got}, expected a {want}")));
        }
        match (self.compat, kind) {
            (Compat::Paper, _) => {
                let levels = self.levels.as_ref().ok_or_else(|| bad("no levels".to_string()))?;
                levels.validate().map_err(bad)?;
                if kind == Kind::State {
                    let h = self.sequence_histogram.as_ref();
                    h.ok_or_else(|| bad("no sequence_histogram".to_string()))?
                        .validate()
                        .map_err(bad)?;
                }
            }
            (Compat::Pcond, Kind::Measure) => {
                let v = self.log10_luminances.as_ref();
                let v = v.ok_or_else(|| bad("no log10_luminances".to_string()))?;
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(bad("a log10 luminance is not finite".to_string()));
                }
            }
            (Compat::Pcond, Kind::State) => {
                let h = self.histogram.as_ref().ok_or_else(|| bad("no histogram".to_string()))?;
                if h.len() < 2 || h.iter().flatten().any(|x| !x.is_finite()) {
                    return Err(bad("the histogram needs two or more finite rows".to_string()));
                }
            }
        }
        Ok(())
    }

    /// What a state does to a run: the paper mode's levels through the returned function, the
    /// pcond mode's histogram set in `config` (then `None`). A state of the other rule set is
    /// an error.
    pub(crate) fn follow(
        &self,
        config: &mut Config,
    ) -> Result<Option<Box<AdaptFn<'static>>>, Failure> {
        if self.compat != config.compat {
            return Err(Failure::Usage(format!(
                "the adaptation state is of the {} rules, the run of the {} rules (give the \
                 same --compat to every step)",
                compat_name(self.compat),
                compat_name(config.compat)
            )));
        }
        match (&self.levels, &self.sequence_histogram, &self.histogram) {
            (Some(levels), Some(histogram), _) => {
                let state = FrameState { levels: levels.clone(), histogram: histogram.clone() };
                let note = self.note.clone().unwrap_or_default();
                Ok(Some(Box::new(move |_: &FovealLevels| Ok((state.clone(), note.clone())))))
            }
            (_, _, Some(_)) => {
                config.precomputed_histogram = histogram_rows(self);
                Ok(None)
            }
            _ => Err(Failure::Input("the adaptation state holds nothing".to_string())),
        }
    }
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Measure => "measurement (vismatch histogram)",
        Kind::State => "state (vismatch smooth)",
    }
}

fn compat_name(c: Compat) -> &'static str {
    match c {
        Compat::Paper => "paper",
        Compat::Pcond => "pcond",
    }
}

/// The report's note on a paper-mode frame's state.
pub(crate) fn paper_note(start: AdaptationStart, m: &TemporalModel) -> String {
    match start {
        AdaptationStart::Adapted => {
            "the sequence's first frame (or a new view): adapted to itself".to_string()
        }
        AdaptationStart::Followed => format!(
            "followed from the previous frame ({} frames/s, cone τ {} s, rod τ {} s)",
            m.fps, m.tau_cone, m.tau_rod
        ),
    }
}

/// The file stem of a picture, as the outputs and states are named.
pub(crate) fn stem_of(path: &Path) -> String {
    path.file_stem().map_or_else(|| "frame".to_string(), |s| s.to_string_lossy().into_owned())
}

/// What a frame measures for its sequence under `config`'s rules.
pub(crate) fn measure(
    input: &Path,
    read: &vismatch_io::ReadOptions,
    config: &Config,
) -> Result<AdaptationFile, Failure> {
    let pic = read_input(input, read)?;
    let mut f = AdaptationFile::new(Kind::Measure, config.compat, stem_of(input));
    match config.compat {
        Compat::Paper => {
            let levels = measure_levels(pic, config).map_err(|e| match e {
                vismatch_pipeline::PipelineError::Config(_) => Failure::Usage(chain(&e)),
                _ => Failure::Input(format!("{}: {}", input.display(), chain(&e))),
            })?;
            f.levels = Some(levels);
        }
        Compat::Pcond => f.log10_luminances = Some(ran2tiff_measure(&pic, config)),
    }
    Ok(f)
}

/// The pcond mode's states of measurements `frames` (in order): ran2tiff's moving histogram.
pub(crate) fn pcond_states(
    frames: &[&AdaptationFile],
    weight: f64,
) -> Result<Vec<AdaptationFile>, Failure> {
    let samples: Vec<Vec<f64>> =
        frames.iter().map(|f| f.log10_luminances.clone().unwrap_or_default()).collect();
    let mh = MovingHistogram { weight, ..MovingHistogram::default() };
    let hists = mh.histograms(&samples).map_err(|e| Failure::Input(chain(&e)))?;
    Ok(frames
        .iter()
        .zip(hists)
        .enumerate()
        .map(|(i, (m, h))| {
            let mut f = AdaptationFile::new(Kind::State, Compat::Pcond, m.stem.clone());
            f.frame = Some(i);
            f.note = Some(format!("ran2tiff's moving histogram, previous frames' weight {weight}"));
            f.histogram = Some(h.into_iter().map(|(l, c)| [l, c]).collect());
            f
        })
        .collect())
}

/// The precomputed-histogram rows of a pcond-mode state.
pub(crate) fn histogram_rows(state: &AdaptationFile) -> Option<Vec<(f64, f64)>> {
    state.histogram.as_ref().map(|h| h.iter().map(|r| (r[0], r[1])).collect())
}

/// Reads an adaptation file of `kind`, naming the file in any error.
fn read_file(path: &Path, kind: Kind) -> Result<AdaptationFile, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Input(format!("{}: cannot read: {e}", path.display())))?;
    let file: AdaptationFile = serde_json::from_str(&text)
        .map_err(|e| Failure::Input(format!("{}: not an adaptation file: {e}", path.display())))?;
    file.check(path, kind)?;
    Ok(file)
}

/// Reads a state for `--adaptation`.
pub(crate) fn read_state(path: &Path) -> Result<AdaptationFile, Failure> {
    read_file(path, Kind::State)
}

/// Writes an adaptation file atomically.
pub(crate) fn write_file(path: &Path, file: &AdaptationFile) -> Result<(), Failure> {
    let text = serde_json::to_string(file)
        .map_err(|e| Failure::Output(format!("{}: {e}", path.display())))?;
    write_atomic(path, &(text + "\n"))
}

/// `vismatch histogram`: one frame's measurement for its sequence.
#[derive(Debug, Parser)]
#[command(name = "vismatch histogram", version, max_term_width = 100)]
pub(crate) struct HistogramArgs {
    /// The frame.
    input: PathBuf,
    /// The measurement, JSON (`vismatch smooth` reads it).
    #[arg(short, long, value_name = "F.json")]
    output: PathBuf,
    #[command(flatten)]
    input_args: InputArgs,
    #[command(flatten)]
    op: OperatorArgs,
}

/// `vismatch smooth`: each frame's adaptation state from the measurements of a sequence.
#[derive(Debug, Parser)]
#[command(name = "vismatch smooth", version, max_term_width = 100)]
pub(crate) struct SmoothArgs {
    /// The frames' measurements, in frame order.
    #[arg(required = true, num_args = 1..)]
    measurements: Vec<PathBuf>,
    /// Where each frame's state goes, as DIR/<stem>.json (made when missing).
    #[arg(long, value_name = "DIR")]
    out_dir: PathBuf,
    #[command(flatten)]
    temporal: TemporalArgs,
}

/// Parses a subcommand's arguments; help and version print and succeed.
fn parse<P: Parser>(name: &str, argv: &[OsString]) -> Result<Option<P>, Failure> {
    match P::try_parse_from(argv) {
        Ok(a) => Ok(Some(a)),
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return Ok(None);
            }
            let first = crate::one_line(&e.to_string());
            Err(Failure::Usage(format!("{first} (see vismatch {name} --help)")))
        }
    }
}

fn sub_name(argv: &[OsString]) -> String {
    argv.get(1).map_or_else(String::new, |a| a.to_string_lossy().into_owned())
}

/// `vismatch histogram ...` and `vismatch smooth ...` (`argv[1]` names which).
pub(crate) fn main(argv: &[OsString]) -> Result<(), Failure> {
    // clap names the program from the first argument: "vismatch histogram".
    let name = sub_name(argv);
    let mut args = vec![OsString::from(format!("vismatch {name}"))];
    args.extend(argv.iter().skip(2).cloned());
    if argv.get(1).is_some_and(|a| a == "histogram") {
        let Some(a) = parse::<HistogramArgs>(&name, &args)? else { return Ok(()) };
        let config = a.op.config().map_err(Failure::Usage)?;
        if crate::args::is_std_stream(&a.input) {
            return Err(Failure::Usage(
                "vismatch histogram names a frame by its file's stem: standard input (-) has none"
                    .to_string(),
            ));
        }
        check_output_dir(&a.output)?;
        let f = measure(&a.input, &a.input_args.read_options(), &config)?;
        return write_file(&a.output, &f);
    }
    let Some(a) = parse::<SmoothArgs>(&name, &args)? else { return Ok(()) };
    let model = a.temporal.model().map_err(Failure::Usage)?;
    let files: Vec<AdaptationFile> =
        a.measurements.iter().map(|p| read_file(p, Kind::Measure)).collect::<Result<_, _>>()?;
    let mut seen = std::collections::HashMap::new();
    for (f, p) in files.iter().zip(&a.measurements) {
        if let Some(other) = seen.insert(f.stem.clone(), p) {
            return Err(Failure::Usage(format!(
                "{} and {} are both frame '{}': their states would share a file",
                other.display(),
                p.display(),
                f.stem
            )));
        }
        if f.compat != files[0].compat {
            return Err(Failure::Input(format!(
                "{}: measured under the {} rules, {} under the {}",
                p.display(),
                compat_name(f.compat),
                a.measurements[0].display(),
                compat_name(files[0].compat)
            )));
        }
    }
    let states = match files[0].compat {
        Compat::Paper => {
            // The histogram's floor is the rule set's, which the measurements record.
            let config = Config { compat: Compat::Paper, ..Config::default() };
            let mut adapter =
                Adapter::for_config(model, &config).map_err(|e| Failure::Usage(chain(&e)))?;
            files
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let levels = f.levels.as_ref().expect("checked when read");
                    let (state, start) = adapter.next(levels);
                    AdaptationFile::paper_state(f.stem.clone(), i, state, start, &model)
                })
                .collect()
        }
        Compat::Pcond => {
            let refs: Vec<&AdaptationFile> = files.iter().collect();
            pcond_states(&refs, a.temporal.history_weight)?
        }
    };
    ensure_dir(&a.out_dir)?;
    for s in &states {
        write_file(&a.out_dir.join(format!("{}.json", s.stem)), s)?;
    }
    Ok(())
}
