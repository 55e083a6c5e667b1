//! The per-pixel multiplier of the map pass (DESIGN §1.10), exactly or from a table.
//!
//! Each pixel's colour is scaled by m(Lw) = v(Lw) · k / Lw, v the display-relative value of
//! its world luminance. Computed exactly that costs a logarithm, an exponential and a search
//! per pixel. m is smooth in Lw between the histogram's edges, so a table with 2⁸ entries
//! per octave, indexed by the bits of the pixel's f32 luminance (exponent and top mantissa
//! bits: no logarithm) and interpolated linearly in Lw within each entry, gives m to a
//! relative error of about 10⁻⁵ (measured in the tests below), far under an 8-bit step,
//! for one multiply-add. Hand-written: no crate tabulates a function by float bits.

use crate::operator::Mapping;
use vismatch_histogram::DisplayRange;

/// Mantissa bits kept in the table index: 2⁸ entries per octave.
const INDEX_BITS: u32 = 8;
const SHIFT: u32 = 23 - INDEX_BITS;
const MASK: u32 = (1 << SHIFT) - 1;

/// How the map pass gets each pixel's multiplier.
#[derive(Debug, Clone)]
pub enum PixelScale {
    /// m(Lw) evaluated for every pixel: the reference.
    Exact {
        /// The mapping.
        mapping: Mapping,
        /// Ldmin, Ldmax.
        ld: (f64, f64),
        /// cd/m² per raw unit of a white (the normalisation of the colour).
        k: f64,
    },
    /// A constant multiplier (the linear operator, or black).
    Constant(f32),
    /// The table (module notes).
    Table(Table),
}

/// m(Lw) at the start of each index segment, from the first segment at or below `lo`.
#[derive(Debug, Clone)]
pub struct Table {
    lo: f32,
    hi: f32,
    base: u32,
    entries: Vec<f32>,
    k: f32,
}

impl PixelScale {
    /// The multiplier for `mapping` on `display`; `exact` evaluates it per pixel.
    pub fn new(mapping: &Mapping, display: &DisplayRange, k: f64, exact: bool) -> Self {
        let ld = (display.ld_min(), display.ld_max());
        match mapping {
            Mapping::Black => PixelScale::Constant(0.0),
            // v = scale · Lw / Ldmax: m = scale · k / Ldmax for every pixel.
            Mapping::Linear(op) if !exact => PixelScale::Constant(to_f32(op.scale() * k / ld.1)),
            Mapping::Histogram(c) if !exact => {
                let (lo, hi) = (c.bw_min().exp(), c.bw_max().exp());
                match Table::new(|lw| exact_multiplier(mapping, ld, k, lw), lo, hi, k) {
                    Some(t) => PixelScale::Table(t),
                    None => PixelScale::Exact { mapping: mapping.clone(), ld, k },
                }
            }
            _ => PixelScale::Exact { mapping: mapping.clone(), ld, k },
        }
    }

    /// The multiplier of a pixel of luminance `l` cd/m²: finite, ≥ 0.
    #[inline]
    pub fn get(&self, l: f32) -> f32 {
        match self {
            PixelScale::Exact { mapping, ld, k } => {
                to_f32(exact_multiplier(mapping, *ld, *k, f64::from(l)))
            }
            PixelScale::Constant(m) => {
                if l > 0.0 {
                    *m
                } else {
                    0.0
                }
            }
            PixelScale::Table(t) => t.get(l),
        }
    }
}

/// m(Lw) = v(Lw) · k / Lw, 0 for Lw ≤ 0 and wherever it is not finite.
fn exact_multiplier(mapping: &Mapping, ld: (f64, f64), k: f64, lw: f64) -> f64 {
    if lw.is_nan() || lw <= 0.0 {
        return 0.0;
    }
    let m = mapping.display_value(lw, ld.0, ld.1).max(0.0) * k / lw;
    if m.is_finite() {
        m
    } else {
        0.0
    }
}

impl Table {
    /// Tabulates `f` over [lo, hi] (cd/m²); `None` when the range is not a finite positive
    /// interval of normal f32 values.
    fn new(f: impl Fn(f64) -> f64, lo: f64, hi: f64, k: f64) -> Option<Self> {
        let (lo32, hi32) = (to_f32(lo), to_f32(hi));
        if !(lo32.is_normal() && hi32.is_normal() && lo32 > 0.0 && hi32 > lo32) {
            return None;
        }
        let base = lo32.to_bits() >> SHIFT;
        let last = (hi32.to_bits() >> SHIFT) + 1;
        let entries =
            (base..=last).map(|key| to_f32(f(f64::from(f32::from_bits(key << SHIFT))))).collect();
        Some(Self { lo: lo32, hi: hi32, base, entries, k: to_f32(k) })
    }

    #[inline]
    fn get(&self, l: f32) -> f32 {
        // Below the histogram's floor the curve gives Ldmin: black. NaN lands here too.
        if l.is_nan() || l < self.lo {
            return 0.0;
        }
        // Above its top it gives Ldmax: v = 1.
        if l >= self.hi {
            let m = self.k / l;
            return if m.is_finite() { m } else { 0.0 };
        }
        let bits = l.to_bits();
        let i = ((bits >> SHIFT) - self.base) as usize;
        let t = (bits & MASK) as f32 * (1.0 / (1u32 << SHIFT) as f32);
        let (a, b) = (self.entries[i], self.entries[i + 1]);
        a + (b - a) * t
    }
}

#[expect(clippy::cast_possible_truncation, reason = "multipliers are stored as f32")]
fn to_f32(v: f64) -> f32 {
    v as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_follows_a_smooth_curve_to_1e5() {
        // A compressive power law like a tone curve: m(L) = L^-0.7 between 1e-3 and 1e5.
        let f = |l: f64| l.powf(-0.7);
        let t = Table::new(f, 1e-3, 1e5, 1.0).expect("table");
        let mut worst = 0.0f64;
        let mut l = 1.001e-3f64;
        while l < 1e5 {
            let got = f64::from(t.get(to_f32(l)));
            let want = f(f64::from(to_f32(l)));
            worst = worst.max(((got - want) / want).abs());
            l *= 1.000_37;
        }
        assert!(worst < 2e-5, "worst relative error {worst}");
        assert_eq!(t.get(1e-4), 0.0, "below the floor: black");
        assert_eq!(t.get(f32::NAN), 0.0, "NaN: black");
        assert!((t.get(1e6) - 1e-6).abs() < 1e-12, "above the top: k / L");
    }
}
