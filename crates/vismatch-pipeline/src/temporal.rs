//! Temporal adaptation for sequences (docs/sequences.md): the eye's adaptation follows the
//! scene over time instead of jumping to each frame, so a sequence does not flicker.
//!
//! Two models, one per rule set:
//!
//! - [`TemporalModel`] (the paper mode): every foveal sample's adaptation luminance follows
//!   the scene's (veil included, eq 12) as Krawczyk, Myszkowski & Seidel (2005) model it,
//!   `La ← La + (L − La)·(1 − exp(−Δt/τ))` in cd/m², with `τ = σ·τ_rod + (1 − σ)·τ_cone`
//!   and the rods' share `σ = 0.04/(0.04 + La)`. Done in luminance, not its logarithm, the
//!   step is fast to light and slow to the dark: after one τ a tenfold brightening is 83% of
//!   the way there in log units, a tenfold darkening 37%. The histogram, the blur (eq 15) and
//!   the colour loss (eq 13) all read these adapted levels.
//! - [`MovingHistogram`] (the pcond mode): RADIANCE's `ran2tiff` recipe, a 200-bin histogram
//!   of each frame's log luminances (the picture box-filtered to fit 128×128) over the range of
//!   the whole sequence, mixed as `H_t = h_t + W·H_{t−1}` (W = 0.9) and given to the operator
//!   as pcond's `-I` histogram.

use crate::error::PipelineError;
use serde::{Deserialize, Serialize};
use vismatch_core::cast::floor_index;

/// A whole number held in an f64 (a bin index, within ±10⁵ here) as an i64.
#[allow(clippy::cast_possible_truncation, reason = "whole numbers far inside i64's range")]
fn whole(v: f64) -> i64 {
    v as i64
}

/// Cone time constant, s (Krawczyk, Myszkowski & Seidel 2005, "Perceptual effects in
/// real-time tone mapping", SCCG; after Hood & Finkelstein's data on neural adaptation).
pub const TAU_CONE_S: f64 = 0.1;
/// Rod time constant, s (Krawczyk et al. 2005).
pub const TAU_ROD_S: f64 = 0.4;
/// Luminance at which the rods' share of the time constant is one half, cd/m² (Krawczyk et
/// al. 2005: `σ(L) = 0.04/(0.04 + L)`).
pub const ROD_HALF_LUMINANCE: f64 = 0.04;
/// Frames per second when none is given.
pub const DEFAULT_FPS: f64 = 30.0;

/// The time course of adaptation for a sequence of frames `1/fps` seconds apart.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TemporalModel {
    /// Frames per second.
    pub fps: f64,
    /// Cone time constant, s.
    pub tau_cone: f64,
    /// Rod time constant, s.
    pub tau_rod: f64,
}

impl Default for TemporalModel {
    fn default() -> Self {
        TemporalModel { fps: DEFAULT_FPS, tau_cone: TAU_CONE_S, tau_rod: TAU_ROD_S }
    }
}

