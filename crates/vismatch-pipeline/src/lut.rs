//! The per-pixel multiplier of the map pass (DESIGN §1.10), exactly or from a table.
//!
//! Each pixel's colour is scaled by m(Lw) = v(Lw) · k / Lw, v the display-relative value of
//! its world luminance. Computed exactly, v costs a logarithm and an exponential per pixel.
//! v is continuous and monotonic in Lw, a power law within each histogram bin, so a table
//! with 2⁸ entries per octave, indexed by the bits of the pixel's f32 luminance (exponent and
//! top mantissa bits: no logarithm) and interpolated linearly in Lw within each entry, gives v
//! for one multiply-add, and stays monotonic (interpolating a monotonic function linearly
//! does). Its error: about 10⁻⁵ relative on a smooth curve, and up to 7·10⁻⁴ where an
//! entry straddles a bin edge at which the log-log slope jumps by 0.8 (both measured in the
//! tests below); an 8-bit sRGB step is 4·10⁻³ at white and larger below. A picture with no more
//! pixels than the table would have entries is mapped exactly ([`PixelScale::for_picture`]).
//! Hand-written: no crate tabulates a function by float bits.

use crate::mapping::Mapping;
use vismatch_core::cast::to_f32;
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

/// v(Lw) at the start of each index segment, from the first segment at or below `lo`.
#[derive(Debug, Clone)]
pub struct Table {
    lo: f32,
    hi: f32,
    base: u32,
    entries: Vec<f32>,
    k: f64,
    /// v below `lo` and at or above `hi`.
    ends: (f32, f32),
}

impl PixelScale {
    /// The multiplier for `mapping` on `display`; `exact` evaluates it per pixel.
    pub fn new(mapping: &Mapping, display: &DisplayRange, k: f64, exact: bool) -> Self {
        let ld = (display.ld_min(), display.ld_max());
        match mapping {
            Mapping::Black => PixelScale::Constant(0.0),
            // v = scale · Lw / Ldmax: m = scale · k / Ldmax for every pixel.
            Mapping::Linear(op) if !exact => PixelScale::Constant(to_f32(op.scale() * k / ld.1)),
            Mapping::Histogram(_) if !exact => {
                let [lo, hi] = tabulated_range(mapping).unwrap_or_default();
                let v = |lw: f64| mapping.display_value(lw, ld.0, ld.1).max(0.0);
                // Below the histogram's floor the curve gives Ldmin (black), above its top Ldmax.
                match Table::new(v, lo, hi, k, (0.0, 1.0)) {
                    Some(t) => PixelScale::Table(t),
                    None => PixelScale::Exact { mapping: mapping.clone(), ld, k },
                }
            }
            Mapping::Jnd(_) if !exact => {
                let [lo, hi] = tabulated_range(mapping).unwrap_or_default();
                let v = |lw: f64| mapping.display_value(lw, ld.0, ld.1).max(0.0);
                // The curve is flat beyond its world range: its end values.
                let ends = (to_f32(v(lo)), to_f32(v(hi)));
                match Table::new(v, lo, hi, k, ends) {
                    Some(t) => PixelScale::Table(t),
                    None => PixelScale::Exact { mapping: mapping.clone(), ld, k },
                }
            }
            _ => PixelScale::Exact { mapping: mapping.clone(), ld, k },
        }
    }

    /// [`PixelScale::new`] for a picture of `pixels` pixels: the table only where it has fewer
    /// entries than the picture has pixels. Building it evaluates the mapping once an entry,
    /// 2⁸ an octave (3 400 for four decades), so on a smaller picture the exact evaluation,
    /// the reference, is the cheaper as well (a quarter of a 16×16 run went into tables).
    #[must_use]
    pub fn for_picture(
        mapping: &Mapping,
        display: &DisplayRange,
        k: f64,
        exact: bool,
        pixels: usize,
    ) -> Self {
        let entries = tabulated_range(mapping).and_then(|[lo, hi]| Table::entries(lo, hi));
        let exact = exact || entries.is_some_and(|n| pixels <= n);
        Self::new(mapping, display, k, exact)
    }

    /// The multiplier of a pixel of luminance `l` cd/m²: finite, ≥ 0. (Always inlined: it
    /// is the map pass's inner step.)
    #[inline(always)]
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

