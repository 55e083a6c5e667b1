//! The operator's configuration: plain data with defaults and one `validate`.

use crate::view::Projection;

/// Which set of constants and rules to follow where the paper and pcond differ.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compat {
    /// The paper's rules (DESIGN §1): Lmin 10⁻⁴ cd/m², foveal samples only,
    /// the stopping rule on the original total, foveal grid capped at the
    /// picture size.
    #[default]
    Paper,
    /// pcond's: Lmin 10⁻⁷, the top widened by 1% and a bin prepended, point
    /// samples added to the histogram, the stopping rule on the current total.
    Pcond,
}

/// The contrast ceiling of the histogram adjustment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Contrast {
    /// Human threshold-vs-intensity ceiling (eq 7c).
    #[default]
    Human,
    /// Linear ceiling (eq 5c): no contrast above the linear operator's.
    Linear,
    /// Naive histogram equalisation (eq 4), no ceiling.
    None,
}

impl Contrast {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Human => "human",
            Self::Linear => "linear",
            Self::None => "none",
        }
    }
}

/// Whether to simulate one of the human-vision effects (paper §5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Effect {
    /// When the scene calls for it (decided by the analysis, reported with a reason).
    #[default]
    Auto,
    /// Always.
    On,
    /// Never.
    Off,
}

/// How the veil's weighted mean is normalised (eq 9; `vismatch_glare::VeilNorm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VeilNormRule {
    /// By each sample's own weights inside the picture, as eq 9 is written and pcond does: a
    /// border sample weighs distant light up to twice as much (docs/robustness.md).
    Eq9,
    /// By the weights of the foveal grid's centre sample where a sample has fewer: no sample
    /// is veiled more for being at the border, a uniform field is unchanged, ramps stay
    /// monotone.
    Centre,
}

/// How strictly the mapping keeps under its contrast ceiling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CeilingRule {
    /// The ceiling holds at every world luminance: the trimmed curve is rebuilt under it
    /// (`vismatch_histogram::FinalStep::Enforce`), and a scene that fits the display under the
    /// human ceiling gets the curve that keeps every level's JND count
    /// (`vismatch_histogram::JndPreserving`) instead of Ward's factor, which matches visibility
    /// at the log-average only. The paper mode's default.
    Strict,
    /// The algorithm as published (and as pcond runs it): trimming stops at its tolerance, so the
    /// curve may run a few percent above the ceiling, and the fallback is Ward's factor. The
    /// pcond mode's default.
    Paper,
}

impl CeilingRule {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Strict => "strict",
            Self::Paper => "paper",
        }
    }
}

/// The glare spread model of the veil (§5.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VeilModel {
    /// The paper's eq 9 (Stiles-Holladay's 10/θ² law, weights cos θ/θ² or eq 10), its 0.087
    /// aged by the age-adjusted Stiles-Holladay factor when an age is given.
    #[default]
    Paper,
    /// The CIE general disability glare equation (CIE 146:2002) for the observer's age and
    /// pigmentation, normalised as eq 9 (`vismatch_glare::CieGlare`).
    Cie,
}

impl VeilModel {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Cie => "cie",
        }
    }
}

/// The CIE model's age when none is given, years: a young observer (the age CIE 146's
/// examples start from).
pub const CIE_DEFAULT_AGE: f64 = 25.0;

/// A named rectangle of the picture, pixels from the top-left corner.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NamedRect {
    /// What it is ("exit sign").
    pub name: String,
    /// `[x, y, width, height]`.
    pub rect: [usize; 4],
}

/// What the visibility analysis is asked for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VisibilityRequest {
    /// The per-pixel maps (`crate::visibility::VisibilityMaps`).
    pub maps: bool,
    /// Targets to report on.
    pub targets: Vec<NamedRect>,
}

impl VisibilityRequest {
    /// True when anything is asked for.
    pub fn any(&self) -> bool {
        self.maps || !self.targets.is_empty()
    }
}

