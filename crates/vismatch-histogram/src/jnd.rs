//! The JND-preserving mapping: the human ceiling's fallback that matches visibility
//! at every level, not only at the log-average as Ward's factor does (DESIGN §1.11).
//!
//! # The curve
//!
//! The number of just-noticeable differences between two luminances is J(L2) − J(L1) with
//! J(L) = ∫ dL/ΔLt(L). Mapping so that J(Ld) − J(Ld,a) = J(Lw) − J(Lw,a) keeps that count
//! between any two levels, and its slope is dLd/dLw = ΔLt(Ld)/ΔLt(Lw): exactly the human
//! ceiling's bound (eq 7). The anchor is Ward's: the world log-average Lw,a maps to the Ld,a that
//! Ward's factor gives it, ΔLt(√(Ldmin·Ldmax))/ΔLt(Lw,a)·Lw,a. Where the curve would leave the
//! display it is clamped to Ldmin or Ldmax (slope 0, within any bound), and outside the world
//! range it was built for it is flat (slope 0 again).
//!
//! # The tables
//!
//! J has no closed form for Table 1's branches, so it is tabulated in y = ln L, where
//! dJ/dy = L/ΔLt(L) (up to one constant factor, ΔLt at the anchor, that cancels): one table over
//! the world range and one over the display's. On each piece, dJ/dy is the quadratic through
//! its values at the piece's ends and middle, so J is a cubic, inverted by Newton's method. A
//! piece is halved until that quadratic is within [`JND_TOLERANCE`]/4 of dJ/dy at the quarter
//! points (where the error of a smooth dJ/dy is within 3 % of its largest, and that of a kink at
//! least half of it), down to a width of 10⁻⁹: a piece that narrow which still fails holds a step
//! of the model (Table 1 has one at each branch join) and takes a constant dJ/dy, the least
//! (world) or greatest (display) of its five values. Each world piece is then scaled by 1 − ε
//! and each display piece by 1 + ε, ε four times its measured error, so that the curve's slope
//! J'w/J'd is at most the exact ΔLt(Ld)/ΔLt(Lw) wherever that bound on the error holds: for a
//! model smooth between finitely many steps, such as Table 1, everywhere, up to float rounding.
//! The scaling costs at most ε of the slope; against a Simpson reference the curve keeps the JND
//! count so that Ld is within 1.1·10⁻⁸ of exact (this crate's tests/jnd.rs), under f32 rounding.

use crate::ceiling::checked_ratio;
use crate::histogram::{bin_index, index_f64};
use crate::spec::bins_f64;
use crate::{DisplayRange, HistogramError, LogHistogram, MAX_BINS};

/// The largest relative error [`JndPreserving`] allows in a table piece's dJ/dy (measured at the
/// piece's quarter points, times a safety factor of 4) before halving the piece: it sets how
/// close the curve's slope comes to its bound and how far Ld may drift from the exact JND-count
/// curve (about 10⁻⁸).
pub const JND_TOLERANCE: f64 = 4e-9;

/// The error measured at the quarter points is multiplied by this before the comparison.
const SAFETY: f64 = 4.0;
/// Width of the first pieces, ln units.
const FIRST_PIECE: f64 = 0.5;
/// Narrowest piece; narrower ones only hold a step of the model.
const NARROWEST: f64 = 1e-9;
/// How far dJ/dy may wander within a narrowest piece beyond its five sampled values.
const NARROWEST_SPREAD: f64 = 1e-8;

/// Which way the sandwich scaling goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Side {
    /// dJ/dy at most the model's: the world table.
    Below,
    /// dJ/dy at least the model's: the display table.
    Above,
    /// Unscaled: for the anchor's offset, a value only.
    Level,
}

/// A piece of a table: on y ∈ [y, y + h], with s = (y − y0)/h, dJ/dy = c0 + c1·s + c2·s² and
/// J = j + h·(c0·s + c1·s²/2 + c2·s³/3).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    y: f64,
    h: f64,
    j: f64,
    c: [f64; 3],
}

