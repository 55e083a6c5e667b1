//! The tone curve of a real picture (paper §4, eq 2-7), with vismatch-histogram alone: the
//! histogram of its foveal adaptation luminances (the grid from vismatch-view), adjusted under
//! the human contrast ceiling (eq 7c, Table 1's thresholds from vismatch-tvi), and the mapping
//! from world to display luminance it gives.
//!
//! ```sh
//! cargo run -p vismatch-histogram --example tone_curve -- [IN.hdr] [LDMAX] [LDDYN]
//! ```
//!
//! Reads IN (default: the shipped `tests/data/valid/sunny-office.hdr`) and prints the
//! histogram, the adjustment and the mapping (world cd/m² → display cd/m², with its slope and
//! the slope the ceiling allows) at a few bins, for a display of white LDMAX cd/m² (default
//! 100) and range LDDYN (default 100).

#[path = "../../vismatch-view/examples/support/geometry.rs"]
mod geometry;
#[path = "../../vismatch-io/examples/support/picture.rs"]
mod picture;

use std::path::PathBuf;
use std::process::ExitCode;

use geometry::{fovea_of, view_of};
use picture::{default_input, luminance_coefficients, positional, positive, read, sig, Failure};
use vismatch_histogram::{
    adjust, fits_display, AdjustOptions, Adjustment, Ceiling, Convergence, DisplayRange,
    HistogramError, HistogramSpec, LinearOperator, LogHistogram, ToneCurve,
};

const USAGE: &str = "usage: tone_curve [IN.hdr|IN.exr|IN.pfm] [LDMAX] [LDDYN]
  IN     default tests/data/valid/sunny-office.hdr
  LDMAX  display white, cd/m² (default 100)
  LDDYN  display range Ldmax/Ldmin (default 100)";

/// The mapping the adjustment chose.
enum Mapping {
    /// The adjusted histogram's curve (eq 4).
    Curve(ToneCurve),
    /// The scene fits the display, or needed no compression: the linear operator (§4.5).
    Linear(LinearOperator),
}

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    display: DisplayRange,
    /// How the trimming ended, when it ran.
    convergence: Option<Convergence>,
    /// (Lw, Ld, dLd/dLw, ΔLt(Ld)/ΔLt(Lw)) at every bin centre, cd/m².
    table: Vec<[f64; 4]>,
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

fn histogram_failure(e: HistogramError) -> Failure {
    Failure::Input(format!("histogram: {e}"))
}

