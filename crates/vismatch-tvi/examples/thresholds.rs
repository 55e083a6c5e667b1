//! The eye's contrast thresholds across a real picture (Table 1 of the paper, after Ferwerda et
//! al. 1996), with vismatch-tvi alone: for each decade of luminance in the picture, the just
//! noticeable difference ΔLt, how many such steps the decade holds, and the slope the human
//! contrast ceiling (eq 7) allows a display to give it.
//!
//! ```sh
//! cargo run -p vismatch-tvi --example thresholds -- [IN.hdr] [LD]
//! ```
//!
//! Reads IN (default: the shipped `tests/data/valid/sunny-office.hdr`) and prints one row per
//! decade of pixel luminance; the ceiling column is ΔLt(LD)/ΔLt(La) for a display luminance LD
//! (default 10 cd/m², the middle of a 1–100 cd/m² display).

#[path = "../../vismatch-io/examples/support/picture.rs"]
mod picture;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use picture::{
    default_input, luminance_coefficients, pixel_luminances, positional, positive, read, sig,
    Failure,
};
use vismatch_core::cast::floor_index;
use vismatch_tvi::{threshold, BREAKPOINTS};

const USAGE: &str = "usage: thresholds [IN.hdr|IN.exr|IN.pfm] [LD]
  IN  default tests/data/valid/sunny-office.hdr
  LD  display luminance for the ceiling column, cd/m² (default 10)";

/// Decades are keyed by ⌊log10 L⌋ + this, so that every luminance above 10⁻⁴⁰ has an index.
const DECADE_OFFSET: f64 = 40.0;

/// One decade of luminance present in the picture.
#[derive(Clone, Copy, Debug)]
struct Decade {
    /// Its lower bound, cd/m².
    lo: f64,
    /// The share of the picture's pixels in it.
    share: f64,
    /// The log-mean luminance of those pixels, cd/m².
    la: f64,
    /// ΔLt(la), cd/m² (Table 1).
    dlt: f64,
    /// Just noticeable steps between the decade's darkest and brightest pixels.
    jnds: f64,
    /// ΔLt(LD)/ΔLt(la): the largest slope dLd/dLw the human ceiling allows here (eq 7).
    ceiling: f64,
}

/// What the example found, for its tests.
#[cfg_attr(not(test), expect(dead_code, reason = "the tests read what `run` found"))]
struct Summary {
    decades: Vec<Decade>,
    black: usize,
}

fn main() -> ExitCode {
    picture::main_with(USAGE, run)
}

/// Table 1's branch for a luminance.
fn branch(la: f64) -> &'static str {
    let x = la.log10();
    let names = ["rods, absolute", "rods", "rods, Weber", "cones", "cones, Weber"];
    names[BREAKPOINTS.iter().filter(|&&b| x >= b).count()]
}

/// ∫ dL / ΔLt(L) from `a` to `b` cd/m²: how many just noticeable steps lie between them
/// (midpoint rule in ln L, where the integrand L/ΔLt(L) is smooth within each branch).
fn jnds_between(a: f64, b: f64) -> f64 {
    const STEPS: usize = 256;
    let (la, lb) = (a.ln(), b.ln());
    let h = (lb - la) / STEPS as f64;
    (0..STEPS).map(|i| (la + (i as f64 + 0.5) * h).exp()).map(|l| l / threshold(l) * h).sum()
}

