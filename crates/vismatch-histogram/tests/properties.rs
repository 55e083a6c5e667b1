//! Property tests: after adjustment the mapping is monotonic, stays within [Ldmin, Ldmax], and
//! its slope respects the ceiling (DESIGN §4 "Ceilings hold") within the tolerance the stopping
//! rule leaves: the paper's and pcond's loops as they are. With `FinalStep::Enforce` the
//! ceilings hold with no such tolerance; `ceilings_hold.rs` tests that.
//!
//! Tolerance derivation (linear ceiling, curve from the trimmed histogram). The last pass cut
//! each bin to c = T·Δb/ΔBd with T = `pass_total`; the curve's total is T' = T − t, t =
//! `last_trimmings`, so in every bin dBde/dBw = ΔBd·f/(T'·Δb) ≤ T/T'. Within a bin that ratio is
//! constant, so dLd/dLw ≤ (T/T')·Ld/Lw everywhere. The stopping rule bounds t by 2.5 % of the
//! original (paper) or current (pcond) total, hence T/T' ≤ 1/0.975 under pcond's rule.
//!
//! Human ceiling. With ρ(Lw, Ld) = ΔLt(Ld)/ΔLt(Lw) · Lw/Ld, the cut was to ρ·c with Ld from the
//! pass's P. Trimming t changes P by at most t/T', so ln Ld moves by at most ΔBd·t/T'; Table 1's
//! log-log slope lies in [0, 1] on each branch, so ln ρ moves no faster than ln Ld, except for
//! the steps between branches (down 0.0120 decades at 10^−1.44 and 0.0031 at 10^1.9; measured
//! in vismatch-tvi's tests): at bin centres the tolerance is T/T' · exp(ΔBd·t/T') · 10^0.0152.
//! Away from the centre, by a distance δ in Bw, d ln ρ/dBw ∈ [−k, 1] with k = dBde/dBw, which
//! adds exp(max(k, 1)·δ) and the steps for Lw as well (another 10^0.0152).
//!
//! pcond's lagging curve (cumulative from before the last pass) is the very histogram the
//! ceilings were computed from, so it exceeds them by at most the weight trimmed from one bin:
//! dBde/dBw ≤ ρ + ΔBd·t/(T·Δb) at bin centres.

use proptest::collection::vec;
use proptest::prelude::*;
use vismatch_histogram::{
    adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalCumulative, HistogramBuilder,
    HistogramSpec, LogHistogram, ToneCurve,
};

/// Table 1's downward steps, 0.0120 + 0.0032 decades, as a factor.
const STEPS: f64 = 1.0357;
const FLOAT: f64 = 1.0 + 1e-9;

fn histogram() -> impl Strategy<Value = LogHistogram> {
    let count = prop_oneof![2 => Just(0.0), 3 => 0.0f64..10.0, 2 => 10.0f64..1e4];
    (2usize..=100, -12.0f64..8.0, 0.5f64..30.0, vec(count, 100)).prop_filter_map(
        "empty histogram",
        |(bins, lo, width, counts)| {
            let mut h = LogHistogram::new(lo, lo + width, bins).ok()?;
            for (i, &c) in counts.iter().take(bins).enumerate() {
                if c > 0.0 {
                    h.add(h.bin_center(i).exp(), c);
                }
            }
            (h.total() > 0.0).then_some(h)
        },
    )
}

/// Histograms as the pipeline builds them: sample luminances over up to 20 decades binned by
/// the paper's or pcond's layout (floor, pcond's widened top and prepended bin with its bottom
/// spread), some with pcond's point samples, rather than arbitrary counts on arbitrary bounds.
fn built_histogram() -> impl Strategy<Value = LogHistogram> {
    let layout = (any::<bool>(), 2usize..=100);
    let samples = vec((0.0f64..1.0, 0.1f64..10.0), 1..300);
    let points = vec(0.0f64..1.0, 0..100);
    (layout, -9.0f64..3.0, 0.0f64..20.0, samples, points).prop_filter_map(
        "nothing visible",
        |((pcond, bins), lo, decades, samples, points)| {
            let spec = if pcond { HistogramSpec::pcond() } else { HistogramSpec::paper() };
            let spec = HistogramSpec { bins: bins.max(2), ..spec };
            let at = |t: f64| 10f64.powf(lo + decades * t);
            let (lmin, lmax) = samples
                .iter()
                .map(|&(t, _)| at(t))
                .chain(points.iter().map(|&t| at(t)))
                .fold((f64::INFINITY, 0.0f64), |(a, b), l| (a.min(l), b.max(l)));
            let mut b = HistogramBuilder::new(lmin, lmax, &spec).ok()?;
            for &(t, w) in &samples {
                b.add(at(t), w);
            }
            let pts: Vec<f64> = points.iter().map(|&t| at(t)).collect();
            b.add_point_samples(&pts);
            let h = b.build();
            (h.total() > 0.0).then_some(h)
        },
    )
}

