//! The JND-preserving fallback against a slow, obviously correct reference, and
//! against Ward's factor on the emergency-lit panel of the issue.

use vismatch_histogram::{Ceiling, DisplayRange, HistogramError, JndPreserving, LinearOperator};
use vismatch_tvi::{ceiling_ratio, threshold, BREAKPOINTS};

/// ∫ dL/ΔLt(L) from `l1` to `l2` (Table 1), by composite Simpson's rule in ln L on every branch
/// separately (each is smooth), 2000 steps a branch: a relative error far below 10⁻¹².
fn jnd_count(l1: f64, l2: f64) -> f64 {
    let (y1, y2) = (l1.ln(), l2.ln());
    let (lo, hi) = (y1.min(y2), y1.max(y2));
    let mut cuts: Vec<f64> = BREAKPOINTS
        .iter()
        .map(|b| b * std::f64::consts::LN_10)
        .filter(|&b| b > lo && b < hi)
        .collect();
    cuts.insert(0, lo);
    cuts.push(hi);
    let f = |y: f64| y.exp() / threshold(y.exp());
    let mut sum = 0.0;
    for w in cuts.windows(2) {
        let n = 2000;
        let h = (w[1] - w[0]) / f64::from(n);
        // Stay off the breakpoint itself, where the other branch's value applies.
        let mut s = f(w[0] + 1e-13) + f(w[1] - 1e-13);
        for k in 1..n {
            s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(w[0] + f64::from(k) * h);
        }
        sum += s * h / 3.0;
    }
    if y2 >= y1 {
        sum
    } else {
        -sum
    }
}

/// The reference mapping: the Ld with the same JND count from Ward's anchor as Lw, by bisection
/// in ln Ld, clamped to the display.
fn reference(lw: f64, avg: f64, display: &DisplayRange) -> f64 {
    let mid = (display.ld_min() * display.ld_max()).sqrt();
    let ld_a = ceiling_ratio(mid, avg) * avg;
    let want = jnd_count(avg, lw);
    let (mut lo, mut hi) = (display.ld_min().ln(), display.ld_max().ln());
    if jnd_count(ld_a, lo.exp()) >= want {
        return lo.exp();
    }
    if jnd_count(ld_a, hi.exp()) <= want {
        return hi.exp();
    }
    for _ in 0..64 {
        let m = 0.5 * (lo + hi);
        if jnd_count(ld_a, m.exp()) < want {
            lo = m;
        } else {
            hi = m;
        }
    }
    (0.5 * (lo + hi)).exp()
}

#[test]
fn the_curve_keeps_the_jnd_count_to_below_f32_rounding() {
    // Scenes that fit the 100:1 display: the panel, a mesopic and a scotopic room, a
    // daylit one, and one that does not fit (both clamps reached).
    let cases = [
        (0.1, [0.01, 1.0], DisplayRange::default()),
        (0.3, [0.02, 2.0], DisplayRange::default()),
        (3e-5, [1e-6, 1e-4], DisplayRange::default()),
        (300.0, [30.0, 3000.0], DisplayRange::new(300.0, 1000.0).expect("display")),
        (1.0, [1e-4, 1e4], DisplayRange::default()),
    ];
    let ratio = ceiling_ratio;
    for (avg, range, display) in cases {
        let curve = JndPreserving::new(avg, range, &display, &ratio).expect("curve");
        for k in 0..=40 {
            let lw = range[0] * (range[1] / range[0]).powf(f64::from(k) / 40.0);
            let (got, want) = (curve.display_luminance(lw), reference(lw, avg, &display));
            let err = (got / want - 1.0).abs();
            assert!(err < 6e-8, "avg {avg}, Lw {lw}: Ld {got} vs reference {want} ({err:e})");
        }
    }
}