impl TemporalModel {
    /// Checks each number against its meaningful range.
    pub fn validate(&self) -> Result<(), crate::ConfigError> {
        let bad =
            |name, value: f64, range| Err(crate::ConfigError::OutOfRange { name, value, range });
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 1e6) {
            return bad("frame rate", self.fps, "0 < frames a second <= 1e6");
        }
        for (name, t) in
            [("cone time constant", self.tau_cone), ("rod time constant", self.tau_rod)]
        {
            if !(t.is_finite() && t > 0.0 && t <= 1e6) {
                return bad(name, t, "0 < seconds <= 1e6");
            }
        }
        Ok(())
    }

    /// The time constant for an eye adapted to `la` cd/m², s: the rods' and the cones'
    /// weighted by the rods' share `σ = 0.04/(0.04 + La)`.
    pub fn tau(&self, la: f64) -> f64 {
        let la = if la.is_finite() { la.max(0.0) } else { 0.0 };
        let sigma = ROD_HALF_LUMINANCE / (ROD_HALF_LUMINANCE + la);
        sigma * self.tau_rod + (1.0 - sigma) * self.tau_cone
    }

    /// One frame's step of an adaptation luminance `adapted` toward the scene's `scene`
    /// (both cd/m²).
    pub fn follow(&self, adapted: f64, scene: f64) -> f64 {
        let scene = if scene.is_finite() { scene.max(0.0) } else { adapted };
        let k = -(-1.0 / (self.fps * self.tau(adapted))).exp_m1();
        adapted + (scene - adapted) * k
    }

    /// One frame's step of a histogram's counts toward a frame's own (`own`), at the cones'
    /// rate: the tone curve follows the adaptation levels a little behind, as counts, so that
    /// levels crossing a bin edge change it by a fraction of a sample, not a whole one.
    /// Bins that decay below [`SEQUENCE_EMPTY_SHARE`] of the total are emptied.
    pub fn follow_counts(
        &self,
        state: &SequenceHistogram,
        own: &SequenceHistogram,
    ) -> SequenceHistogram {
        let k = -(-1.0 / (self.fps * self.tau_cone)).exp_m1();
        let lo = state.first.min(own.first);
        let end = |h: &SequenceHistogram| h.first + i64::try_from(h.counts.len()).unwrap_or(0);
        let hi = end(state).max(end(own));
        let at = |h: &SequenceHistogram, j: i64| {
            usize::try_from(j - h.first).ok().and_then(|i| h.counts.get(i)).copied().unwrap_or(0.0)
        };
        let (lo, hi) = match (state.counts.is_empty(), own.counts.is_empty()) {
            (true, _) => return own.clone(),
            (false, true) => (state.first, end(state)),
            _ => (lo, hi),
        };
        let mut counts: Vec<f64> =
            (lo..hi).map(|j| at(state, j) + (at(own, j) - at(state, j)) * k).collect();
        let floor = SEQUENCE_EMPTY_SHARE * counts.iter().sum::<f64>();
        for c in &mut counts {
            if *c < floor {
                *c = 0.0;
            }
        }
        // Keep the stored span tight: from the first to the last bin with a count.
        let a = counts.iter().position(|&c| c > 0.0).unwrap_or(0);
        let b = counts.iter().rposition(|&c| c > 0.0).map_or(0, |b| b + 1);
        let first = lo + i64::try_from(a).unwrap_or(0);
        SequenceHistogram { first, counts: counts.get(a..b).unwrap_or(&[]).to_vec() }
    }

    /// Frames until a step from `from` to `to` cd/m² has come within `within` log10 units of
    /// `to` (`None` if not in a million frames): the settling the docs state.
    pub fn frames_to_settle(&self, from: f64, to: f64, within: f64) -> Option<usize> {
        let mut la = from;
        (0..1_000_000).find(|_| {
            let done = (la.max(1e-12).log10() - to.max(1e-12).log10()).abs() <= within;
            la = self.follow(la, to);
            done
        })
    }
}

/// Adaptation luminances on a foveal grid, cd/m², row-major: what one frame measures (the
/// foveal samples with the veil, before any temporal step) and what a sequence's state gives a
/// frame to map with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FovealLevels {
    /// Grid columns.
    pub width: usize,
    /// Grid rows.
    pub height: usize,
    /// One luminance per sample, cd/m².
    pub luminance: Vec<f64>,
}

impl FovealLevels {
    /// Checks the shape and that every level is finite and not negative (levels read from a
    /// file are not trusted).
    pub fn validate(&self) -> Result<(), String> {
        if self.width.checked_mul(self.height) != Some(self.luminance.len()) {
            return Err(format!(
                "{} levels for a {}x{} grid",
                self.luminance.len(),
                self.width,
                self.height
            ));
        }
        if let Some(i) = self.luminance.iter().position(|l| !(l.is_finite() && *l >= 0.0)) {
            return Err(format!("level {i} is {} (expected finite and >= 0)", self.luminance[i]));
        }
        Ok(())
    }
}

