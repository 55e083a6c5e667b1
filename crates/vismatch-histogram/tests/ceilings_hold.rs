//! The ceilings hold strictly (DESIGN §4 "Ceilings hold"): with
//! `FinalStep::Enforce` the adjusted curve, and the `JndPreserving` fallback, never have a
//! slope above their bound, dLd/dLw ≤ Ld/Lw (linear) or ≤ ΔLt(Ld)/ΔLt(Lw) (human, Table 1), at
//! any probed world luminance, with no tolerance from convergence: only float rounding.
//!
//! The slope is probed two ways at each point x = ln Lw: the curve's own `slope`, against the
//! bound at that point; and the difference quotient D = Δ ln Ld / Δ ln Lw over [x − δ, x + δ],
//! which is the mean of the curve's log-log slope there, against the larger of the bound's
//! values at the two ends (the bound is continuous or steps, and varies by O(δ²) from
//! monotone over so short a step). The allowance for D is the rounding of the logarithms
//! divided by the step, 64 ulps of |ln Ld| + |ln Lw| + 1 over 2δ.
//!
//! Probes: every bin's edges, centre, ±0.25 and ±0.48 of its width, and random points inside,
//! and beyond both ends. Histograms: smooth bumps, a bump with spikes, and two-level scenes,
//! from 10⁻⁶ to 10⁸ cd/m², binned by the paper's and pcond's layouts.

use proptest::collection::vec;
use proptest::prelude::*;
use vismatch_histogram::{
    adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalStep, HistogramBuilder,
    HistogramSpec, JndPreserving, LinearOperator, LogHistogram,
};

const STEP: f64 = 1e-6;

/// The bound on the log-log slope d ln Ld/d ln Lw: 1 (linear) or ΔLt(Ld)/ΔLt(Lw)·Lw/Ld.
fn log_bound(human: bool, ld: f64, lw: f64) -> f64 {
    if human {
        vismatch_tvi::ceiling_ratio(ld, lw) * lw / ld
    } else {
        1.0
    }
}

/// Checks a mapping `map` (Lw → Ld) and its `slope` at ln luminances `xs`: within the display,
/// monotonic, and under the bound both ways (module docs).
fn check_mapping(
    map: &dyn Fn(f64) -> f64,
    slope: &dyn Fn(f64) -> f64,
    xs: &mut [f64],
    display: &DisplayRange,
    human: bool,
) -> Result<(), TestCaseError> {
    xs.sort_by(f64::total_cmp);
    let (lo, hi) = (display.ld_min(), display.ld_max());
    let mut last = 0.0;
    for &x in xs.iter() {
        let lw = x.exp();
        let ld = map(lw);
        prop_assert!(ld >= lo && ld <= hi, "Ld {ld} outside [{lo}, {hi}] at Lw {lw}");
        prop_assert!(ld >= last, "not monotonic at Lw {lw}: {ld} < {last}");
        last = ld;
        let s = slope(lw);
        let bound = if human { vismatch_tvi::ceiling_ratio(ld, lw) } else { ld / lw };
        prop_assert!(
            s >= 0.0 && s <= bound * (1.0 + 1e-12),
            "slope {s} above the bound {bound} at Lw {lw}, Ld {ld}"
        );
        let (a, b) = ((x - STEP).exp(), (x + STEP).exp());
        let (da, db) = (map(a).ln(), map(b).ln());
        let run = b.ln() - a.ln();
        let d = (db - da) / run;
        let allowance =
            64.0 * f64::EPSILON * (1.0 + da.abs() + db.abs() + a.ln().abs() + b.ln().abs()) / run;
        let bound = log_bound(human, map(a), a).max(log_bound(human, map(b), b));
        prop_assert!(
            d <= bound + allowance,
            "difference quotient {d} above the bound {bound} (+{allowance}) at Lw {lw}"
        );
    }
    Ok(())
}