impl Piece {
    fn rise(&self, s: f64) -> f64 {
        let [c0, c1, c2] = self.c;
        self.h * s * (c0 + s * (0.5 * c1 + s * c2 / 3.0))
    }

    fn derivative(&self, s: f64) -> f64 {
        let [c0, c1, c2] = self.c;
        c0 + s * (c1 + s * c2)
    }

    /// The s in [0, 1] at which the piece rises by `r`.
    fn solve(&self, r: f64) -> f64 {
        let full = self.rise(1.0);
        if r >= full {
            return 1.0;
        }
        // Newton's method on the cubic, kept within a bracket where it changes sign.
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut s = (r / full).clamp(0.0, 1.0);
        for _ in 0..16 {
            let f = self.rise(s) - r;
            if f == 0.0 {
                break;
            }
            if f > 0.0 {
                hi = s;
            } else {
                lo = s;
            }
            let next = s - f / (self.h * self.derivative(s));
            let next = if next >= lo && next <= hi { next } else { 0.5 * (lo + hi) };
            let done = (next - s).abs() <= 4.0 * f64::EPSILON;
            s = next;
            if done {
                break;
            }
        }
        s
    }
}

/// J over [y_lo, y_hi], 0 at y_lo, as pieces in increasing y (and J).
#[derive(Debug, Clone, PartialEq)]
struct Table {
    pieces: Vec<Piece>,
    /// Each piece's start in y and in J, apart, and indexed, for the searches.
    ys: Vec<f64>,
    js: Vec<f64>,
    by_y: Index,
    by_j: Index,
    y_lo: f64,
    y_hi: f64,
    j_hi: f64,
}

/// Equal cells over a table's keys (its pieces' starts in y or in J), each knowing the pieces
/// it overlaps, so that a lookup searches a few pieces rather than all: the curve maps every
/// pixel through two lookups.
#[derive(Debug, Clone, PartialEq)]
struct Index {
    lo: f64,
    hi: f64,
    /// For each cell edge, the piece holding it; one more entry than cells.
    first: Vec<usize>,
}

impl Index {
    fn new(keys: &[f64], lo: f64, hi: f64) -> Self {
        let cells = (2 * keys.len()).clamp(1, MAX_BINS);
        // One sweep: the edges rise with c (rounding keeps that), so the count of keys at or
        // below an edge only grows; a binary search per edge was a sixth of a small run.
        let mut below = 0;
        let first = (0..=cells)
            .map(|c| {
                let key = lo + (hi - lo) * index_f64(c) / bins_f64(cells);
                while below < keys.len() && keys[below] <= key {
                    below += 1;
                }
                below.saturating_sub(1)
            })
            .collect();
        Self { lo, hi, first }
    }

    /// The last of `keys` at or below `key` (the first if none is), for non-empty `keys`.
    ///
    /// The cell is found by a division that can round a key lying within an ulp or two of a
    /// cell edge into the neighbouring cell, whose pieces then start just above it or end just
    /// below it: the search is stepped to the exact answer, so that the piece found always
    /// holds the key (a piece starting above it once gave a slope of 1/0).
    fn find(&self, keys: &[f64], key: f64) -> usize {
        let c = bin_index(key, self.lo, self.hi, self.first.len() - 1);
        let (a, b) = (self.first[c], self.first[c + 1]);
        let mut i = a + keys[a..=b].partition_point(|&k| k <= key).saturating_sub(1);
        while i > 0 && keys[i] > key {
            i -= 1;
        }
        while i + 1 < keys.len() && keys[i + 1] <= key {
            i += 1;
        }
        i
    }
}

/// dJ/dy = L/ΔLt(L) up to a constant factor: L/ratio(L, reference).
struct Integrand<'a> {
    ratio: &'a (dyn Fn(f64, f64) -> f64 + Sync),
    reference: f64,
}

