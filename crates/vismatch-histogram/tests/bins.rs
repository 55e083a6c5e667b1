//! Bin layout rules (DESIGN §1.7): the paper's §4.2 and `pcond`'s `comphist`/`gethisto`
//! (LBNL-ETA/Radiance src/px/pcond3.c).

use vismatch_histogram::{
    BinRule, HistogramBuilder, HistogramError, HistogramSpec, LogHistogram, PCOND_TOP,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn paper_rule_spans_floor_or_minimum_to_maximum() {
    let spec = HistogramSpec::paper();
    assert_eq!((spec.bins, spec.rule, spec.floor), (100, BinRule::Paper, 1e-4), "defaults");
    assert_eq!(HistogramSpec::default(), spec, "default is the paper");
    let h = LogHistogram::from_samples(&[0.01, 1.5, 100.0], &spec).expect("samples");
    assert!(close(h.bw_min(), 0.01f64.ln()) && close(h.bw_max(), 100f64.ln()), "extrema");
    assert_eq!(h.counts()[0], 1.0, "minimum in the first bin");
    assert_eq!(h.counts()[99], 1.0, "maximum on the top edge, in the last bin");
    // ln 1.5 = 0.405465 is 54.40 % of the way from ln 0.01 to ln 100.
    assert_eq!(h.counts()[54], 1.0, "1.5 cd/m² in bin 54");
    // Below the floor: bounds start at ln Lmin; darker samples are not counted.
    let h = LogHistogram::from_samples(&[1e-6, 5e-5, 1e-4, 1.0], &spec).expect("samples");
    assert!(close(h.bw_min(), 1e-4f64.ln()), "floor");
    assert_eq!((h.total(), h.rejected().below), (2.0, 2), "two below the floor");
}

#[test]
fn pcond_rule_widens_the_top_and_prepends_a_bin() {
    let spec = HistogramSpec::pcond();
    assert_eq!((spec.rule, spec.floor), (BinRule::Pcond, 1e-7), "pcond defaults");
    let h = LogHistogram::from_samples(&[1.0, 10.0, 100.0], &spec).expect("samples");
    let top = 101f64.ln();
    assert!(close(h.bw_max(), top), "top widened by 1 %: {}", h.bw_max());
    // N−1 bins from the minimum to the top, one more below.
    assert!(close(h.bw_min(), top - top * 100.0 / 99.0), "bottom {}", h.bw_min());
    assert!(close(h.bin_width(), top / 99.0), "width");
    // The minimum sits on the bin 0/1 edge; after "false samples at bottom" bins 0 and 1 share
    // its weight: (½, ½) if it landed in bin 1, (1, 0) if rounding put it in bin 0.
    let (b0, b1) = (h.counts()[0], h.counts()[1]);
    assert!((b0, b1) == (0.5, 0.5) || (b0, b1) == (1.0, 0.0), "bottom bins {b0}, {b1}");
    assert_eq!(h.total(), 3.0, "spreading keeps the total");
    assert!(close(h.mean_bw().expect("non-empty"), 1000f64.ln() / 3.0), "mean ln L");
}

#[test]
fn pcond_rule_clamps_to_its_floor_and_cap() {
    let spec = HistogramSpec::pcond();
    // A black pixel puts the minimum below Lmin: no prepended bin, no spreading.
    let h = LogHistogram::from_samples(&[0.0, 1e-3, 1.0], &spec).expect("samples");
    assert!(close(h.bw_min(), 1e-7f64.ln()), "floor");
    assert_eq!(h.counts()[0], 0.0, "nothing spread into bin 0");
    assert_eq!((h.total(), h.rejected().below), (2.0, 1), "black pixel below");
    // Above LMAX: top capped, brighter samples left out.
    let h = LogHistogram::from_samples(&[1.0, 5e6, 2e7], &spec).expect("samples");
    assert!(close(h.bw_max(), PCOND_TOP.ln()), "cap");
    assert_eq!((h.total(), h.rejected().above), (2.0, 1), "one above the cap");
}

#[test]
fn bad_samples_are_tallied_not_counted() {
    let samples = [f64::NAN, -1.0, f64::INFINITY, f64::NEG_INFINITY, 0.0, 1.0, 10.0];
    let h = LogHistogram::from_samples(&samples, &HistogramSpec::paper()).expect("two usable");
    let r = h.rejected();
    assert_eq!((r.invalid, r.below, h.total()), (4, 1, 2.0), "{r:?}");
    for bad in [&[][..], &[f64::NAN, -2.0][..], &[1e-9, 1e-5][..]] {
        let err = LogHistogram::from_samples(bad, &HistogramSpec::paper()).expect_err("none");
        assert!(matches!(err, HistogramError::NoVisibleSamples { .. }), "{bad:?}: {err}");
    }
    let mut h = LogHistogram::new(0.0, 1.0, 4).expect("bounds");
    assert!(!h.add(2.0, f64::NAN), "NaN weight");
    assert!(!h.add(2.0, -1.0), "negative weight");
    assert!(!h.add(10.0, 1.0), "above the top");
    assert!(h.add(1f64.exp(), 1.0), "top edge included");
    assert_eq!(h.rejected().above, 1, "tally");
}

#[test]
fn specs_and_bounds_are_validated() {
    let msg = |e: HistogramError| e.to_string();
    assert_eq!(
        msg(LogHistogram::new(0.0, 1.0, 0).expect_err("zero bins")),
        "invalid bin count 0 (expected 1..=65536)",
        "bins"
    );
    assert_eq!(
        msg(LogHistogram::new(1.0, 1.0, 5).expect_err("empty span")),
        "invalid histogram bounds [1, 1] (expected finite ln luminances, min < max)",
        "bounds"
    );
    let one_bin_pcond = HistogramSpec { bins: 1, ..HistogramSpec::pcond() };
    assert_eq!(
        msg(LogHistogram::from_samples(&[1.0], &one_bin_pcond).expect_err("needs 2")),
        "invalid bin count 1 (expected 2..=65536)",
        "pcond needs a bin to prepend"
    );
    let bad_floor = HistogramSpec { floor: -1.0, ..HistogramSpec::paper() };
    assert_eq!(
        msg(LogHistogram::from_samples(&[1.0], &bad_floor).expect_err("floor")),
        "invalid luminance floor -1 cd/m² (expected finite > 0)",
        "floor"
    );
}

#[test]
fn many_point_samples_give_the_same_bits_as_adding_them_one_by_one() {
    // Enough points for the logarithms to be taken in parallel, with invalid ones, zeros and
    // samples outside the range among them.
    let points: Vec<f64> = (0..100_000u32)
        .map(|k| match k % 997 {
            0 => f64::NAN,
            1 => -1.0,
            2 => 0.0,
            3 => 1e9,
            _ => 0.5 + f64::from(k % 1013) * 0.05,
        })
        .collect();
    let spec = HistogramSpec::pcond();
    let mut bulk = HistogramBuilder::new(0.5, 50.0, &spec).expect("layout");
    let mut single = HistogramBuilder::new(0.5, 50.0, &spec).expect("layout");
    for b in [&mut bulk, &mut single] {
        for l in [1.0, 2.0, 4.0, 8.0] {
            b.add(l, 1.0);
        }
    }
    bulk.add_point_samples(&points);
    let w = single.total() / points.len() as f64;
    for &l in &points {
        single.add(l, w);
    }
    let (bulk, single) = (bulk.build(), single.build());
    assert_eq!(bulk.rejected(), single.rejected(), "the same samples left out");
    let bits = |h: &LogHistogram| h.counts().iter().map(|c| c.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&bulk), bits(&single), "the same counts, bit for bit");
    assert_eq!(bulk.total().to_bits(), single.total().to_bits(), "the same total");
}