fn run(args: &[String]) -> Result<Summary, Failure> {
    let args = positional(args, 2)?;
    let input = args.first().map_or_else(default_input, PathBuf::from);
    let ld = args.get(1).map_or(Ok(10.0), |a| positive(a, "LD"))?;
    let picture = read(&input)?;
    let coef = luminance_coefficients(&picture.info);
    let lum = pixel_luminances(&picture, coef);

    // Per decade: pixel count, Σ ln L, darkest and brightest.
    let mut decades: BTreeMap<usize, (usize, f64, f64, f64)> = BTreeMap::new();
    let mut black = 0;
    for &l in &lum {
        if l < 1e-40 {
            black += 1;
            continue;
        }
        let e = decades.entry(floor_index(l.log10() + DECADE_OFFSET)).or_insert((0, 0.0, l, l));
        *e = (e.0 + 1, e.1 + l.ln(), e.2.min(l), e.3.max(l));
    }
    println!(
        "{}: {} pixels, {} black; the display at {} cd/m² for the ceiling",
        input.display(),
        lum.len(),
        black,
        sig(ld)
    );
    println!(
        "{:<19} {:>6} {:>9} {:>10} {:>8}  {:<15} {:>6} {:>8}",
        "decade cd/m²",
        "pixels",
        "La cd/m²",
        "ΔLt cd/m²",
        "ΔLt/La",
        "Table 1 branch",
        "JNDs",
        "ceiling"
    );
    let n = lum.len() as f64;
    let mut rows = Vec::new();
    for (&k, &(count, sum_ln, darkest, brightest)) in &decades {
        let lo = 10f64.powf(k as f64 - DECADE_OFFSET);
        let la = (sum_ln / count as f64).exp();
        let dlt = threshold(la);
        let d = Decade {
            lo,
            share: count as f64 / n,
            la,
            dlt,
            jnds: jnds_between(darkest, brightest),
            ceiling: threshold(ld) / dlt,
        };
        println!(
            "{:<19} {:>5.1}% {:>9} {:>10} {:>8}  {:<15} {:>6.1} {:>8}",
            format!("{} – {}", sig(d.lo), sig(10.0 * d.lo)),
            100.0 * d.share,
            sig(d.la),
            sig(d.dlt),
            sig(d.dlt / d.la),
            branch(d.la),
            d.jnds,
            sig(d.ceiling)
        );
        rows.push(d);
    }
    if let (Some(&(_, _, darkest, _)), Some(&(_, _, _, brightest))) =
        (decades.values().next(), decades.values().next_back())
    {
        println!(
            "darkest to brightest pixel: {:.0} just noticeable steps",
            jnds_between(darkest, brightest)
        );
    }
    Ok(Summary { decades: rows, black })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> String {
        default_input().with_file_name(name).display().to_string()
    }

    #[test]
    fn the_office_is_seen_by_the_cones() {
        let s = run(&[shipped("sunny-office.hdr")]).expect("runs");
        assert_eq!(s.black, 0, "no black pixels");
        let total: f64 = s.decades.iter().map(|d| d.share).sum();
        assert!((total - 1.0).abs() < 1e-9, "every pixel in a decade: {total}");
        // Above 10^1.9 cd/m², Table 1 is Weber's law: ΔLt = La · 10^−1.255, so a decade full of
        // pixels holds ln 10 / 10^−1.255 = 41.4 just noticeable steps.
        let weber = 10f64.powf(-1.255);
        let bright =
            s.decades.iter().find(|d| (d.lo - 100.0).abs() < 1e-9).expect("a 100 – 1000 decade");
        assert!((bright.dlt / bright.la - weber).abs() < 1e-12, "Weber fraction");
        assert!((bright.jnds - 41.4).abs() < 0.5, "{} steps", bright.jnds);
        // The ceiling of eq 7: steeper than 1 for scene levels brighter than the display.
        assert!(bright.ceiling < 1.0, "a 10 cd/m² display compresses 100+ cd/m²");
    }

    #[test]
    fn the_darkest_decades_hold_few_steps() {
        let s = run(&[shipped("extreme-range.hdr")]).expect("runs");
        // Below 10^−3.94 cd/m² the threshold is the constant 10^−2.86, larger than the
        // luminance itself: a whole decade there is less than one step.
        let dark = s.decades.iter().find(|d| d.lo < 1e-4).expect("a decade below 10⁻⁴");
        assert_eq!(dark.dlt, 10f64.powf(-2.86), "the rods' absolute threshold");
        assert!(dark.jnds < 1.0, "{} steps", dark.jnds);
    }

    #[test]
    fn bad_arguments_and_files_are_errors_not_panics() {
        let missing = run(&[shipped("no-such-picture.hdr")]);
        assert!(matches!(missing, Err(Failure::Input(_))), "missing file");
        let not_hdr = run(&[env!("CARGO_MANIFEST_DIR").to_string() + "/Cargo.toml"]);
        assert!(matches!(not_hdr, Err(Failure::Input(_))), "not a picture");
        let ld = run(&[shipped("sunny-office.hdr"), "bright".into()]);
        assert!(matches!(ld, Err(Failure::Usage(_))), "LD not a number");
    }
}