impl Integrand<'_> {
    fn at(&self, y: f64) -> Result<f64, HistogramError> {
        let l = y.exp();
        let t = checked_ratio(self.ratio, l, self.reference)?;
        let d = l / t;
        if d.is_finite() && d > 0.0 {
            Ok(d)
        } else {
            Err(HistogramError::InvalidCeilingRatio { ld: l, lw: self.reference, value: t })
        }
    }

    /// The table of J over [y_lo, y_hi].
    fn table(&self, y_lo: f64, y_hi: f64, side: Side) -> Result<Table, HistogramError> {
        self.table_within(y_lo, y_hi, [y_lo, y_hi], side)
    }

    /// The table of J over [y_lo, y_hi] laid out in first pieces as [`Integrand::table`] lays
    /// them out, but built only over the first pieces that meet `needed` (J 0 at the first of
    /// them): the same pieces, so the same curve up to the rounding of J's running sum.
    fn table_within(
        &self,
        y_lo: f64,
        y_hi: f64,
        needed: [f64; 2],
        side: Side,
    ) -> Result<Table, HistogramError> {
        let mut pieces = Vec::new();
        let width = y_hi - y_lo;
        let (mut start, mut end) = (y_lo, y_hi);
        if width > 0.0 {
            let n = (width / FIRST_PIECE).ceil().max(1.0);
            let h = width / n;
            // First piece k is [y0(k), y1(k)], as the loop over every k makes them.
            let y0 = |k: f64| y_lo + k * h;
            let y1 = |k: f64| if k + 1.0 >= n { y_hi } else { y0(k) + h };
            // The first pieces that meet `needed`: k in [k0, k1).
            let mut k0 = ((needed[0] - y_lo) / h).floor().clamp(0.0, n - 1.0);
            let mut k1 = ((needed[1] - y_lo) / h).ceil().clamp(k0 + 1.0, n);
            // Float rounding of the divisions: widen until the pieces hold `needed`.
            while k0 > 0.0 && y0(k0) > needed[0] {
                k0 -= 1.0;
            }
            while k1 < n && y1(k1 - 1.0) < needed[1] {
                k1 += 1.0;
            }
            (start, end) = (y0(k0), y1(k1 - 1.0));
            let mut d0 = self.at(if k0 > 0.0 { y1(k0 - 1.0) } else { y_lo })?;
            let mut k = k0;
            while k < k1 {
                let (a, b) = (y0(k), y1(k));
                let d1 = self.at(b)?;
                self.refine(a, b - a, [d0, d1], None, side, &mut pieces)?;
                d0 = d1;
                k += 1.0;
            }
        }
        let (y_lo, y_hi) = (start, end);
        let mut j = 0.0;
        for p in &mut pieces {
            p.j = j;
            j += p.rise(1.0);
        }
        let ys: Vec<f64> = pieces.iter().map(|p| p.y).collect();
        let js: Vec<f64> = pieces.iter().map(|p| p.j).collect();
        let (by_y, by_j) = (Index::new(&ys, y_lo, y_hi), Index::new(&js, 0.0, j));
        Ok(Table { pieces, ys, js, by_y, by_j, y_lo, y_hi, j_hi: j })
    }

    /// Appends the pieces of [y0, y0 + h], whose end values are `ends` (and middle value `mid`
    /// if known), halving until each passes the error test.
    fn refine(
        &self,
        y0: f64,
        h: f64,
        ends: [f64; 2],
        mid: Option<f64>,
        side: Side,
        out: &mut Vec<Piece>,
    ) -> Result<(), HistogramError> {
        let [a, b] = ends;
        let m = match mid {
            Some(m) => m,
            None => self.at(y0 + 0.5 * h)?,
        };
        let (q1, q3) = (self.at(y0 + 0.25 * h)?, self.at(y0 + 0.75 * h)?);
        // The quadratic through (0, a), (½, m), (1, b).
        let c = [a, -3.0 * a + 4.0 * m - b, 2.0 * a - 4.0 * m + 2.0 * b];
        let at = |s: f64| c[0] + s * (c[1] + s * c[2]);
        let error = ((at(0.25) / q1 - 1.0).abs()).max((at(0.75) / q3 - 1.0).abs());
        let bound = SAFETY * error;
        if bound <= JND_TOLERANCE || h <= NARROWEST {
            let c = if bound <= JND_TOLERANCE {
                let e = bound.max(4.0 * f64::EPSILON);
                let f = match side {
                    Side::Below => 1.0 - e,
                    Side::Above => 1.0 + e,
                    Side::Level => 1.0,
                };
                c.map(|x| x * f)
            } else {
                // A step of the model: the extreme of the five values, a little beyond.
                let v = [a, q1, m, q3, b];
                match side {
                    Side::Below => [v.iter().copied().fold(f64::INFINITY, f64::min), 0.0, 0.0]
                        .map(|x| x * (1.0 - NARROWEST_SPREAD)),
                    Side::Above => [v.iter().copied().fold(0.0, f64::max), 0.0, 0.0]
                        .map(|x| x * (1.0 + NARROWEST_SPREAD)),
                    Side::Level => c,
                }
            };
            out.push(Piece { y: y0, h, j: 0.0, c });
            return Ok(());
        }
        let half = 0.5 * h;
        self.refine(y0, half, [a, m], Some(q1), side, out)?;
        self.refine(y0 + half, half, [m, b], Some(q3), side, out)
    }
}