fn display() -> impl Strategy<Value = DisplayRange> {
    (1.0f64..1000.0, 2.0f64..1000.0).prop_map(|(m, r)| DisplayRange::new(m, r).expect("valid"))
}

/// Points at which to probe: each bin's centre and four offsets, plus beyond both ends.
fn probes(c: &ToneCurve) -> Vec<(usize, f64)> {
    let w = c.bin_width();
    let mut v: Vec<(usize, f64)> = (0..c.bins())
        .flat_map(|i| [0.0, -0.48, -0.25, 0.25, 0.48].map(|f| (i, c.bin_center(i) + f * w)))
        .collect();
    v.push((0, c.bw_min() - 1.0));
    v.push((c.bins() - 1, c.bw_max() + 1.0));
    v
}

fn check_monotonic_in_range(c: &ToneCurve, d: &DisplayRange) -> Result<(), TestCaseError> {
    let mut bws: Vec<f64> = probes(c).into_iter().map(|p| p.1).collect();
    bws.sort_by(f64::total_cmp);
    let mut last = 0.0;
    for bw in bws {
        let lw = bw.exp();
        let ld = c.display_luminance(lw);
        prop_assert!(ld >= d.ld_min() && ld <= d.ld_max(), "Ld {ld} outside the display at {lw}");
        prop_assert!(ld >= last, "not monotonic at {lw}: {ld} < {last}");
        let s = c.slope(lw);
        prop_assert!(s.is_finite() && s >= 0.0, "slope {s} at {lw}");
        last = ld;
    }
    Ok(())
}

/// ΔLt(Ld)/ΔLt(Lw) for the human ceiling, Ld/Lw for the linear one: the bound on dLd/dLw.
fn bound(human: bool, ld: f64, lw: f64) -> f64 {
    if human {
        vismatch_tvi::ceiling_ratio(ld, lw)
    } else {
        ld / lw
    }
}

fn check_ceiling(c: &ToneCurve, human: bool) -> Result<(), TestCaseError> {
    let conv = c.convergence();
    let (t, tp) = (conv.pass_total, conv.pass_total - conv.last_trimmings);
    let span = c.display().log_range();
    let mut centre_tol = t / tp * FLOAT;
    if human {
        centre_tol *= (span * conv.last_trimmings / tp).exp() * STEPS;
    }
    for (i, bw) in probes(c) {
        let lw = bw.exp();
        if !(bw > c.bw_min() && bw < c.bw_max()) {
            continue;
        }
        let ld = c.display_luminance(lw);
        let slope = c.slope(lw);
        let k = slope * lw / ld;
        let delta = (bw - c.bin_center(i)).abs();
        let tol = if human && delta > 0.0 {
            centre_tol * (k.max(1.0) * delta).exp() * STEPS
        } else {
            centre_tol
        };
        let b = bound(human, ld, lw);
        prop_assert!(slope <= b * tol, "slope {slope} > {b} × {tol} at Lw {lw} (bin {i})");
    }
    Ok(())
}

fn check_lagging_ceiling(c: &ToneCurve, human: bool) -> Result<(), TestCaseError> {
    let conv = c.convergence();
    let span = c.display().log_range();
    let excess = span * conv.last_trimmings / (conv.pass_total * c.bin_width());
    for i in 0..c.bins() {
        let lw = c.bin_center(i).exp();
        let ld = c.display_luminance(lw);
        let k = c.slope(lw) * lw / ld;
        let rho = bound(human, ld, lw) * lw / ld;
        prop_assert!(k <= (rho + excess) * FLOAT, "bin {i}: dBde/dBw {k} > {rho} + {excess}");
    }
    Ok(())
}