#[test]
fn wards_factor_exceeds_the_jnd_ceiling_on_the_panel_and_the_curve_does_not() {
    // The emergency-lit control panel: 0.01-1 cd/m², log-average about 0.1.
    let display = DisplayRange::default();
    let ratio = ceiling_ratio;
    let ward = LinearOperator::from_log_average(0.1, &display, &Ceiling::Human(&ratio))
        .expect("Ward's factor");
    assert!((ward.scale() - 26.6).abs() < 0.5, "it scales the world by {}", ward.scale());
    let curve = JndPreserving::new(0.1, [0.01, 1.0], &display, &ratio).expect("curve");
    let mut ward_worst = 0.0f64;
    for k in 0..=200 {
        let lw = 0.01 * 100f64.powf(f64::from(k) / 200.0);
        let ld = ward.display_luminance(lw);
        if ld > display.ld_min() && ld < display.ld_max() {
            ward_worst = ward_worst.max(ward.scale() / ceiling_ratio(ld, lw));
        }
        let ld = curve.display_luminance(lw);
        let s = curve.slope(lw);
        assert!(s <= ceiling_ratio(ld, lw) * (1.0 + 1e-12), "slope {s} at {lw}");
    }
    assert!(ward_worst > 4.0, "Ward's factor reaches {ward_worst} times the bound");
    // The same anchor, and at it the JND curve is no steeper than the bound either.
    let at = curve.display_luminance(0.1);
    assert!((at / ward.display_luminance(0.1) - 1.0).abs() < 1e-12, "anchor {at}");
}

#[test]
fn clamped_and_flat_where_the_curve_leaves_the_display_or_the_world_range() {
    let display = DisplayRange::default();
    let ratio = ceiling_ratio;
    let curve = JndPreserving::new(1.0, [1e-4, 1e4], &display, &ratio).expect("curve");
    assert_eq!(curve.display_luminance(1e-4), display.ld_min(), "the bottom is black");
    assert_eq!(curve.display_luminance(1e4), display.ld_max(), "the top is white");
    assert_eq!((curve.slope(1e-4), curve.slope(1e4)), (0.0, 0.0), "flat on the clamps");
    let narrow = JndPreserving::new(1.0, [0.5, 2.0], &display, &ratio).expect("curve");
    let [lo, hi] = narrow.world_range();
    assert!((lo - 0.5).abs() < 1e-12 && (hi - 2.0).abs() < 1e-12, "range [{lo}, {hi}]");
    let (bottom, top) = (narrow.display_luminance(0.5), narrow.display_luminance(2.0));
    assert!(bottom > display.ld_min() && top < display.ld_max(), "inside the display");
    for lw in [0.1, 1e-30] {
        assert_eq!(narrow.display_luminance(lw), bottom, "flat below the range: {lw}");
        assert_eq!(narrow.slope(lw), 0.0, "slope 0 below: {lw}");
    }
    for lw in [0.0, f64::NAN, -1.0] {
        assert_eq!(narrow.display_luminance(lw), display.ld_min(), "black: {lw}");
        assert_eq!(narrow.slope(lw), 0.0, "slope 0: {lw}");
    }
    for lw in [10.0, f64::INFINITY] {
        assert_eq!(narrow.display_luminance(lw), top, "flat above the range: {lw}");
        assert_eq!(narrow.slope(lw), 0.0, "slope 0 above: {lw}");
    }
    let [pieces_world, pieces_display] = narrow.pieces();
    assert!(pieces_world > 0 && pieces_display > 0, "tables built");
}

#[test]
fn bad_input_is_an_error_naming_the_value() {
    let display = DisplayRange::default();
    let ratio = ceiling_ratio;
    let err = |r: Result<JndPreserving, HistogramError>| r.expect_err("invalid").to_string();
    assert_eq!(
        err(JndPreserving::new(0.0, [1.0, 2.0], &display, &ratio)),
        "invalid log-average luminance 0 cd/m² (expected finite > 0)",
        "log-average"
    );
    assert_eq!(
        err(JndPreserving::new(1.0, [2.0, 1.0], &display, &ratio)),
        "invalid world range [2, 1] cd/m² (expected finite, 0 < min <= max)",
        "range"
    );
    assert!(JndPreserving::new(1.0, [f64::NAN, 1.0], &display, &ratio).is_err(), "NaN range");
    let nan = |_: f64, _: f64| f64::NAN;
    assert!(
        matches!(
            JndPreserving::new(1.0, [0.5, 2.0], &display, &nan),
            Err(HistogramError::InvalidCeilingRatio { .. })
        ),
        "NaN bound"
    );
    let unbounded = |ld: f64, lw: f64| if ld > 50.0 { f64::INFINITY } else { ld / lw };
    assert!(
        matches!(
            JndPreserving::new(1.0, [0.5, 2.0], &display, &unbounded),
            Err(HistogramError::InvalidCeilingRatio { .. })
        ),
        "an infinite threshold has no JND count"
    );
}

