//! The display range, the fit test, display-relative encoding (DESIGN §1.8, §1.10) and the
//! linear operator (§1.11; `scalef` in `mapimage`, LBNL-ETA/Radiance src/px/pcond.c).

use vismatch_histogram::{
    display_relative, fits_display, Ceiling, DisplayRange, HistogramError, HistogramSpec,
    LinearOperator, LogHistogram,
};

#[test]
fn display_range_is_validated_with_one_line_messages() {
    let d = DisplayRange::new(200.0, 50.0).expect("valid");
    assert_eq!((d.ld_max(), d.ld_min(), d.range()), (200.0, 4.0, 50.0), "accessors");
    assert!((d.log_range() - 50f64.ln()).abs() < 1e-12, "ΔBd");
    assert_eq!(
        DisplayRange::default(),
        DisplayRange::new(100.0, 100.0).expect("ok"),
        "pcond's default"
    );
    let msg = |r: Result<DisplayRange, HistogramError>| r.expect_err("invalid").to_string();
    assert_eq!(
        msg(DisplayRange::new(100.0, 0.5)),
        "invalid display range 0.5 (expected > 1 and <= 1e12)",
        "range"
    );
    assert_eq!(
        msg(DisplayRange::new(100.0, 1.0)),
        "invalid display range 1 (expected > 1 and <= 1e12)",
        "range 1"
    );
    assert!(DisplayRange::new(100.0, f64::INFINITY).is_err(), "infinite range");
    assert!(DisplayRange::new(100.0, 2e12).is_err(), "absurd range");
    assert_eq!(
        msg(DisplayRange::new(0.0, 100.0)),
        "invalid display maximum 0 cd/m² (expected finite > 1e-6)",
        "max"
    );
    assert!(DisplayRange::new(f64::NAN, 100.0).is_err(), "NaN max");
}

#[test]
fn fits_display_compares_log_ranges() {
    let d = DisplayRange::default();
    assert!(fits_display(1.0, 100.0, &d), "exactly 100:1 fits");
    assert!(fits_display(3.0, 3.0, &d), "constant scene fits");
    assert!(!fits_display(1.0, 101.0, &d), "101:1 does not");
    for (lo, hi) in [(0.0, 1.0), (f64::NAN, 1.0), (1.0, f64::INFINITY), (2.0, 1.0), (-1.0, 1.0)] {
        assert!(!fits_display(lo, hi, &d), "invalid extrema ({lo}, {hi})");
    }
    // pcond decides on its widened histogram bounds: 1-99 cd/m² fits as extrema, not as pcond's
    // histogram (top ×1.01, one bin prepended: span ln(99.99)·100/99 = 4.652 > ln 100 = 4.605).
    let h = LogHistogram::from_samples(&[1.0, 99.0], &HistogramSpec::pcond()).expect("samples");
    assert!(fits_display(1.0, 99.0, &d) && !h.fits_display(&d), "pcond's bounds are wider");
}

#[test]
fn display_relative_maps_black_to_0_and_white_to_1() {
    let d = DisplayRange::new(100.0, 100.0).expect("ok");
    assert_eq!(display_relative(1.0, &d), 0.0, "black");
    assert_eq!(display_relative(100.0, &d), 1.0, "white");
    assert!((display_relative(50.5, &d) - 0.5).abs() < 1e-15, "linear in Ld");
    for (ld, want) in [(f64::NAN, 0.0), (-5.0, 0.0), (1e9, 1.0), (f64::INFINITY, 1.0)] {
        assert_eq!(display_relative(ld, &d), want, "clamped at {ld}");
    }
}