/// Fixation points that share the histogram with the foveal samples (pcond `-i frac`).
#[derive(Clone, Debug, PartialEq)]
pub struct Fixations {
    /// Share of the histogram the fixations make up, 0 < share <= 1.
    pub share: f64,
    /// Picture positions (column from the left, row from the top), pixels.
    pub points: Vec<(usize, usize)>,
}

/// Longest value quoted in a [`FixationError`]: a binary file's "word" can be megabytes long.
const QUOTED_CHARS: usize = 24;

/// Fixation data that are not `x y` pairs of integers ([`Fixations::parse_positions`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FixationError {
    /// A value that is not an integer.
    #[error("line {line}: '{value}' is not an integer (expected x y pixel positions)")]
    NotInteger {
        /// The line it is on, from 1.
        line: usize,
        /// The value, cut to 24 characters.
        value: String,
    },
    /// An odd number of values: the last has no partner.
    #[error("line {line}: {count} values, expected x y pairs ('{value}' has no y)")]
    Unpaired {
        /// The line of the last value, from 1.
        line: usize,
        /// How many values there are.
        count: usize,
        /// The last value.
        value: String,
    },
}

impl Fixations {
    /// Reads fixation data as pcond's `-i` does (pcond3.c `getfixations`): integers taken in
    /// `x y` pairs, one pair a line by convention but, as pcond's `fscanf`, whatever the line
    /// breaks (`x1 y1 x2 y2` on one line is two points). Blank lines and `#` comments (to the
    /// end of the line; pcond has none) are skipped, so a file can say where it came from.
    /// The positions are RADIANCE's: x from the left, y from the BOTTOM; [`Fixations::in_picture`]
    /// places them once the picture's size is known. One parser for both front ends
    /// (`vismatch pcond -i F < FILE` and `vismatch --fixations FILE`), so a file means the same
    /// to each.
    ///
    /// ```
    /// use vismatch_pipeline::Fixations;
    ///
    /// let pos = Fixations::parse_positions("# eye tracker, session 3\n10 4\n\n0 0 9 4\n")?;
    /// assert_eq!(pos, vec![(10, 4), (0, 0), (9, 4)]);
    /// let e = Fixations::parse_positions("1 2\n3 x\n").unwrap_err();
    /// assert_eq!(e.to_string(), "line 2: 'x' is not an integer (expected x y pixel positions)");
    /// # Ok::<(), vismatch_pipeline::FixationError>(())
    /// ```
    pub fn parse_positions(text: &str) -> Result<Vec<(i64, i64)>, FixationError> {
        let quoted = |t: &str| t.chars().take(QUOTED_CHARS).collect::<String>();
        let mut values: Vec<(i64, usize, &str)> = Vec::new();
        for (k, line) in text.lines().enumerate() {
            let data = line.split('#').next().unwrap_or("");
            for t in data.split_whitespace() {
                let v = t
                    .parse::<i64>()
                    .map_err(|_| FixationError::NotInteger { line: k + 1, value: quoted(t) })?;
                values.push((v, k + 1, t));
            }
        }
        if let (true, Some(&(_, line, t))) = (!values.len().is_multiple_of(2), values.last()) {
            return Err(FixationError::Unpaired { line, count: values.len(), value: quoted(t) });
        }
        Ok(values.chunks_exact(2).map(|p| (p[0].0, p[1].0)).collect())
    }

    /// The positions of [`Fixations::parse_positions`] that fall inside a `width` × `height`
    /// picture, as [`Fixations::points`] takes them (column from the left, row from the top:
    /// RADIANCE's pixel `(x, y)` is at `((x+.5)/width, (y+.5)/height)` from the bottom left).
    /// Positions outside are dropped, as pcond drops them (pcond keeps the in-picture
    /// neighbours of a point just outside; here a point counts only inside).
    pub fn in_picture(
        positions: &[(i64, i64)],
        width: usize,
        height: usize,
    ) -> Vec<(usize, usize)> {
        positions
            .iter()
            .filter_map(|&(x, y)| {
                let x = usize::try_from(x).ok().filter(|&x| x < width)?;
                let y = usize::try_from(y).ok().filter(|&y| y < height)?;
                Some((x, height - 1 - y))
            })
            .collect()
    }
}

