//! [`FinalStep::Enforce`](crate::FinalStep::Enforce): the adjusted curve rebuilt so that its slope
//! is under its ceiling at every world luminance, not only at the bin centres of the
//! last trimming pass.
//!
//! # The construction
//!
//! Within bin j the curve is a straight line in log-log, of slope k_j = dBde/dBw =
//! ΔBd·f_j/(T·Δb) (eq 3-4). The linear ceiling (eq 5c) is k_j ≤ 1; the human one (eq 7c) is
//! k_j ≤ ρ(Lw, Ld) = ΔLt(Ld)/ΔLt(Lw)·Lw/Ld at every point of the bin. The paper's loop
//! converges towards the histogram whose bins are min(f_j, c_j) for ceilings c_j computed from
//! that histogram itself; in slope terms, for some level μ (the count at which a bin's slope is
//! 1), k_j = min(f_j/μ, cap_j), with cap_j the largest slope bin j may have given where the curve
//! enters it. For a given μ that curve is built exactly, in one sweep over the bins from Ldmin
//! upwards. Its total rise E(μ) = Σ k_j·Δb falls as μ grows (as long as no bin's Ld rises by
//! more than a factor e across it; the search does not rely on it), and the step searches μ for
//! the smallest rise that still reaches Ldmax: ΔBd ≤ E(μ) ≤ ΔBd·(1 + 10⁻⁶), starting from the
//! paper's own level T·Δb/ΔBd. The curve returned is that one, scaled down by ΔBd/E ≤ 1 so that
//! it ends at Ldmax: lowering a curve and its slopes keeps it under the ceiling (below). When
//! every populated bin is at its cap and the curve still falls short of Ldmax, no curve under
//! the ceiling spans the display: no compression is needed.
//!
//! For the linear ceiling this is the exact fixed point of eq 5c's trimming (water filling),
//! found in two or three sweeps. Termination: the search makes at most [`MAX_SWEEPS`] sweeps
//! and keeps the last curve that reached Ldmax, which is under the ceiling whenever the search
//! stops (if none did, the sweep with every bin at its cap decides); more sweeps only give back
//! the contrast lost to the final scaling.
//!
//! # What is guaranteed for the human ceiling
//!
//! W(L) = ΔLt(L)/L is the Weber fraction, and ρ = W(Ld)/W(Lw). If W does not increase with L
//! (a threshold that grows at most in proportion to the luminance: Table 1's branches have
//! log-log slopes in [0, 0.90] and [0.32, 1]), then over a piece [ta, tb] of a bin, where Lw and
//! Ld both increase, ρ ≥ W(Ld(tb))/W(Lw(ta)): a bound from two luminances, whatever W does in
//! between, including its steps down (Table 1's at 10^−1.44, 10^−0.0184 and 10^1.9). A bin's cap
//! is the largest slope for which these bounds, over 2^[`PIECE_DEPTH`] equal pieces of the bin,
//! are at least (1 + [`CEILING_MARGIN`]) times the slope. The margin covers steps up in W of up
//! to 5·10⁻⁴ each (one in a piece on either side, one crossed by the final scaling): Table 1
//! steps up only at 10^−3.94, by 1.6·10⁻⁵, and pcond's floor constant (`PcondThreshold`) by
//! 2.9·10⁻⁴. So for such models, and Table 1 in particular, the slope of the curve returned is
//! at most ΔLt(Ld)/ΔLt(Lw) at every world luminance inside the histogram (and 0 outside), up to
//! float rounding; in a capped bin it stays below the least ρ over the bin by the margin and the
//! variation of W over one piece.

use crate::ceiling::checked_ratio;
use crate::histogram::index_f64;
use crate::{DisplayRange, HistogramError};

