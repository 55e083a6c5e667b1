//! How the histogram's bins are laid out (DESIGN §1.7, paper §4.2).

use crate::HistogramError;

/// Largest bin count accepted; far more than the histogram's foveal samples can fill.
pub const MAX_BINS: usize = 1 << 16;

/// The paper's luminance floor Lmin in cd/m² (§4.2): darker samples are not visible and go black.
pub const PAPER_FLOOR: f64 = 1e-4;

/// `pcond`'s floor `LMIN` in cd/m² (pcond.h).
pub const PCOND_FLOOR: f64 = 1e-7;

/// `pcond`'s cap `LMAX` on the histogram's top in cd/m² (pcond.h); brighter samples are left out.
pub const PCOND_TOP: f64 = 1e7;

/// `pcond` widens the histogram's top by this factor (`lwmax *= 1.01` in `comphist`, pcond3.c),
/// so that the brightest sample falls inside the last bin; the paper's rule puts it on the edge.
pub const PCOND_TOP_WIDENING: f64 = 1.01;

/// RADIANCE's `FTINY`, the absolute margin `pcond` uses in some comparisons.
pub(crate) const PCOND_FTINY: f64 = 1e-6;

/// Which rule places the bins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BinRule {
    /// The paper's §4.2: N bins from ln max(Lmin, min) to ln max, Lmin = 10⁻⁴ cd/m²; the top edge
    /// belongs to the last bin.
    #[default]
    Paper,
    /// RADIANCE `pcond` (`comphist`, pcond3.c): Lmin = 10⁻⁷, top widened by 1 % and capped at
    /// 10⁷ cd/m²; when the minimum is above Lmin one extra bin is prepended below it and, once
    /// the histogram is complete, half of the minimum's bin is moved into it ("false samples at
    /// bottom"), so the darkest samples do not all map to black.
    Pcond,
}

impl BinRule {
    /// The floor Lmin this rule uses unless told otherwise.
    #[must_use]
    pub fn default_floor(self) -> f64 {
        match self {
            Self::Paper => PAPER_FLOOR,
            Self::Pcond => PCOND_FLOOR,
        }
    }
}

/// Histogram configuration: bin count, layout rule and luminance floor.
///
/// `Default` is the paper's rule with 100 bins and Lmin = 10⁻⁴. The floor does not follow the
/// rule automatically when the struct is built field by field; use [`HistogramSpec::for_rule`]
/// (or [`HistogramSpec::pcond`]) to get each rule's own floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistogramSpec {
    /// Number of bins N (the paper and `pcond` use 100).
    pub bins: usize,
    /// How the bins are laid out.
    pub rule: BinRule,
    /// Lmin in cd/m²: darker samples are not counted and map to black.
    pub floor: f64,
}

impl Default for HistogramSpec {
    fn default() -> Self {
        Self::for_rule(BinRule::Paper)
    }
}

/// Bounds chosen by a rule, plus whether a bottom bin was prepended (pcond only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Layout {
    pub(crate) bw_min: f64,
    pub(crate) bw_max: f64,
    /// Whether half of bin 1 is to be moved into the prepended bin 0 (pcond only).
    pub(crate) spread_bottom: bool,
}

impl HistogramSpec {
    /// 100 bins with the rule's own floor.
    #[must_use]
    pub fn for_rule(rule: BinRule) -> Self {
        Self { bins: 100, rule, floor: rule.default_floor() }
    }

    /// The paper's rule: 100 bins, Lmin = 10⁻⁴ cd/m².
    #[must_use]
    pub fn paper() -> Self {
        Self::for_rule(BinRule::Paper)
    }

    /// `pcond`'s rule: 100 bins, Lmin = 10⁻⁷ cd/m².
    #[must_use]
    pub fn pcond() -> Self {
        Self::for_rule(BinRule::Pcond)
    }

    /// Checks the bin count (1..=[`MAX_BINS`], at least 2 for the pcond rule) and the floor.
    pub fn validate(&self) -> Result<(), HistogramError> {
        let min = match self.rule {
            BinRule::Paper => 1,
            BinRule::Pcond => 2,
        };
        if self.bins < min || self.bins > MAX_BINS {
            return Err(HistogramError::InvalidBins { bins: self.bins, min, max: MAX_BINS });
        }
        if !(self.floor.is_finite() && self.floor > 0.0) {
            return Err(HistogramError::InvalidFloor { floor: self.floor });
        }
        Ok(())
    }

    /// Highest luminance the rule keeps: +∞ for the paper, `LMAX` for pcond.
    pub(crate) fn top(&self) -> f64 {
        match self.rule {
            BinRule::Paper => f64::INFINITY,
            BinRule::Pcond => PCOND_TOP,
        }
    }

    /// Histogram bounds in ln cd/m² for samples spanning `[lw_min, lw_max]` cd/m²; `lw_min` may
    /// be 0 (black pixels), which puts the bottom on the floor.
    ///
    /// Returns `None` when no luminance in that span is visible under the rule.
    pub(crate) fn layout(&self, lw_min: f64, lw_max: f64) -> Option<Layout> {
        if !(lw_min >= 0.0 && lw_max >= lw_min && lw_max.is_finite() && lw_max > 0.0) {
            return None;
        }
        match self.rule {
            BinRule::Paper => {
                if lw_max < self.floor {
                    return None;
                }
                let bw_min = lw_min.max(self.floor).ln();
                let mut bw_max = lw_max.ln();
                // The paper does not say what to do when every sample has the same luminance;
                // we widen the top by pcond's 1 % so the histogram has a positive width (and the
                // scene then fits any display, so the linear operator is used).
                if bw_max - bw_min < 1e-9 {
                    bw_max = bw_min + PCOND_TOP_WIDENING.ln();
                }
                Some(Layout { bw_min, bw_max, spread_bottom: false })
            }
            BinRule::Pcond => {
                // pcond: top widened by 1 %, then capped at LMAX.
                let top = (lw_max * PCOND_TOP_WIDENING).min(PCOND_TOP);
                let bw_max = top.ln();
                let (bw_min, prepended) = if lw_min < self.floor {
                    (self.floor.ln(), false)
                } else {
                    // pcond: the span from the minimum to the top is divided into N−1 bins and
                    // one more bin of the same width is prepended below the minimum.
                    let n = bins_f64(self.bins);
                    (bw_max - (bw_max - lw_min.ln()) * n / (n - 1.0), true)
                };
                // pcond spreads the bottom bin only when `lwmin > LMIN + FTINY` (FTINY = 1e-6
                // cd/m², an absolute margin), so a prepended bin above a minimum within about
                // 1.1e-6 cd/m² stays empty; we keep that test.
                let spread_bottom = prepended && bw_min.exp() > self.floor + PCOND_FTINY;
                (bw_min < bw_max && top > self.floor).then_some(Layout {
                    bw_min,
                    bw_max,
                    spread_bottom,
                })
            }
        }
    }
}

/// A bin count as f64 (exact for every count up to [`MAX_BINS`]).
pub(crate) fn bins_f64(bins: usize) -> f64 {
    u32::try_from(bins).map_or(f64::from(u32::MAX), f64::from)
}