/// Width of a sequence histogram's bins, log10 units: the width of the paper's 100 bins over
/// the 2.5 decades of a lit interior. A sequence's bins are fixed in luminance (bin `j` holds
/// `[j, j + 1)` × this), not stretched over each frame's range as a single picture's are, so
/// that the counts, not the bin edges, carry the scene's changes from frame to frame.
pub const SEQUENCE_BIN_LOG10: f64 = 0.025;
/// A bin whose count has decayed below this share of the histogram's total is emptied: what
/// left the view leaves the histogram in finite time (after about 30 frames at 30 frames a
/// second).
pub const SEQUENCE_EMPTY_SHARE: f64 = 1e-4;

/// A sequence's adaptation histogram: counts of the adaptation levels on fixed bins of
/// [`SEQUENCE_BIN_LOG10`], following each frame's own counts over time
/// ([`TemporalModel::follow_counts`]). The tone curve of a frame is the histogram adjustment of
/// these counts. Bins between `first` and the last are stored; the rest are empty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SequenceHistogram {
    /// Index of the first stored bin (bin `j` holds log10 luminances in `[j, j + 1)` ×
    /// [`SEQUENCE_BIN_LOG10`]).
    pub first: i64,
    /// Counts of the stored bins.
    pub counts: Vec<f64>,
}

impl SequenceHistogram {
    /// The counts of `levels` at or above `floor` cd/m² (the histogram's visibility floor),
    /// each shared between the two bins whose centres it lies between, in proportion to its
    /// nearness (linear binning): a level moving across a bin edge moves its count smoothly,
    /// so the counts, and the tone curve made from them, change by as little as the levels do.
    pub fn of(levels: &[f64], floor: f64) -> Self {
        // Position in bins from the centre of bin 0.
        let pos = |l: f64| l.log10() / SEQUENCE_BIN_LOG10 - 0.5;
        let visible = || levels.iter().copied().filter(|&l| l.is_finite() && l >= floor && l > 0.0);
        let (lo, hi) = visible().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), l| {
            (a.min(pos(l).floor()), b.max(pos(l).floor() + 1.0))
        });
        if !(lo.is_finite() && hi.is_finite()) {
            return SequenceHistogram { first: 0, counts: Vec::new() };
        }
        let mut counts = vec![0.0; floor_index(hi - lo) + 1];
        for l in visible() {
            let p = pos(l);
            let (j, f) = (p.floor(), p - p.floor());
            let i = floor_index(j - lo);
            counts[i] += 1.0 - f;
            counts[i + 1] += f;
        }
        // Trim bins left empty at the ends (a level exactly on a centre).
        let a = counts.iter().position(|&c| c > 0.0).unwrap_or(0);
        let b = counts.iter().rposition(|&c| c > 0.0).map_or(0, |b| b + 1);
        let first = whole(lo) + i64::try_from(a).unwrap_or(0);
        SequenceHistogram { first, counts: counts[a..b].to_vec() }
    }

    /// Total count.
    pub fn total(&self) -> f64 {
        self.counts.iter().sum()
    }

    /// Checks that the counts are finite, not negative, and few enough to lay out.
    pub fn validate(&self) -> Result<(), String> {
        if self.counts.len() > 100_000 {
            return Err(format!("{} bins (at most 100000)", self.counts.len()));
        }
        if self.first.unsigned_abs() > 1_000_000 {
            return Err(format!("first bin {} out of range", self.first));
        }
        match self.counts.iter().position(|c| !(c.is_finite() && *c >= 0.0)) {
            Some(i) => Err(format!("count {i} is {} (expected finite and >= 0)", self.counts[i])),
            None => Ok(()),
        }
    }

    /// The histogram in the operator's form: its bins from the first to the last non-empty
    /// one, each count at its bin's centre; `None` when every bin is empty.
    pub fn to_log_histogram(
        &self,
    ) -> Result<Option<vismatch_histogram::LogHistogram>, PipelineError> {
        let (Some(a), Some(b)) =
            (self.counts.iter().position(|&c| c > 0.0), self.counts.iter().rposition(|&c| c > 0.0))
        else {
            return Ok(None);
        };
        let ln_step = SEQUENCE_BIN_LOG10 * std::f64::consts::LN_10;
        let edge = |j: usize| (self.first as f64 + j as f64) * ln_step;
        let mut h = vismatch_histogram::LogHistogram::new(edge(a), edge(b + 1), b + 1 - a)?;
        for (j, &c) in self.counts.iter().enumerate().take(b + 1).skip(a) {
            if c > 0.0 {
                h.add((edge(j) + 0.5 * ln_step).exp(), c);
            }
        }
        Ok(Some(h))
    }
}

