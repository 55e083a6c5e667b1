//! `vismatch pcond [pcond's options] INPUT [OUTPUT]`: RADIANCE `pcond`'s own
//! command line (DESIGN §3), so scripts can swap vismatch in for pcond.
//!
//! Two layers, as in the main front end: [`parse`] turns pcond's syntax into
//! [`PcondArgs`] (no I/O), and [`PcondArgs::resolve`] turns that into the
//! pipeline [`Config`] by translating it into the main front end's own
//! arguments and resolving them with the same code (`LowArgs::resolve`), so
//! the same intent gives the same configuration from either front end. Only
//! what the main front end cannot say yet (the effects, centre weighting,
//! output primaries, and the data pcond reads from standard input) is set on
//! top.
//!
//! Semantics follow pcond.c `main()` (Radiance, master): options come first
//! and the first argument not starting with `-` ends them; `-h -a -v -s -c -w
//! -l -I` take an optional `+`/`y`/`Y`/`t`/`T`/`1` (on) or `-`/`n`/`N`/`f`/
//! `F`/`0` (off), and alone they toggle; `-h` is all four human effects
//! (acuity, veil, human contrast sensitivity, colour). Deliberate
//! differences, each refused with exit 1 where pcond would go on:
//! numbers that are not numbers (pcond's `atof` reads them as 0); `-d` ≤ 1
//! (pcond does not check it and maps to nonsense); `-e 0` (pcond reads a
//! multiplier ≤ 1e-6 as "choose the scale yourself"); `-i` shares above 1
//! (pcond treats them as 1); `-f` and `-m` (macbethcal and colour warps are
//! not implemented). Fixation and histogram data that pcond would reject or
//! half-read are an input error (exit 2, pcond exits 1), and an unwritable
//! `-x` file an output error (exit 3, pcond exits 1).
//!
//! One difference in what is written: with the linear operator pcond's `-x`
//! table gives `inpexp·scalef·Lw`, the display value per original picture
//! unit times the world luminance, which is Ldmax/179 times the display
//! luminance (1.79× at the default 100 cd/m²); vismatch writes the display
//! luminance in cd/m², as for the histogram mapping.

use crate::args::LowArgs;
use crate::{
    broken_pipe, chain, check_output_dir, finish, header_lines, read_input, read_text, shown,
    write_mapping, Failure,
};
use clap::Parser;
use std::ffi::{OsStr, OsString};
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use vismatch_io::{write_picture, OutputFormat, Primaries, ReadOptions, WriteOptions};
use vismatch_pipeline::{
    run, Config, Effect, Fixations, OperatorKind, PipelineError, RunOptions, Target, WHITE_EFFICACY,
};

/// pcond's usage line, with the options vismatch supports.
const USAGE: &str = "vismatch pcond [-{h|a|v|s|c|l|w}[+-]][-I|-i ffrac][-e ev]\
[-p xr yr xg yg xb yb xw yw][-u Ldmax][-d Lddyn][-x mapfile][--veil-opening R][--layer NAME] \
inpic|- [outpic|-]";

/// RADIANCE's `FTINY`, pcond's threshold for "zero".
const FTINY: f64 = 1e-6;

// pcond's `what2do` bits (pcond.h), kept as bits so that toggles and `-h`
// combine exactly as in pcond.
const DO_ACUITY: u16 = 0o1;
const DO_VEIL: u16 = 0o2;
const DO_HSENS: u16 = 0o4;
const DO_COLOR: u16 = 0o10;
const DO_CWEIGHT: u16 = 0o20;
const DO_PREHIST: u16 = 0o100;
const DO_LINEAR: u16 = 0o200;
const DO_HUMAN: u16 = DO_ACUITY | DO_VEIL | DO_HSENS | DO_COLOR;

/// `-e`: pcond reads a leading `+` or `-` as f-stops, anything else as a
/// multiplier of the picture's values.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Exposure {
    /// `-e +N` / `-e -N`: × 2^N.
    Stops(f64),
    /// `-e M`: × M.
    Multiplier(f64),
}

impl Exposure {
    /// The exposure in stops, as `Config::exposure_ev` takes it.
    fn ev(self) -> Result<f64, String> {
        match self {
            Exposure::Stops(s) => Ok(s),
            Exposure::Multiplier(m) if m.is_finite() && m > 0.0 => Ok(m.log2()),
            Exposure::Multiplier(m) => Err(format!(
                "-e: invalid exposure multiplier {m} (expected a multiplier > 0, or +N/-N stops)"
            )),
        }
    }
}

