//! Histogram adjustment against hand-worked cases (paper eq 2-7, DESIGN §1.8).

use vismatch_histogram::{
    adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalCumulative, FinalStep,
    HistogramError, HistogramSpec, LogHistogram, StopRule, ToneCurve,
};
use vismatch_tvi::{Ferwerda1996, PcondThreshold, ThresholdModel};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Four bins over Bw ∈ [0, 8] (Δb = 2) with counts [1, 8, 1, 0], display 1-100 cd/m².
fn four_bins() -> LogHistogram {
    let mut h = LogHistogram::new(0.0, 8.0, 4).expect("valid bounds");
    for (i, w) in [1.0, 8.0, 1.0].into_iter().enumerate() {
        assert!(h.add(h.bin_center(i).exp(), w), "bin {i} sample counted");
    }
    h
}

fn compressed(a: Adjustment) -> (ToneCurve, usize, f64) {
    match a {
        Adjustment::Compressed { curve, iterations, trimmed_fraction } => {
            (curve, iterations, trimmed_fraction)
        }
        Adjustment::NoCompressionNeeded { iterations } => {
            panic!("expected compression, got none after {iterations} passes")
        }
    }
}

// Hand computation, linear ceiling (eq 5c). ΔBd = ln 100 = 4.605170, so the ceiling is
// c = T·Δb/ΔBd = 0.434294·T. Only bin 1 ever exceeds it (bins 0 and 2 hold 1 < c throughout):
//
// | pass | T at start | c        | bin 1 → c           | trimmed  | paper: ≤ 0.25? | pcond: ≤ 0.025·T? |
// |------|------------|----------|---------------------|----------|----------------|-------------------|
// | 1    | 10         | 4.342945 | 8 → 4.342945        | 3.657055 | no             | no                |
// | 2    | 6.342945   | 2.754706 | 4.342945 → 2.754706 | 1.588239 | no             | no                |
// | 3    | 4.754706   | 2.064943 |                     | 0.689763 | no             | no                |
// | 4    | 4.064943   | 1.765382 |                     | 0.299560 | no             | no                |
// | 5    | 3.765382   | 1.635285 |                     | 0.130097 | yes: stop      | no (0.094135)     |
// | 6    | 3.635285   | 1.578784 |                     | 0.056501 |                | yes (0.090882)    |
//
// Paper: final counts [1, 1.635285, 1, 0], T = 3.635285, trimmed 1 − 3.635285/10 = 0.636472,
// P at the edges [0, 1/T, 2.635285/T, 1, 1] = [0, 0.275082, 0.724918, 1, 1].
// Ld(Bw) = 1 · 100^P(Bw): Bw = 1 → P = 0.137541, Ld = 1.884003; Bw = 3 → P = 0.5, Ld = 10;
// Bw = 5 → P = 0.862459, Ld = 53.078468; Bw ≥ 6 → 100.
// pcond (current-total stop, cumulative from the start of the last pass): 6 passes and, since
// pass 6 starts from the paper's final histogram, the same curve. With a fresh cumulative after
// pass 6: counts [1, 1.578784, 1, 0], P = [0, 0.279425, 0.720575, 1, 1].
#[test]
fn linear_ceiling_matches_the_hand_computation() {
    let hist = four_bins();
    let display = DisplayRange::new(100.0, 100.0).expect("valid display");
    let (curve, iterations, trimmed) =
        compressed(adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Linear)).expect("ok"));
    assert_eq!(iterations, 5, "paper stops after pass 5");
    assert!(close(trimmed, 0.636472, 1e-6), "trimmed fraction {trimmed}");
    let want = [0.0, 0.275082, 0.724918, 1.0, 1.0];
    for (p, w) in curve.cumulative().iter().zip(want) {
        assert!(close(*p, w, 1e-6), "P {p} vs hand {w}");
    }
    for (bw, ld) in [(1.0, 1.884003), (3.0, 10.0), (5.0, 53.078468), (6.5, 100.0)] {
        let got = curve.display_luminance(f64::exp(bw));
        assert!(close(got, ld, 1e-5), "Ld at Bw {bw}: {got} vs hand {ld}");
    }
    let conv = curve.convergence();
    assert!(close(conv.pass_total, 3.765382, 1e-6), "pass total {}", conv.pass_total);
    assert!(close(conv.last_trimmings, 0.130097, 1e-6), "last trim {}", conv.last_trimmings);

    let (pc, pit, _) =
        compressed(adjust(&hist, &display, &AdjustOptions::pcond(Ceiling::Linear)).expect("ok"));
    assert_eq!(pit, 6, "pcond's current-total rule needs pass 6");
    for (p, q) in pc.cumulative().iter().zip(curve.cumulative()) {
        assert!(close(*p, *q, 1e-12), "pcond lagging curve is the paper's: {p} vs {q}");
    }
    let fresh = AdjustOptions {
        final_cumulative: FinalCumulative::Trimmed,
        ..AdjustOptions::pcond(Ceiling::Linear)
    };
    let (fc, _, _) = compressed(adjust(&hist, &display, &fresh).expect("ok"));
    for (p, w) in fc.cumulative().iter().zip([0.0, 0.279425, 0.720575, 1.0, 1.0]) {
        assert!(close(*p, w, 1e-6), "fresh P {p} vs hand {w}");
    }
}

