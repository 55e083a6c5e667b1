//! The tone curve: eq 4 with the adjusted histogram's cumulative distribution.

use crate::histogram::{bin_index, index_f64};
use crate::spec::bins_f64;
use crate::DisplayRange;

/// How the trimming loop ended, to bound how far the final curve may exceed its ceiling.
///
/// The last pass cut bins to ceilings computed from `pass_total` and the P of that pass; the
/// curve built from the trimmed histogram has total `pass_total − last_trimmings`, so at a bin
/// centre its slope can exceed the linear ceiling by the factor
/// `pass_total / (pass_total − last_trimmings)`, and the human ceiling by that factor times
/// exp(ΔBd · last_trimmings / (pass_total − last_trimmings)) (the shift of P moves Ld, and
/// ΔLt(Ld)/Ld changes at most as fast as 1/Ld).
///
/// A curve rebuilt by [`crate::FinalStep::Enforce`] has `last_trimmings` 0 and `pass_total`
/// its own total: it is under its ceiling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    /// T of the input histogram.
    pub original_total: f64,
    /// T at the start of the last pass (the curve's own total after the final step).
    pub pass_total: f64,
    /// Weight trimmed in the last pass (0 after the final step).
    pub last_trimmings: f64,
    /// Sweeps over the bins made by [`crate::FinalStep::Enforce`] (0 without it).
    pub final_sweeps: usize,
}

/// The adjusted mapping from world to display luminance (eq 4): Bde(Bw) = ln Ldmin +
/// (ln Ldmax − ln Ldmin)·P(Bw), P the cumulative distribution of the adjusted histogram,
/// interpolated linearly between bin edges.
#[derive(Debug, Clone, PartialEq)]
pub struct ToneCurve {
    bw_min: f64,
    bw_max: f64,
    /// P at the N+1 bin edges: 0 at `bw_min`, 1 at `bw_max`.
    cum: Vec<f64>,
    counts: Vec<f64>,
    display: DisplayRange,
    /// ln Ldmin, ln Ldmax and their difference, once: every mapped value needs them, and
    /// recomputing them per call was most of a call's cost (the scene analysis maps millions).
    ln_ld: [f64; 3],
    convergence: Convergence,
}

/// P at the bin edges of `counts` with total `total`, computed as `pcond`'s `mkcumf` does:
/// running sums divided by the total, and exactly 1 at the top.
pub(crate) fn cumulative(counts: &[f64], total: f64) -> Vec<f64> {
    let mut sum = 0.0;
    let mut cum: Vec<f64> = counts
        .iter()
        .map(|&c| {
            let p = if total > 0.0 { (sum / total).clamp(0.0, 1.0) } else { 0.0 };
            sum += c;
            p
        })
        .collect();
    cum.push(1.0);
    cum
}

impl ToneCurve {
    pub(crate) fn new(
        bw_min: f64,
        bw_max: f64,
        cum: Vec<f64>,
        counts: Vec<f64>,
        display: DisplayRange,
        convergence: Convergence,
    ) -> Self {
        let ln_ld = [display.ld_min().ln(), display.ld_max().ln(), display.log_range()];
        Self { bw_min, bw_max, cum, counts, display, ln_ld, convergence }
    }

    /// Bottom of the mapped range, ln cd/m²; darker maps to Ldmin.
    #[must_use]
    pub fn bw_min(&self) -> f64 {
        self.bw_min
    }

    /// Top of the mapped range, ln cd/m²; brighter maps to Ldmax.
    #[must_use]
    pub fn bw_max(&self) -> f64 {
        self.bw_max
    }

    /// Number of bins N.
    #[must_use]
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Bin width Δb, ln units.
    #[must_use]
    pub fn bin_width(&self) -> f64 {
        (self.bw_max - self.bw_min) / bins_f64(self.counts.len())
    }

    /// Centre of bin `i`, ln cd/m².
    #[must_use]
    pub fn bin_center(&self, i: usize) -> f64 {
        self.bw_min + (index_f64(i) + 0.5) * self.bin_width()
    }