impl Table {
    /// The piece holding y (the first or last beyond the ends) and s within it, in [0, 1].
    fn locate(&self, y: f64) -> Option<(&Piece, f64)> {
        if self.pieces.is_empty() {
            return None;
        }
        let p = &self.pieces[self.by_y.find(&self.ys, y)];
        Some((p, ((y - p.y) / p.h).clamp(0.0, 1.0)))
    }

    /// J(y); flat beyond the ends.
    fn value(&self, y: f64) -> f64 {
        if y >= self.y_hi {
            return self.j_hi;
        }
        self.locate(y).map_or(0.0, |(p, s)| p.j + p.rise(s))
    }

    /// dJ/dy at y (0 beyond the ends).
    fn derivative(&self, y: f64) -> f64 {
        match self.locate(y) {
            Some((p, s)) if y >= p.y && y <= self.y_hi => p.derivative(s),
            _ => 0.0,
        }
    }

    /// The y with J(y) = `j`, for 0 ≤ j ≤ J(y_hi).
    fn inverse(&self, j: f64) -> f64 {
        self.inverse_and_derivative(j).0
    }

    /// The y with J(y) = `j` and dJ/dy there, both from the one piece that holds `j`: a second
    /// lookup by y could land beyond the piece's end, which rounding leaves an ulp from the next
    /// piece's start or the table's end (0 for the pieces-free table).
    fn inverse_and_derivative(&self, j: f64) -> (f64, f64) {
        if self.pieces.is_empty() {
            return (self.y_hi, 0.0);
        }
        let p = &self.pieces[self.by_j.find(&self.js, j)];
        let s = p.solve(j - p.j);
        (p.y + s * p.h, p.derivative(s))
    }
}

