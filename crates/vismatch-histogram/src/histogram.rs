//! The log-luminance histogram of the adaptation samples (DESIGN §1.7, paper §4.2).

use rayon::prelude::*;

use crate::spec::{bins_f64, Layout, PCOND_FTINY, PCOND_TOP};

/// Point samples take their logarithms in parallel chunks of at least this many.
const PARALLEL_LOGS: usize = 16_384;
use crate::{BinRule, DisplayRange, HistogramError, HistogramSpec, MAX_BINS};

/// How samples at the edges are accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Acceptance {
    /// `bw_min ≤ Bw ≤ bw_max`; the top edge goes to the last bin (paper, and [`LogHistogram::new`]).
    Closed,
    /// `bw_min ≤ Bw < bw_max` (pcond skips `l >= lwmax`; see [`LogHistogram::add`]).
    HalfOpen,
}

/// Samples [`LogHistogram::add`] left out, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rejected {
    /// Below the histogram's bottom (darker than the floor): these go black.
    pub below: usize,
    /// Above the histogram's top (only with the pcond rule's 10⁷ cd/m² cap, or past the bounds
    /// given to [`LogHistogram::new`]).
    pub above: usize,
    /// Luminance that is NaN, infinite or negative, or weight that is not finite and positive.
    pub invalid: usize,
}

/// A histogram of ln world luminance Bw = ln Lw over N equal bins, with f64 weights.
///
/// It also keeps the weighted mean of Bw over the counted samples (`pcond`'s `bwavg`), which sets
/// the linear operator ([`crate::LinearOperator::from_log_average`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LogHistogram {
    bw_min: f64,
    bw_max: f64,
    counts: Vec<f64>,
    total: f64,
    sum_bw: f64,
    acceptance: Acceptance,
    rejected: Rejected,
}

