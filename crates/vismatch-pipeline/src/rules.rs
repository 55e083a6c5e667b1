//! Every choice where the paper and pcond differ, made once from the configuration.
//!
//! The stage crates ship each rule as a preset (`HistogramSpec::paper()`/`pcond()`,
//! `VeilParams::PAPER`/`PCOND`, `Mesopic::paper()`/`pcond()`, …); [`Rules::new`] picks the set
//! for [`Compat`] and the accuracy knobs of [`Config`], and the stages read these values. No
//! other module looks at the compatibility mode.

use crate::config::{
    CeilingRule, Compat, Config, VeilModel, VeilNormRule, CIE_DEFAULT_AGE, DEFAULT_VEIL_OPENING,
    PCOND_VEIL_OPENING,
};
use crate::fovea::{FoveaFilter, FoveaRule};
use vismatch_acuity::{LevelRule, PyramidEdges};
use vismatch_color::{Mesopic, ScotopicModel};
use vismatch_glare::{CieGlare, VeilEdges, VeilParams, VeilSum, VeilWeight};
use vismatch_histogram::{FinalCumulative, FinalStep, HistogramSpec, StopRule};
use vismatch_tvi::ThresholdModel;

/// How `auto` decides the three human-vision effects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decider {
    /// By the visible change each would make to the 8-bit output, just before it would run
    /// ([`crate::analysis`]; the paper mode).
    VisibleChange,
    /// By pcond's `check2do` rules, all three from the histogram before the veil
    /// ([`crate::pcond_rules`]).
    PcondRules,
}

/// What maps a scene that needs no compression under the human ceiling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// The curve that keeps the JND count between any two levels, anchored where Ward's factor
    /// anchors the log-average (`vismatch_histogram::JndPreserving`): under the ceiling at
    /// every level.
    JndPreserving,
    /// Ward's (1994) factor ΔLt(Ld,mid)/ΔLt(Lw,avg): visibility matched at the log-average
    /// only (the paper and pcond).
    WardFactor,
}

/// The rules of one run: what each stage does where the paper and pcond differ.
#[derive(Clone, Copy)]
pub struct Rules {
    /// The mode these rules come from (reported, never matched on by the stages).
    pub compat: Compat,
    /// Foveal grid size (eq 1).
    pub fovea_rule: FoveaRule,
    /// The foveal box filter.
    pub fovea_filter: FoveaFilter,
    /// Histogram bounds and bins (§4.2).
    pub histogram: HistogramSpec,
    /// pcond's random full-resolution point samples in the histogram.
    pub point_samples: bool,
    /// When the trimming loop stops (§4.4).
    pub stop_rule: StopRule,
    /// Which histogram the final curve is built from.
    pub final_cumulative: FinalCumulative,
    /// How strictly the mapping keeps under its ceiling.
    pub ceiling_rule: CeilingRule,
    /// What follows the trimming loop ([`CeilingRule::Strict`]: the curve rebuilt under the
    /// ceiling at every world luminance).
    pub final_step: FinalStep,
    /// What maps a scene that needs no compression under the human ceiling.
    pub fallback: Fallback,
    /// Ward's factor capped so that the linear operator shows the world's log-average no
    /// brighter than display white. The cap binds only on a display whose Weber fraction at
    /// white, ΔLt(Ld,mid)/Ldmax, exceeds the world's at its log-average (a display dimmer
    /// than vision's threshold; docs/robustness.md), and it only lowers the slope, so the
    /// mapping stays under the human ceiling. pcond has no cap.
    pub cap_ward_factor: bool,
    /// The threshold-versus-intensity model of the human ceiling (eq 7) and Ward's factor.
    pub threshold: &'static dyn ThresholdModel,
    /// The veil's constants and weight (eq 9-12).
    pub veil: VeilParams,
    /// How the veil sum is evaluated.
    pub veil_sum: VeilSum,
    /// How the veil's weighted mean is normalised.
    pub veil_norm: VeilNormRule,
    /// How the foveal veil is interpolated beyond the outer samples (eq 11).
    pub veil_edges: VeilEdges,
    /// Which mip-map level each acuity is read from (eq 15).
    pub acuity_levels: LevelRule,
    /// How the acuity mip-map is built and read at the picture's borders.
    pub acuity_edges: PyramidEdges,
    /// The mesopic ramp for RGB pictures (eq 13).
    pub mesopic_rgb: Mesopic,
    /// The mesopic ramp for XYZ pictures.
    pub mesopic_xyz: Mesopic,
    /// Top of the mesopic range, cd/m² (pcond's rounded constant in its mode).
    pub top_mesopic: f64,
    /// How `auto` decides the effects.
    pub decider: Decider,
    /// pcond's output conversion: floating-point outputs go through its `matscan` (to its
    /// output primaries, gamut clipped toward its grey point) whenever the input is XYZ, has a
    /// `PRIMARIES=` line (even the standard one: pcond compares pointers, and reads the header
    /// after choosing its output primaries) or `-p` is given.
    pub pcond_matscan: bool,
}