/// The relative margin by which a bin capped by [`crate::FinalStep::Enforce`] stays below the
/// human ceiling's bound.
///
/// The cap rests on the Weber fraction ΔLt(L)/L not growing with L, which Table 1 and
/// `PcondThreshold` satisfy except for single steps up at their floor break (1.6·10⁻⁵ and
/// 2.9·10⁻⁴ of the fraction); the margin absorbs steps up of up to 5·10⁻⁴ each, and costs 0.15 %
/// of the slope in capped bins.
pub const CEILING_MARGIN: f64 = 1.5e-3;

/// [`crate::FinalStep::Enforce`] bounds the human ceiling over each bin from its 2^`PIECE_DEPTH`
/// equal pieces, each by the Weber fractions at its two far corners: the bound found is within
/// about Δb/2^`PIECE_DEPTH` (in ln units, times how fast the Weber fractions change) of the
/// least value over the bin.
pub const PIECE_DEPTH: u32 = 6;

/// Most sweeps [`crate::FinalStep::Enforce`] makes; it typically needs 2-3 for the linear
/// ceiling and 4-7 for the human one (a sweep is one pass over the bins, like a trimming pass).
pub const MAX_SWEEPS: usize = 60;

/// Relative excess rise E/ΔBd − 1 at which the search stops, and the relative precision of a
/// bin's cap: the curve gives away at most about this fraction of its slope.
const PRECISION: f64 = 1e-6;

/// The result of the construction.
pub(crate) struct Enforced {
    /// Per-bin counts of the final curve: slope × μ, in the histogram's units, where the level
    /// μ is positive; the slopes themselves at μ = 0.
    pub(crate) counts: Vec<f64>,
    /// The level μ found.
    pub(crate) level: f64,
    /// Sweeps made.
    pub(crate) sweeps: usize,
}

/// Where the bins lie and what bounds them.
pub(crate) struct Geometry<'a> {
    /// ln Lw of the lower edge of bin 0.
    pub(crate) bw_min: f64,
    /// Bin width Δb, ln units.
    pub(crate) bin_width: f64,
    /// The display.
    pub(crate) display: DisplayRange,
    /// The eq 7 bound for the human ceiling; `None` for the linear one.
    pub(crate) ratio: Option<&'a (dyn Fn(f64, f64) -> f64 + Sync)>,
}

/// What a sweep found: the rise E(μ) and how it splits between the two kinds of bin.
#[derive(Clone, Copy)]
struct Sweep {
    rise: f64,
    /// Σ f over the bins at f/μ (not capped).
    free_counts: f64,
    /// Σ cap·Δb over the capped bins.
    capped_rise: f64,
}

/// Rebuilds `counts` as described in the module docs; `None` when no curve under the ceiling
/// reaches Ldmax from Ldmin (no compression needed).
pub(crate) fn enforce(
    counts: &[f64],
    geometry: &Geometry<'_>,
) -> Result<Option<Enforced>, HistogramError> {
    let span = geometry.display.log_range();
    let db = geometry.bin_width;
    let total: f64 = counts.iter().sum();
    let mut search = Search {
        counts,
        geometry,
        slopes: vec![0.0; counts.len()],
        hints: vec![None; counts.len()],
        stack: Vec::new(),
        sweeps: 0,
    };
    // The paper's level: below every cap the slopes f/μ rise by exactly ΔBd.
    let mut b = total * db / span;
    let mut last = search.sweep(b)?;
    if last.rise >= span {
        return Ok(Some(search.result(b)));
    }
    // Search μ in (0, b) for ΔBd ≤ E(μ) ≤ ΔBd·(1 + PRECISION), E non-increasing in μ and close
    // to linear in 1/μ while the same bins are capped. The first step assumes the capped bins
    // keep their caps, μ = Σ f(free)·Δb/(ΔBd − capped rise), exact for the linear ceiling once
    // the capped set is right; then secant steps in 1/μ through the last two sweeps. Both aim
    // just above ΔBd (by far more than rounding, far less than the target's width), and fall
    // back to bisection outside the bracket (a, b).
    let aim = span * (1.0 + 1e-3 * PRECISION);
    let (mut a, mut found) = (0.0, None::<Vec<f64>>);
    let (mut previous, mut mu) = (None::<(f64, f64)>, b);
    while search.sweeps < MAX_SWEEPS {
        if last.free_counts <= 0.0 && last.rise < span {
            // Every populated bin at its cap: the steepest curve the ceiling allows falls short.
            return Ok(None);
        }
        let newest = (1.0 / mu, last.rise);
        let mut m = match previous {
            Some((x0, e0)) if newest.1 != e0 => {
                1.0 / (newest.0 + (aim - newest.1) * (newest.0 - x0) / (newest.1 - e0))
            }
            _ => last.free_counts * db / (aim - last.capped_rise),
        };
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        last = search.sweep(m)?;
        (previous, mu) = (Some(newest), m);
        if last.rise >= span {
            a = m;
            found = Some(search.slopes.clone());
            if last.rise <= span * (1.0 + PRECISION) {
                break;
            }
        } else {
            b = m;
        }
        if found.is_some() && b - a <= 1e-12 * b {
            break;
        }
    }
    match found {
        Some(slopes) => {
            search.slopes = slopes;
            Ok(Some(search.result(a)))
        }
        None => {
            // Out of sweeps before a level was found: μ = 0 decides.
            if search.sweep(0.0)?.rise >= span {
                Ok(Some(search.result(0.0)))
            } else {
                Ok(None)
            }
        }
    }
}