fn run(
    h: &LogHistogram,
    d: &DisplayRange,
    opts: &AdjustOptions<'_>,
    human: bool,
) -> Result<(), TestCaseError> {
    match adjust(h, d, opts) {
        Ok(Adjustment::Compressed { curve, trimmed_fraction, .. }) => {
            prop_assert!((0.0..=1.0).contains(&trimmed_fraction), "fraction {trimmed_fraction}");
            check_monotonic_in_range(&curve, d)?;
            match opts.final_cumulative {
                FinalCumulative::Trimmed => check_ceiling(&curve, human)?,
                FinalCumulative::BeforeLastPass => check_lagging_ceiling(&curve, human)?,
            }
        }
        Ok(Adjustment::NoCompressionNeeded { iterations }) => {
            prop_assert!(iterations >= 1, "at least one pass before giving up");
        }
        Err(e) => return Err(TestCaseError::fail(format!("adjust failed: {e}"))),
    }
    Ok(())
}

/// `PROPTEST_CASES` when set (a longer local run), else `default`: an explicit case count would
/// otherwise override the variable.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(64), ..ProptestConfig::default() })]

    /// The same ceilings on the histograms the pipeline builds (both bin layouts, point samples).
    #[test]
    fn ceilings_hold_on_built_histograms(h in built_histogram(), d in display()) {
        let ratio = vismatch_tvi::ceiling_ratio;
        for human in [false, true] {
            let ceiling = if human { Ceiling::Human(&ratio) } else { Ceiling::Linear };
            run(&h, &d, &AdjustOptions::paper(ceiling), human)?;
            run(&h, &d, &AdjustOptions::pcond(ceiling), human)?;
        }
    }

    #[test]
    fn linear_ceiling_holds(h in histogram(), d in display()) {
        run(&h, &d, &AdjustOptions::paper(Ceiling::Linear), false)?;
        run(&h, &d, &AdjustOptions::pcond(Ceiling::Linear), false)?;
    }

    #[test]
    fn human_ceiling_holds(h in histogram(), d in display()) {
        let ratio = vismatch_tvi::ceiling_ratio;
        run(&h, &d, &AdjustOptions::paper(Ceiling::Human(&ratio)), true)?;
        run(&h, &d, &AdjustOptions::pcond(Ceiling::Human(&ratio)), true)?;
        let fresh = AdjustOptions { final_cumulative: FinalCumulative::Trimmed, ..AdjustOptions::pcond(Ceiling::Human(&ratio)) };
        run(&h, &d, &fresh, true)?;
    }

    #[test]
    fn naive_equalisation_is_the_cumulative(h in histogram(), d in display()) {
        let Ok(Adjustment::Compressed { curve, iterations, .. }) = adjust(&h, &d, &AdjustOptions::paper(Ceiling::None)) else {
            return Err(TestCaseError::fail("naive equalisation always maps"));
        };
        prop_assert_eq!(iterations, 0, "no passes");
        let mut sum = 0.0;
        for (i, &f) in h.counts().iter().enumerate() {
            prop_assert!((curve.cumulative()[i] - sum / h.total()).abs() < 1e-12, "P at edge {}", i);
            sum += f;
        }
        check_monotonic_in_range(&curve, &d)?;
    }

    #[test]
    fn from_samples_never_panics_and_counts_what_it_keeps(
        samples in vec(prop_oneof![
            4 => (-9.0f64..9.0).prop_map(|e| 10f64.powf(e)),
            1 => Just(0.0), 1 => Just(f64::NAN), 1 => Just(f64::INFINITY), 1 => Just(-1.0),
        ], 0..200),
        pcond in any::<bool>(),
    ) {
        let spec = if pcond { HistogramSpec::pcond() } else { HistogramSpec::paper() };
        let Ok(h) = LogHistogram::from_samples(&samples, &spec) else {
            return Ok(());
        };
        let kept: Vec<f64> = samples.iter().copied()
            .filter(|l| l.is_finite() && *l > 0.0 && l.ln() >= h.bw_min() && l.ln() <= h.bw_max())
            .collect();
        prop_assert_eq!(h.total(), kept.len() as f64, "every in-range sample counted once");
        let r = h.rejected();
        prop_assert_eq!(r.below + r.above + r.invalid + kept.len(), samples.len(), "tallies add up");
        let avg = h.log_average().expect("non-empty");
        let lo = kept.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = kept.iter().copied().fold(0.0, f64::max);
        prop_assert!(avg >= lo * (1.0 - 1e-12) && avg <= hi * (1.0 + 1e-12), "log-average {} in [{}, {}]", avg, lo, hi);
    }
}