/// pcond's options, validated for syntax only.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PcondArgs {
    /// pcond's `what2do` bits after every option (`DO_FIXHIST` excepted).
    what2do: u16,
    /// The last `-i` share; fixations are used when it is above `FTINY`.
    fixfrac: f64,
    /// `-e`.
    exposure: Option<Exposure>,
    /// `-p`.
    primaries: Option<Primaries>,
    /// `-u`.
    ldmax: f64,
    /// `-d`.
    lddyn: f64,
    /// `-x`.
    map: Option<PathBuf>,
    /// `--veil-opening R` (vismatch's, not pcond's): the veil sum's opening ratio, 0 for every
    /// pair; `None` for the pcond mode's default.
    veil_opening: Option<f64>,
    /// `--layer NAME` (vismatch's, not pcond's): the OpenEXR layer to map.
    layer: Option<String>,
    /// The input picture; `-` is standard input.
    input: PathBuf,
    /// The output picture; standard output when absent.
    output: Option<PathBuf>,
}

/// What [`parse`] found.
#[derive(Debug, PartialEq)]
pub(crate) enum Parsed {
    /// A run (boxed: the arguments are large beside `Help`).
    Run(Box<PcondArgs>),
    /// `--help` (not pcond's, which has none): print the usage.
    Help,
}

/// pcond's options as a clap command, for `vismatch pcond --help`, the shell completions and
/// the man page only: pcond's syntax (`-h+`, toggles, options ending at the first file) is
/// not clap's, so [`parse`] reads the arguments. The unit tests check that [`parse`] takes
/// every option listed here.
pub(crate) fn command() -> clap::Command {
    use clap::{Arg, ArgAction, Command, ValueHint};
    let toggle = |letter: char, what: &str| {
        Arg::new(what.to_string())
            .short(letter)
            .action(ArgAction::SetTrue)
            .help(format!("{what}: -{letter}+ on, -{letter}- off, -{letter} alone toggles"))
    };
    let value = |letter: char, name: &'static str, help: &'static str| {
        Arg::new(name).short(letter).value_name(name).help(help)
    };
    Command::new("pcond")
        .about(
            "RADIANCE pcond's own command line: a RADIANCE picture out, to OUTPUT or standard \
             output, so scripts can swap vismatch in for pcond (docs/pcond-compat.md)",
        )
        .override_usage(USAGE)
        .disable_help_flag(true)
        .disable_version_flag(true)
        .arg(toggle('h', "human vision: acuity, veil, contrast sensitivity and colour"))
        .arg(toggle('a', "acuity loss"))
        .arg(toggle('v', "veiling glare"))
        .arg(toggle('s', "human contrast sensitivity (the JND ceiling)"))
        .arg(toggle('c', "mesopic colour loss"))
        .arg(toggle('w', "centre-weighted histogram"))
        .arg(toggle('l', "the linear operator"))
        .arg(toggle('I', "a precomputed histogram on standard input"))
        .arg(value('i', "FFRAC", "fixations on standard input (x y a line) taking this share"))
        .arg(value('e', "EV", "exposure of the linear operator: +N/-N stops, or a multiplier"))
        .arg(
            Arg::new("PRIMARIES")
                .short('p')
                .num_args(8)
                .value_names(["xr", "yr", "xg", "yg", "xb", "yb", "xw", "yw"])
                .help("output primaries and white point (CIE xy)"),
        )
        .arg(value('u', "LDMAX", "display white, cd/m² (default 100)"))
        .arg(value('d', "LDDYN", "display dynamic range, white over black (default 100)"))
        .arg(
            value('x', "MAPFILE", "write the mapping, world and display cd/m² a line")
                .value_hint(ValueHint::FilePath),
        )
        .arg(
            Arg::new("veil-opening")
                .long("veil-opening")
                .value_name("R")
                .help("vismatch's: the veil sum's opening ratio (0 sums every pair)"),
        )
        .arg(
            Arg::new("layer")
                .long("layer")
                .value_name("NAME")
                .help("vismatch's: the OpenEXR layer to map"),
        )
        .arg(
            Arg::new("help")
                .long("help")
                .action(ArgAction::Help)
                .help("print this help (pcond has none)"),
        )
        .arg(
            Arg::new("inpic")
                .required(true)
                .value_hint(ValueHint::FilePath)
                .help("the RADIANCE, OpenEXR or PFM picture; - reads standard input"),
        )
        .arg(
            Arg::new("outpic")
                .value_hint(ValueHint::FilePath)
                .help("the RADIANCE picture written; standard output without one, or -"),
        )
}

/// A syntax error: the problem and pcond's usage line.
fn usage(what: &str) -> String {
    format!("pcond: {what}; usage: {USAGE}")
}