/// The mapping that keeps the number of just-noticeable differences between any two levels
/// (dLd/ΔLt(Ld) = dLw/ΔLt(Lw)), anchored where Ward's factor puts the world log-average and
/// clamped to the display: the human ceiling's fallback whose slope never exceeds ΔLt(Ld)/ΔLt(Lw)
/// at any world luminance (eq 7), where [`crate::LinearOperator`] with Ward's factor matches it
/// at the log-average only.
///
/// J(L) = ∫ dL/ΔLt(L) is tabulated in ln L, for the world range and the display's, as cubics
/// refined until their derivative is within [`JND_TOLERANCE`] of L/ΔLt(L), and each nudged by its
/// own error bound (the world's down, the display's up), so the slope holds at every point for a
/// model smooth between finitely many steps, such as Table 1, up to float rounding; Ld stays
/// within about 10⁻⁸ of the exact JND-count curve, under f32 rounding. Beyond the display the
/// curve is clamped and beyond the world range it is flat (slope 0). The tables hold a few
/// hundred to a few thousand pieces ([`JndPreserving::pieces`]).
///
/// ```
/// use vismatch_histogram::{DisplayRange, JndPreserving, LinearOperator, Ceiling};
///
/// // An emergency-lit panel, 0.01-1 cd/m², log-average 0.1, on a 1-100 cd/m² display.
/// let ratio = vismatch_tvi::ceiling_ratio;
/// let display = DisplayRange::default();
/// let curve = JndPreserving::new(0.1, [0.01, 1.0], &display, &ratio)?;
/// let ward = LinearOperator::from_log_average(0.1, &display, &Ceiling::Human(&ratio))?;
/// // The same anchor as Ward's factor…
/// assert!((curve.display_luminance(0.1) / ward.display_luminance(0.1) - 1.0).abs() < 1e-12);
/// // …but never steeper than the JND ceiling, where Ward's factor is 4 times steeper at 1 cd/m².
/// let (lw, ld) = (1.0, curve.display_luminance(1.0));
/// assert!(curve.slope(lw) <= ratio(ld, lw) * (1.0 + 1e-12));
/// assert!(ward.scale() > 4.0 * ratio(ward.display_luminance(lw), lw));
/// # Ok::<(), vismatch_histogram::HistogramError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct JndPreserving {
    display: DisplayRange,
    world: Table,
    screen: Table,
    /// ln of the world range's ends.
    bw: [f64; 2],
    /// J of the display table at the anchor, minus J of the world table at the anchor.
    offset: f64,
    anchor: [f64; 2],
}

impl JndPreserving {
    /// The curve for a scene with log-average `log_avg_lw` and luminances in `world_range` (both
    /// cd/m², the range widened to hold the log-average), on `display`, with the threshold
    /// model's eq 7 bound `ratio(Ld, Lw)` = ΔLt(Ld)/ΔLt(Lw) as [`crate::Ceiling::Human`] takes it.
    ///
    /// Errors: a log-average or range that is not finite and positive, and a bound that is not a
    /// finite positive number ([`HistogramError::InvalidCeilingRatio`]).
    pub fn new(
        log_avg_lw: f64,
        world_range: [f64; 2],
        display: &DisplayRange,
        ratio: &(dyn Fn(f64, f64) -> f64 + Sync),
    ) -> Result<Self, HistogramError> {
        Self::within(log_avg_lw, world_range, world_range, display, ratio)
    }

