//! `vismatch`: the thin command-line front end of the vismatch pipeline.
//!
//! A library so the `vismatch` package's binary is one line and its
//! integration tests can run the real executable.
//!
//! Exit codes: 0 success; 1 bad arguments; 2 unreadable, corrupt or
//! unsupported input; 3 output could not be written. Errors are one line on
//! stderr: `vismatch: error: <file>: <what>`.

mod args;
mod batch;
mod generate;
mod pcond;
mod sequence;

use args::{Dest, HiArgs, LowArgs};
use clap::Parser;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use vismatch_io::{
    read_picture_from, read_stream, write_file_atomically, write_picture, write_picture_to,
    OutputFormat, PictureInfo, ReadOptions, WriteOptions,
};
use vismatch_pipeline::falsecolor::{self, LogScale};
use vismatch_pipeline::visibility::{NamedRect, VisibilityMaps};
use vismatch_pipeline::{
    report::ms_since, run_adapted, Adaptation, PipelineError, RunOptions, Target,
};

/// A failure, already sorted by exit code.
#[derive(Debug)]
pub(crate) enum Failure {
    /// Exit 1.
    Usage(String),
    /// Exit 2: the input.
    Input(String),
    /// Exit 3: an output.
    Output(String),
    /// Already reported on stderr (a run of many pictures): this exit code alone.
    Reported(u8),
}

impl Failure {
    fn code(&self) -> u8 {
        match self {
            Failure::Usage(_) => 1,
            Failure::Input(_) => 2,
            Failure::Output(_) => 3,
            Failure::Reported(c) => *c,
        }
    }
    fn message(&self) -> &str {
        match self {
            Failure::Usage(m) | Failure::Input(m) | Failure::Output(m) => m,
            Failure::Reported(_) => "",
        }
    }
}

use vismatch_core::error_chain as chain;

/// A clap error folded to one line with its facts: the first paragraph (the message and, for a
/// missing argument, the arguments it names), without clap's `error: ` prefix and usage.
pub(crate) fn one_line(text: &str) -> String {
    let paragraph: Vec<&str> =
        text.lines().take_while(|l| !l.trim().is_empty()).map(str::trim).collect();
    let joined = paragraph.join(" ");
    let joined = joined.strip_prefix("error: ").unwrap_or(&joined).to_string();
    if joined.is_empty() {
        "bad arguments".to_string()
    } else {
        joined
    }
}

/// Parse the process's arguments, run, and return the exit code.
pub fn main() -> ExitCode {
    run(std::env::args_os())
}

/// Run `vismatch` with the given arguments (the first is the program name)
/// and return its exit code, as the binary would.
///
/// ```
/// use std::process::ExitCode;
/// // Bad arguments exit 1 with a one-line message on stderr.
/// assert_eq!(vismatch_cli::run(["vismatch", "in.hdr", "-o", "out.gif"]), ExitCode::from(1));
/// // A missing input exits 2.
/// assert_eq!(vismatch_cli::run(["vismatch", "no-such.hdr", "-o", "out.png"]), ExitCode::from(2));
/// ```
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    // `vismatch pcond ...`: pcond's own syntax (see the `pcond` module).
    let argv: Vec<std::ffi::OsString> = args.into_iter().map(Into::into).collect();
    if argv.get(1).is_some_and(|a| a == "pcond") {
        return pcond::main(&argv[2..]);
    }
    // The render-farm steps of a sequence (docs/sequences.md).
    if argv.get(1).is_some_and(|a| a == "histogram" || a == "smooth") {
        return finish(sequence::main(&argv));
    }
    // Shell completions and the man page, from the argument definitions.
    if argv.get(1).is_some_and(|a| a == "completions") {
        return finish(generate::completions(&argv));
    }
    if argv.get(1).is_some_and(|a| a == "man") {
        return finish(generate::man(&argv));
    }
    let command_line = argv.iter().map(|a| a.to_string_lossy()).collect::<Vec<_>>().join(" ");
    let low = match LowArgs::try_parse_from(&argv) {
        Ok(a) => a,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            eprintln!("vismatch: error: {} (see vismatch --help)", one_line(&e.to_string()));
            return ExitCode::from(1);
        }
    };
    finish(low.resolve().map_err(Failure::Usage).and_then(|hi| execute(&hi, &command_line)))
}