/// Everything that decides how a picture is mapped.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Paper or pcond rules.
    pub compat: Compat,
    /// Contrast ceiling.
    pub contrast: Contrast,
    /// Use the linear operator alone (pcond `-l`).
    pub linear: bool,
    /// Exposure of the linear operator in stops (pcond `-e +N`): display
    /// value = picture value × 2^EV. Implies `linear`.
    pub exposure_ev: Option<f64>,
    /// Display white Ldmax, cd/m².
    pub display_max: f64,
    /// Display dynamic range Ldmax/Ldmin.
    pub display_range: f64,
    /// Field of view override, degrees: horizontal and optional vertical.
    pub fov: Option<(f64, Option<f64>)>,
    /// Projection override.
    pub projection: Option<Projection>,
    /// RADIANCE view options applied on top of the picture's VIEW= header.
    pub view: Option<String>,
    /// cd/m² per unit of R,G,B (or Y) at EXPOSURE 1; `None`: 179 for RGB
    /// pictures (RADIANCE's white efficacy), 1 for XYZE (whose Y already
    /// carries the factor through its EXPOSURE line, as pcond's `cielum`
    /// assumes).
    pub luminance_scale: Option<f64>,
    /// Spacing of the foveal samples, degrees (the paper: 1, the fovea's diameter). Finer
    /// grids (½°, ¼°) are an accuracy knob for the veil and the adaptation image.
    pub fovea_deg: f64,
    /// Histogram bins (paper and pcond: 100).
    pub bins: usize,
    /// Convergence tolerance of the trimming iteration (paper and pcond: 2.5%).
    pub tolerance: f64,
    /// How strictly the mapping keeps under its ceiling; `None`: the mode's default
    /// ([`CeilingRule::Strict`] in the paper mode, [`CeilingRule::Paper`] in the pcond mode).
    pub ceiling_rule: Option<CeilingRule>,
    /// Veiling glare (§5.1, eq 9-12).
    pub veil: Effect,
    /// Veil weights: the exact cos θ/θ² instead of the paper's eq 10
    /// approximation cos θ/(2 − 2 cos θ), which the paper and pcond use and
    /// which is within 1% of exact up to 19.7° but twice as fast.
    pub veil_exact: bool,
    /// How the veil sum (eq 9) is evaluated: `Some(0.0)` every pair (O(n²)); `Some(r)`,
    /// 0 < r < 1, hierarchical grouping with opening ratio r (`vismatch_glare::VeilSum::Tree`);
    /// `None`, the mode's default: [`DEFAULT_VEIL_OPENING`] in the paper mode,
    /// [`PCOND_VEIL_OPENING`] in the pcond mode (`Some(0.0)` there reproduces pcond's numbers
    /// to its printed precision).
    pub veil_opening: Option<f64>,
    /// How the veil's weighted mean is normalised; `None`, the mode's:
    /// [`VeilNormRule::Centre`] in the paper mode, [`VeilNormRule::Eq9`] in the pcond mode.
    pub veil_norm: Option<VeilNormRule>,
    /// Evaluate each pixel's tone-mapping multiplier exactly (a logarithm and an exponential
    /// per pixel) instead of from the table of [`crate::lut`] (relative error ≤ 7·10⁻⁴). A
    /// picture with no more pixels than the table has entries (2⁸ an octave of its range) is
    /// mapped exactly either way ([`crate::lut::PixelScale::for_picture`]).
    pub map_exact: bool,
    /// Loss of acuity (§5.3, eq 15).
    pub acuity: Effect,
    /// Blur to acuity with the exact spatially varying Gaussian (σ = s/√12 for the level
    /// rule's box of s pixels, summed directly, O(N·σ²)) instead of the paper's mip-map
    /// (`vismatch_acuity::AcuityFilter`): the reference, much slower where the blur is wide.
    pub acuity_exact: bool,
    /// Mesopic colour loss (§5.2, eq 13).
    pub color: Effect,
    /// Weight foveal samples toward the view centre (pcond `-w`).
    pub center_weighted: bool,
    /// Fixation points sharing the histogram (pcond `-i`).
    pub fixations: Option<Fixations>,
    /// A precomputed histogram replacing the picture's (pcond `-I`):
    /// `(log10 cd/m², count)` pairs in equal steps.
    pub precomputed_histogram: Option<Vec<(f64, f64)>>,
    /// Output primaries for floating-point outputs (pcond `-p`); `None`: the picture's.
    pub output_primaries: Option<vismatch_io::Primaries>,
    /// The observer's age, years; `None`: the paper's observer (its veil unaged, thresholds as
    /// Table 1 gives them). See docs/visibility.md.
    pub age: Option<f64>,
    /// The glare spread model.
    pub veil_model: VeilModel,
    /// The eye's pigmentation for the CIE model: 0 black, 0.5 brown, 1.0 light, 1.2 very light
    /// blue.
    pub pigment: f64,
    /// The visibility analysis asked for (maps, named targets); nothing by default.
    pub visibility: VisibilityRequest,
}