#[test]
fn weber_thresholds_make_the_human_ceiling_linear() {
    // With ΔLt(L) = L the ratio ΔLt(Ld)/ΔLt(Lw) is Ld/Lw and eq 7c reduces to eq 5c.
    let hist = four_bins();
    let display = DisplayRange::default();
    let weber = |ld: f64, lw: f64| (0.01 * ld) / (0.01 * lw);
    let human = adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&weber))).expect("ok");
    let linear = adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Linear)).expect("ok");
    let ((h, hi, _), (l, li, _)) = (compressed(human), compressed(linear));
    assert_eq!(hi, li, "same passes");
    for (a, b) in h.cumulative().iter().zip(l.cumulative()) {
        assert!(close(*a, *b, 1e-12), "same P: {a} vs {b}");
    }
}

#[test]
fn naive_equalisation_gives_the_cumulative_distribution_exactly() {
    let hist = four_bins();
    let display = DisplayRange::default();
    let (curve, iterations, trimmed) =
        compressed(adjust(&hist, &display, &AdjustOptions::paper(Ceiling::None)).expect("ok"));
    assert_eq!((iterations, trimmed), (0, 0.0), "no trimming");
    assert_eq!(curve.cumulative(), &[0.0, 0.1, 0.9, 1.0, 1.0], "P = running sums / 10");
    // Eq 4 between edges: halfway through bin 1, P = 0.5, Ld = sqrt(Ldmin·Ldmax) = 10.
    assert!(close(curve.display_luminance(3f64.exp()), 10.0, 1e-12), "Ld at Bw = 3");
    // Eq 3: slope of Bde in bin 1 = ΔBd · f/(T·Δb) = 4.60517 · 8/20.
    let lw = 2.5f64.exp();
    let k = curve.slope(lw) * lw / curve.display_luminance(lw);
    assert!(close(k, 100f64.ln() * 0.4, 1e-12), "dBde/dBw = {k}");
}

#[test]
fn a_peak_with_outliers_needs_no_compression() {
    // 1000 samples at 10 cd/m² and one at 10⁴: the range exceeds 100:1 only through the outlier.
    let mut samples = vec![10.0; 1000];
    samples.push(1e4);
    let hist = LogHistogram::from_samples(&samples, &HistogramSpec::paper()).expect("samples");
    let display = DisplayRange::default();
    assert!(!hist.fits_display(&display), "range 1000:1 exceeds the display");
    for opts in [AdjustOptions::paper(Ceiling::Linear), AdjustOptions::pcond(Ceiling::Linear)] {
        let got = adjust(&hist, &display, &opts).expect("ok");
        assert!(
            matches!(got, Adjustment::NoCompressionNeeded { iterations } if iterations >= 1),
            "trimmed below 2.5 %: {got:?}"
        );
    }
}