/// How a frame's adaptation state came about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AdaptationStart {
    /// The first frame, or one whose grid differs from the last: adapted to itself.
    Adapted,
    /// Followed from the previous frame's state.
    Followed,
}

/// A frame's adaptation state in the paper mode: the levels the blur and the colour loss use,
/// and the histogram the tone curve is made from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameState {
    /// The adaptation levels.
    pub levels: FovealLevels,
    /// The adaptation histogram.
    pub histogram: SequenceHistogram,
}

/// The paper mode's state through a sequence: each frame's adaptation levels from the last
/// frame's and its own measurement ([`TemporalModel::follow`] per sample), and its histogram
/// from the last one's and the counts of its levels ([`TemporalModel::follow_counts`]).
/// Sequential by nature and cheap: well under a millisecond a frame.
#[derive(Clone, Debug)]
pub struct Adapter {
    model: TemporalModel,
    floor: f64,
    state: Option<FrameState>,
}

impl Adapter {
    /// A sequence not yet started; `floor` is the histogram's visibility floor, cd/m².
    pub fn new(model: TemporalModel, floor: f64) -> Self {
        Adapter { model, floor, state: None }
    }

    /// A sequence not yet started, for runs of `config` (its histogram's floor).
    pub fn for_config(model: TemporalModel, config: &crate::Config) -> Result<Self, PipelineError> {
        Ok(Adapter::new(model, crate::Rules::new(config)?.histogram.floor))
    }

    /// The state for the next frame, which measured `measured`. A first frame, and a frame whose
    /// grid differs from the last one's (a cut to another view), starts adapted to itself.
    pub fn next(&mut self, measured: &FovealLevels) -> (FrameState, AdaptationStart) {
        let (state, start) = match &self.state {
            Some(s) if s.levels.width == measured.width && s.levels.height == measured.height => {
                let luminance = s
                    .levels
                    .luminance
                    .iter()
                    .zip(&measured.luminance)
                    .map(|(&a, &l)| self.model.follow(a, l))
                    .collect();
                let levels = FovealLevels { luminance, ..measured.clone() };
                let own = SequenceHistogram::of(&levels.luminance, self.floor);
                let histogram = self.model.follow_counts(&s.histogram, &own);
                (FrameState { levels, histogram }, AdaptationStart::Followed)
            }
            _ => {
                let histogram = SequenceHistogram::of(&measured.luminance, self.floor);
                (FrameState { levels: measured.clone(), histogram }, AdaptationStart::Adapted)
            }
        };
        self.state = Some(state.clone());
        (state, start)
    }
}