impl LogHistogram {
    /// (Lw, `map(Lw)`) in cd/m² at each bin centre: the table `pcond -x` writes of a mapping
    /// (`putmapping`), for any of this crate's mappings.
    #[must_use]
    pub fn mapping_table(&self, map: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..self.bins())
            .map(|i| {
                let lw = self.bin_center(i).exp();
                (lw, map(lw))
            })
            .collect()
    }

    /// An empty histogram of `bins` bins spanning `[bw_min, bw_max]` in ln cd/m², both edges
    /// included.
    pub fn new(bw_min: f64, bw_max: f64, bins: usize) -> Result<Self, HistogramError> {
        if bins == 0 || bins > MAX_BINS {
            return Err(HistogramError::InvalidBins { bins, min: 1, max: MAX_BINS });
        }
        if !(bw_min.is_finite() && bw_max.is_finite() && bw_min < bw_max) {
            return Err(HistogramError::InvalidBounds { bw_min, bw_max });
        }
        Ok(Self {
            bw_min,
            bw_max,
            counts: vec![0.0; bins],
            total: 0.0,
            sum_bw: 0.0,
            acceptance: Acceptance::Closed,
            rejected: Rejected::default(),
        })
    }

    /// Bins `samples` (luminances in cd/m², weight 1 each) with bounds taken from the samples per
    /// `spec.rule` (DESIGN §1.7).
    ///
    /// Samples that are NaN, infinite or negative are skipped and tallied in
    /// [`Rejected::invalid`]; they do not influence the bounds. Zero is a black pixel: like
    /// `pcond`, it pulls the minimum below the floor (so the pcond rule prepends no bin), and it
    /// is tallied, with every other sample below the floor, in [`Rejected::below`]. Fails with
    /// [`HistogramError::NoVisibleSamples`] when nothing visible remains.
    ///
    /// ```
    /// use vismatch_histogram::{HistogramSpec, LogHistogram};
    ///
    /// // Four foveal samples, one below the paper's floor of 10⁻⁴ cd/m².
    /// let hist = LogHistogram::from_samples(&[1e-6, 1.0, 10.0, 100.0], &HistogramSpec::paper())?;
    /// assert_eq!(hist.bins(), 100);
    /// // From the floor (the darkest sample is below it) to the brightest sample.
    /// assert_eq!((hist.bw_min(), hist.bw_max()), (1e-4f64.ln(), 100f64.ln()));
    /// assert_eq!((hist.total(), hist.rejected().below), (3.0, 1)); // the dark one goes black
    /// # Ok::<(), vismatch_histogram::HistogramError>(())
    /// ```
    pub fn from_samples(samples: &[f64], spec: &HistogramSpec) -> Result<Self, HistogramError> {
        let (lo, hi) = extrema(samples);
        let mut builder = HistogramBuilder::for_extrema(lo, hi, samples.len(), spec)?;
        for &lw in samples {
            builder.add(lw, 1.0);
        }
        let hist = builder.build();
        if hist.total > 0.0 {
            Ok(hist)
        } else {
            Err(no_visible(samples.len(), spec))
        }
    }

    /// A histogram loaded from `(log10 Lw, count)` rows at an even step, as `pcond -I` reads from
    /// its standard input (`gethisto`, pcond3.c), laid out with `spec.bins` bins and `spec.floor`.
    ///
    /// Like pcond: the step must exceed 10⁻⁶ and stay even to 0.001; each row's luminance is the
    /// left edge of its interval; the bounds enclose the first and last non-empty rows (less and
    /// more 0.001 of a step), clamped to `[floor, 10⁷]`; a bin is prepended below when the floor
    /// did not clamp, and half the lowest bin is moved into it. Counts must be finite and ≥ 0
    /// (pcond does not check), and at least 2 bins are needed. Rows outside the bounds are
    /// dropped.
    pub fn from_precomputed(
        rows: &[(f64, f64)],
        spec: &HistogramSpec,
    ) -> Result<Self, HistogramError> {
        spec.validate()?;
        if spec.bins < 2 {
            return Err(HistogramError::InvalidBins { bins: spec.bins, min: 2, max: MAX_BINS });
        }
        let bad = |row, reason| HistogramError::InvalidPrecomputed { row, reason };
        if rows.len() < 2 {
            return Err(bad(rows.len(), "fewer than two rows"));
        }
        let step10 = rows[1].0 - rows[0].0;
        if !(step10 > 1e-6 && step10.is_finite() && rows[0].0.is_finite()) {
            return Err(bad(1, "step size not finite and > 1e-6"));
        }
        for (i, pair) in rows.windows(2).enumerate() {
            let deviation = (pair[1].0 - pair[0].0 - step10).abs();
            if deviation.is_nan() || deviation > 0.001 {
                return Err(bad(i + 1, "uneven step size"));
            }
        }
        if let Some(i) = rows.iter().position(|r| !(r.1.is_finite() && r.1 >= 0.0)) {
            return Err(bad(i, "count not finite and >= 0"));
        }
        let start = rows[0].0 * std::f64::consts::LN_10;
        let step = step10 * std::f64::consts::LN_10;
        // pcond treats counts up to FTINY = 1e-6 as empty when looking for the extrema.
        let first = rows.iter().position(|r| r.1 > 1e-6);
        let last = rows.iter().rposition(|r| r.1 > 1e-6);
        let (Some(first), Some(last)) = (first, last) else {
            return Err(bad(0, "every count is zero"));
        };
        let mut bw_min = start + (index_f64(first) - 0.001) * step;
        let bw_max = (start + (index_f64(last) + 1.001) * step).min(PCOND_TOP.ln());
        let prepended = bw_min >= spec.floor.ln();
        if prepended {
            let n = bins_f64(spec.bins);
            bw_min = bw_max - (bw_max - bw_min) * n / (n - 1.0);
        } else {
            bw_min = spec.floor.ln();
        }
        if bw_min.is_nan() || bw_min >= bw_max {
            return Err(bad(last, "no row within the visible range"));
        }
        // gethisto spreads the bottom bin when `bwmin > Bl(LMIN) + FTINY`, a margin in ln units.
        let spread_bottom = bw_min > spec.floor.ln() + PCOND_FTINY;
        let layout = Layout { bw_min, bw_max, spread_bottom };
        let mut builder = HistogramBuilder::from_layout(layout, spec);
        for (i, &(_, count)) in rows.iter().enumerate() {
            let b = start + index_f64(i) * step;
            if count > 0.0 && b >= bw_min && b < bw_max {
                builder.hist.insert(b, count);
            }
        }
        Ok(builder.build())
    }

    /// Adds a sample of luminance `lw` (cd/m²) with `weight`, returning whether it was counted.
    ///
    /// Samples below the bottom edge (darker than the floor) are not counted: they go black.
    /// At the top, histograms from [`LogHistogram::new`] and the paper's rule include the edge in
    /// the last bin; the pcond rule excludes it (its top is 1 % above the brightest sample, so
    /// only samples past its 10⁷ cd/m² cap fall there). Zero luminance counts as below; NaN,
    /// infinite or negative luminances, and weights that are not finite and positive, are
    /// tallied as invalid.
    ///
    /// `pcond` compares against its edges with an absolute margin of 10⁻⁶ cd/m² (`FTINY`,
    /// `comphist`); we compare exactly, because that margin drops every sample within 10⁻⁶
    /// cd/m² of an edge: much of a scene darker than about 10⁻⁴ cd/m², and all of one whose
    /// samples all lie below 10⁻⁶ cd/m².
    pub fn add(&mut self, lw: f64, weight: f64) -> bool {
        self.add_logged(lw, lw.ln(), weight)
    }

    /// [`LogHistogram::add`] with `bw` = `lw.ln()` already taken (the caller's, e.g. in
    /// parallel for many samples): the same checks and the same bin.
    fn add_logged(&mut self, lw: f64, bw: f64, weight: f64) -> bool {
        if !(lw.is_finite() && lw >= 0.0 && weight.is_finite() && weight > 0.0) {
            self.rejected.invalid += 1;
            return false;
        }
        if lw == 0.0 || bw < self.bw_min {
            self.rejected.below += 1;
            return false;
        }
        let past_top = match self.acceptance {
            Acceptance::Closed => bw > self.bw_max,
            Acceptance::HalfOpen => bw >= self.bw_max,
        };
        if past_top {
            self.rejected.above += 1;
            return false;
        }
        self.insert(bw, weight);
        true
    }

    /// Adds `weight` at `bw`, which the caller has checked lies within the bounds.
    fn insert(&mut self, bw: f64, weight: f64) {
        // Under the pcond rule the minimum sample sits exactly on the edge between the prepended
        // bin 0 and bin 1, and rounding in `bwhi` decides which one gets it. We keep pcond's
        // arithmetic (same operations, same order) so the same luminances land in the same bins;
        // measured against `pcond -x`, the two placements differ by up to 2e-3 in Ld at bins 0-1.
        let i = self.bin_index(bw);
        self.counts[i] += weight;
        self.total += weight;
        self.sum_bw += weight * bw;
    }

    /// The bin holding `bw`, clamped into `0..bins`, computed as pcond's `bwhi` does.
    pub(crate) fn bin_index(&self, bw: f64) -> usize {
        bin_index(bw, self.bw_min, self.bw_max, self.counts.len())
    }

    /// Number of bins N.
    #[must_use]
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Bottom edge, ln cd/m².
    #[must_use]
    pub fn bw_min(&self) -> f64 {
        self.bw_min
    }

    /// Top edge, ln cd/m².
    #[must_use]
    pub fn bw_max(&self) -> f64 {
        self.bw_max
    }

    /// Bin width Δb in ln units.
    #[must_use]
    pub fn bin_width(&self) -> f64 {
        (self.bw_max - self.bw_min) / bins_f64(self.counts.len())
    }

    /// Centre of bin `i` in ln cd/m² (also defined past the last bin, by extrapolation).
    #[must_use]
    pub fn bin_center(&self, i: usize) -> f64 {
        self.bw_min + (index_f64(i) + 0.5) * self.bin_width()
    }

    /// The weight in each bin, f(b).
    #[must_use]
    pub fn counts(&self) -> &[f64] {
        &self.counts
    }

    /// Total weight T.
    #[must_use]
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Weighted mean of Bw over the counted samples (`pcond`'s `bwavg`), or `None` when empty.
    #[must_use]
    pub fn mean_bw(&self) -> Option<f64> {
        (self.total > 0.0).then(|| self.sum_bw / self.total)
    }

    /// exp of [`LogHistogram::mean_bw`]: the log-average world luminance in cd/m².
    #[must_use]
    pub fn log_average(&self) -> Option<f64> {
        self.mean_bw().map(f64::exp)
    }

    /// The samples [`LogHistogram::add`] left out.
    #[must_use]
    pub fn rejected(&self) -> Rejected {
        self.rejected
    }

    /// The test of DESIGN §1.8 on this histogram's bounds: `bw_max − bw_min ≤ ln(Ldmax/Ldmin)`.
    ///
    /// This is `pcond`'s `check2do` (pcond.c), which looks at the histogram's bounds (including
    /// its 1 % widening and prepended bin) rather than the samples' extrema; compare
    /// [`crate::fits_display`].
    #[must_use]
    pub fn fits_display(&self, display: &DisplayRange) -> bool {
        self.bw_max - self.bw_min <= display.log_range()
    }
}

