//! The acuity function (paper §5.3, eq 15), a fit to Shaler's (1937) data.

/// Spatial frequency in cycles per degree of visual angle: the unit of visual acuity, kept apart
/// from plain numbers (pixels, luminances) so they cannot be swapped by mistake.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct CyclesPerDegree(pub f64);

impl CyclesPerDegree {
    /// The value in cycles per degree.
    #[must_use]
    pub fn get(self) -> f64 {
        self.0
    }

    /// Whether the value is finite (the ones [`acuity`] returns always are).
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.0.is_finite()
    }
}

/// The adaptation luminance (cd/m²) at which [`ACUITY_FLOOR`] is taken: 10⁻⁶ cd/m², the usual
/// figure for the absolute threshold of (scotopic) vision. Below it nothing is seen at all, so
/// the eye resolves no finer detail than there.
pub const ACUITY_FLOOR_LUMINANCE: f64 = 1e-6;

/// The smallest acuity [`acuity`] returns, cycles/degree: eq 15 at [`ACUITY_FLOOR_LUMINANCE`],
/// 17.25·atan(1.4·(−6) + 0.35) + 25.72 ≈ 0.7557.
///
/// Eq 15 itself falls to zero at La ≈ 6.5·10⁻¹⁰ cd/m² and to 25.72 − 17.25·π/2 ≈ −1.376 at 0, so
/// without a floor a blur size of pixels-per-degree / (2R) would become infinite or negative.
/// (`pcond` has no floor: a negative acuity there gives a negative sample rate, which leaves the
/// pixel unblurred.)
pub const ACUITY_FLOOR: f64 = 0.755_698_947_894_647;

/// Eq 15 exactly: R(La) = 17.25·atan(1.4·log10 La + 0.35) + 25.72 cycles/degree, La in cd/m².
///
/// Rises from 25.72 − 17.25·π/2 ≈ −1.376 at La = 0 through zero at La ≈ 6.5·10⁻¹⁰ to
/// 25.72 + 17.25·π/2 ≈ 52.82 as La → ∞. Negative La and NaN give NaN. Use [`acuity`] for a
/// value that can size a blur.
#[must_use]
pub fn acuity_unclamped(la: f64) -> f64 {
    17.25 * (1.4 * la.log10() + 0.35).atan() + 25.72
}

/// Visual acuity at adaptation luminance `la` (cd/m²): eq 15 raised to [`ACUITY_FLOOR`].
///
/// Always finite and at least the floor: zero, negative, NaN and tiny luminances give the floor
/// (the least acuity, hence the most blur); +∞ gives the limit 25.72 + 17.25·π/2. Monotonic
/// non-decreasing in `la`.
///
/// ```
/// use vismatch_acuity::{acuity, acuity_unclamped, ACUITY_FLOOR};
///
/// // Eq 15 at 100 cd/m²: 17.25·atan(1.4·2 + 0.35) + 25.72 ≈ 48.5 cycles per degree.
/// assert!((acuity(100.0).get() - (17.25 * 3.15f64.atan() + 25.72)).abs() < 1e-9);
/// // Far below starlight eq 15 turns negative; the floor keeps a blur size finite.
/// assert!(acuity_unclamped(1e-12) < 0.0);
/// assert_eq!(acuity(1e-12).get(), ACUITY_FLOOR);
/// assert_eq!(acuity(f64::NAN).get(), ACUITY_FLOOR);
/// ```
#[must_use]
pub fn acuity(la: f64) -> CyclesPerDegree {
    let r = acuity_unclamped(la);
    // `max` returns the other operand for NaN, so NaN input lands on the floor too.
    CyclesPerDegree(r.max(ACUITY_FLOOR))
}