/// Previous frame's weight in ran2tiff's moving histogram (its `-W`).
pub const RAN2TIFF_WEIGHT: f64 = 0.9;
/// Bins of ran2tiff's histogram.
pub const RAN2TIFF_BINS: usize = 200;
/// ran2tiff shrinks each frame to fit this many pixels each way before counting.
pub const RAN2TIFF_SIZE: usize = 128;
/// ran2tiff counts luminances above this, cd/m².
pub const RAN2TIFF_FLOOR: f64 = 1e-7;
/// ran2tiff widens the sequence's log10 range by this each way.
pub const RAN2TIFF_MARGIN: f64 = 0.01;

/// The log10 luminances ran2tiff counts for one frame: the picture box-filtered to fit
/// [`RAN2TIFF_SIZE`] square pixels each way and stored as RGBE (`pfilt -1 -x 128 -y 128 -p 1`),
/// its luminances (`pvalue -o -b`, × 179) above [`RAN2TIFF_FLOOR`] cd/m². `pixels` are the
/// picture's raw values, shape (rows, columns, 3); `coef` its cd/m² per raw unit of each channel
/// ([`crate::luminance_coefficients`]). Non-finite cells are left out.
pub fn ran2tiff_samples(pixels: ndarray::ArrayView3<'_, f32>, coef: [f64; 3]) -> Vec<f64> {
    let (height, width, _) = pixels.dim();
    if width == 0 || height == 0 {
        return Vec::new();
    }
    let (w, h) = ran2tiff_size(width, height);
    let mut sums = vec![([0.0f64; 3], 0.0f64); w * h];
    for ((y, x, c), &v) in pixels.indexed_iter() {
        let cell = &mut sums[(y * h / height) * w + x * w / width];
        cell.0[c] += f64::from(v);
        if c == 0 {
            cell.1 += 1.0;
        }
    }
    sums.iter()
        .filter(|(_, n)| *n > 0.0)
        .map(|(s, n)| {
            let mean = s.map(|v| vismatch_core::cast::to_f32(v / n));
            let rgb = vismatch_io::rgbe_round_trip(mean);
            (0..3).map(|c| coef[c] * f64::from(rgb[c])).sum::<f64>()
        })
        .filter(|&l| l > RAN2TIFF_FLOOR && l.is_finite())
        .map(f64::log10)
        .collect()
}

/// [`ran2tiff_samples`] of a picture as read, under `config` (its luminance scale): the pcond
/// mode's measurement of a frame.
pub fn ran2tiff_measure(pic: &vismatch_io::HdrPicture, config: &crate::Config) -> Vec<f64> {
    ran2tiff_samples(pic.pixels.view(), crate::luminance_coefficients(&pic.info, config))
}

/// The size `pfilt -x 128 -y 128 -p 1` reduces a `width` × `height` picture of square pixels
/// to: the larger side 128, the other in proportion (never more than the picture's own).
fn ran2tiff_size(width: usize, height: usize) -> (usize, usize) {
    let s = RAN2TIFF_SIZE as f64;
    let scale = (s / width as f64).min(s / height as f64).min(1.0);
    let side = |n: usize| floor_index(((n as f64) * scale).round()).clamp(1, n);
    (side(width), side(height))
}

/// ran2tiff's moving histogram over a sequence whose frames counted `frames` (each
/// [`ran2tiff_samples`]): each frame's histogram rows `(log10 cd/m², count)`, bin centres
/// over the whole sequence's range widened by [`RAN2TIFF_MARGIN`], `H_t = h_t + weight·H_{t−1}`.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingHistogram {
    /// The previous frame's weight.
    pub weight: f64,
    /// Bins.
    pub bins: usize,
}

impl Default for MovingHistogram {
    fn default() -> Self {
        MovingHistogram { weight: RAN2TIFF_WEIGHT, bins: RAN2TIFF_BINS }
    }
}