/// Weighted luminances of a scene, ln cd/m² centres over 10⁻⁶..10⁸.
fn scene() -> impl Strategy<Value = Vec<(f64, f64)>> {
    let decade = -6.0f64..8.0;
    let bump = (decade.clone(), 0.02f64..1.5, 0.1f64..10.0);
    prop_oneof![
        vec(bump.clone(), 1..5).prop_map(|bumps| {
            let mut s = Vec::new();
            for (c, sigma, w) in bumps {
                add_bump(&mut s, c, sigma, w);
            }
            s
        }),
        (bump, vec((decade.clone(), 1.0f64..300.0), 1..6)).prop_map(|((c, sigma, w), spikes)| {
            let mut s = Vec::new();
            add_bump(&mut s, c, sigma, w);
            s.extend(spikes.into_iter().map(|(d, w)| (10f64.powf(d), w)));
            s
        }),
        (decade, 0.5f64..8.0, 0.01f64..0.3, 0.02f64..0.98).prop_map(|(c, gap, sigma, share)| {
            let mut s = Vec::new();
            add_bump(&mut s, c, sigma, 10.0 * share);
            add_bump(&mut s, c + gap, sigma, 10.0 * (1.0 - share));
            s
        }),
    ]
}

/// A log-normal bump of `sigma` decades about 10^`centre`, within 10⁻⁶..10⁸ cd/m².
fn add_bump(samples: &mut Vec<(f64, f64)>, centre: f64, sigma: f64, weight: f64) {
    for k in 0..=60 {
        let t = -3.0 + 0.1 * f64::from(k);
        let decade = centre + sigma * t;
        if (-6.0..=8.0).contains(&decade) {
            samples.push((10f64.powf(decade), weight * (-0.5 * t * t).exp()));
        }
    }
}

fn histogram(samples: &[(f64, f64)], pcond: bool, bins: usize) -> Option<LogHistogram> {
    let spec = if pcond { HistogramSpec::pcond() } else { HistogramSpec::paper() };
    let spec = HistogramSpec { bins, ..spec };
    let lo = samples.iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let hi = samples.iter().map(|s| s.0).fold(0.0, f64::max);
    let mut b = HistogramBuilder::new(lo, hi, &spec).ok()?;
    for &(l, w) in samples {
        b.add(l, w);
    }
    let h = b.build();
    (h.total() > 0.0).then_some(h)
}

fn display() -> impl Strategy<Value = DisplayRange> {
    (-0.5f64..3.5, 0.5f64..4.0)
        .prop_map(|(m, r)| DisplayRange::new(10f64.powf(m), 10f64.powf(r)).expect("valid"))
}

