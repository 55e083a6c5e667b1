//! Each human-vision effect's decision as data: requested, applied, and why, with the scene
//! analysis's figures when it decided.

use crate::config::Effect;
use serde::Serialize;

/// The visibility threshold, in 8-bit sRGB code values: an effect whose predicted change stays
/// at or below one code value is skipped. One code is the smallest change an 8-bit output can
/// carry, and it is below the display viewer's own threshold everywhere on the display: the
/// Table 1 JND ΔLt(Ld) at the display luminance Ld, expressed in code values, is at least
/// [`crate::analysis::MIN_DISPLAY_JND_CODES`] on the default 1-100 cd/m² display (each reason states it at the
/// level concerned). Skipping below it keeps the promise of the tests: forcing a skipped effect
/// on moves no pixel by more than rounding.
pub const VISIBLE_STEP_CODES: f64 = 1.0;

/// One effect's decision.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffectDecision {
    /// What was asked for.
    pub requested: Effect,
    /// Whether the effect ran.
    pub applied: bool,
    /// Why, in plain words with the figures that decided it.
    pub reason: String,
    /// The scene analysis's figures (paper mode, `auto` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prediction: Option<Prediction>,
}

/// What the scene analysis predicted an effect would do to the 8-bit sRGB output.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Prediction {
    /// Largest change of any pixel channel, code values.
    pub max_codes: f64,
    /// Share of the view changed by more than the threshold, percent.
    pub visible_percent: f64,
    /// The threshold, code values ([`VISIBLE_STEP_CODES`]).
    pub threshold_codes: f64,
}

impl Prediction {
    /// A prediction against [`VISIBLE_STEP_CODES`].
    pub fn new(max_codes: f64, visible_percent: f64) -> Self {
        Prediction { max_codes, visible_percent, threshold_codes: VISIBLE_STEP_CODES }
    }
}

impl EffectDecision {
    /// An `auto` decision of the scene analysis.
    pub fn auto(applied: bool, reason: String, prediction: Prediction) -> Self {
        EffectDecision { requested: Effect::Auto, applied, reason, prediction: Some(prediction) }
    }

    /// The decision for an explicit `on` or `off`; `None` for `auto`.
    pub fn forced(requested: Effect) -> Option<Self> {
        match requested {
            Effect::On => Some(EffectDecision {
                requested,
                applied: true,
                reason: "requested".into(),
                prediction: None,
            }),
            Effect::Off => Some(EffectDecision {
                requested,
                applied: false,
                reason: "not requested".into(),
                prediction: None,
            }),
            Effect::Auto => None,
        }
    }
}

/// The decisions for the three effects.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffectsPlan {
    /// Veiling glare (§5.1).
    pub veil: EffectDecision,
    /// Loss of acuity (§5.3).
    pub acuity: EffectDecision,
    /// Mesopic colour loss (§5.2).
    pub color: EffectDecision,
}

impl EffectsPlan {
    /// The plan in one line of plain words: each effect, whether it runs and on whose word.
    pub fn summary(&self) -> String {
        let one = |name: &str, d: &EffectDecision| {
            let how = match (d.requested, d.applied) {
                (Effect::Auto, true) => "applied (auto)",
                (Effect::Auto, false) => "skipped (auto)",
                (_, true) => "applied (requested)",
                (_, false) => "off (requested)",
            };
            format!("{name} {how}")
        };
        format!(
            "{}, {}, {}",
            one("veil", &self.veil),
            one("acuity", &self.acuity),
            one("colour", &self.color)
        )
    }
}