#[test]
fn log_average_maps_to_the_display_log_middle() {
    let d = DisplayRange::new(100.0, 100.0).expect("ok");
    // sqrt(1 · 100) = 10: a scene log-averaging 250 cd/m² is scaled by 10/250.
    let op = LinearOperator::from_log_average(250.0, &d, &Ceiling::Linear).expect("ok");
    assert!((op.scale() - 0.04).abs() < 1e-15, "scale {}", op.scale());
    assert!((op.display_luminance(250.0) - 10.0).abs() < 1e-12, "log-average to 10");
    assert_eq!(op.display_luminance(1e6), 100.0, "clamped to Ldmax");
    assert_eq!(op.display_luminance(1.0), 1.0, "clamped to Ldmin");
    assert_eq!(op.display_luminance(f64::NAN), 1.0, "NaN to Ldmin");
    assert_eq!(op.display_luminance_unclamped(1e6), 4e4, "unclamped");
    assert_eq!(op.display_luminance_unclamped(f64::NAN), 0.0, "NaN to 0");
    let none = LinearOperator::from_log_average(250.0, &d, &Ceiling::None).expect("ok");
    assert_eq!(none.scale(), op.scale(), "naive uses the same scale");
}

#[test]
fn human_linear_scale_is_the_threshold_ratio() {
    let d = DisplayRange::new(100.0, 100.0).expect("ok");
    let ratio = vismatch_tvi::ceiling_ratio;
    let op = LinearOperator::from_log_average(0.01, &d, &Ceiling::Human(&ratio)).expect("ok");
    let want = vismatch_tvi::threshold(10.0) / vismatch_tvi::threshold(0.01);
    assert!((op.scale() / want - 1.0).abs() < 1e-14, "Ward's factor {} vs {want}", op.scale());
    // A dark scene is scaled less than by matching log-averages, so it stays dim on the display.
    assert!(op.scale() < 10.0 / 0.01, "contrast-based factor below the brightness match");
    let zero = |_: f64, _: f64| 0.0;
    assert!(
        matches!(
            LinearOperator::from_log_average(1.0, &d, &Ceiling::Human(&zero)),
            Err(HistogramError::InvalidCeilingRatio { .. })
        ),
        "zero bound"
    );
    let unbounded = |_: f64, _: f64| f64::INFINITY;
    assert!(
        matches!(
            LinearOperator::from_log_average(1.0, &d, &Ceiling::Human(&unbounded)),
            Err(HistogramError::InvalidScale { .. })
        ),
        "an infinite factor is no scale"
    );
}

#[test]
fn pixel_multiplier_follows_pcond_e() {
    // pcond -e m multiplies pixels by m and shows a pixel of 1 at Ldmax; RADIANCE RGB pixels
    // are 1/179 of cd/m². On scene3 (tests/pcond_x.rs) pcond -l wrote EXPOSURE=3.7951 for its
    // automatic scale, i.e. m = 3.7951 corresponds to 3.7951 · 100/179 = 2.1202 cd/m² per cd/m².
    let d = DisplayRange::default();
    let op = LinearOperator::from_pixel_multiplier(3.7951, 179.0, &d).expect("ok");
    assert!((op.scale() - 3.7951 * 100.0 / 179.0).abs() < 1e-12, "scale {}", op.scale());
    let op = LinearOperator::from_pixel_multiplier(2f64.powi(-2), 179.0, &d).expect("-e -2");
    assert!((op.scale() - 0.25 * 100.0 / 179.0).abs() < 1e-15, "2^-2");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(LinearOperator::from_pixel_multiplier(bad, 179.0, &d).is_err(), "m = {bad}");
        assert!(LinearOperator::with_scale(bad, &d).is_err(), "scale = {bad}");
        assert!(
            LinearOperator::from_log_average(bad, &d, &Ceiling::Linear).is_err(),
            "avg = {bad}"
        );
    }
    assert_eq!(
        LinearOperator::with_scale(-1.0, &d).expect_err("bad").to_string(),
        "invalid linear scale -1 (expected finite > 0)",
        "message"
    );
}

#[test]
fn table_is_at_bin_centres() {
    let h = LogHistogram::from_samples(&[1.0, 1e4], &HistogramSpec::paper()).expect("samples");
    let op = LinearOperator::with_scale(0.01, &DisplayRange::default()).expect("ok");
    let t = op.table(&h);
    assert_eq!(t.len(), 100, "one row per bin");
    assert!((t[0].0 - h.bin_center(0).exp()).abs() < 1e-12, "first centre");
    assert!(t.windows(2).all(|w| w[0].1 <= w[1].1), "monotonic");
}