/// Builds a histogram whose bounds follow a [`BinRule`] from known extrema, for callers that
/// add weighted samples (pcond's centre weighting `-w`, point samples, fixations `-i`).
///
/// ```
/// use vismatch_histogram::{HistogramBuilder, HistogramSpec};
///
/// let foveal = [0.5, 2.0, 40.0, 900.0];
/// let points = [0.2, 3.0, 1500.0];
/// // pcond takes the extrema over both sample sets.
/// let mut b = HistogramBuilder::new(0.2, 1500.0, &HistogramSpec::pcond())?;
/// for &l in &foveal {
///     b.add(l, 1.0);
/// }
/// b.add_point_samples(&points); // weighted so their total equals the foveal samples'
/// let hist = b.build();
/// assert!((hist.total() - 8.0).abs() < 1e-12);
/// # Ok::<(), vismatch_histogram::HistogramError>(())
/// ```
#[derive(Debug, Clone)]
pub struct HistogramBuilder {
    hist: LogHistogram,
    spread_bottom: bool,
}

impl HistogramBuilder {
    /// An empty histogram laid out by `spec` for samples spanning `[lw_min, lw_max]` cd/m²
    /// (`lw_min` may be 0; `lw_max` must be finite and > 0).
    pub fn new(lw_min: f64, lw_max: f64, spec: &HistogramSpec) -> Result<Self, HistogramError> {
        Self::for_extrema(lw_min, lw_max, 0, spec)
    }

