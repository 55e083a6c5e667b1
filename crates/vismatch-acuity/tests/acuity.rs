//! Eq 15 (paper §5.3), R(La) = 17.25·atan(1.4·log10 La + 0.35) + 25.72, against hand-worked
//! values and the paper's round figures, and the floor.

use vismatch_acuity::{acuity, acuity_unclamped, ACUITY_FLOOR, ACUITY_FLOOR_LUMINANCE};

#[test]
fn office_and_dusk_values() {
    // 25 cd/m²: 1.4·1.39794 + 0.35 = 2.30712, atan = 1.16193 → 45.761 ("about 45-46").
    let office = acuity(25.0).get();
    assert!((office - 45.761).abs() < 1e-3, "R(25) = {office}");
    assert!(office.round() == 46.0 && office > 45.0, "R(25) = {office}");
    // 0.05 cd/m²: 1.4·(−1.30103) + 0.35 = −1.47144, atan = −0.97378 → 8.920 ("about 9").
    let dusk = acuity(0.05).get();
    assert!((dusk - 8.920).abs() < 1e-3, "R(0.05) = {dusk}");
    assert_eq!(dusk.round(), 9.0, "R(0.05) = {dusk}");
}

#[test]
fn unclamped_limits_and_zero_crossing() {
    let at_zero = acuity_unclamped(0.0);
    assert!((at_zero - (25.72 - 17.25 * std::f64::consts::FRAC_PI_2)).abs() < 1e-12, "{at_zero}");
    assert!(at_zero < 0.0, "eq 15 is negative at La = 0: {at_zero}");
    let at_inf = acuity_unclamped(f64::INFINITY);
    assert!((at_inf - 52.816_236_637).abs() < 1e-6, "R(inf) = {at_inf}");
    // Zero at log10 La = (−tan(25.72/17.25) − 0.35)/1.4 ≈ −9.184.
    let zero = 10f64.powf((-(25.72f64 / 17.25).tan() - 0.35) / 1.4);
    assert!((zero - 6.5466e-10).abs() < 1e-13, "zero crossing {zero}");
    assert!(acuity_unclamped(zero * 0.9) < 0.0, "negative below the crossing");
    assert!(acuity_unclamped(zero * 1.1) > 0.0, "positive above the crossing");
    assert!(acuity_unclamped(f64::NAN).is_nan(), "NaN stays NaN unclamped");
    assert!(acuity_unclamped(-1.0).is_nan(), "negative La is NaN unclamped");
}

#[test]
fn floor_is_eq15_at_the_absolute_threshold() {
    let r = acuity_unclamped(ACUITY_FLOOR_LUMINANCE);
    assert!(r > 0.0 && (r - ACUITY_FLOOR).abs() < 1e-12, "floor {ACUITY_FLOOR} vs R(1e-6) = {r}");
    for la in [0.0, 1e-12, 6.5e-10, 1e-7, -3.0, f64::NAN, f64::NEG_INFINITY] {
        let a = acuity(la);
        assert_eq!(a.get(), ACUITY_FLOOR, "acuity({la}) = {a:?}");
    }
    assert_eq!(acuity(f64::INFINITY).get(), acuity_unclamped(f64::INFINITY), "top limit");
    // Just above the floor's luminance eq 15 takes over again.
    assert!(acuity(2e-6).get() > ACUITY_FLOOR, "above the floor luminance");
}

#[test]
fn monotonic_and_finite_over_the_visible_range() {
    let mut last = 0.0;
    for k in -1400..=1000 {
        let la = 10f64.powf(f64::from(k) / 100.0);
        let r = acuity(la).get();
        assert!(r.is_finite() && r >= ACUITY_FLOOR, "acuity({la}) = {r}");
        assert!(r >= last, "not monotonic at {la}: {r} < {last}");
        assert!(r < 52.82, "above eq 15's limit at {la}: {r}");
        last = r;
    }
}