#[test]
fn single_bin_histograms() {
    let display = DisplayRange::default();
    // Wider than the display: the ceiling T·Δb/ΔBd exceeds T, nothing is trimmed, and the curve
    // is the straight line from (bw_min, Ldmin) to (bw_max, Ldmax) in log-log.
    let mut wide = LogHistogram::new(0.0, 10.0, 1).expect("one bin");
    wide.add(5f64.exp(), 3.0);
    let (curve, it, trimmed) =
        compressed(adjust(&wide, &display, &AdjustOptions::default()).expect("ok"));
    assert_eq!((it, trimmed), (1, 0.0), "one pass, no trimming");
    assert!(close(curve.log_display(2.5), 1.0f64.ln() + 100f64.ln() * 0.25, 1e-12), "ramp");
    // Narrower than the display: each pass cuts the bin to ΔBd-th of itself until it vanishes.
    let mut narrow = LogHistogram::new(0.0, 2.0, 1).expect("one bin");
    narrow.add(1f64.exp(), 3.0);
    let got = adjust(&narrow, &display, &AdjustOptions::default()).expect("ok");
    assert!(matches!(got, Adjustment::NoCompressionNeeded { .. }), "{got:?}");
}

#[test]
fn all_equal_samples_fit_any_display() {
    for spec in [HistogramSpec::paper(), HistogramSpec::pcond()] {
        let hist = LogHistogram::from_samples(&[5.0; 10], &spec).expect("samples");
        assert!(hist.bw_max() > hist.bw_min(), "{spec:?}: positive width");
        assert_eq!(hist.total(), 10.0, "{spec:?}: all counted");
        let display = DisplayRange::new(100.0, 1.5).expect("display");
        assert!(hist.fits_display(&display), "{spec:?}: fits a 1.5:1 display");
        let got = adjust(&hist, &display, &AdjustOptions::default()).expect("ok");
        assert!(matches!(got, Adjustment::NoCompressionNeeded { .. }), "{spec:?}: {got:?}");
    }
}

#[test]
fn invalid_options_and_empty_histograms_are_errors() {
    let hist = four_bins();
    let display = DisplayRange::default();
    for tolerance in [0.0, 1.0, f64::NAN, -0.1] {
        let opts = AdjustOptions { tolerance, ..AdjustOptions::default() };
        let err = adjust(&hist, &display, &opts).expect_err("bad tolerance");
        assert!(matches!(err, HistogramError::InvalidTolerance { .. }), "{err}");
    }
    let opts = AdjustOptions { max_iterations: 0, ..AdjustOptions::default() };
    assert_eq!(
        adjust(&hist, &display, &opts).expect_err("zero limit").to_string(),
        "invalid iteration limit 0 (expected >= 1)",
        "message names the value"
    );
    let opts = AdjustOptions { max_iterations: 2, ..AdjustOptions::default() };
    let err = adjust(&hist, &display, &opts).expect_err("needs 5 passes");
    assert!(matches!(err, HistogramError::NotConverged { iterations: 2, .. }), "{err}");
    let empty = LogHistogram::new(0.0, 1.0, 10).expect("bounds");
    let err = adjust(&empty, &display, &AdjustOptions::default()).expect_err("empty");
    assert_eq!(err.to_string(), "histogram total 0 (expected > 0)", "message");
    let nan = |_: f64, _: f64| f64::NAN;
    let err =
        adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&nan))).expect_err("NaN");
    assert!(matches!(err, HistogramError::InvalidCeilingRatio { .. }), "{err}");
    let zero = |_: f64, _: f64| 0.0;
    let err =
        adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&zero))).expect_err("zero");
    assert!(
        err.to_string().starts_with("ceiling ratio ΔLt(Ld)/ΔLt(Lw) is 0 at Ld "),
        "message names the value: {err}"
    );
}