    /// [`PixelScale::get`] of each of `lum`, into `out` (the same values, bit for bit). For the
    /// table, the lookups come first and the divisions after in a loop of their own, which the
    /// compiler vectorises: one pixel's f64 division no longer waits for the last's.
    pub fn fill(&self, lum: &[f32], out: &mut [f32]) {
        match self {
            PixelScale::Table(t) => {
                for (o, &l) in out.iter_mut().zip(lum) {
                    *o = t.value(l);
                }
                for (o, &l) in out.iter_mut().zip(lum) {
                    *o = t.multiplier(*o, l);
                }
            }
            _ => {
                for (o, &l) in out.iter_mut().zip(lum) {
                    *o = self.get(l);
                }
            }
        }
    }
}

/// The world range (cd/m²) over which [`PixelScale::new`] tabulates `mapping`: the histogram's
/// bounds or the JND curve's world range; `None` for mappings it does not tabulate.
fn tabulated_range(mapping: &Mapping) -> Option<[f64; 2]> {
    match mapping {
        Mapping::Histogram(c) => Some([c.bw_min().exp(), c.bw_max().exp()]),
        Mapping::Jnd(c) => Some(c.world_range()),
        _ => None,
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
    fn new(f: impl Fn(f64) -> f64, lo: f64, hi: f64, k: f64, ends: (f32, f32)) -> Option<Self> {
        let [base, last] = Self::keys(lo, hi)?;
        let entries =
            (base..=last).map(|key| to_f32(f(f64::from(f32::from_bits(key << SHIFT))))).collect();
        Some(Self { lo: to_f32(lo), hi: to_f32(hi), base, entries, k, ends })
    }

    /// The first and last index keys of the table over [lo, hi]; `None` as for [`Table::new`].
    fn keys(lo: f64, hi: f64) -> Option<[u32; 2]> {
        let (lo32, hi32) = (to_f32(lo), to_f32(hi));
        if !(lo32.is_normal() && hi32.is_normal() && lo32 > 0.0 && hi32 > lo32) {
            return None;
        }
        Some([lo32.to_bits() >> SHIFT, (hi32.to_bits() >> SHIFT) + 1])
    }

    /// How many entries the table over [lo, hi] holds, if it can be built.
    fn entries(lo: f64, hi: f64) -> Option<usize> {
        Self::keys(lo, hi).and_then(|[base, last]| usize::try_from(last - base + 1).ok())
    }

    /// The display-relative value v of luminance `l` (the table's end values beyond it; NaN
    /// takes the lower).
    #[inline(always)]
    fn value(&self, l: f32) -> f32 {
        if l.is_nan() || l < self.lo {
            return self.ends.0;
        }
        if l >= self.hi {
            return self.ends.1;
        }
        let bits = l.to_bits();
        let i = ((bits >> SHIFT) - self.base) as usize;
        let t = (bits & MASK) as f32 * (1.0 / (1u32 << SHIFT) as f32);
        let (a, b) = (self.entries[i], self.entries[i + 1]);
        a + (b - a) * t
    }

    /// The multiplier v · k / l, in f64 as the exact path computes it (so a pixel above the
    /// table's top, v = 1, gets exactly the exact path's multiplier).
    #[inline(always)]
    fn get(&self, l: f32) -> f32 {
        self.multiplier(self.value(l), l)
    }

    /// v · k / l for the value `v` of `l`.
    #[inline(always)]
    fn multiplier(&self, v: f32, l: f32) -> f32 {
        let m = f64::from(v) * self.k / f64::from(l);
        if m.is_finite() {
            to_f32(m)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Max relative error of the table of `f` over [lo, hi], and whether it is monotonic.
    fn check(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, bool) {
        let t = Table::new(&f, lo, hi, 1.0, (0.0, 1.0)).expect("table");
        let (mut worst, mut last, mut monotonic) = (0.0f64, 0.0f32, true);
        let mut l = lo * 1.001;
        while l < hi {
            let got = t.value(to_f32(l));
            let want = f(f64::from(to_f32(l)));
            worst = worst.max(((f64::from(got) - want) / want).abs());
            monotonic &= got >= last;
            last = got;
            l *= 1.000_37;
        }
        (worst, monotonic)
    }

    #[test]
    fn table_follows_a_smooth_curve_to_1e5() {
        // A compressive power law like a tone curve: v(L) = (L/1e5)^0.3 from 1e-3 to 1e5.
        let (worst, monotonic) = check(|l| (l / 1e5).powf(0.3), 1e-3, 1e5);
        assert!(worst < 2e-5 && monotonic, "worst relative error {worst}, monotonic {monotonic}");
        let t = Table::new(|l| (l / 1e5).powf(0.3), 1e-3, 1e5, 1.0, (0.0, 1.0)).expect("table");
        assert_eq!(t.get(1e-4), 0.0, "below the floor: black");
        assert_eq!(t.get(f32::NAN), 0.0, "NaN: black");
        assert!((t.get(1e6) - 1e-6).abs() < 1e-12, "above the top: v = 1, m = k / L");
    }

    #[test]
    fn table_error_at_bin_edges_is_first_order_and_small() {
        // A curve whose log-log slope jumps from 0.1 to 0.9 at each of 100 bin edges over
        // 1e-2..1e4 (far sharper than an adjusted histogram's): the table's worst case.
        let edges: Vec<f64> = (0..=100).map(|i| 1e-2 * 1e6f64.powf(f64::from(i) / 100.0)).collect();
        let f = |l: f64| {
            let mut ln_v = 0.0;
            for (i, w) in edges.windows(2).enumerate() {
                let slope = if i % 2 == 0 { 0.1 } else { 0.9 };
                let seg = (l.min(w[1]) / w[0]).ln().max(0.0);
                ln_v += slope * seg;
            }
            (ln_v - 6.9).exp()
        };
        let (worst, monotonic) = check(f, 1e-2, 1e4);
        assert!(worst < 8e-4 && monotonic, "worst relative error {worst}, monotonic {monotonic}");
    }

    #[test]
    fn fill_is_get_for_every_pixel() {
        let t = Table::new(|l| (l / 1e5).powf(0.3), 1e-3, 1e5, 179.0, (0.0, 1.0)).expect("table");
        let scales = [PixelScale::Table(t), PixelScale::Constant(0.25)];
        let mut lum: Vec<f32> = (0..5000).map(|i| to_f32(1e-5 * 1.005f64.powi(i))).collect();
        lum.extend([0.0, -0.0, -1.0, f32::NAN, f32::INFINITY, f32::MIN_POSITIVE / 4.0, f32::MAX]);
        for scale in &scales {
            let mut out = vec![0.0; lum.len()];
            scale.fill(&lum, &mut out);
            for (&l, &m) in lum.iter().zip(&out) {
                assert_eq!(m.to_bits(), scale.get(l).to_bits(), "at {l}");
            }
        }
    }

    /// A picture no larger than the table is mapped exactly (the table would cost more than
    /// the picture), a larger one from the table; the linear operator's constant multiplier
    /// is kept at any size, and `exact` is honoured at any size.
    #[test]
    fn a_picture_smaller_than_the_table_is_mapped_exactly() {
        use vismatch_histogram::{JndPreserving, LinearOperator};
        let display = DisplayRange::default();
        let ratio = vismatch_tvi::ceiling_ratio;
        let jnd = JndPreserving::new(1.0, [1e-2, 1e2], &display, &ratio).expect("curve");
        let mapping = Mapping::Jnd(Box::new(jnd));
        let entries = Table::entries(1e-2, 1e2).expect("entries");
        // Four decades, 13.3 octaves of 256 entries.
        assert!((3390..=3420).contains(&entries), "{entries} entries");
        let pick =
            |pixels, exact| PixelScale::for_picture(&mapping, &display, 179.0, exact, pixels);
        assert!(matches!(pick(16 * 16, false), PixelScale::Exact { .. }));
        assert!(matches!(pick(entries, false), PixelScale::Exact { .. }));
        assert!(matches!(pick(entries + 1, false), PixelScale::Table(_)));
        assert!(matches!(pick(1 << 20, true), PixelScale::Exact { .. }));
        let linear = Mapping::Linear(LinearOperator::with_scale(1.0, &display).expect("op"));
        let small = PixelScale::for_picture(&linear, &display, 179.0, false, 4);
        assert!(matches!(small, PixelScale::Constant(_)));
    }
}