    /// P at the N+1 bin edges (non-decreasing, 0 … 1).
    #[must_use]
    pub fn cumulative(&self) -> &[f64] {
        &self.cum
    }

    /// The histogram the curve was built from (see [`crate::FinalCumulative`]).
    #[must_use]
    pub fn counts(&self) -> &[f64] {
        &self.counts
    }

    /// The display it maps to.
    #[must_use]
    pub fn display(&self) -> DisplayRange {
        self.display
    }

    /// How the trimming loop ended.
    #[must_use]
    pub fn convergence(&self) -> Convergence {
        self.convergence
    }

    /// P(Bw), linear between bin edges; 0 at or below `bw_min` (and for NaN), 1 at or above
    /// `bw_max`.
    #[must_use]
    pub fn cumulative_at(&self, bw: f64) -> f64 {
        if bw.is_nan() || bw <= self.bw_min {
            return 0.0;
        }
        if bw >= self.bw_max {
            return 1.0;
        }
        let n = self.counts.len();
        let i = bin_index(bw, self.bw_min, self.bw_max, n);
        let x = (bins_f64(n) * (bw - self.bw_min) / (self.bw_max - self.bw_min) - index_f64(i))
            .clamp(0.0, 1.0);
        // Written as a step from the lower edge and capped at the upper one (pcond's `cf` weights
        // the two edges), so P is monotonic to the last bit, also across flat and bin edges.
        let (lo, hi) = (self.cum[i], self.cum[i + 1]);
        (lo + (hi - lo).max(0.0) * x).min(hi).clamp(0.0, 1.0)
    }

    /// Bde(Bw) = ln Ldmin + (ln Ldmax − ln Ldmin)·P(Bw) (eq 4), in [ln Ldmin, ln Ldmax].
    #[must_use]
    pub fn log_display(&self, bw: f64) -> f64 {
        let [lo, hi, range] = self.ln_ld;
        (lo + range * self.cumulative_at(bw)).clamp(lo, hi)
    }

    /// Ld = exp(Bde(ln Lw)) in cd/m², within [Ldmin, Ldmax]. Luminances at or below the bottom
    /// edge (the floor), zero, negative and NaN give Ldmin; +∞ gives Ldmax.
    #[must_use]
    pub fn display_luminance(&self, lw: f64) -> f64 {
        let (lo, hi) = (self.display.ld_min(), self.display.ld_max());
        if lw.is_nan() || lw <= 0.0 {
            return lo;
        }
        self.log_display(lw.ln()).exp().clamp(lo, hi)
    }

    /// dLd/dLw at `lw` cd/m²: Ld/Lw · (ln Ldmax − ln Ldmin) · f(b)/(T·Δb) (eq 3 and 4), using
    /// the bin that contains `lw` (the right derivative on an edge). 0 outside
    /// (`bw_min`, `bw_max`) and for non-finite or non-positive `lw`.
    #[must_use]
    pub fn slope(&self, lw: f64) -> f64 {
        if !(lw > 0.0 && lw.is_finite()) {
            return 0.0;
        }
        let bw = lw.ln();
        if !(bw >= self.bw_min && bw < self.bw_max) {
            return 0.0;
        }
        let i = bin_index(bw, self.bw_min, self.bw_max, self.counts.len());
        let dp = (self.cum[i + 1] - self.cum[i]).max(0.0);
        let k = self.display.log_range() * dp / self.bin_width();
        k * self.display_luminance(lw) / lw
    }

    /// (Lw, Ld) in cd/m² at each bin centre: the mapping `pcond -x` writes (`putmapping`).
    #[must_use]
    pub fn table(&self) -> Vec<(f64, f64)> {
        (0..self.counts.len())
            .map(|i| {
                let lw = self.bin_center(i).exp();
                (lw, self.display_luminance(lw))
            })
            .collect()
    }
}