impl MovingHistogram {
    /// Every frame's histogram; an error when no frame has a sample above the floor.
    pub fn histograms(&self, frames: &[Vec<f64>]) -> Result<Vec<Vec<(f64, f64)>>, PipelineError> {
        if !(self.weight.is_finite() && (0.0..1.0).contains(&self.weight)) {
            return Err(crate::ConfigError::OutOfRange {
                name: "previous frame weight",
                value: self.weight,
                range: "0 <= weight < 1",
            }
            .into());
        }
        let all = frames.iter().flatten().copied().filter(|v| v.is_finite());
        let (lo, hi) =
            all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(PipelineError::Sequence(
                "no frame has a luminance above 1e-7 cd/m² to count".to_string(),
            ));
        }
        let (lo, hi) = (lo - RAN2TIFF_MARGIN, hi + RAN2TIFF_MARGIN);
        let n = self.bins;
        let step = (hi - lo) / n as f64;
        let mut moving = vec![0.0f64; n];
        let mut out = Vec::new();
        for frame in frames {
            let mut counts = vec![0.0f64; n];
            for &v in frame {
                let i = ((v - lo) / step).floor();
                if i >= 0.0 && i < n as f64 {
                    counts[floor_index(i)] += 1.0;
                }
            }
            for (m, c) in moving.iter_mut().zip(&counts) {
                *m = c + self.weight * *m;
            }
            out.push(
                moving
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| (lo + step * (i as f64 + 0.5), c))
                    .collect(),
            );
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_adaptation_is_fast_and_dark_adaptation_slow() {
        let m = TemporalModel::default();
        let up = m.frames_to_settle(1.0, 100.0, 0.01).expect("settles");
        let down = m.frames_to_settle(100.0, 1.0, 0.01).expect("settles");
        assert!(2 * up < down, "slower to the dark: up {up}, down {down}");
        // After one cone time constant (3 frames at 30 fps) a step up by 10 is most of the way.
        let m = TemporalModel { fps: 10.0, ..m };
        let la = m.follow(10.0, 100.0);
        let frac = (la.log10() - 1.0) / 1.0;
        assert!(frac > 0.8 && frac < 0.85, "one tau up: {frac}");
        let la = m.follow(100.0, 10.0);
        let frac = (2.0 - la.log10()) / 1.0;
        assert!(frac > 0.3 && frac < 0.4, "one tau down: {frac}");
    }

    #[test]
    fn rods_slow_adaptation_in_the_dark() {
        let m = TemporalModel::default();
        assert!((m.tau(1e4) - TAU_CONE_S).abs() < 1e-5, "photopic: cones");
        assert!((m.tau(0.0) - TAU_ROD_S).abs() < 1e-12, "dark: rods");
        assert!((m.tau(0.04) - 0.25).abs() < 1e-12, "half way at 0.04 cd/m²");
        assert_eq!(m.follow(5.0, f64::NAN), 5.0, "a bad scene level leaves the state");
    }

    #[test]
    fn first_frame_starts_adapted_and_a_new_grid_restarts() {
        let mut a = Adapter::new(TemporalModel::default(), 1e-4);
        let f = |l: f64, w: usize| FovealLevels { width: w, height: 1, luminance: vec![l; w] };
        let (s, start) = a.next(&f(10.0, 2));
        assert_eq!((&s.levels, start), (&f(10.0, 2), AdaptationStart::Adapted), "first");
        // log10 10 / 0.025 = 40, half a bin above the centre of bin 39: shared equally.
        assert_eq!(s.histogram.counts, [1.0, 1.0], "two levels between two centres");
        assert_eq!(s.histogram.first, 39, "from the bin below");
        let (s, start) = a.next(&f(100.0, 2));
        assert_eq!(start, AdaptationStart::Followed, "second");
        let l = s.levels.luminance[0];
        assert!(l > 10.0 && l < 100.0, "part way: {l}");
        let h = &s.histogram;
        assert!((h.total() - 2.0).abs() < 1e-12, "counts keep their total: {h:?}");
        assert!(h.counts[0] > 0.0 && h.counts[0] < 2.0, "the old bin empties gradually: {h:?}");
        let (s, start) = a.next(&f(100.0, 3));
        assert_eq!((&s.levels, start), (&f(100.0, 3), AdaptationStart::Adapted), "cut");
    }