/// `PROPTEST_CASES` when set, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), ..ProptestConfig::default() })]

    /// The adjusted curve under `FinalStep::Enforce`, from the paper's and pcond's loops.
    #[test]
    fn enforced_curves_stay_under_their_ceilings(
        samples in scene(),
        layout in (any::<bool>(), 8usize..=160),
        d in display(),
        fractions in vec(0.0f64..1.0, 3),
    ) {
        let Some(h) = histogram(&samples, layout.0, layout.1) else { return Ok(()) };
        let ratio = vismatch_tvi::ceiling_ratio;
        for human in [false, true] {
            let ceiling = if human { Ceiling::Human(&ratio) } else { Ceiling::Linear };
            for base in [AdjustOptions::paper(ceiling), AdjustOptions::pcond(ceiling)] {
                let opts = AdjustOptions { final_step: FinalStep::Enforce, ..base };
                let curve = match adjust(&h, &d, &opts) {
                    Ok(Adjustment::Compressed { curve, .. }) => curve,
                    Ok(Adjustment::NoCompressionNeeded { .. }) => continue,
                    Err(e) => return Err(TestCaseError::fail(format!("adjust failed: {e}"))),
                };
                prop_assert_eq!(curve.convergence().last_trimmings, 0.0, "rebuilt curve");
                let w = curve.bin_width();
                let mut xs: Vec<f64> = (0..curve.bins())
                    .flat_map(|i| {
                        let c = curve.bin_center(i);
                        [-0.5, -0.48, -0.25, 0.0, 0.25, 0.48]
                            .into_iter()
                            .chain(fractions.iter().map(|f| f - 0.5))
                            .map(move |f| c + f * w)
                    })
                    .collect();
                xs.extend([curve.bw_max(), curve.bw_min() - 1.0, curve.bw_max() + 1.0]);
                check_mapping(
                    &|lw| curve.display_luminance(lw),
                    &|lw| curve.slope(lw),
                    &mut xs,
                    &d,
                    human,
                )?;
            }
        }
    }

    /// The same on arbitrary counts over arbitrary bounds, down to two bins 15 ln units wide.
    #[test]
    fn enforced_curves_stay_under_their_ceilings_on_arbitrary_counts(
        bins in 2usize..=100,
        lo in -14.0f64..18.0,
        width in 0.5f64..30.0,
        counts in vec(prop_oneof![2 => Just(0.0), 3 => 0.0f64..10.0, 2 => 10.0f64..1e4], 100),
        d in display(),
    ) {
        let Ok(mut h) = LogHistogram::new(lo, lo + width, bins) else { return Ok(()) };
        for (i, &c) in counts.iter().take(bins).enumerate() {
            if c > 0.0 {
                h.add(h.bin_center(i).exp(), c);
            }
        }
        if h.total() <= 0.0 {
            return Ok(());
        }
        let ratio = vismatch_tvi::ceiling_ratio;
        for human in [false, true] {
            let ceiling = if human { Ceiling::Human(&ratio) } else { Ceiling::Linear };
            let opts = AdjustOptions { final_step: FinalStep::Enforce, ..AdjustOptions::paper(ceiling) };
            let curve = match adjust(&h, &d, &opts) {
                Ok(Adjustment::Compressed { curve, .. }) => curve,
                Ok(Adjustment::NoCompressionNeeded { .. }) => continue,
                Err(e) => return Err(TestCaseError::fail(format!("adjust failed: {e}"))),
            };
            let w = curve.bin_width();
            let mut xs: Vec<f64> = (0..curve.bins())
                .flat_map(|i| {
                    let c = curve.bin_center(i);
                    [-0.5, -0.48, -0.3, -0.1, 0.0, 0.1, 0.3, 0.48].map(move |f| c + f * w)
                })
                .collect();
            xs.push(curve.bw_max());
            check_mapping(&|lw| curve.display_luminance(lw), &|lw| curve.slope(lw), &mut xs, &d, human)?;
        }
    }

    /// The JND-preserving fallback over world ranges that fit the display (and some that do
    /// not, as after "no compression needed"), anchored anywhere in the range.
    #[test]
    fn jnd_preserving_curves_never_exceed_the_jnd_ceiling(
        lo in -6.0f64..7.0,
        share in 0.0f64..1.4,
        at in 0.0f64..1.0,
        d in display(),
        probes in vec(-0.2f64..1.2, 24),
    ) {
        let decades = share * d.range().log10();
        let (lw_lo, lw_hi) = (10f64.powf(lo), 10f64.powf(lo + decades));
        let avg = 10f64.powf(lo + at * decades);
        let ratio = vismatch_tvi::ceiling_ratio;
        let curve = JndPreserving::new(avg, [lw_lo, lw_hi], &d, &ratio)
            .map_err(|e| TestCaseError::fail(format!("{e}")))?;
        let mut xs: Vec<f64> = probes
            .iter()
            .map(|p| (lo + p * decades.max(0.5)) * std::f64::consts::LN_10)
            .chain([lw_lo.ln(), lw_hi.ln(), avg.ln()])
            .collect();
        check_mapping(
            &|lw| curve.display_luminance(lw),
            &|lw| curve.slope(lw),
            &mut xs,
            &d,
            true,
        )?;
        let [_, ld_a] = curve.anchor();
        if ld_a > d.ld_min() && ld_a < d.ld_max() {
            let got = curve.display_luminance(avg);
            prop_assert!((got / ld_a - 1.0).abs() < 1e-12, "anchor {got} vs Ward's {ld_a}");
        }
    }

    /// The linear ceiling's fallback, the plain linear operator, meets its own bound
    /// dLd/dLw ≤ Ld/Lw everywhere: it is equal to it where Ld = scale·Lw and 0 on the clamps.
    #[test]
    fn the_linear_operator_meets_the_linear_bound(
        log_avg in -6.0f64..8.0,
        d in display(),
        probes in vec(-9.0f64..11.0, 32),
    ) {
        let op = LinearOperator::from_log_average(10f64.powf(log_avg), &d, &Ceiling::Linear)
            .map_err(|e| TestCaseError::fail(format!("{e}")))?;
        let scale = op.scale();
        // The clamps themselves: Lw at which scale·Lw reaches Ldmin and Ldmax.
        let mut xs: Vec<f64> = probes.iter().map(|p| p * std::f64::consts::LN_10).collect();
        xs.extend([(d.ld_min() / scale).ln(), (d.ld_max() / scale).ln()]);
        let slope = |lw: f64| {
            let ld = scale * lw;
            if ld > d.ld_min() && ld < d.ld_max() { scale } else { 0.0 }
        };
        check_mapping(&|lw| op.display_luminance(lw), &slope, &mut xs, &d, false)?;
    }
}