#[test]
fn stop_rules_differ_only_in_the_total_they_compare_with() {
    let hist = four_bins();
    let display = DisplayRange::default();
    let run = |stop_rule| {
        let opts = AdjustOptions { stop_rule, ..AdjustOptions::paper(Ceiling::Linear) };
        compressed(adjust(&hist, &display, &opts).expect("ok")).1
    };
    assert_eq!((run(StopRule::OriginalTotal), run(StopRule::CurrentTotal)), (5, 6), "passes");
}

#[test]
fn curve_handles_non_finite_input() {
    let hist = four_bins();
    let display = DisplayRange::default();
    let (curve, _, _) = compressed(adjust(&hist, &display, &AdjustOptions::default()).expect("ok"));
    let (lo, hi) = (display.ld_min(), display.ld_max());
    for (lw, want) in
        [(f64::NAN, lo), (0.0, lo), (-3.0, lo), (f64::NEG_INFINITY, lo), (f64::INFINITY, hi)]
    {
        assert_eq!(curve.display_luminance(lw), want, "Ld({lw})");
        assert_eq!(curve.slope(lw), 0.0, "slope({lw})");
    }
    assert_eq!(curve.log_display(f64::NAN), lo.ln(), "NaN Bw");
    assert_eq!(curve.table().len(), 4, "one row per bin");
}

/// The eq 7 bound of any threshold model, as [`Ceiling::Human`] takes it.
fn bound_of<M: ThresholdModel>(model: &M) -> impl Fn(f64, f64) -> f64 + Sync + '_ {
    |ld, lw| model.ceiling_ratio(ld, lw)
}

/// Curve bits and passes of one adjustment, or `None` when no compression is needed.
fn outcome(hist: &LogHistogram, display: &DisplayRange, opts: &AdjustOptions<'_>) -> Vec<u64> {
    match adjust(hist, display, opts).expect("adjusts") {
        Adjustment::Compressed { curve, iterations, .. } => {
            let mut bits: Vec<u64> = curve.cumulative().iter().map(|p| p.to_bits()).collect();
            bits.push(iterations as u64);
            bits
        }
        Adjustment::NoCompressionNeeded { iterations } => vec![iterations as u64],
    }
}

// pcond's `htcontrs` (PcondThreshold) is Table 1 (Ferwerda1996) except below the floor break:
// its constant 1.38e-3 cd/m² applies below 1.148e-4 cd/m² instead of 10^-2.86 below
// 10^-3.94 = 1.14815e-4, and its rod branch covers the sliver between the two. So the two models
// adjust a histogram identically, to the last bit, unless a bin centre or a display luminance
// lies below 10^-3.94.
#[test]
fn pcond_and_table1_thresholds_differ_only_below_the_floor_break() {
    let floor_break = 10f64.powf(vismatch_tvi::BREAKPOINTS[0]);
    let (pcond, table1) = (bound_of(&PcondThreshold), bound_of(&Ferwerda1996));
    let grid: Vec<f64> = (0..=400).map(|k| 10f64.powf(-7.0 + 0.03 * f64::from(k))).collect();
    let mut differ_below = 0;
    for &ld in &grid {
        for &lw in &grid {
            let same = pcond(ld, lw).to_bits() == table1(ld, lw).to_bits();
            if ld >= floor_break && lw >= floor_break {
                assert!(same, "bounds differ at Ld {ld}, Lw {lw} above the floor break");
            } else if !same {
                differ_below += 1;
            }
        }
    }
    assert!(differ_below > 0, "the models differ somewhere below the break");

    // A peak at 0.01-0.02 cd/m² over a spread from 2e-4 to 200 cd/m²: the ceilings cut the peak.
    let mut peaked: Vec<f64> = (0..400).map(|k| 0.01 * 1.001f64.powi(k)).collect();
    peaked.extend((0..100).map(|k| 2e-4 * 1.15f64.powi(k)));
    let bright = LogHistogram::from_samples(&peaked, &HistogramSpec::paper()).expect("samples");
    // A peak at 1e-5 cd/m² in a spread from 1e-6 to 4000 cd/m², binned with pcond's floor.
    let mut dimmed: Vec<f64> = (0..400).map(|k| 1e-5 * 1.001f64.powi(k)).collect();
    dimmed.extend((0..100).map(|k| 1e-6 * 1.25f64.powi(k)));
    let dim = LogHistogram::from_samples(&dimmed, &HistogramSpec::pcond()).expect("samples");
    assert!(bright.bw_min().exp() >= floor_break, "bright scene above the break");
    let displays = [DisplayRange::default(), DisplayRange::new(1.0, 1000.0).expect("dim display")];
    for options in [AdjustOptions::paper, AdjustOptions::pcond] {
        let (p, t) = (options(Ceiling::Human(&pcond)), options(Ceiling::Human(&table1)));
        for d in &displays {
            let got = outcome(&bright, d, &p);
            assert!(got.len() > 1 && got[got.len() - 1] >= 2, "{d:?}: trimmed, compressed");
            assert_eq!(got, outcome(&bright, d, &t), "{d:?}: same bits");
        }
        assert_ne!(
            outcome(&dim, &displays[0], &p),
            outcome(&dim, &displays[0], &t),
            "scene below the break"
        );
    }
}

