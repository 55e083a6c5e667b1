//! Table 1 of the threshold-versus-intensity model.
//!
//! Provenance: G. Ward Larson, H. Rushmeier, C. Piatko, "A Visibility Matching Tone Reproduction
//! Operator for High Dynamic Range Scenes", IEEE TVCG 3(4), 1997 (LBNL-39882), Table 1, which
//! reproduces the fit of J. Ferwerda, S. Pattanaik, P. Shirley, D. Greenberg, "A Model of Visual
//! Adaptation for Realistic Image Synthesis", SIGGRAPH 96, pp. 249-258:
//!
//! | log10 La          | log10 ΔLt(La)                  |
//! |-------------------|--------------------------------|
//! | < −3.94           | −2.86                          |
//! | −3.94 … −1.44     | (0.405 log10 La + 1.6)^2.18 − 2.86 |
//! | −1.44 … −0.0184   | log10 La − 0.395               |
//! | −0.0184 … 1.9     | (0.249 log10 La + 0.65)^2.7 − 0.72 |
//! | > 1.9             | log10 La − 1.255               |
//!
//! RADIANCE's `pcond` (LBNL-ETA/Radiance, src/px/pcond3.c, `htcontrs`) evaluates the same table
//! but tests the floor as La < 1.148e-4 and returns 1.38e-3 there.
//! The gaps asserted below were measured by evaluating both neighbouring branches at each
//! breakpoint (python3, IEEE doubles): +6.9336e-6, −1.19874e-2, −3.714e-7, −3.13752e-3.

use vismatch_tvi::{
    ceiling_ratio, log10_threshold, threshold, Ferwerda1996, PcondThreshold, ThresholdModel,
    BREAKPOINTS,
};

/// The five branches written out independently of the crate, indexed 0..5.
fn branch(i: usize, x: f64) -> f64 {
    match i {
        0 => -2.86,
        1 => (0.405 * x + 1.6).powf(2.18) - 2.86,
        2 => x - 0.395,
        3 => (0.249 * x + 0.65).powf(2.7) - 0.72,
        _ => x - 1.255,
    }
}

/// log10 La sweep from 1e-9 to 1e9 cd/m² in steps of 1e-4 decades.
fn sweep() -> impl Iterator<Item = f64> {
    (0..=180_000).map(|k| -9.0 + f64::from(k) * 1e-4)
}

#[test]
fn branches_match_table_1_inside_each_interval() {
    let samples =
        [(-6.0, 0), (-3.0, 1), (-2.0, 1), (-1.0, 2), (-0.5, 2), (0.0, 3), (1.0, 3), (3.0, 4)];
    for (x, i) in samples {
        let got = log10_threshold(x);
        assert_eq!(got, branch(i, x), "log10 La = {x} should use branch {i}");
    }
    // Spot values worked by hand: La = 100 cd/m² → 2 − 1.255; La = 0.1 → −1 − 0.395.
    assert!((threshold(100.0) - 10f64.powf(0.745)).abs() < 1e-12, "Weber cone branch at 100");
    assert!((threshold(0.1) - 10f64.powf(-1.395)).abs() < 1e-15, "Weber rod branch at 0.1");
}

#[test]
fn breakpoints_use_the_upper_branch_and_gaps_are_as_measured() {
    let expected_gap = [6.9336e-6, -1.19874e-2, -3.714e-7, -3.13752e-3];
    let tolerance = [1e-9, 1e-7, 1e-10, 1e-8];
    for (k, &b) in BREAKPOINTS.iter().enumerate() {
        assert_eq!(
            log10_threshold(b),
            branch(k + 1, b),
            "breakpoint {b} belongs to branch {}",
            k + 1
        );
        let below = log10_threshold(b - 1e-12);
        assert!((below - branch(k, b)).abs() < 1e-9, "just below {b} is branch {k}");
        let gap = branch(k + 1, b) - branch(k, b);
        assert!(
            (gap - expected_gap[k]).abs() < tolerance[k],
            "gap at {b}: measured {gap:e}, expected {:e}",
            expected_gap[k]
        );
        // The step seen by the implemented function across the breakpoint is the same gap.
        let step = log10_threshold(b) - below;
        assert!((step - gap).abs() < 1e-9, "step {step:e} vs gap {gap:e} at {b}");
    }
}