/// The state of the search: the histogram, the bounds, the slopes of the last sweep and each
/// bin's last cap.
struct Search<'s, 'a> {
    counts: &'s [f64],
    geometry: &'s Geometry<'a>,
    slopes: Vec<f64>,
    hints: Vec<Option<Hint>>,
    stack: Vec<Node>,
    sweeps: usize,
}

impl Search<'_, '_> {
    /// Builds the curve for level `mu` bin by bin from ln Ldmin.
    fn sweep(&mut self, mu: f64) -> Result<Sweep, HistogramError> {
        self.sweeps += 1;
        let db = self.geometry.bin_width;
        let mut y = self.geometry.display.ld_min().ln();
        let mut out = Sweep { rise: 0.0, free_counts: 0.0, capped_rise: 0.0 };
        for (j, &f) in self.counts.iter().enumerate() {
            let mut k = 0.0;
            if f > 0.0 {
                let want = if mu > 0.0 { f / mu } else { f64::INFINITY };
                k = match self.geometry.ratio {
                    None => want.min(1.0),
                    Some(ratio) => {
                        let bin = HumanBin::new(ratio, self.geometry, j, y);
                        let (k, hint) = bin.cap(want, self.hints[j], &mut self.stack)?;
                        self.hints[j] = hint.or(self.hints[j]);
                        k
                    }
                };
                if k < want {
                    out.capped_rise += k * db;
                } else {
                    out.free_counts += f;
                }
            }
            self.slopes[j] = k;
            y += k * db;
            out.rise += k * db;
        }
        Ok(out)
    }

    /// The last sweep's curve at level `mu`, in the histogram's units: f for a bin at f/μ,
    /// slope × μ for a capped one; as slopes at μ = 0.
    fn result(&self, mu: f64) -> Enforced {
        let counts = if mu > 0.0 {
            let count = |(&k, &f): (&f64, &f64)| if k == f / mu { f } else { k * mu };
            self.slopes.iter().zip(self.counts).map(count).collect()
        } else {
            self.slopes.clone()
        };
        Enforced { counts, level: mu, sweeps: self.sweeps }
    }
}

/// Where a bin's cap was found: the slope and the piece whose bound set it.
#[derive(Clone, Copy)]
struct Hint {
    slope: f64,
    piece: [f64; 2],
}

/// A piece [ta, tb] of a bin, its depth in the halving and its corner bound.
type Node = (f64, f64, u32, f64);