/// Parse pcond's arguments (those after `vismatch pcond`).
pub(crate) fn parse(args: &[OsString]) -> Result<Parsed, String> {
    if args.len() == 1 && (args[0] == "--help" || args[0] == "-help") {
        return Ok(Parsed::Help);
    }
    let mut what2do = 0u16;
    let mut fixfrac = 0.0;
    let mut exposure = None;
    let mut primaries = None;
    let (mut ldmax, mut lddyn) = (100.0, 100.0);
    let mut map = None;
    let mut veil_opening = None;
    let mut layer = None;
    let mut i = 0;
    // The value after option `opt`, as a string.
    let value = |i: &mut usize, opt: &str| -> Result<String, String> {
        *i += 1;
        let v = args.get(*i).ok_or_else(|| usage(&format!("{opt} needs a value")))?;
        v.to_str().map(str::to_owned).ok_or_else(|| format!("pcond: {opt}: value is not UTF-8"))
    };
    let number = |s: &str, opt: &str| -> Result<f64, String> {
        s.trim().parse::<f64>().map_err(|_| format!("pcond: {opt}: '{s}' is not a number"))
    };
    let unsupported = |opt: &str, what: &str| {
        format!("pcond: {opt} ({what}) is not supported by vismatch; use -p for output primaries")
    };
    while let Some(arg) = args.get(i) {
        let bytes = arg.as_encoded_bytes();
        // `-` alone is standard input, a file argument.
        if bytes.first() != Some(&b'-') || bytes == b"-" {
            break;
        }
        let Some(opt) = arg.to_str() else {
            return Err(usage(&format!("unknown option {}", arg.to_string_lossy())));
        };
        // vismatch's one addition to pcond's options: how the veil is summed.
        if let Some(tail) = opt.strip_prefix("--veil-opening") {
            let v = match tail.strip_prefix('=') {
                Some(v) => v.to_string(),
                None if tail.is_empty() => value(&mut i, "--veil-opening")?,
                None => return Err(usage(&format!("unknown option {opt}"))),
            };
            veil_opening = Some(number(&v, "--veil-opening")?);
            i += 1;
            continue;
        }
        // And which layer of an OpenEXR input to map.
        if let Some(tail) = opt.strip_prefix("--layer") {
            layer = Some(match tail.strip_prefix('=') {
                Some(v) => v.to_string(),
                None if tail.is_empty() => value(&mut i, "--layer")?,
                None => return Err(usage(&format!("unknown option {opt}"))),
            });
            i += 1;
            continue;
        }
        let mut chars = opt[1..].chars();
        let (letter, rest) = (chars.next(), chars.as_str());
        let flag = match letter {
            Some('h') => Some(DO_HUMAN),
            Some('a') => Some(DO_ACUITY),
            Some('v') => Some(DO_VEIL),
            Some('s') => Some(DO_HSENS),
            Some('c') => Some(DO_COLOR),
            Some('w') => Some(DO_CWEIGHT),
            Some('I') => Some(DO_PREHIST),
            Some('l') => Some(DO_LINEAR),
            _ => None,
        };
        if let Some(bits) = flag {
            // pcond's `check_bool`.
            match rest {
                "" => what2do ^= bits,
                "y" | "Y" | "t" | "T" | "+" | "1" => what2do |= bits,
                "n" | "N" | "f" | "F" | "-" | "0" => what2do &= !bits,
                _ => return Err(usage(&format!("unknown option {opt}"))),
            }
            i += 1;
            continue;
        }
        if !rest.is_empty() {
            return Err(usage(&format!("unknown option {opt}")));
        }
        match letter {
            Some('i') => fixfrac = number(&value(&mut i, opt)?, opt)?,
            Some('e') => {
                let v = value(&mut i, opt)?;
                let n = number(&v, opt)?;
                exposure = Some(if v.trim_start().starts_with(['+', '-']) {
                    Exposure::Stops(n)
                } else {
                    Exposure::Multiplier(n)
                });
                // pcond: -e implies -l (a later -l- still turns it off).
                what2do |= DO_LINEAR;
            }
            Some('p') => {
                let mut p = [0.0; 8];
                for v in &mut p {
                    *v = number(&value(&mut i, opt)?, opt)?;
                }
                primaries = Some(Primaries {
                    red: [p[0], p[1]],
                    green: [p[2], p[3]],
                    blue: [p[4], p[5]],
                    white: [p[6], p[7]],
                });
            }
            Some('u') => ldmax = number(&value(&mut i, opt)?, opt)?,
            Some('d') => lddyn = number(&value(&mut i, opt)?, opt)?,
            Some('x') => {
                i += 1;
                let v = args.get(i).ok_or_else(|| usage("-x needs a value"))?;
                map = Some(PathBuf::from(v));
            }
            Some('f') => return Err(unsupported(opt, "macbethcal colour calibration")),
            Some('m') => return Err(unsupported(opt, "colour warp")),
            _ => return Err(usage(&format!("unknown option {opt}"))),
        }
        i += 1;
    }
    let files = &args[i..];
    let (input, output) = match files {
        [input] => (PathBuf::from(input), None),
        // `-` as the output is standard output, where pcond writes without one.
        [input, output] if output == "-" => (PathBuf::from(input), None),
        [input, output] => (PathBuf::from(input), Some(PathBuf::from(output))),
        [] => return Err(usage("no input picture")),
        [_, _, extra, ..] => {
            return Err(usage(&format!("unexpected argument {}", extra.to_string_lossy())))
        }
    };
    Ok(Parsed::Run(Box::new(PcondArgs {
        what2do,
        fixfrac,
        exposure,
        primaries,
        ldmax,
        lddyn,
        map,
        veil_opening,
        layer,
        input,
        output,
    })))
}