/// The paper mode's veil opening ratio: the veil map within 0.3-0.8% of the direct sum on a
/// 180° fisheye, a 360°×180° panorama and random lamp scenes, at a twentieth of its time or
/// less there, and at most 1 code value from it on every scene of docs/accuracy-vs-time.md.
/// Its worst-case bound is loose (`vismatch_glare::error_bound`, 52%); the measured errors are
/// what the choice rests on.
pub const DEFAULT_VEIL_OPENING: f64 = 0.25;

/// The pcond mode's veil opening ratio: the grouped sum keeps every case of the conformance
/// suite within RADIANCE's own test of pcond (radcompare `-rms 0.03 -max 0.2`, the table in
/// docs/pcond-compat.md) and passes that test on RADIANCE's own `pcond -h` reference picture
/// (test/px), at a fraction of the every-pair sum's time on wide views; `--veil-opening 0`
/// asks for every pair, which reproduces pcond's veil to its printed precision.
pub const PCOND_VEIL_OPENING: f64 = 0.25;

impl Default for Config {
    fn default() -> Self {
        Config {
            compat: Compat::Paper,
            contrast: Contrast::Human,
            linear: false,
            exposure_ev: None,
            display_max: 100.0,
            display_range: 100.0,
            fov: None,
            projection: None,
            view: None,
            luminance_scale: None,
            fovea_deg: 1.0,
            bins: 100,
            tolerance: 0.025,
            ceiling_rule: None,
            veil: Effect::Auto,
            veil_exact: false,
            veil_opening: None,
            veil_norm: None,
            map_exact: false,
            acuity: Effect::Auto,
            acuity_exact: false,
            color: Effect::Auto,
            center_weighted: false,
            fixations: None,
            precomputed_histogram: None,
            output_primaries: None,
            age: None,
            veil_model: VeilModel::Paper,
            pigment: 0.5,
            visibility: VisibilityRequest::default(),
        }
    }
}

/// An invalid configuration value, with the value and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A number outside its range.
    #[error("invalid {name} {} (expected {range})", short(*value))]
    OutOfRange {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        range: &'static str,
    },
}