/// One bin under the human ceiling, entered at display ln luminance `y_lo`.
struct HumanBin<'a> {
    ratio: &'a (dyn Fn(f64, f64) -> f64 + Sync),
    bw_lo: f64,
    bin_width: f64,
    y_lo: f64,
}

impl<'a> HumanBin<'a> {
    fn new(
        ratio: &'a (dyn Fn(f64, f64) -> f64 + Sync),
        geometry: &Geometry<'_>,
        j: usize,
        y_lo: f64,
    ) -> Self {
        let bin_width = geometry.bin_width;
        Self { ratio, bw_lo: geometry.bw_min + index_f64(j) * bin_width, bin_width, y_lo }
    }

    /// W(Ld(tb))/W(Lw(ta)) for slope `k`: a lower bound of ρ over [ta, tb] (module docs); 0
    /// (nothing certified) where the luminances leave f64's range.
    fn corner(&self, k: f64, ta: f64, tb: f64) -> Result<f64, HistogramError> {
        let ld = (self.y_lo + k * tb).exp();
        let lw = (self.bw_lo + ta).exp();
        if !(ld.is_finite() && lw.is_finite() && ld > 0.0 && lw > 0.0) {
            return Ok(0.0);
        }
        let rho = checked_ratio(self.ratio, ld, lw)? * lw / ld;
        Ok(if rho.is_nan() { 0.0 } else { rho })
    }

    /// Whether slope `k` is certified, i.e. every one of the bin's 2^[`PIECE_DEPTH`] pieces has a
    /// corner bound of at least (1 + margin)·k; if not, a piece that falls short. Branch and
    /// bound: a piece's corner bounds those of its halves from below, so a piece whose corner
    /// reaches the target is not split.
    fn certify(&self, k: f64, stack: &mut Vec<Node>) -> Result<Option<[f64; 2]>, HistogramError> {
        let target = (1.0 + CEILING_MARGIN) * k;
        stack.clear();
        stack.push((0.0, self.bin_width, 0, self.corner(k, 0.0, self.bin_width)?));
        while let Some((ta, tb, depth, corner)) = stack.pop() {
            if corner >= target {
                continue;
            }
            if depth == PIECE_DEPTH {
                return Ok(Some([ta, tb]));
            }
            let m = 0.5 * (ta + tb);
            let left = (ta, m, depth + 1, self.corner(k, ta, m)?);
            let right = (m, tb, depth + 1, self.corner(k, m, tb)?);
            // The lower half is popped first.
            if left.3 <= right.3 {
                stack.extend([right, left]);
            } else {
                stack.extend([left, right]);
            }
        }
        Ok(None)
    }