/// The human ceiling (eq 7c) with Table 1's bound ΔLt(Ld)/ΔLt(Lw) (vismatch-tvi, which the
/// histogram crate already tests its ceiling with). The one place the ceiling is built.
fn human_ceiling() -> Ceiling<'static> {
    Ceiling::Human(&vismatch_tvi::ceiling_ratio)
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let args = positional(args, 3)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let ld_max = args.get(1).map_or(Ok(100.0), |a| positive(a, "LDMAX"))?;
    let range = args.get(2).map_or(Ok(100.0), |a| positive(a, "LDDYN"))?;
    let display = DisplayRange::new(ld_max, range).map_err(|e| Failure::Usage(e.to_string()))?;
    let picture = read(&input)?;
    let coef = luminance_coefficients(&picture.info);
    let (view, _) = view_of(&picture);
    let fovea = fovea_of(&picture, &view, coef);
    let samples = &fovea.luminance;

    // §4.2: 100 bins of ln La from max(10⁻⁴ cd/m², the darkest sample) to the brightest.
    let hist =
        LogHistogram::from_samples(samples, &HistogramSpec::paper()).map_err(histogram_failure)?;
    let (lo, hi) = (hist.bw_min().exp(), hist.bw_max().exp());
    println!(
        "{}: {} foveal samples, {} – {} cd/m² ({:.1} decades); display {} – {} cd/m² ({:.1})",
        input.display(),
        samples.len(),
        sig(lo),
        sig(hi),
        (hi / lo).log10(),
        sig(display.ld_min()),
        sig(display.ld_max()),
        display.range().log10()
    );
    println!(
        "histogram (§4.2): {} bins of {:.3} ln units; {} samples below its floor",
        hist.bins(),
        hist.bin_width(),
        hist.rejected().below
    );

    let ceiling = human_ceiling();
    let linear = |why: &str| {
        println!("{why}: the linear operator (§4.5)");
        let avg = hist.log_average().ok_or_else(|| Failure::Input("no visible samples".into()))?;
        LinearOperator::from_log_average(avg, &display, &ceiling)
            .map(Mapping::Linear)
            .map_err(histogram_failure)
    };
    let mapping = if fits_display(lo, hi, &display) {
        linear("the scene's range fits the display's")?
    } else {
        match adjust(&hist, &display, &AdjustOptions::paper(ceiling)).map_err(histogram_failure)? {
            Adjustment::Compressed { curve, iterations, trimmed_fraction } => {
                println!(
                    "human ceiling (eq 7c): {:.1}% of the samples trimmed, passes: {iterations}",
                    100.0 * trimmed_fraction,
                );
                Mapping::Curve(curve)
            }
            Adjustment::NoCompressionNeeded { .. } => linear("no compression needed")?,
        }
    };

    let (pairs, convergence) = match &mapping {
        Mapping::Curve(c) => (c.table(), Some(c.convergence())),
        Mapping::Linear(l) => (l.table(&hist), None),
    };
    let dlt = vismatch_tvi::threshold;
    let table: Vec<[f64; 4]> = pairs
        .iter()
        .map(|&(lw, ld)| {
            let slope = match &mapping {
                Mapping::Curve(c) => c.slope(lw),
                Mapping::Linear(l) => l.scale(),
            };
            [lw, ld, slope, dlt(ld) / dlt(lw)]
        })
        .collect();
    println!("  world cd/m²  display cd/m²  slope dLd/dLw  ceiling ΔLt(Ld)/ΔLt(Lw)");
    // Nine bins, from the darkest to the brightest.
    let mut shown: Vec<usize> = (0..=8).map(|k| k * (table.len() - 1) / 8).collect();
    shown.dedup();
    for row in shown.iter().map(|&i| table[i]) {
        println!("{:>13} {:>14} {:>14} {:>14}", sig(row[0]), sig(row[1]), sig(row[2]), sig(row[3]));
    }
    if let Some(c) = convergence {
        // The last pass cut each bin to a ceiling of the total before the cut (`Convergence`).
        let kept = c.pass_total - c.last_trimmings;
        let bound = c.pass_total / kept * (display.log_range() * c.last_trimmings / kept).exp();
        println!(
            "(the trimming stops within its tolerance: a slope may exceed its ceiling by {:.1}%)",
            100.0 * (bound - 1.0)
        );
    }
    Ok(Summary { display, convergence, table })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> String {
        default_input().with_file_name(name).display().to_string()
    }

    #[test]
    fn the_office_curve_stays_under_the_human_ceiling() {
        let s = run(&[shipped("sunny-office.hdr")]).expect("runs");
        let c = s.convergence.expect("3.1 decades into 2: the histogram is adjusted");
        // How far a bin may exceed its ceiling once the trimming stops (see `Convergence`).
        let kept = c.pass_total - c.last_trimmings;
        let bound = c.pass_total / kept * (s.display.log_range() * c.last_trimmings / kept).exp();
        let (lo, hi) = (s.display.ld_min(), s.display.ld_max());
        for pair in s.table.windows(2) {
            let [[_, ld0, _, _], [lw, ld, slope, ceiling]] = [pair[0], pair[1]];
            assert!(ld >= ld0 && (lo..=hi).contains(&ld), "monotonic, on the display: {ld}");
            assert!(slope <= ceiling * bound * (1.0 + 1e-9), "eq 7 at {lw}: {slope} > {ceiling}");
        }
        // P runs from 0 to 1 over the bins (eq 4): the curve spans the display.
        let (first, last) = (s.table[0][1], s.table[s.table.len() - 1][1]);
        assert!(first < 1.1 * lo && last > 0.9 * hi, "{first} – {last} cd/m²");
    }

    #[test]
    fn a_scene_that_fits_maps_linearly() {
        let s = run(&[shipped("fits-display.hdr")]).expect("runs");
        assert!(s.convergence.is_none(), "no adjustment");
        // Ward's factor ΔLt(10 cd/m²)/ΔLt(log-average), clamped to the display's 1 – 100 cd/m².
        let scale = s.table[0][2];
        for r in &s.table {
            assert_eq!(r[2], scale, "one slope");
            let want = (scale * r[0]).clamp(1.0, 100.0);
            assert!((r[1] - want).abs() <= 1e-9 * want, "Ld = scale · Lw: {r:?}");
        }
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[shipped("no-such-picture.hdr")]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        let office = shipped("sunny-office.hdr");
        for bad in [["x", "100"], ["100", "1"], ["100", "nan"]] {
            let args = [office.clone(), bad[0].into(), bad[1].into()];
            assert!(matches!(run(&args), Err(Failure::Usage(_))), "{bad:?}");
        }
    }
}