/// A number as a person would write it: plain between 10⁻⁴ and 10¹⁵, else in exponent form
/// (so 1e-300 is not printed with 300 digits).
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Largest display white accepted, cd/m² (brighter than any display, and far
/// from where f32 display values would lose precision).
pub const MAX_DISPLAY_MAX: f64 = 1e6;
/// Largest display dynamic range accepted (10⁸:1 is beyond any display).
pub const MAX_DISPLAY_RANGE: f64 = 1e8;

impl Config {
    /// Check every number against its meaningful range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |name, value: f64, range| Err(ConfigError::OutOfRange { name, value, range });
        // The floor is the histogram stage's (pcond's `-u` limit): below it Ldmin would leave
        // the range where the display model means anything. Checked here so that such a value
        // is an argument error, not a later input error naming the picture.
        if !(self.display_max.is_finite()
            && self.display_max > vismatch_histogram::MIN_DISPLAY_MAX
            && self.display_max <= MAX_DISPLAY_MAX)
        {
            return bad("display max", self.display_max, "1e-6 < cd/m² <= 1e6");
        }
        if !(self.display_range.is_finite()
            && self.display_range > 1.0
            && self.display_range <= MAX_DISPLAY_RANGE)
        {
            return bad("display range", self.display_range, "1 < range <= 1e8");
        }
        if let Some(r) = self.veil_opening {
            if !(r == 0.0 || (r > 0.0 && r < 1.0)) {
                return bad("veil opening ratio", r, "0 (every pair) or 0 < ratio < 1");
            }
        }
        if let Some(k) = self.luminance_scale {
            if !(k.is_finite() && k > 0.0) {
                return bad("luminance scale", k, "a finite number > 0");
            }
        }
        if let Some(ev) = self.exposure_ev {
            if !(ev.is_finite() && ev.abs() <= 100.0) {
                return bad("exposure", ev, "-100 <= EV <= 100");
            }
        }
        if let Some((h, v)) = self.fov {
            if !(h.is_finite() && h > 0.0 && h <= 360.0) {
                return bad("horizontal field of view", h, "0 < degrees <= 360");
            }
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0 && v <= 360.0) {
                    return bad("vertical field of view", v, "0 < degrees <= 360");
                }
            }
        }
        if !(self.fovea_deg.is_finite() && self.fovea_deg >= 0.1 && self.fovea_deg <= 10.0) {
            return bad("foveal sample spacing", self.fovea_deg, "0.1 <= degrees <= 10");
        }
        if !(2..=100_000).contains(&self.bins) {
            return bad("bin count", self.bins as f64, "2 <= bins <= 100000");
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", self.tolerance, "0 < tolerance < 1");
        }
        if let Some(a) = self.age {
            if !(a.is_finite() && (1.0..=100.0).contains(&a)) {
                return bad("age", a, "1 <= years <= 100");
            }
        }
        if !(self.pigment.is_finite() && (0.0..=2.0).contains(&self.pigment)) {
            return bad("pigmentation", self.pigment, "0 <= p <= 2");
        }
        if let Some(f) = &self.fixations {
            if !(f.share.is_finite() && f.share > 0.0 && f.share <= 1.0) {
                return bad("fixation share", f.share, "0 < share <= 1");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_name_the_range() {
        assert_eq!(Config::default().validate(), Ok(()), "defaults");
        let c = Config { display_range: 0.5, ..Config::default() };
        let e = c.validate().unwrap_err().to_string();
        assert_eq!(e, "invalid display range 0.5 (expected 1 < range <= 1e8)", "message");
        let c = Config { display_max: f64::NAN, ..Config::default() };
        assert!(c.validate().is_err(), "nan display max");
        let c = Config { display_range: 1.0, ..Config::default() };
        assert!(c.validate().is_err(), "range 1 is no display");
        let c = Config { luminance_scale: Some(0.0), ..Config::default() };
        assert!(c.validate().is_err(), "zero scale");
        // A display max the histogram stage refuses is an argument error here, with its range.
        for ld_max in [1e-6, 1e-300, 5e-324] {
            let c = Config { display_max: ld_max, ..Config::default() };
            let e = c.validate().expect_err("below the floor").to_string();
            assert!(e.ends_with("(expected 1e-6 < cd/m² <= 1e6)"), "{ld_max}: {e}");
            assert!(e.len() < 80, "the value in exponent form: {e}");
        }
        let c =
            Config { display_max: 1.1e-6, display_range: MAX_DISPLAY_RANGE, ..Config::default() };
        assert_eq!(c.validate(), Ok(()), "just above the floor, widest range");
    }
}