    /// [`JndPreserving::new`] built only where it is used: over the luminances `needed` (cd/m²,
    /// widened to hold the log-average, within `world_range`) and flat beyond. The world table
    /// is laid out as for the whole `world_range` and only its first pieces (about 0.5 in ln L
    /// each) that meet `needed` are built, so within them the curve is the whole range's up to
    /// the rounding of J's running sum (about 10⁻¹⁶ relative; this crate's tests/jnd.rs). The
    /// cost is in the pieces: the scotopic end, 10⁻⁹-10⁻⁴ cd/m², takes most of them.
    ///
    /// Errors: as [`JndPreserving::new`], and a `needed` range that is not finite and positive.
    pub fn within(
        log_avg_lw: f64,
        world_range: [f64; 2],
        needed: [f64; 2],
        display: &DisplayRange,
        ratio: &(dyn Fn(f64, f64) -> f64 + Sync),
    ) -> Result<Self, HistogramError> {
        let [n_lo, n_hi] = needed;
        if !(n_lo.is_finite() && n_hi.is_finite() && n_lo > 0.0 && n_lo <= n_hi) {
            return Err(HistogramError::InvalidWorldRange { lw_min: n_lo, lw_max: n_hi });
        }
        if !(log_avg_lw.is_finite() && log_avg_lw > 0.0) {
            return Err(HistogramError::InvalidLogAverage { value: log_avg_lw });
        }
        let [lo, hi] = world_range;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(HistogramError::InvalidWorldRange { lw_min: lo, lw_max: hi });
        }
        let mid = (display.ld_min() * display.ld_max()).sqrt();
        let ld_a = checked_ratio(ratio, mid, log_avg_lw)? * log_avg_lw;
        if !(ld_a.is_finite() && ld_a > 0.0) {
            return Err(HistogramError::InvalidScale { what: "anchor luminance", value: ld_a });
        }
        let integrand = Integrand { ratio, reference: log_avg_lw };
        let (y_wa, y_da) = (log_avg_lw.ln(), ld_a.ln());
        let bw = [lo.ln().min(y_wa), hi.ln().max(y_wa)];
        let needed = [n_lo.ln().min(y_wa), n_hi.ln().max(y_wa)];
        let world = integrand.table_within(bw[0], bw[1], needed, Side::Below)?;
        let bw = [world.y_lo, world.y_hi];
        let (y_min, y_max) = (display.ld_min().ln(), display.ld_max().ln());
        let screen = integrand.table(y_min, y_max, Side::Above)?;
        let at_anchor = if y_da < y_min {
            -integrand.table(y_da, y_min, Side::Level)?.j_hi
        } else if y_da > y_max {
            screen.j_hi + integrand.table(y_max, y_da, Side::Level)?.j_hi
        } else {
            screen.value(y_da)
        };
        let offset = at_anchor - world.value(y_wa);
        Ok(Self { display: *display, world, screen, bw, offset, anchor: [log_avg_lw, ld_a] })
    }

    /// The world log-average and the display luminance Ward's factor maps it to (cd/m²; the
    /// curve passes through it when it lies on the display).
    #[must_use]
    pub fn anchor(&self) -> [f64; 2] {
        self.anchor
    }

    /// The world range the curve was built for, cd/m²; it is flat beyond.
    #[must_use]
    pub fn world_range(&self) -> [f64; 2] {
        self.bw.map(f64::exp)
    }

    /// The display it maps to.
    #[must_use]
    pub fn display(&self) -> DisplayRange {
        self.display
    }

    /// The display table's J at world ln luminance `bw` (clamped to the world range).
    fn target(&self, bw: f64) -> f64 {
        self.world.value(bw.clamp(self.bw[0], self.bw[1])) + self.offset
    }

    /// Ld in cd/m² for world luminance `lw`, within [Ldmin, Ldmax]. Zero, negative and NaN give
    /// Ldmin, as the other mappings do; +∞ gives the value at the top of the world range.
    #[must_use]
    pub fn display_luminance(&self, lw: f64) -> f64 {
        let (lo, hi) = (self.display.ld_min(), self.display.ld_max());
        if lw.is_nan() || lw <= 0.0 {
            return lo;
        }
        let t = self.target(lw.ln());
        if t <= 0.0 {
            lo
        } else if t >= self.screen.j_hi {
            hi
        } else {
            self.screen.inverse(t).exp().clamp(lo, hi)
        }
    }

    /// dLd/dLw at `lw` cd/m²: (Ld/Lw)·J'w/J'd, at most ΔLt(Ld)/ΔLt(Lw); 0 where the curve is
    /// clamped or flat and for non-finite or non-positive `lw`.
    #[must_use]
    pub fn slope(&self, lw: f64) -> f64 {
        if !(lw > 0.0 && lw.is_finite()) {
            return 0.0;
        }
        let bw = lw.ln();
        let t = self.target(bw);
        if !(bw >= self.bw[0] && bw <= self.bw[1] && t > 0.0 && t < self.screen.j_hi) {
            return 0.0;
        }
        let (yd, d_screen) = self.screen.inverse_and_derivative(t);
        if d_screen.is_nan() || d_screen <= 0.0 {
            return 0.0;
        }
        yd.exp() / lw * self.world.derivative(bw) / d_screen
    }

    /// (Lw, Ld) in cd/m² at each of `hist`'s bin centres, as `pcond -x` writes a mapping.
    #[must_use]
    pub fn table(&self, hist: &LogHistogram) -> Vec<(f64, f64)> {
        hist.mapping_table(|lw| self.display_luminance(lw))
    }

    /// How many table pieces the curve uses (world, display): its cost in memory and build time.
    #[must_use]
    pub fn pieces(&self) -> [usize; 2] {
        [self.world.pieces.len(), self.screen.pieces.len()]
    }
}