/// What pcond reads from standard input.
#[derive(Clone, Copy, Debug, PartialEq)]
enum StdinData {
    /// Nothing.
    Nothing,
    /// `-i frac`: fixation points `x y`, this share of the histogram.
    Fixations(f64),
    /// `-I`: a histogram, `log10L count` pairs.
    Histogram,
}

/// The resolved invocation.
#[derive(Debug)]
pub(crate) struct PcondHi {
    input: PathBuf,
    read: ReadOptions,
    output: Option<PathBuf>,
    map: Option<PathBuf>,
    /// Everything but what comes from standard input.
    config: Config,
    stdin: StdinData,
}

impl PcondArgs {
    fn has(&self, bit: u16) -> bool {
        self.what2do & bit != 0
    }

    /// pcond's "on" for an effect is a request that pcond's `check2do` may
    /// still drop when the scene does not call for it (the veil below 4.5
    /// natural-log units of range, acuity when the eye out-resolves the
    /// picture, colour above the mesopic range): that is `Effect::Auto` with
    /// `Compat::Pcond`. pcond's default, no effect, is `Effect::Off`.
    fn effect(&self, bit: u16) -> Effect {
        if self.has(bit) {
            Effect::Auto
        } else {
            Effect::Off
        }
    }

    /// Resolve into a configuration; errors are argument errors (exit 1).
    pub(crate) fn resolve(&self) -> Result<PcondHi, String> {
        let fixations = self.fixfrac > FTINY;
        if fixations && self.has(DO_PREHIST) {
            return Err("pcond: only one of -i or -I option".to_string());
        }
        if (fixations || self.has(DO_PREHIST)) && crate::args::is_std_stream(&self.input) {
            let opt = if fixations { "-i" } else { "-I" };
            return Err(format!(
                "pcond: {opt} reads its data from standard input, so the picture cannot come \
                 from there too (give a file, not -)"
            ));
        }
        let linear = self.has(DO_LINEAR);
        // pcond uses -e only for the linear operator (a later -l- drops it).
        let ev = match (linear, self.exposure) {
            (true, Some(e)) => Some(e.ev()?),
            _ => None,
        };
        // The main front end's spelling of the same intent. pcond writes a
        // RADIANCE picture whatever OUTPUT is called, so the main front
        // end's output (which only picks the format there) is a stand-in.
        let mut argv: Vec<OsString> = [
            "vismatch",
            "-o",
            "pcond-output.hdr",
            "--compat=pcond",
            if self.has(DO_HSENS) { "--contrast=human" } else { "--contrast=linear" },
        ]
        .map(OsString::from)
        .into();
        argv.push(format!("--display-max={}", self.ldmax).into());
        argv.push(format!("--display-range={}", self.lddyn).into());
        for (flag, bit) in [("--veil", DO_VEIL), ("--acuity", DO_ACUITY), ("--color", DO_COLOR)] {
            let v = if self.effect(bit) == Effect::Off { "off" } else { "auto" };
            argv.push(format!("{flag}={v}").into());
        }
        if linear {
            argv.push("--linear".into());
        }
        if let Some(ev) = ev {
            argv.push(format!("--exposure={ev}").into());
        }
        if let Some(r) = self.veil_opening {
            argv.push(format!("--veil-opening={r}").into());
        }
        argv.push("--".into());
        argv.push(self.input.clone().into());
        let low = LowArgs::try_parse_from(argv).map_err(|e| {
            let text = e.to_string();
            format!("pcond: {}", text.lines().next().unwrap_or("bad arguments"))
        })?;
        let mut config = low.resolve()?.config;
        // Not spelled in the main front end.
        config.center_weighted = self.has(DO_CWEIGHT);
        if let Some(p) = self.primaries {
            if vismatch_pipeline::display::luminance_weights(p).is_none() {
                return Err(format!(
                    "pcond: -p: unusable primaries {:?} (collinear or white y = 0)",
                    [p.red, p.green, p.blue, p.white].concat()
                ));
            }
            config.output_primaries = Some(p);
        }
        let stdin = if fixations {
            // Checked here so the share's range is reported before any work.
            let probe = Config {
                fixations: Some(Fixations { share: self.fixfrac, points: Vec::new() }),
                ..Config::default()
            };
            probe.validate().map_err(|e| format!("-i: {e}"))?;
            StdinData::Fixations(self.fixfrac)
        } else if self.has(DO_PREHIST) {
            StdinData::Histogram
        } else {
            StdinData::Nothing
        };
        Ok(PcondHi {
            input: self.input.clone(),
            read: ReadOptions { layer: self.layer.clone(), ..ReadOptions::default() },
            output: self.output.clone(),
            map: self.map.clone(),
            config,
            stdin,
        })
    }
}