impl Rules {
    /// How `auto` decides the effects under these rules, in words (for `--explain`).
    pub fn auto_rule(&self) -> String {
        match self.decider {
            Decider::VisibleChange => format!(
                "auto skips an effect when it would change no pixel of the 8-bit output by more \
                 than {} code value",
                crate::decision::VISIBLE_STEP_CODES
            ),
            Decider::PcondRules => "auto follows pcond's rules".to_string(),
        }
    }

    /// The rules for `config` (validated first).
    pub fn new(config: &Config) -> Result<Self, crate::config::ConfigError> {
        config.validate()?;
        let veil_weight = if config.veil_exact { VeilWeight::Exact } else { VeilWeight::Paper };
        // The observer: the mode's veil aged, or the CIE general equation (docs/visibility.md).
        let observer = |base: VeilParams| match config.veil_model {
            VeilModel::Paper => VeilParams { weight: veil_weight, ..base }.aged(config.age),
            VeilModel::Cie => VeilParams::cie(CieGlare {
                age: config.age.unwrap_or(CIE_DEFAULT_AGE),
                pigment: config.pigment,
            }),
        };
        let veil_sum = |default: VeilSum| match config.veil_opening {
            Some(r) if r > 0.0 => VeilSum::Tree { opening: r },
            Some(_) => VeilSum::Direct,
            None => default,
        };
        let strict = |default: CeilingRule| {
            let rule = config.ceiling_rule.unwrap_or(default);
            match rule {
                CeilingRule::Strict => (rule, FinalStep::Enforce, Fallback::JndPreserving),
                CeilingRule::Paper => (rule, FinalStep::None, Fallback::WardFactor),
            }
        };
        let (paper_rule, pcond_rule) = (strict(CeilingRule::Strict), strict(CeilingRule::Paper));
        Ok(match config.compat {
            Compat::Paper => Rules {
                compat: Compat::Paper,
                fovea_rule: FoveaRule::Paper,
                fovea_filter: FoveaFilter::AreaWeighted,
                histogram: HistogramSpec { bins: config.bins, ..HistogramSpec::paper() },
                point_samples: false,
                // The paper stops when a pass trims at most 2.5% of the ORIGINAL total and maps
                // with the freshly trimmed histogram (docs/pcond-compat.md has what each rule
                // does on the dimmed office).
                stop_rule: StopRule::OriginalTotal,
                final_cumulative: FinalCumulative::Trimmed,
                ceiling_rule: paper_rule.0,
                final_step: paper_rule.1,
                fallback: paper_rule.2,
                cap_ward_factor: true,
                threshold: &vismatch_tvi::Ferwerda1996,
                veil: observer(VeilParams::PAPER),
                veil_sum: veil_sum(VeilSum::Tree { opening: DEFAULT_VEIL_OPENING }),
                veil_norm: config.veil_norm.unwrap_or(VeilNormRule::Centre),
                veil_edges: VeilEdges::Clamp,
                acuity_levels: LevelRule::Paper,
                acuity_edges: PyramidEdges::Clamp,
                mesopic_rgb: Mesopic::paper(),
                mesopic_xyz: Mesopic::paper(),
                top_mesopic: vismatch_color::TOP_MESOPIC,
                decider: Decider::VisibleChange,
                pcond_matscan: false,
            },
            Compat::Pcond => Rules {
                compat: Compat::Pcond,
                fovea_rule: FoveaRule::Pcond,
                fovea_filter: FoveaFilter::Pfilt,
                histogram: HistogramSpec { bins: config.bins, ..HistogramSpec::pcond() },
                point_samples: true,
                // pcond (since 2021) compares with the current total, and its curve lags one
                // pass (its `mkcumf` runs at the top of the loop).
                stop_rule: StopRule::CurrentTotal,
                final_cumulative: FinalCumulative::BeforeLastPass,
                ceiling_rule: pcond_rule.0,
                final_step: pcond_rule.1,
                fallback: pcond_rule.2,
                cap_ward_factor: false,
                // Table 1 with pcond's own constants (`htcontrs`), so `pcond -s` is reproduced to the
                // last digit.
                threshold: &vismatch_tvi::PcondThreshold,
                veil: observer(VeilParams::PCOND),
                // The grouped sum, within RADIANCE's own tolerance of pcond (every pair, which
                // reproduces pcond's numbers, with `--veil-opening 0`).
                veil_sum: veil_sum(VeilSum::Tree { opening: PCOND_VEIL_OPENING }),
                veil_norm: config.veil_norm.unwrap_or(VeilNormRule::Eq9),
                // pcond's `addveil` extrapolates beyond the outer samples.
                veil_edges: VeilEdges::Extrapolate,
                acuity_levels: LevelRule::Pcond,
                // pcond's `getascan` drops odd rows and columns, `ascanval` extrapolates.
                acuity_edges: PyramidEdges::Pcond,
                mesopic_rgb: Mesopic::pcond(),
                mesopic_xyz: Mesopic { scotopic: ScotopicModel::XyzPcond, ..Mesopic::pcond() },
                top_mesopic: vismatch_color::PCOND_TOP_MESOPIC,
                decider: Decider::PcondRules,
                pcond_matscan: true,
            },
        })
    }
}