    fn for_extrema(
        lw_min: f64,
        lw_max: f64,
        samples: usize,
        spec: &HistogramSpec,
    ) -> Result<Self, HistogramError> {
        spec.validate()?;
        let layout = spec.layout(lw_min, lw_max).ok_or_else(|| no_visible(samples, spec))?;
        Ok(Self::from_layout(layout, spec))
    }

    fn from_layout(layout: Layout, spec: &HistogramSpec) -> Self {
        let acceptance = match spec.rule {
            BinRule::Paper => Acceptance::Closed,
            BinRule::Pcond => Acceptance::HalfOpen,
        };
        let hist = LogHistogram {
            bw_min: layout.bw_min,
            bw_max: layout.bw_max,
            counts: vec![0.0; spec.bins],
            total: 0.0,
            sum_bw: 0.0,
            acceptance,
            rejected: Rejected::default(),
        };
        Self { hist, spread_bottom: layout.spread_bottom }
    }

    /// Adds one sample; see [`LogHistogram::add`].
    pub fn add(&mut self, lw: f64, weight: f64) -> bool {
        self.hist.add(lw, weight)
    }

    /// Adds random full-resolution point samples as `pcond`'s `comphist` does: each weighs the
    /// current total divided by the number of points, so together they weigh as much as what is
    /// already in (pcond draws `min(16 · foveal samples, pixels)` of them). Call after adding the
    /// foveal samples.
    pub fn add_point_samples(&mut self, points: &[f64]) {
        if points.is_empty() {
            return;
        }
        let w = self.hist.total / index_f64(points.len());
        // pcond draws 16 points per foveal sample (half a million on a 180° fisheye), and the
        // logarithm is most of each one's cost: they are taken in parallel, then added in order,
        // so the histogram has the same bits as when they are added one by one.
        let logs: Vec<f64> =
            points.par_iter().with_min_len(PARALLEL_LOGS).map(|l| l.ln()).collect();
        for (&lw, &bw) in points.iter().zip(&logs) {
            self.hist.add_logged(lw, bw, w);
        }
    }