/// Read standard input, at most [`crate::MAX_TEXT_BYTES`].
fn read_stdin() -> Result<String, String> {
    read_text(std::io::stdin().lock())
}

/// pcond's fixation list (pcond3.c `getfixations`): `x y` picture positions in RADIANCE's
/// convention, by [`Fixations::parse_positions`], the parser the main command's `--fixations`
/// uses too; [`Fixations::in_picture`] places them once the picture is read.
fn parse_fixations(text: &str) -> Result<Vec<(i64, i64)>, String> {
    Fixations::parse_positions(text).map_err(|e| format!("fixation data: {e}"))
}

/// pcond's precomputed histogram (pcond3.c `gethisto`): at least two
/// `log10L count` pairs in equal steps of log10L (within 0.001).
fn parse_histogram(text: &str) -> Result<Vec<(f64, f64)>, String> {
    let values: Vec<f64> = text
        .split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("histogram data: '{t}' is not a finite number"))
        })
        .collect::<Result<_, _>>()?;
    if !values.len().is_multiple_of(2) || values.len() < 4 {
        return Err(format!(
            "histogram data: {} values, expected at least two log10L count pairs",
            values.len()
        ));
    }
    let pairs: Vec<(f64, f64)> = values.chunks_exact(2).map(|p| (p[0], p[1])).collect();
    let step = pairs[1].0 - pairs[0].0;
    if step <= FTINY {
        return Err(format!("histogram data: illegal step {step} in log10L"));
    }
    for (k, w) in pairs.windows(2).enumerate() {
        if (w[1].0 - w[0].0 - step).abs() > 0.001 {
            return Err(format!("histogram data: uneven step in log10L at entry {}", k + 1));
        }
    }
    if let Some((b, c)) = pairs.iter().find(|p| p.1 < 0.0) {
        return Err(format!("histogram data: negative count {c} at log10L {b}"));
    }
    if !pairs.iter().any(|p| p.1 > FTINY) {
        return Err("histogram data: every count is 0".to_string());
    }
    Ok(pairs)
}

/// A word of the command line as RADIANCE's `printargs` writes it: quoted
/// when it holds white space.
fn header_word(w: &OsStr) -> String {
    let w = w.to_string_lossy().replace(['\n', '\r'], " ");
    if w.is_empty() || w.contains(char::is_whitespace) {
        if w.contains('"') {
            format!("'{w}'")
        } else {
            format!("\"{w}\"")
        }
    } else {
        w
    }
}

/// Run `vismatch pcond` with the arguments after `pcond`.
pub(crate) fn main(args: &[OsString]) -> ExitCode {
    let parsed = parse(args);
    let result = match parsed {
        Ok(Parsed::Help) => {
            println!("{}", command().name("vismatch pcond").render_help());
            return ExitCode::SUCCESS;
        }
        Ok(Parsed::Run(low)) => low.resolve().map_err(Failure::Usage).and_then(|hi| execute(&hi)),
        Err(e) => Err(Failure::Usage(e)),
    };
    finish(result)
}