    #[test]
    fn sequence_histograms_lay_out_on_fixed_bins() {
        let h = SequenceHistogram::of(&[1.0, 1.0, 100.0, 0.0, f64::NAN, 1e-5], 1e-4);
        assert_eq!((h.first, h.counts.len()), (-1, 82), "{h:?}");
        assert!((h.total() - 3.0).abs() < 1e-12, "three visible levels: {h:?}");
        assert!((h.counts[0] - 1.0).abs() < 1e-9 && (h.counts[1] - 1.0).abs() < 1e-9, "{h:?}");
        let lh = h.to_log_histogram().expect("lays out").expect("not empty");
        assert_eq!(lh.bins(), 82, "one bin each");
        let ln_step = 0.025 * std::f64::consts::LN_10;
        assert!((lh.bw_min() + ln_step).abs() < 1e-12, "bottom edge {}", lh.bw_min());
        assert!((lh.bw_max() - 81.0 * ln_step).abs() < 1e-9, "top edge {}", lh.bw_max());
        // A level moving by a hundredth of a bin moves a hundredth of a count.
        let a = SequenceHistogram::of(&[10f64.powf(0.0125)], 1e-4);
        let b = SequenceHistogram::of(&[10f64.powf(0.0125 + 0.00025)], 1e-4);
        assert!((a.counts[0] - b.counts[0] - 0.01).abs() < 1e-6, "{a:?} {b:?}");
        let m = TemporalModel::default();
        // What has left the view leaves the histogram within about a second.
        let mut s = h.clone();
        let bright = SequenceHistogram::of(&[100.0; 3], 1e-4);
        for _ in 0..40 {
            s = m.follow_counts(&s, &bright);
        }
        assert_eq!((s.first, s.counts.len()), (79, 2), "only the bright level is left: {s:?}");
    }

    #[test]
    fn moving_histogram_mixes_frames_over_the_sequence_range() {
        let frames = vec![vec![0.0, 0.0], vec![2.0]];
        let h = MovingHistogram { weight: 0.5, bins: 4 }.histograms(&frames).expect("counts");
        assert_eq!(h.len(), 2, "one a frame");
        let (lo, step) = (-0.01, 2.02 / 4.0);
        assert!((h[0][0].0 - (lo + step / 2.0)).abs() < 1e-12, "centre {:?}", h[0][0]);
        assert_eq!(h[0].iter().map(|r| r.1).collect::<Vec<_>>(), [2.0, 0.0, 0.0, 0.0], "first");
        assert_eq!(h[1].iter().map(|r| r.1).collect::<Vec<_>>(), [1.0, 0.0, 0.0, 1.0], "mixed");
        let none = MovingHistogram::default().histograms(&[vec![]]);
        assert!(none.is_err(), "nothing to count");
    }

    #[test]
    fn ran2tiff_shrinks_to_128_and_drops_the_dark() {
        assert_eq!(ran2tiff_size(256, 192), (128, 96), "landscape");
        assert_eq!(ran2tiff_size(64, 32), (64, 32), "never enlarged");
        let mut px = ndarray::Array3::from_elem((192, 256, 3), 10.0f32);
        px.slice_mut(ndarray::s![0, 0, ..]).fill(0.0);
        let coef = [1.0 / 3.0; 3];
        let s = ran2tiff_samples(px.view(), coef);
        assert_eq!(s.len(), 128 * 96, "every cell counts: {}", s.len());
        assert!((s[0] - 7.5f64.log10()).abs() < 1e-3, "box mean of 4, as RGBE: {}", s[0]);
        let dark = ndarray::Array3::<f32>::zeros((2, 2, 3));
        assert!(ran2tiff_samples(dark.view(), coef).is_empty(), "all below the floor");
    }
}