#[test]
fn monotonic_within_branches_and_drops_only_at_two_breakpoints() {
    let mut previous: Option<(f64, f64)> = None;
    let mut largest_drop = 0.0f64;
    for x in sweep() {
        let y = log10_threshold(x);
        assert!(y.is_finite(), "finite at {x}");
        if let Some((px, py)) = previous {
            if y < py {
                let crossed = BREAKPOINTS.iter().find(|&&b| px < b && b <= x);
                assert!(
                    matches!(crossed, Some(&b) if b == -1.44 || b == 1.9),
                    "decrease between {px} and {x} is not at a stepping breakpoint"
                );
                largest_drop = largest_drop.max(py - y);
            }
        }
        previous = Some((x, y));
    }
    // Globally non-decreasing up to the −1.44 step: within 0.0120 decades.
    assert!(largest_drop > 0.011 && largest_drop < 0.0120, "largest drop {largest_drop}");
    // Off the steps, the function rises: ΔLt(1e9) ≫ ΔLt(1e-9).
    assert!(threshold(1e9) > threshold(1e-9) * 1e9, "overall rise");
}

#[test]
fn agrees_with_pcond_htcontrs() {
    // pcond3.c `htcontrs`: 1.38e-3 below La = 1.148e-4, otherwise 10^(Table 1 upper branches).
    let htcontrs = |la: f64| {
        if la < 1.148e-4 {
            1.38e-3
        } else {
            let x = la.log10();
            let i = BREAKPOINTS.iter().skip(1).filter(|&&b| x >= b).count() + 1;
            10f64.powf(branch(i, x))
        }
    };
    let mut worst = 0.0f64;
    for x in sweep() {
        let la = 10f64.powf(x);
        let ours = threshold(la);
        let theirs = htcontrs(la);
        let rel = (ours / theirs - 1.0).abs();
        worst = worst.max(rel);
        assert_eq!(PcondThreshold.threshold(la), theirs, "PcondThreshold = htcontrs at {la:e}");
        if la >= 1.1482e-4 {
            assert!(rel < 1e-12, "identical above the floor, La = {la:e}: {rel:e}");
        }
    }
    // The only difference is the floor constant: 10^-2.86 = 1.380384e-3 vs 1.38e-3.
    assert!((worst - 2.7843e-4).abs() < 1e-7, "worst relative difference {worst:e}");
}

#[test]
fn out_of_domain_inputs_never_give_nan() {
    let floor = 10f64.powf(-2.86);
    for la in [0.0, -0.0, -1.0, f64::NAN, f64::NEG_INFINITY, 1e-310, f64::MIN_POSITIVE / 2.0] {
        assert_eq!(threshold(la), floor, "floor for {la:e}");
        assert!(!PcondThreshold.threshold(la).is_nan(), "pcond model finite for {la:e}");
    }
    assert_eq!(threshold(f64::INFINITY), f64::INFINITY, "+inf maps to +inf");
    assert_eq!(log10_threshold(f64::NAN), -2.86, "NaN log gives the floor");
    assert_eq!(ceiling_ratio(f64::INFINITY, f64::INFINITY), 1.0, "inf/inf is 1");
    assert_eq!(ceiling_ratio(f64::INFINITY, 1.0), f64::INFINITY, "inf/finite is inf");
    assert_eq!(ceiling_ratio(1.0, f64::INFINITY), 0.0, "finite/inf is 0");
    assert_eq!(ceiling_ratio(f64::NAN, f64::NAN), 1.0, "both dark: ratio 1");
    assert_eq!(Ferwerda1996.ceiling_ratio(f64::INFINITY, f64::INFINITY), 1.0, "trait default");
}

#[test]
fn ceiling_ratio_is_the_threshold_ratio() {
    for (ld, lw) in [(1.0, 1000.0), (50.0, 1e-3), (0.01, 1e5), (100.0, 100.0)] {
        let r = ceiling_ratio(ld, lw);
        assert_eq!(r, threshold(ld) / threshold(lw), "ratio at ({ld}, {lw})");
        assert_eq!(Ferwerda1996.ceiling_ratio(ld, lw), r, "trait agrees at ({ld}, {lw})");
    }
    assert_eq!(ceiling_ratio(100.0, 100.0), 1.0, "equal luminances give 1");
    // Both in the photopic Weber regime: the ratio is the luminance ratio (Weber's law).
    assert!((ceiling_ratio(200.0, 2000.0) - 0.1).abs() < 1e-12, "Weber ratio");
}