fn execute(hi: &PcondHi) -> Result<(), Failure> {
    for p in hi.output.iter().chain(hi.map.iter()) {
        check_output_dir(p)?;
    }
    let input = shown(&hi.input);
    let mut config = hi.config.clone();
    let stdin_err = |e: String| Failure::Input(format!("<stdin>: {e}"));
    // Standard input's data first (the picture never comes from there with -i or -I), so bad
    // data are reported before any work.
    let positions = match hi.stdin {
        StdinData::Nothing => None,
        StdinData::Fixations(share) => {
            Some((share, parse_fixations(&read_stdin().map_err(stdin_err)?).map_err(stdin_err)?))
        }
        StdinData::Histogram => {
            config.precomputed_histogram =
                Some(parse_histogram(&read_stdin().map_err(stdin_err)?).map_err(stdin_err)?);
            None
        }
    };
    let pic = read_input(&hi.input, &hi.read)?;
    if let Some((share, positions)) = positions {
        let points = Fixations::in_picture(&positions, pic.width(), pic.height());
        // No fixation in the picture: the picture's histogram alone (pcond does the same for
        // shares below 1).
        config.fixations = (!points.is_empty()).then_some(Fixations { share, points });
    }
    // pcond's header: the input's lines (less FORMAT, PRIMARIES and
    // EXPOSURE), then its command line, PRIMARIES, EXPOSURE.
    let words: Vec<String> = std::env::args_os().map(|a| header_word(&a)).collect();
    let mut header = header_lines(&pic.info, true, words.join(" "));
    // pcond names the output primaries when -p gave them or they are not
    // RADIANCE's (a standard PRIMARIES= line written to 4 decimals counts as
    // standard, as pcond's own output shows).
    let asked_primaries = config.output_primaries.is_some();
    let rendered =
        run(pic, &config, Target::Native, RunOptions::default()).map_err(|e| match e {
            PipelineError::Config(_) => Failure::Usage(chain(&e)),
            _ => Failure::Input(format!("{input}: {}", chain(&e))),
        })?;
    let p = rendered.primaries;
    let r = Primaries::RADIANCE;
    let standard = [p.red, p.green, p.blue, p.white]
        .concat()
        .iter()
        .zip([r.red, r.green, r.blue, r.white].concat())
        .all(|(a, b)| (a - b).abs() < 5e-4);
    if asked_primaries || !standard {
        let v = [p.red, p.green, p.blue, p.white].concat();
        let v: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
        header.push(format!("PRIMARIES= {}", v.join(" ")));
    }
    let report = &rendered.report;
    if let (true, Some(scale)) =
        (report.contrast.operator == OperatorKind::Linear, report.contrast.linear_scale)
    {
        // pcond records `inpexp * scalef`, its display value per original
        // (EXPOSURE 1) picture value: Ld/Lw · 179 / Ldmax.
        header.push(format!("EXPOSURE={:.6e}", scale * WHITE_EFFICACY / config.display_max));
    }
    let opts = WriteOptions { header_lines: header, ..WriteOptions::default() };
    match &hi.output {
        Some(out) => write_picture(out, rendered.pixels.view(), OutputFormat::Radiance, &opts)
            .map_err(|e| Failure::Output(format!("{}: {}", out.display(), chain(&e))))?,
        None => {
            let mut w = BufWriter::new(std::io::stdout().lock());
            let written = vismatch_io::write_radiance(&mut w, rendered.pixels.view(), &opts)
                .and_then(|()| w.flush().map_err(Into::into));
            match written {
                Ok(()) => {}
                // The reader stopped early (`| head`): like a filter that SIGPIPE ends, stop
                // quietly, and write nothing more (the -x map included).
                Err(e) if broken_pipe(&e) => return Ok(()),
                Err(e) => return Err(Failure::Output(format!("<stdout>: {}", chain(&e)))),
            }
        }
    }
    if let Some(m) = &hi.map {
        write_mapping(m, &report.mapping)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use vismatch_pipeline::Contrast;

    fn args(s: &str) -> Vec<OsString> {
        s.split_whitespace().map(OsString::from).collect()
    }

    /// The clap command that the help, completions and man page come from lists no option
    /// the parser refuses, and misses none of pcond's letters the parser takes.
    #[test]
    fn the_documented_options_are_the_parsed_ones() {
        let cmd = command();
        let mut letters = String::new();
        for a in cmd.get_arguments().filter(|a| a.get_id() != "help") {
            let flag = match (a.get_short(), a.get_long()) {
                (Some(c), _) => {
                    letters.push(c);
                    format!("-{c}")
                }
                (None, Some(l)) => format!("--{l}"),
                (None, None) => continue,
            };
            let values = a.get_num_args().map_or(0, |n| n.min_values());
            let line = match (values, a.get_action().takes_values()) {
                (_, false) => format!("{flag}+ in.hdr"),
                (0 | 1, true) => format!("{flag} 0.5 in.hdr"),
                (n, true) => format!("{flag} {} in.hdr", vec!["0.3"; n].join(" ")),
            };
            assert!(parse(&args(&line)).is_ok(), "{line}: listed, so parsed");
        }
        assert_eq!(letters, "havscwlIiepudx", "every letter pcond takes, once");
    }

    fn low(s: &str) -> PcondArgs {
        match parse(&args(s)) {
            Ok(Parsed::Run(a)) => *a,
            other => panic!("{s}: {other:?}"),
        }
    }

    fn config(s: &str) -> Config {
        low(s).resolve().unwrap_or_else(|e| panic!("{s}: {e}")).config
    }

    #[test]
    fn defaults_are_pconds() {
        let c = config("x.hdr");
        assert_eq!(c.compat, vismatch_pipeline::Compat::Pcond, "pcond's constants");
        assert_eq!(c.contrast, Contrast::Linear, "no -s: linear ceiling");
        assert_eq!((c.veil, c.acuity, c.color), (Effect::Off, Effect::Off, Effect::Off), "none");
        assert_eq!((c.display_max, c.display_range), (100.0, 100.0), "display");
        assert!(!c.linear && c.exposure_ev.is_none() && !c.center_weighted, "histogram");
        let a = low("x.hdr y.hdr");
        assert_eq!(a.output, Some(PathBuf::from("y.hdr")), "output");
    }

    #[test]
    fn boolean_spellings_and_toggles() {
        let c = config("-h x.hdr");
        assert_eq!(c.contrast, Contrast::Human, "-h includes -s");
        assert_eq!((c.veil, c.acuity, c.color), (Effect::Auto, Effect::Auto, Effect::Auto), "-h");
        let c = config("-h -a- -c0 x.hdr");
        assert_eq!((c.veil, c.acuity, c.color), (Effect::Auto, Effect::Off, Effect::Off), "off");
        let c = config("-v -v x.hdr");
        assert_eq!(c.veil, Effect::Off, "bare options toggle");
        for on in ["+", "y", "Y", "t", "T", "1"] {
            assert!(config(&format!("-w{on} x.hdr")).center_weighted, "-w{on}");
        }
        for off in ["-", "n", "N", "f", "F", "0"] {
            assert!(!config(&format!("-w -w{off} x.hdr")).center_weighted, "-w{off}");
        }
        assert!(config("-l+ x.hdr").linear, "-l+");
        assert!(parse(&args("-hq x.hdr")).is_err(), "bad boolean suffix");
    }

    #[test]
    fn exposure_stops_and_multipliers() {
        let c = config("-e +2 x.hdr");
        assert!(c.linear, "-e implies -l");
        assert_eq!(c.exposure_ev, Some(2.0), "+2 stops");
        assert_eq!(config("-e -1.5 x.hdr").exposure_ev, Some(-1.5), "-1.5 stops");
        assert_eq!(config("-e 4 x.hdr").exposure_ev, Some(2.0), "multiplier 4 = 2 stops");
        assert_eq!(config("-e 0.5 x.hdr").exposure_ev, Some(-1.0), "multiplier 0.5");
        let c = config("-e 4 -l- x.hdr");
        assert!(!c.linear && c.exposure_ev.is_none(), "-l- after -e: histogram");
        let e = low("-e 0 x.hdr").resolve().unwrap_err();
        assert!(e.contains("multiplier 0"), "{e}");
        assert!(parse(&args("-e two x.hdr")).unwrap_err().contains("not a number"), "nan");
    }

    #[test]
    fn display_primaries_map_and_stdin_sources() {
        let c = config("-u 200 -d 50 x.hdr");
        assert_eq!((c.display_max, c.display_range), (200.0, 50.0), "-u -d");
        let e = low("-d 0.5 x.hdr").resolve().unwrap_err();
        assert!(e.contains("display range 0.5") && e.contains("expected 1 < range"), "{e}");
        let e = low("-u 0 x.hdr").resolve().unwrap_err();
        assert!(e.contains("display max 0"), "{e}");
        let c = config("-p .64 .33 .3 .6 .15 .06 .3127 .329 x.hdr");
        assert_eq!(c.output_primaries.map(|p| p.white), Some([0.3127, 0.329]), "-p");
        let e = low("-p 0 0 0 0 0 0 .3 .3 x.hdr").resolve().unwrap_err();
        assert!(e.contains("unusable primaries"), "{e}");
        assert_eq!(low("-x m.txt x.hdr").map, Some(PathBuf::from("m.txt")), "-x");
        // vismatch's addition: the veil sum, in either spelling; 0 is every pair.
        assert_eq!(config("--veil-opening 0 -h x.hdr").veil_opening, Some(0.0), "every pair");
        assert_eq!(config("--veil-opening=0.1 x.hdr").veil_opening, Some(0.1), "= spelling");
        assert_eq!(config("-h x.hdr").veil_opening, None, "the pcond mode's default");
        for bad in ["--veil-opening x.hdr", "--veil-opening=a x.hdr", "--veil-openings x.hdr"] {
            assert!(parse(&args(bad)).is_err(), "{bad}");
        }
        let e = low("--veil-opening 1.5 x.hdr").resolve().unwrap_err();
        assert!(e.contains("opening"), "{e}");
        let hi = low("-i 0.25 x.hdr").resolve().unwrap();
        assert_eq!(hi.stdin, StdinData::Fixations(0.25), "-i");
        assert_eq!(low("-i 0 x.hdr").resolve().unwrap().stdin, StdinData::Nothing, "-i 0");
        assert_eq!(low("-I x.hdr").resolve().unwrap().stdin, StdinData::Histogram, "-I");
        let e = low("-I -i .5 x.hdr").resolve().unwrap_err();
        assert!(e.contains("only one of -i or -I"), "{e}");
        let e = low("-i 1.5 x.hdr").resolve().unwrap_err();
        assert!(e.contains("fixation share 1.5"), "{e}");
    }

    #[test]
    fn syntax_errors_carry_the_usage() {
        for bad in ["-q x.hdr", "", "-u", "x.hdr y.hdr z.hdr", "-ux 3 x.hdr", "--layer"] {
            let e = parse(&args(bad)).unwrap_err();
            assert!(e.contains("usage: vismatch pcond"), "{bad:?}: {e}");
            assert!(!e.contains('\n'), "one line: {e}");
        }
        // `-` alone is a file argument: standard input, or as the output standard output.
        let a = low("-s - -");
        assert_eq!((a.input, a.output), (PathBuf::from("-"), None), "- and -");
        assert_eq!(low("- y.hdr").output, Some(PathBuf::from("y.hdr")), "- then a file");
        let a = low("--layer ViewLayer.Normal x.exr");
        assert_eq!(a.layer.as_deref(), Some("ViewLayer.Normal"), "--layer NAME");
        assert_eq!(low("--layer=beauty x.exr").layer.as_deref(), Some("beauty"), "--layer=NAME");
        let e = parse(&args("-f mb.cal x.hdr")).unwrap_err();
        assert!(e.contains("-f") && e.contains("not supported"), "{e}");
        assert!(parse(&args("-m w.cwp x.hdr")).unwrap_err().contains("not supported"), "-m");
        assert_eq!(parse(&args("--help")), Ok(Parsed::Help), "help");
        // Options end at the first argument not starting with '-'.
        assert!(parse(&args("x.hdr -s")).is_ok(), "-s is the output's name, as in pcond");
    }

    #[test]
    fn same_config_as_the_main_front_end() {
        let p = config("-s -u 200 -d 50 x.hdr");
        let main = LowArgs::parse_from([
            "vismatch",
            "x.hdr",
            "-o",
            "y.hdr",
            "--compat",
            "pcond",
            "--contrast",
            "human",
            "--display-max",
            "200",
            "--display-range",
            "50",
            "--veil=off",
            "--acuity=off",
            "--color=off",
        ]);
        let m = main.resolve().unwrap().config;
        assert_eq!(p, m, "same intent, same configuration");
        let p = config("-l -e +1 x.hdr");
        let main = LowArgs::parse_from([
            "vismatch",
            "x.hdr",
            "-o",
            "y.hdr",
            "--compat",
            "pcond",
            "--contrast",
            "linear",
            "--exposure",
            "1",
            "--veil=off",
            "--acuity=off",
            "--color=off",
        ]);
        let m = main.resolve().unwrap().config;
        assert_eq!(p, m, "linear with an exposure");
    }

    #[test]
    fn fixations_use_radiance_picture_coordinates() {
        let parse_fixations = |text: &str, w: usize, h: usize| {
            parse_fixations(text).map(|p| Fixations::in_picture(&p, w, h))
        };
        let pts = parse_fixations("0 0\n9 4  3 2\n-1 2 10 0 0 5", 10, 5).unwrap();
        // y counts from the bottom: (0, 0) is the bottom-left pixel.
        assert_eq!(pts, vec![(0, 4), (9, 0), (3, 2)], "converted, outside points dropped");
        assert!(parse_fixations("1 2 3", 10, 5).unwrap_err().contains("pairs"), "odd");
        let e = parse_fixations("1 2\n# a note\n\n1 2.5", 10, 5).unwrap_err();
        assert_eq!(
            e, "fixation data: line 4: '2.5' is not an integer (expected x y pixel positions)",
            "a float, on its line"
        );
        assert_eq!(parse_fixations("", 10, 5), Ok(vec![]), "empty");
        assert_eq!(parse_fixations("1 1 # x y\n", 10, 5), Ok(vec![(1, 3)]), "a comment");
    }

    #[test]
    fn histogram_data_is_checked_like_gethisto() {
        let h = parse_histogram("-1 0\n0 5\n1 10\n2.0005 3\n").unwrap();
        assert_eq!(h.len(), 4, "entries");
        assert_eq!(h[2], (1.0, 10.0), "pair");
        assert!(parse_histogram("0 1").unwrap_err().contains("at least two"), "short");
        assert!(parse_histogram("0 1 1 1 2.1 1").unwrap_err().contains("uneven"), "uneven");
        assert!(parse_histogram("1 1 0 1").unwrap_err().contains("illegal step"), "down");
        assert!(parse_histogram("0 1 1 -1").unwrap_err().contains("negative"), "negative");
        assert!(parse_histogram("0 0 1 0").unwrap_err().contains("every count"), "empty");
        assert!(parse_histogram("0 1 1 x").unwrap_err().contains("not a finite"), "text");
        assert!(parse_histogram("0 1 1 inf").is_err(), "infinite");
    }

    #[test]
    fn header_words_are_quoted_like_printargs() {
        assert_eq!(header_word(OsStr::new("-s")), "-s", "plain");
        assert_eq!(header_word(OsStr::new("my pic.hdr")), "\"my pic.hdr\"", "space");
    }
}