    /// The largest slope the piece [ta, tb] certifies, from a start `k`: the root of
    /// g(k) = corner(k) − (1 + margin)·k, which falls as k grows (Ld rises and W(Ld) does not
    /// increase), by regula falsi (Illinois) on a bracket that one fixed-point step k →
    /// corner(k)/(1 + margin) provides. Returns the certified end (g ≥ 0, the very test of
    /// [`HumanBin::certify`]) of the final bracket.
    fn piece_cap(&self, piece: [f64; 2], k: f64) -> Result<f64, HistogramError> {
        let [ta, tb] = piece;
        let margin = 1.0 + CEILING_MARGIN;
        let g =
            |k: f64| -> Result<f64, HistogramError> { Ok(self.corner(k, ta, tb)? - margin * k) };
        // One fixed-point step k → corner(k)/(1 + margin) crosses the root, which it reaches
        // at once where W(Ld) is constant (a Weber branch): then rounding decides the sign, and
        // a few ulps down settle it.
        let (mut lo, mut g_lo, mut hi, mut g_hi);
        let g0 = g(k)?;
        let k1 = ((g0 + margin * k) / margin).max(0.0);
        if g0 >= 0.0 {
            (lo, g_lo) = (k, g0);
            if k1 <= k {
                return Ok(k);
            }
            let g1 = g(k1)?;
            if g1 >= 0.0 {
                return Ok(k1);
            }
            (hi, g_hi) = (k1, g1);
        } else {
            (hi, g_hi) = (k, g0);
            (lo, g_lo) = (k1, g(k1)?);
            let mut steps = 0;
            while g_lo.is_nan() || g_lo < 0.0 {
                // Rounding at the root, or a bound that rose with k (not a TVI shape this
                // construction knows): walk down, geometrically after the first few ulps.
                (hi, g_hi) = (lo, g_lo);
                lo *= if steps < 4 { 1.0 - 4.0 * f64::EPSILON } else { 0.5 };
                g_lo = g(lo)?;
                steps += 1;
                if steps > 64 {
                    return Ok(0.0);
                }
            }
        }
        let mut side = 0i8;
        for _ in 0..60 {
            if hi - lo <= 1e-12 * hi {
                break;
            }
            let mut m = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
            if !(m > lo && m < hi) {
                m = 0.5 * (lo + hi);
            }
            let gm = g(m)?;
            if gm >= 0.0 {
                lo = m;
                g_lo = gm;
                if side == 1 {
                    g_hi *= 0.5;
                }
                side = 1;
            } else {
                hi = m;
                g_hi = gm;
                if side == -1 {
                    g_lo *= 0.5;
                }
                side = -1;
            }
            if g_lo <= 1e-13 * margin * lo {
                break;
            }
        }
        Ok(lo)
    }

    /// The largest certified slope up to `want` (∞ allowed), and where it was found when below
    /// `want`; `hint` is where the bin's last cap was found.
    ///
    /// The certified slopes are [0, cap] with cap the least of the pieces' own caps (each piece's
    /// bound falls as k grows). Starting from a piece that fails at `want`, take its cap; if
    /// another piece fails there, take that one's, which is lower: at most one step per piece,
    /// and the slope returned is certified and within 10⁻¹² of the cap. A bin capped in the
    /// last sweep starts from the piece that capped it, skipping the test at `want`.
    fn cap(
        &self,
        want: f64,
        hint: Option<Hint>,
        stack: &mut Vec<Node>,
    ) -> Result<(f64, Option<Hint>), HistogramError> {
        // ρ at the bin's lower corner does not depend on k: no certified slope exceeds it.
        let want = want.min(self.corner(0.0, 0.0, 0.0)? / (1.0 + CEILING_MARGIN));
        // `piece` fails at `k`.
        let (mut piece, mut k, mut start) = match hint {
            Some(h) if h.slope < want => {
                let k = self.piece_cap(h.piece, h.slope)?;
                if k >= want {
                    (self.certify(want, stack)?, want, want)
                } else {
                    match self.certify(k, stack)? {
                        None => return Ok((k, Some(Hint { slope: k, piece: h.piece }))),
                        failing => (failing, k, k),
                    }
                }
            }
            _ => (self.certify(want, stack)?, want, want),
        };
        for _ in 0..=(1usize << PIECE_DEPTH) {
            // Only a first test at `want` can have passed here.
            let Some(failing) = piece else {
                return Ok((k, None));
            };
            let next = self.piece_cap(failing, start)?;
            // The failing piece's cap lies below k; should rounding say otherwise, step down.
            k = if next < k { next } else { k * (1.0 - 1e-12) };
            start = k;
            piece = self.certify(k, stack)?;
            if piece.is_none() {
                return Ok((k, Some(Hint { slope: k, piece: failing })));
            }
        }
        // Not reached for a bound that falls with k; the fixed-point iteration from k ends.
        while k > f64::MIN_POSITIVE {
            match self.certify(k, stack)? {
                None => return Ok((k, None)),
                Some([ta, tb]) => {
                    k = (self.corner(k, ta, tb)? / (1.0 + CEILING_MARGIN)).min(0.5 * k);
                }
            }
        }
        Ok((0.0, None))
    }
}
