//! Conformance with RADIANCE `pcond -x` (the mapping at each bin centre).
//!
//! Provenance: pcond from pyradiance 1.3.1 (RADIANCE `pcond3.c` 3.20, 2024-09-11). The scene is a
//! 42×42 grey picture, so that pcond's foveal image (42×42 for its default 40° view, through
//! `pfilt -1 -b -pa 0 -x 42 -y 42`, which is then the identity) is the picture itself, and its
//! "random" point samples (min(16·42·42, 42·42) of them) are every pixel, each of weight 1:
//! the histogram is deterministic and equals two copies of the pixels. Commands:
//!
//! ```text
//! pvalue -r -h -H -y 42 +x 42 -d pix3.txt > scene3.hdr   # 60 % near 1 cd/m², 15 % near 10^3.1,
//!                                                         # the rest spread over 10^-2..10^4
//! pvalue -h -H -df -b scene3.hdr                          # → data/scene3_pixels.txt (f32)
//! pcond    -x data/scene3_pcond_x.txt   scene3.hdr        # linear ceiling
//! pcond -s -x data/scene3_pcond_s_x.txt scene3.hdr        # human ceiling
//! pcond -l -x data/scene3_pcond_l_x.txt scene3.hdr        # linear operator; wrote EXPOSURE=3.7951
//! ```
//!
//! Measured agreement: bin centres to 4.3e-7 (print precision); Ld to 4.6e-7 at bins 2-99 and
//! 2.1e-3 at bins 0-1. The bottom difference is the minimum sample landing on the other side of
//! the bin 0/1 edge, which it sits on exactly: pcond computes luminance from the RGB floats with
//! its own white-balance matrix, and the last-bit difference decides the rounding.

use vismatch_histogram::{
    adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalCumulative, HistogramBuilder,
    HistogramSpec, LinearOperator, LogHistogram, ToneCurve,
};
use vismatch_tvi::{PcondThreshold, ThresholdModel};

fn parse_pairs(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter_map(|l| {
            let mut it = l.split_whitespace().map(|x| x.parse::<f64>().expect("number"));
            Some((it.next()?, it.next()?))
        })
        .collect()
}

fn scene() -> LogHistogram {
    let lum: Vec<f64> = include_str!("data/scene3_pixels.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| 179.0 * f64::from(l.trim().parse::<f32>().expect("f32")))
        .collect();
    assert_eq!(lum.len(), 42 * 42, "fixture size");
    let lo = lum.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = lum.iter().copied().fold(0.0, f64::max);
    let mut b = HistogramBuilder::new(lo, hi, &HistogramSpec::pcond()).expect("layout");
    for &l in &lum {
        b.add(l, 1.0);
    }
    b.add_point_samples(&lum);
    b.build()
}

fn curve(hist: &LogHistogram, opts: &AdjustOptions<'_>) -> ToneCurve {
    match adjust(hist, &DisplayRange::default(), opts).expect("adjusts") {
        Adjustment::Compressed { curve, .. } => curve,
        other => panic!("pcond compressed this scene: {other:?}"),
    }
}

/// Largest relative difference in Lw, in Ld at bins 0-1, and in Ld at bins 2 and up.
fn worst(ours: &[(f64, f64)], theirs: &[(f64, f64)]) -> (f64, f64, f64) {
    assert_eq!(ours.len(), theirs.len(), "row count");
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    let mut w = (0.0f64, 0.0f64, 0.0f64);
    for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
        w.0 = w.0.max(rel(a.0, b.0));
        if i < 2 {
            w.1 = w.1.max(rel(a.1, b.1));
        } else {
            w.2 = w.2.max(rel(a.1, b.1));
        }
    }
    w
}

fn assert_conforms(name: &str, ours: &[(f64, f64)], theirs: &[(f64, f64)]) {
    let (lw, bottom, rest) = worst(ours, theirs);
    assert!(lw < 1e-6, "{name}: bin centres differ by {lw:e}");
    assert!(rest < 1e-6, "{name}: Ld at bins 2.. differs by {rest:e}");
    assert!(bottom < 3e-3, "{name}: Ld at bins 0-1 differs by {bottom:e}");
}

#[test]
fn linear_ceiling_matches_pcond() {
    let theirs = parse_pairs(include_str!("data/scene3_pcond_x.txt"));
    let ours = curve(&scene(), &AdjustOptions::pcond(Ceiling::Linear)).table();
    assert_conforms("pcond -x", &ours, &theirs);
}

#[test]
fn human_ceiling_matches_pcond_s() {
    let theirs = parse_pairs(include_str!("data/scene3_pcond_s_x.txt"));
    let ratio = |ld: f64, lw: f64| PcondThreshold.ceiling_ratio(ld, lw);
    let hist = scene();
    let ours = curve(&hist, &AdjustOptions::pcond(Ceiling::Human(&ratio))).table();
    assert_conforms("pcond -s -x", &ours, &theirs);
    // pcond's mapping lags its last trimming pass; the paper's fresh cumulative is visibly off.
    let fresh = AdjustOptions {
        final_cumulative: FinalCumulative::Trimmed,
        ..AdjustOptions::pcond(Ceiling::Human(&ratio))
    };
    let (_, _, off) = worst(&curve(&hist, &fresh).table(), &theirs);
    assert!(off > 0.01, "fresh cumulative differs from pcond by {off:e}");
}

#[test]
fn linear_operator_matches_pcond_l_up_to_its_179_over_ldmax_factor() {
    let theirs = parse_pairs(include_str!("data/scene3_pcond_l_x.txt"));
    let hist = scene();
    let display = DisplayRange::default();
    let avg = hist.log_average().expect("non-empty");
    let op = LinearOperator::from_log_average(avg, &display, &Ceiling::Linear).expect("scale");
    // pcond's header records EXPOSURE = scalef = scale · 179/Ldmax (printed to 5 digits).
    let exposure = op.scale() * 179.0 / display.ld_max();
    assert!((exposure / 3.7951 - 1.0).abs() < 2e-5, "EXPOSURE {exposure}");
    // Its -x table prints scalef·Lw clamped, i.e. our Ld times 179/Ldmax.
    let scaled: Vec<(f64, f64)> = op
        .table(&hist)
        .iter()
        .map(|&(lw, _)| (lw, (exposure * lw).clamp(display.ld_min(), display.ld_max())))
        .collect();
    let (lw, bottom, rest) = worst(&scaled, &theirs);
    assert!(lw < 1e-6 && bottom < 1e-6 && rest < 1e-6, "pcond -l -x: {lw:e} {bottom:e} {rest:e}");
}