// FinalStep::Enforce on the hand-computed histogram. The paper's passes cut bin 1 to
// c_{n+1} = (2 + c_n)·Δb/ΔBd (the table above); their limit is the fixed point
// c* = 2·0.4342945/(1 − 0.4342945) = 1.5354076, which the final step constructs: counts
// [1, c*, 1, 0], T = 3.5354076, and bin 1's slope ΔBd·c*/(T·Δb) = 1 exactly, where the paper's
// curve (c = 1.635285) is 3.6 % steeper than the linear operator.
#[test]
fn enforcing_the_linear_ceiling_reaches_the_fixed_point() {
    let hist = four_bins();
    let display = DisplayRange::new(100.0, 100.0).expect("valid display");
    let slope_in_bin_1 = |c: &ToneCurve| {
        let lw = 3f64.exp();
        c.slope(lw) * lw / c.display_luminance(lw)
    };
    let (paper, _, _) =
        compressed(adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Linear)).expect("ok"));
    assert!(close(slope_in_bin_1(&paper), 1.035787, 1e-6), "paper: {}", slope_in_bin_1(&paper));
    for base in [AdjustOptions::paper(Ceiling::Linear), AdjustOptions::pcond(Ceiling::Linear)] {
        let opts = AdjustOptions { final_step: FinalStep::Enforce, ..base };
        let (curve, iterations, trimmed) = compressed(adjust(&hist, &display, &opts).expect("ok"));
        assert_eq!(
            iterations,
            if base.stop_rule == StopRule::OriginalTotal { 5 } else { 6 },
            "the loop's passes"
        );
        let r = 2.0 / 100f64.ln();
        let c = 2.0 * r / (1.0 - r);
        let counts = curve.counts();
        assert!(close(counts[1], c, 1e-8), "bin 1 at the fixed point: {} vs {c}", counts[1]);
        assert_eq!([counts[0], counts[2], counts[3]], [1.0, 1.0, 0.0], "other bins untouched");
        assert!(close(slope_in_bin_1(&curve), 1.0, 1e-8), "slope {}", slope_in_bin_1(&curve));
        assert!(slope_in_bin_1(&curve) <= 1.0 + 1e-15, "never above the linear operator");
        assert!(close(trimmed, 1.0 - (2.0 + c) / 10.0, 1e-8), "trimmed {trimmed}");
        let conv = curve.convergence();
        assert_eq!(conv.last_trimmings, 0.0, "nothing left to trim");
        assert!((1..=3).contains(&conv.final_sweeps), "sweeps {}", conv.final_sweeps);
    }
}