#[test]
fn built_within_a_needed_range_it_is_the_whole_curve_there_and_flat_beyond() {
    let display = DisplayRange::default();
    let ratio = ceiling_ratio;
    let full_range = [1e-9, 1e10];
    // A dim office (0.3-30 cd/m²), a night scene and a bright one: the same curve inside the
    // needed range, to the rounding of J's running sum, for a fraction of the pieces.
    for (avg, needed) in [(3.0, [3e-5, 3e5]), (0.01, [1e-7, 10.0]), (300.0, [0.03, 3e7])] {
        let full = JndPreserving::new(avg, full_range, &display, &ratio).expect("full curve");
        let part =
            JndPreserving::within(avg, full_range, needed, &display, &ratio).expect("curve within");
        let [lo, hi] = part.world_range();
        assert!(lo <= needed[0] && hi >= needed[1], "[{lo}, {hi}] holds {needed:?}");
        assert!(lo >= full_range[0] && hi <= full_range[1] * (1.0 + 1e-12), "[{lo}, {hi}]");
        let (pf, pp) = (full.pieces(), part.pieces());
        assert!(pp[0] < pf[0] && pp[1] == pf[1], "world pieces {pp:?} of {pf:?}");
        let steps = 4000;
        for k in 0..=steps {
            let lw = needed[0] * (needed[1] / needed[0]).powf(f64::from(k) / f64::from(steps));
            let (a, b) = (full.display_luminance(lw), part.display_luminance(lw));
            assert!((a - b).abs() <= 1e-13 * a, "Ld at {lw}: {a} vs {b}");
            let (sa, sb) = (full.slope(lw), part.slope(lw));
            assert!((sa - sb).abs() <= 1e-12 * sa.abs(), "slope at {lw}: {sa} vs {sb}");
        }
        assert_eq!(part.display_luminance(lo * 1e-3), part.display_luminance(lo), "flat below");
        assert_eq!(part.display_luminance(hi * 1e3), part.display_luminance(hi), "flat above");
    }
    // The whole range needed: the curve of `new`, exactly.
    let full = JndPreserving::new(1.0, full_range, &display, &ratio).expect("full curve");
    let same = JndPreserving::within(1.0, full_range, full_range, &display, &ratio).expect("same");
    assert_eq!(full, same, "within the whole range is new");
    let bad = JndPreserving::within(1.0, full_range, [0.0, 1.0], &display, &ratio);
    assert!(matches!(bad, Err(HistogramError::InvalidWorldRange { .. })), "{bad:?}");
}

/// Where Ward's factor maps the log-average near the display's middle, the anchor lands on a
/// boundary between two display pieces, an ulp or two from either side. The lookups must find
/// the piece that holds it: CI once found the next piece (its start an ulp above), whose
/// derivative there was taken as 0, and the slope came out as 1/0 (the case below is that
/// proptest failure, kept in ceilings_hold.proptest-regressions beside this file). Swept over
/// anchors around it, and probed an ulp either side, the slope stays finite, positive and under
/// its bound; the old lookups fail the sweep.
#[test]
fn the_slope_at_a_piece_boundary_is_that_of_the_piece_holding_it() {
    let ratio = ceiling_ratio;
    let display = DisplayRange::new(6.326_309_229_022_726, 962.174_581_887_874_1).expect("display");
    let (lo, decades) = (-4.501_369_687_533_72, 1.259_244_893_256_670_7 * display.range().log10());
    for k in 0..=400 {
        let at = 0.96 + 0.024 * f64::from(k) / 400.0;
        let at = if k == 200 { 0.972_052_801_673_736_4 } else { at };
        let avg = 10f64.powf(lo + at * decades);
        let range = [10f64.powf(lo), 10f64.powf(lo + decades)];
        let curve = JndPreserving::new(avg, range, &display, &ratio).expect("curve");
        for lw in [avg.next_down(), avg, avg.next_up()] {
            let (ld, s) = (curve.display_luminance(lw), curve.slope(lw));
            let bound = ratio(ld, lw);
            assert!(s > 0.0 && s <= bound * (1.0 + 1e-12), "slope {s} (bound {bound}) at {lw}");
        }
    }
}