#[test]
fn builder_weights_point_samples_and_fixations_like_pcond() {
    let spec = HistogramSpec::pcond();
    let mut b = HistogramBuilder::new(0.5, 50.0, &spec).expect("layout");
    for l in [1.0, 2.0, 4.0, 8.0] {
        b.add(l, 1.0);
    }
    b.add_point_samples(&[0.5, 50.0]);
    assert!(close(b.total(), 8.0), "points weigh as much as the foveal samples");
    b.add_fixation_samples(&[3.0, 3.0], 0.2).expect("share");
    // share/(1 − share) · 8 = 2 in all.
    assert!(close(b.total(), 10.0), "fixations are 20 % of the result: {}", b.total());
    for share in [0.0, 1.0, 1.5, f64::NAN] {
        let err = b.add_fixation_samples(&[3.0], share).expect_err("bad share");
        assert!(matches!(err, HistogramError::InvalidFixationShare { .. }), "{share}: {err}");
    }
    let mut only = HistogramBuilder::new(1.0, 9.0, &spec).expect("layout");
    only.add_fixation_samples(&[2.0, 3.0], 1.0).expect("fixations alone");
    assert_eq!(only.build().total(), 2.0, "weight 1 each on an empty histogram");
}

#[test]
fn precomputed_histograms_follow_gethisto() {
    let spec = HistogramSpec::pcond();
    // log10 L = -1, -0.5, ..., 2 with the first and last rows empty.
    let rows: Vec<(f64, f64)> = [0.0, 3.0, 5.0, 2.0, 4.0, 1.0, 0.0]
        .iter()
        .enumerate()
        .map(|(i, &c)| (-1.0 + 0.5 * i as f64, c))
        .collect();
    let h = LogHistogram::from_precomputed(&rows, &spec).expect("valid rows");
    let ln10 = std::f64::consts::LN_10;
    let step = 0.5 * ln10;
    let top = -ln10 + 6.001 * step; // last non-empty row is 5: start + (5 + 1.001) step
    let bottom = -ln10 + 0.999 * step; // first non-empty row is 1: start + (1 − 0.001) step
    assert!(close(h.bw_max(), top), "top {}", h.bw_max());
    assert!(close(h.bw_min(), top - (top - bottom) * 100.0 / 99.0), "bottom {}", h.bw_min());
    assert!(close(h.total(), 15.0), "all counts kept");
    let uneven = [(0.0, 1.0), (0.5, 1.0), (1.2, 1.0)];
    let err = LogHistogram::from_precomputed(&uneven, &spec).expect_err("uneven");
    assert_eq!(err.to_string(), "invalid precomputed histogram at row 2: uneven step size", "msg");
    let err = LogHistogram::from_precomputed(&[(0.0, 0.0), (1.0, 0.0)], &spec).expect_err("zeros");
    assert!(matches!(err, HistogramError::InvalidPrecomputed { .. }), "{err}");
}