#[test]
fn the_final_step_is_off_unless_asked_for() {
    for opts in [
        AdjustOptions::default(),
        AdjustOptions::paper(Ceiling::Linear),
        AdjustOptions::pcond(Ceiling::Linear),
    ] {
        assert_eq!(opts.final_step, FinalStep::None, "{opts:?}");
    }
    assert_eq!(FinalStep::default(), FinalStep::None, "default");
    // Naive equalisation has no ceiling to enforce.
    let hist = four_bins();
    let display = DisplayRange::default();
    let naive =
        AdjustOptions { final_step: FinalStep::Enforce, ..AdjustOptions::paper(Ceiling::None) };
    let (curve, iterations, _) = compressed(adjust(&hist, &display, &naive).expect("ok"));
    assert_eq!((iterations, curve.cumulative()), (0, &[0.0, 0.1, 0.9, 1.0, 1.0][..]), "eq 4");
}

#[test]
fn a_histogram_no_curve_can_span_needs_no_compression_under_the_final_step() {
    // One bin 2 ln units wide, narrower than the display's 4.6: at slope 1 it rises by 2 only.
    let display = DisplayRange::default();
    let mut narrow = LogHistogram::new(0.0, 2.0, 1).expect("one bin");
    narrow.add(1f64.exp(), 3.0);
    let ratio = vismatch_tvi::ceiling_ratio;
    for ceiling in [Ceiling::Linear, Ceiling::Human(&ratio)] {
        let opts =
            AdjustOptions { final_step: FinalStep::Enforce, ..AdjustOptions::paper(ceiling) };
        let got = adjust(&narrow, &display, &opts).expect("ok");
        assert!(matches!(got, Adjustment::NoCompressionNeeded { .. }), "{ceiling:?}: {got:?}");
    }
    let nan = |_: f64, _: f64| f64::NAN;
    let opts = AdjustOptions {
        final_step: FinalStep::Enforce,
        ..AdjustOptions::paper(Ceiling::Human(&nan))
    };
    let err = adjust(&four_bins(), &display, &opts).expect_err("NaN bound");
    assert!(matches!(err, HistogramError::InvalidCeilingRatio { .. }), "{err}");
}

#[test]
fn enforcing_the_human_ceiling_keeps_every_bin_under_it() {
    // The pcond conformance scene's histogram is in pcond_x.rs; here a peak over a wide spread,
    // where the paper's last pass leaves bins above eq 7c's bound.
    let mut samples: Vec<f64> = (0..400).map(|k| 0.01 * 1.001f64.powi(k)).collect();
    samples.extend((0..100).map(|k| 2e-4 * 1.15f64.powi(k)));
    let hist = LogHistogram::from_samples(&samples, &HistogramSpec::paper()).expect("samples");
    let display = DisplayRange::default();
    let ratio = vismatch_tvi::ceiling_ratio;
    // Largest slope/bound over 9 points in each bin.
    let worst = |c: &ToneCurve| {
        let w = c.bin_width();
        (0..c.bins())
            .flat_map(|i| (0..9).map(move |f| c.bin_center(i) + (f64::from(f) / 8.0 - 0.5) * w))
            .map(|bw| {
                let lw = bw.exp();
                c.slope(lw) / vismatch_tvi::ceiling_ratio(c.display_luminance(lw), lw)
            })
            .fold(0.0, f64::max)
    };
    let (paper, _, _) = compressed(
        adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&ratio))).expect("ok"),
    );
    let opts = AdjustOptions {
        final_step: FinalStep::Enforce,
        ..AdjustOptions::paper(Ceiling::Human(&ratio))
    };
    let (strict, _, _) = compressed(adjust(&hist, &display, &opts).expect("ok"));
    assert!(worst(&paper) > 1.01, "the paper's curve runs above: {}", worst(&paper));
    let w = worst(&strict);
    assert!(w <= 1.0 / (1.0 + vismatch_histogram::CEILING_MARGIN) * (1.0 + 1e-12), "{w}");
    assert!(w > 0.99, "and close under it, where a bin is capped: {w}");
}