    /// Adds fixation samples (pcond `-i share`) so that they make up `share` of the histogram:
    /// each weighs `share/(1−share) · total / n`, or 1 when the histogram is still empty (pcond
    /// with `share` ≥ 1 adds only fixations). `share` must be in (0, 1), or 1 on an empty
    /// histogram.
    pub fn add_fixation_samples(
        &mut self,
        fixations: &[f64],
        share: f64,
    ) -> Result<(), HistogramError> {
        let empty = self.hist.total <= 1e-6;
        let valid = share > 0.0 && (share < 1.0 || (share == 1.0 && empty));
        if !valid {
            return Err(HistogramError::InvalidFixationShare { share });
        }
        if fixations.is_empty() {
            return Ok(());
        }
        let w = if empty {
            1.0
        } else {
            share / (1.0 - share) * self.hist.total / index_f64(fixations.len())
        };
        for &lw in fixations {
            self.hist.add(lw, w);
        }
        Ok(())
    }

    /// Total weight added so far.
    #[must_use]
    pub fn total(&self) -> f64 {
        self.hist.total
    }

    /// The finished histogram. Under the pcond rule with a prepended bottom bin, half of bin 1
    /// (the darkest samples) is moved into bin 0, as `comphist` does ("add false samples at
    /// bottom"); totals and the mean are unchanged.
    #[must_use]
    pub fn build(mut self) -> LogHistogram {
        if self.spread_bottom && self.hist.counts.len() >= 2 {
            let half = 0.5 * self.hist.counts[1];
            self.hist.counts[1] = half;
            self.hist.counts[0] += half;
        }
        self.hist
    }
}

/// Smallest and largest finite non-negative sample, or (NaN, NaN) when there is none.
fn extrema(samples: &[f64]) -> (f64, f64) {
    samples.iter().filter(|l| l.is_finite() && **l >= 0.0).fold(
        (f64::NAN, f64::NAN),
        |(lo, hi), &l| {
            (if lo.is_nan() { l } else { lo.min(l) }, if hi.is_nan() { l } else { hi.max(l) })
        },
    )
}

fn no_visible(samples: usize, spec: &HistogramSpec) -> HistogramError {
    HistogramError::NoVisibleSamples { samples, floor: spec.floor, top: spec.top() }
}

/// An index as f64 (exact below 2⁵³).
pub(crate) fn index_f64(i: usize) -> f64 {
    u32::try_from(i).map_or_else(|_| f64::from(u32::MAX), f64::from)
}

/// pcond's `bwhi`: `(int)(N·(b − bw_min)/(bw_max − bw_min))`, clamped into `0..bins`.
pub(crate) fn bin_index(bw: f64, bw_min: f64, bw_max: f64, bins: usize) -> usize {
    let x = bins_f64(bins) * (bw - bw_min) / (bw_max - bw_min);
    let last = bins.saturating_sub(1);
    if x.is_nan() || x <= 0.0 {
        return 0;
    }
    if x >= bins_f64(last) {
        return last;
    }
    #[expect(clippy::cast_possible_truncation, reason = "x is in [0, bins - 1), so it fits")]
    let i = x.floor() as usize;
    i.min(last)
}