/// Where both front ends end: a failure becomes its one-line message on stderr and its exit
/// code.
fn finish(result: Result<(), Failure>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !matches!(f, Failure::Reported(_)) {
                eprintln!("vismatch: error: {}", f.message());
            }
            ExitCode::from(f.code())
        }
    }
}

/// Check that an output's directory exists before doing any work.
fn check_output_dir(path: &Path) -> Result<(), Failure> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(Failure::Output(format!(
            "{}: cannot write: directory {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(Failure::Output(format!("{}: cannot write: is a directory", path.display())));
    }
    // A directory that exists but takes no new file (read-only, /proc, no permission) must
    // fail here, before any work and before another output is replaced: `--json /proc/r.json`
    // is an output error before the picture is written, not after. Devices and pipes are
    // written in place, so only their own openability matters.
    let in_place = std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
    if !in_place {
        tempfile::Builder::new().prefix(".vismatch-").tempfile_in(dir).map_err(|e| {
            // The OS's words without the probe's random file name.
            let text = e.to_string();
            let why = text.split(" at path ").next().unwrap_or(&text);
            Failure::Output(format!("{}: cannot write in {}: {why}", path.display(), dir.display()))
        })?;
    }
    Ok(())
}

/// Make an output folder and its parents when missing (`--out-dir`, `vismatch smooth
/// --out-dir`, `--effect-maps`), before anything is written into it. A file in the way, or a
/// folder that cannot be made (permission, read-only file system), is an output error that
/// names it.
pub(crate) fn ensure_dir(dir: &Path) -> Result<(), Failure> {
    // The nearest part of the path that exists must be a folder: a file there is named as
    // what is in the way, not reported as the OS's "Not a directory" for the whole path.
    if let Some(existing) = dir.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists()) {
        if !existing.is_dir() {
            return Err(Failure::Output(format!(
                "{}: exists and is not a directory",
                existing.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        Failure::Output(format!("{}: cannot create the directory: {e}", dir.display()))
    })
}

/// Write text to `path` atomically ([`vismatch_io::write_file_atomically`]: beside it, then
/// renamed into place), so a failure never leaves a partial or clobbered file.
fn write_atomic(path: &Path, text: &str) -> Result<(), Failure> {
    write_file_atomically(path, text.as_bytes())
        .map_err(|e| Failure::Output(format!("{}: {}", path.display(), chain(&e))))
}

/// The RADIANCE header lines both front ends give their output after `#?RADIANCE` (the writer
/// adds `FORMAT=`): the input's own lines, its `PIXASPECT=` when `keep_pixel_aspect` (pcond
/// keeps it; `vismatch` has never written it) and it is not 1, its `VIEW=`, then the command
/// line. `vismatch pcond` appends its `PRIMARIES=` and `EXPOSURE=` lines after these.
fn header_lines(input: &PictureInfo, keep_pixel_aspect: bool, command_line: String) -> Vec<String> {
    let mut header = input.other_lines.clone();
    if keep_pixel_aspect && input.pixel_aspect != 1.0 {
        header.push(format!("PIXASPECT= {}", input.pixel_aspect));
    }
    if let Some(v) = &input.view {
        header.push(format!("VIEW= {v}"));
    }
    header.push(command_line);
    header
}

/// Writes the `--map` (`-x`) table: a line `Lw Ld` in cd/m² per histogram bin centre, as
/// pcond's `-x` writes it.
fn write_mapping(path: &Path, mapping: &[[f64; 2]]) -> Result<(), Failure> {
    let text: String =
        mapping.iter().map(|[w, d]| format!("{} {}\n", c_exp(*w), c_exp(*d))).collect();
    write_atomic(path, &text)
}

/// `v` as C's `%e` prints it (`2.030610e+00`, `1.000000e-07`): what pcond's `-x` writes, so
/// that scripts diffing mapping files see the same text. Rust's `{:e}` writes `2.030610e0`.
fn c_exp(v: f64) -> String {
    let s = format!("{v:.6e}");
    match s.split_once('e') {
        Some((mantissa, exp)) => match exp.parse::<i32>() {
            Ok(e) => format!("{mantissa}e{}{:02}", if e < 0 { '-' } else { '+' }, e.unsigned_abs()),
            Err(_) => s.clone(),
        },
        None => s, // inf, NaN
    }
}

/// Reads a `--targets` file: a JSON list of `{"name", "rect": [x, y, width, height]}`.
fn read_targets(path: &Path) -> Result<Vec<NamedRect>, Failure> {
    let bad = |why: String| Failure::Input(format!("{}: {why}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let targets: Vec<NamedRect> = serde_json::from_str(&text)
        .map_err(|e| bad(format!("not a list of {{\"name\", \"rect\": [x, y, w, h]}}: {e}")))?;
    if let Some(t) = targets.iter().find(|t| t.rect[2] == 0 || t.rect[3] == 0) {
        return Err(bad(format!("target '{}' has an empty rectangle", t.name)));
    }
    Ok(targets)
}

/// Most bytes of text read from a fixations file or from standard input (`vismatch pcond -i`,
/// `-I`): 64 MiB, millions of points, and no more memory whatever the file's size.
pub(crate) const MAX_TEXT_BYTES: u64 = 64 << 20;

/// At most [`MAX_TEXT_BYTES`] of UTF-8 text from `source`, or what is wrong with it.
pub(crate) fn read_text(source: impl std::io::Read) -> Result<String, String> {
    use std::io::Read;
    let mut buf = Vec::new();
    source.take(MAX_TEXT_BYTES + 1).read_to_end(&mut buf).map_err(|e| e.to_string())?;
    if buf.len() as u64 > MAX_TEXT_BYTES {
        return Err(format!("more than {MAX_TEXT_BYTES} bytes"));
    }
    String::from_utf8(buf).map_err(|_| "not text".to_string())
}

/// Reads a `--fixations` file and checks its syntax ([`vismatch_pipeline::Fixations::parse_positions`],
/// the parser of `vismatch pcond -i` too): its `x y` positions, or the input error naming the
/// file (and the line).
fn read_fixations(path: &Path) -> Result<Vec<(i64, i64)>, Failure> {
    let bad = |why: String| Failure::Input(format!("{}: {why}", path.display()));
    let file = std::fs::File::open(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let text = read_text(file)
        .map_err(|e| bad(format!("{e} (expected x y pixel positions, one a line)")))?;
    vismatch_pipeline::Fixations::parse_positions(&text).map_err(|e| bad(e.to_string()))
}

/// `config` with the `--fixations` of `hi` placed in a `width` × `height` picture (those
/// outside dropped); `config` itself without them. A file with no point inside the picture
/// leaves the picture's histogram alone, with a warning that names it.
fn with_fixations(
    hi: &HiArgs,
    config: &vismatch_pipeline::Config,
    (width, height): (usize, usize),
    input: &str,
) -> Option<vismatch_pipeline::Config> {
    let file = hi.fixations.as_ref()?;
    let mut config = config.clone();
    let points = vismatch_pipeline::Fixations::in_picture(&file.positions, width, height);
    if points.is_empty() {
        eprintln!(
            "vismatch: warning: {input}: none of the {} fixations of {} is inside the {width}x\
             {height} picture: its histogram alone",
            file.positions.len(),
            file.path.display()
        );
    }
    if let Some(f) = &mut config.fixations {
        f.points = points;
    }
    Some(config)
}

/// The configuration with the visibility analysis `hi` asks for.
fn with_visibility(hi: &HiArgs) -> Result<vismatch_pipeline::Config, Failure> {
    let mut config = hi.config.clone();
    config.visibility.maps = hi.maps.each().next().is_some();
    if let Some(t) = &hi.targets {
        config.visibility.targets = read_targets(t)?;
    }
    Ok(config)
}

fn execute(hi: &HiArgs, command_line: &str) -> Result<(), Failure> {
    let config = with_visibility(hi)?;
    // The fixations' syntax is checked before any work; their points are placed in each
    // picture once it is read (`render`).
    let fixations = match &hi.fixations {
        Some(f) => {
            Some(args::FixationsFile { path: f.path.clone(), positions: read_fixations(&f.path)? })
        }
        None => None,
    };
    let hi = &HiArgs { config, fixations, ..hi.clone() };
    match &hi.dest {
        Dest::Dir(dir) => batch::run(hi, dir, command_line),
        Dest::File(_) | Dest::Stdout => {
            let input = &hi.inputs[0];
            let output = match &hi.dest {
                Dest::File(o) => Some(o.as_path()),
                _ => None,
            };
            let frame = Frame { input, output, json: hi.json.as_deref(), map: hi.map.as_deref() };
            let outputs = output.into_iter().chain(hi.map.as_deref()).chain(hi.json.as_deref());
            for p in outputs.chain(hi.maps.each().map(PathBuf::as_path)) {
                check_output_dir(p)?;
            }
            if let Some(dir) = &hi.effect_maps {
                ensure_dir(dir)?;
            }
            if output.is_none() && std::io::stdout().is_terminal() {
                return Err(Failure::Output(
                    "<stdout>: is a terminal; send the picture to a file or a pipe".to_string(),
                ));
            }
            match &hi.adaptation {
                None => render(hi, &frame, &hi.config, Adaptation::Own, command_line),
                Some(state) => {
                    let state = sequence::read_state(state)?;
                    let mut config = hi.config.clone();
                    let mut follow = state.follow(&mut config)?;
                    let adaptation = match &mut follow {
                        Some(f) => Adaptation::Follow(&mut **f),
                        None => Adaptation::Own,
                    };
                    render(hi, &frame, &config, adaptation, command_line)
                }
            }
        }
    }
}

/// One picture's files.
pub(crate) struct Frame<'a> {
    /// The input; `-` is standard input.
    pub(crate) input: &'a Path,
    /// The output picture; `None` is standard output.
    pub(crate) output: Option<&'a Path>,
    pub(crate) json: Option<&'a Path>,
    pub(crate) map: Option<&'a Path>,
}

/// How a file is named in messages and reports: `<stdin>` for `-`.
pub(crate) fn shown(path: &Path) -> String {
    if args::is_std_stream(path) {
        "<stdin>".to_string()
    } else {
        path.display().to_string()
    }
}

/// Reads a picture from a file or, for `-`, from standard input (held whole in memory, within
/// the read limits: an OpenEXR reader seeks), naming the source in the error.
pub(crate) fn read_input(
    input: &Path,
    opts: &ReadOptions,
) -> Result<vismatch_io::HdrPicture, Failure> {
    let read = if args::is_std_stream(input) {
        read_stream(std::io::stdin().lock(), &opts.limits)
            .and_then(|bytes| read_picture_from(std::io::Cursor::new(bytes), opts))
    } else {
        std::fs::File::open(input).map_err(Into::into).and_then(|f| {
            // A large buffer: the RADIANCE reader takes its scanlines a buffer at a time.
            read_picture_from(std::io::BufReader::with_capacity(1 << 20, f), opts)
        })
    };
    read.map_err(|e| Failure::Input(format!("{}: {}", shown(input), chain(&e))))
}

/// Whether `e` or any of its causes is a closed pipe (the reader of standard output stopped
/// early, as `| head` does): like a filter that SIGPIPE ends, stop quietly.
pub(crate) fn broken_pipe(e: &(dyn std::error::Error + 'static)) -> bool {
    std::iter::successors(Some(e), |e| e.source()).any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Maps one picture to its output (and its `--map` and `--json` files) with `config`, its
/// adaptation levels from `adaptation`.
pub(crate) fn render(
    hi: &HiArgs,
    frame: &Frame<'_>,
    config: &vismatch_pipeline::Config,
    adaptation: Adaptation<'_>,
    command_line: &str,
) -> Result<(), Failure> {
    let start = Instant::now();
    let t = Instant::now();
    let input = shown(frame.input);
    let pic = read_input(frame.input, &hi.read)?;
    let read_ms = ms_since(t);
    let placed = with_fixations(hi, config, (pic.width(), pic.height()), &input);
    let config = placed.as_ref().unwrap_or(config);
    // The report's input preview, before the run maps the pixels in place.
    let preview = hi.report.as_ref().map(|_| vismatch_report::shrink(pic.pixels.view()));
    let spinner = Spinner::start(&input, hi.batch.quiet || matches!(hi.dest, Dest::Dir(_)));
    let header = header_lines(&pic.info, false, command_line.replace(['\n', '\r'], " "));
    let out = hi.output_display;
    let target = match (hi.format.is_hdr(), out.primaries == vismatch_io::Primaries::SRGB) {
        (true, _) => Target::Native,
        (false, true) => Target::Srgb,
        (false, false) => Target::Display(out.primaries),
    };
    let opts = RunOptions { strict: hi.strict };
    let rendered = run_adapted(pic, config, target, opts, adaptation).map_err(|e| match e {
        PipelineError::Config(_) => Failure::Usage(chain(&e)),
        _ => Failure::Input(format!("{input}: {}", chain(&e))),
    });
    spinner.stop();
    let mut rendered = rendered?;
    // A panorama without view information is mapped as a 40° view: say so where it is seen.
    let i = &rendered.report.input;
    let wide = i.height > 0 && (i.width as f64 / i.height as f64 - 2.0).abs() < 0.02;
    if wide && i.view_source == vismatch_pipeline::view::ViewSource::Default40 {
        eprintln!(
            "vismatch: warning: {input}: a 2:1 picture with no view: mapped as a 40° \
             perspective view (pcond's rule); for a panorama give --projection equirect"
        );
    }
    let opts = WriteOptions {
        depth: hi.depth,
        png_compression: hi.png_compression,
        header_lines: header,
        primaries: (hi.format == OutputFormat::Radiance || hi.format == OutputFormat::Exr)
            .then_some(rendered.primaries),
        hdr: hdr_signal(hi, config),
        ..WriteOptions::default()
    };
    let t = Instant::now();
    match frame.output {
        Some(path) => write_picture(path, rendered.pixels.view(), hi.format, &opts)
            .map_err(|e| Failure::Output(format!("{}: {}", path.display(), chain(&e))))?,
        None => match write_picture_to(
            std::io::stdout().lock(),
            rendered.pixels.view(),
            hi.format,
            &opts,
        ) {
            Ok(()) => {}
            // Nobody reads the picture any more: nothing else is worth writing.
            Err(e) if broken_pipe(&e) => return Ok(()),
            Err(e) => return Err(Failure::Output(format!("<stdout>: {}", chain(&e)))),
        },
    }
    let report = &mut rendered.report;
    report.timings_ms.read = Some(read_ms);
    report.timings_ms.write = Some(ms_since(t));
    report.input.path = input;
    report.run.command_line = command_line.replace(['\n', '\r'], " ");
    if let Some(m) = frame.map {
        write_mapping(m, &report.mapping)?;
    }
    report.timings_ms.total = Some(ms_since(start));
    if let Some(dir) = &hi.effect_maps {
        write_effect_maps(dir, &rendered.insight.maps)?;
    }
    if let (Some(path), Some(preview)) = (&hi.report, &preview) {
        write_report(path, frame, &rendered, preview)?;
    }
    let report = &rendered.report;
    if hi.explain {
        for line in report.explain() {
            eprintln!("vismatch: {line}");
        }
    }
    if let Some(maps) = &rendered.visibility {
        write_maps(hi, maps)?;
    }
    if let Some(j) = frame.json {
        let text = serde_json::to_string_pretty(report)
            .map_err(|e| Failure::Output(format!("{}: {e}", j.display())))?;
        write_atomic(j, &(text + "\n"))?;
    }
    Ok(())
}

/// The HDR signal of `hi`'s 8/16-bit output (PQ, HLG, or sRGB in wide primaries), with the
/// display `config` maps to; for OpenEXR the display's white (its `whiteLuminance`).
fn hdr_signal(
    hi: &HiArgs,
    config: &vismatch_pipeline::Config,
) -> Option<vismatch_io::transfer::HdrSignal> {
    let out = hi.output_display;
    let wide = out.transfer != vismatch_io::transfer::Transfer::Srgb
        || out.primaries != vismatch_io::Primaries::SRGB;
    wide.then(|| vismatch_io::transfer::HdrSignal {
        transfer: out.transfer,
        peak: config.display_max,
        black: config.display_max / config.display_range,
        primaries: out.primaries,
        luminance: vismatch_pipeline::display::luminance_weights(out.primaries)
            .unwrap_or([0.2627, 0.6780, 0.0593]),
    })
}

/// Writes the visibility maps `hi` names: false colour with a legend for 8/16-bit formats, the
/// numbers (the same value in each channel) for floating-point ones.
fn write_maps(hi: &HiArgs, maps: &VisibilityMaps) -> Result<(), Failure> {
    let loss;
    let each: [(&Option<std::path::PathBuf>, &[f32], LogScale); 3] = [
        (&hi.maps.visibility, &maps.scene_jnd, jnd_scale()),
        (
            &hi.maps.loss,
            {
                loss = maps.loss();
                &loss
            },
            jnd_scale(),
        ),
        (&hi.maps.falsecolor, &maps.luminance, LogScale::fitting(&maps.luminance, 4.0, "cd/m2")),
    ];
    for (path, values, scale) in each {
        let Some(path) = path else { continue };
        let format = args::format_of(path).map_err(Failure::Usage)?;
        let (w, h) = (maps.width, maps.height);
        let pixels = if format.is_hdr() {
            ndarray::Array3::from_shape_fn((h, w, 3), |(y, x, _)| values[y * w + x])
        } else {
            falsecolor::to_linear(&falsecolor::render(values, w, h, &scale))
        };
        write_picture(path, pixels.view(), format, &WriteOptions::default())
            .map_err(|e| Failure::Output(format!("{}: {}", path.display(), chain(&e))))?;
    }
    Ok(())
}

/// The JND maps' scale: 0.1 to 100 JNDs (below a tenth of a JND is invisible, above a hundred
/// plain to anyone).
fn jnd_scale() -> LogScale {
    LogScale { top: 2.0, decades: 3.0, steps: 6, unit: "JND".to_string() }
}

/// A spinner on stderr for a run that takes more than a second (hidden when stderr is not a
/// terminal, and for `--quiet` or a run of many pictures, which has its own bar).
struct Spinner {
    done: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Spinner {
    fn start(what: &str, quiet: bool) -> Self {
        use std::sync::atomic::{AtomicBool, Ordering};
        let done = std::sync::Arc::new(AtomicBool::new(false));
        let thread = (!quiet).then(|| {
            let (done, what) = (std::sync::Arc::clone(&done), what.to_string());
            std::thread::spawn(move || {
                let started = Instant::now();
                while started.elapsed() < std::time::Duration::from_secs(1) {
                    if done.load(Ordering::SeqCst) {
                        return;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(20));
                }
                let target = indicatif::ProgressDrawTarget::stderr();
                let bar = indicatif::ProgressBar::with_draw_target(None, target);
                if let Ok(style) =
                    indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed}")
                {
                    bar.set_style(style);
                }
                bar.set_message(format!("mapping {what}"));
                while !done.load(Ordering::SeqCst) {
                    bar.tick();
                    std::thread::sleep(std::time::Duration::from_millis(100));
                }
                bar.finish_and_clear();
            })
        });
        Spinner { done, thread }
    }

    fn stop(self) {
        self.done.store(true, std::sync::atomic::Ordering::SeqCst);
        if let Some(t) = self.thread {
            let _ = t.join();
        }
    }
}

/// Writes the effects' maps into `dir`: `<name>.pfm` (the numbers on the foveal grid, the same
/// value in each channel) and `<name>.png` (false colour with a legend).
fn write_effect_maps(
    dir: &Path,
    m: &vismatch_pipeline::insight::EffectMaps,
) -> Result<(), Failure> {
    for (stem, _, values, scale) in vismatch_report::maps(m) {
        let (w, h) = (m.width, m.height);
        let numbers = ndarray::Array3::from_shape_fn((h, w, 3), |(y, x, _)| {
            vismatch_report::to_f32(values[y * w + x])
        });
        let pfm = dir.join(format!("{stem}.pfm"));
        write_picture(&pfm, numbers.view(), OutputFormat::Pfm, &WriteOptions::default())
            .map_err(|e| Failure::Output(format!("{}: {}", pfm.display(), chain(&e))))?;
        let png = dir.join(format!("{stem}.png"));
        let pic = falsecolor::to_linear(&vismatch_report::map_picture(&values, (w, h), &scale));
        write_picture(&png, pic.view(), OutputFormat::Png, &WriteOptions::default())
            .map_err(|e| Failure::Output(format!("{}: {}", png.display(), chain(&e))))?;
    }
    Ok(())
}

/// Writes the HTML report of a run (`vismatch_report`), atomically.
fn write_report(
    path: &Path,
    frame: &Frame<'_>,
    rendered: &vismatch_pipeline::Rendered,
    preview: &ndarray::Array3<f32>,
) -> Result<(), Failure> {
    let r = &rendered.report;
    let fail =
        |e: &dyn std::error::Error| Failure::Output(format!("{}: {}", path.display(), chain(e)));
    let json = serde_json::to_string_pretty(r).map_err(|e| fail(&e))?;
    // A plain exposure: the log-average at 18% of the display's white.
    let avg = rendered
        .insight
        .histogram
        .as_ref()
        .and_then(|h| h.log_average)
        .unwrap_or(r.luminance.stats.median)
        .max(1e-9);
    let scale = r.input.luminance_per_unit * 0.18 / avg;
    let input = vismatch_report::plain_exposure(preview.view(), scale);
    let output = vismatch_report::shrink(rendered.pixels.view());
    let title = shown(frame.input);
    let page = vismatch_report::Page {
        title: &title,
        input: input.view(),
        output: output.view(),
        report: r,
        mapping: &rendered.mapping,
        insight: &rendered.insight,
        json: &json,
    };
    let html = vismatch_report::html(&page).map_err(|e| fail(&e))?;
    write_atomic(path, &html)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapping_numbers_are_written_as_c_does() {
        assert_eq!(c_exp(2.030_61), "2.030610e+00", "pcond's %e");
        assert_eq!(c_exp(1e-7), "1.000000e-07", "two exponent digits");
        assert_eq!(c_exp(1.5e123), "1.500000e+123", "three when needed");
        assert_eq!(c_exp(0.0), "0.000000e+00", "zero");
    }

    #[test]
    fn clap_errors_keep_their_facts_on_one_line() {
        let text = "error: the following required arguments were not provided:\n  --output <OUTPUT>\n\nUsage: vismatch <INPUT>\n";
        assert_eq!(
            one_line(text),
            "the following required arguments were not provided: --output <OUTPUT>",
            "the missing argument is named"
        );
        assert_eq!(one_line(""), "bad arguments", "nothing to say");
    }
}
