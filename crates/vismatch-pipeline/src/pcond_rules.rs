//! pcond's rules for `auto` effects (`check2do` in pcond.c), kept for `--compat pcond` and
//! `vismatch pcond`.
//!
//! In the pcond mode (`--compat pcond`, `vismatch pcond`) `auto` follows
//! pcond's own rules (`check2do` in pcond.c): no veil when the foveal samples
//! span less than e^4.5 ≈ 90:1; no acuity loss when the eye resolves, at the
//! 5th-percentile adaptation luminance, at least as fine a detail as the
//! picture holds; no colour loss when that 5th percentile is photopic. The
//! paper mode decides by the visible change instead ([`crate::analysis`]);
//! both return decisions of the same shape ([`crate::decision`]).

use crate::config::Effect;
use crate::decision::{EffectDecision, EffectsPlan};
use crate::view::View;
use vismatch_histogram::LogHistogram;

/// pcond's veil threshold: the ln-luminance span of the foveal samples below
/// which glare is not worth simulating (`check2do`: `bwmax - bwmin < 4.5`).
pub const PCOND_VEIL_MIN_LN_RANGE: f64 = 4.5;

/// What the rules look at, all cheap to compute before any effect runs.
#[derive(Clone, Copy, Debug)]
pub struct SceneFacts {
    /// ln(max/min) of the foveal adaptation samples' histogram.
    pub ln_range: f64,
    /// 5th-percentile foveal adaptation luminance, cd/m².
    pub p05: f64,
    /// Acuity of the eye at `p05`, cycles/degree (eq 15).
    pub acuity_at_p05: f64,
    /// Picture resolution, pixels per degree (mean of both axes at the centre).
    pub pixels_per_degree: f64,
    /// Top of the mesopic range, cd/m².
    pub top_mesopic: f64,
}

fn decide_one(requested: Effect, auto: (bool, String)) -> EffectDecision {
    EffectDecision::forced(requested).unwrap_or(EffectDecision {
        requested,
        applied: auto.0,
        reason: auto.1,
        prediction: None,
    })
}

/// Decide the three effects by pcond's rules (`check2do`).
pub fn plan(veil: Effect, acuity: Effect, color: Effect, f: &SceneFacts) -> EffectsPlan {
    let ratio = f.ln_range.exp();
    let veil_auto = if f.ln_range < PCOND_VEIL_MIN_LN_RANGE {
        (
            false,
            format!(
                "skipped: the adaptation samples span {ratio:.0}:1, under pcond's {:.0}:1 \
                 threshold for visible glare",
                PCOND_VEIL_MIN_LN_RANGE.exp()
            ),
        )
    } else {
        (
            true,
            format!(
                "applied: the adaptation samples span {ratio:.0}:1, over pcond's {:.0}:1 \
                 threshold for visible glare",
                PCOND_VEIL_MIN_LN_RANGE.exp()
            ),
        )
    };
    // pcond compares acuity in cycles/degree with pixels per degree directly.
    let acuity_auto = if f.acuity_at_p05 >= f.pixels_per_degree {
        (
            false,
            format!(
                "skipped: at the 5th-percentile adaptation {:.3e} cd/m² the eye resolves \
                 {:.1} cycles/°, at least the picture's {:.1} pixels/°",
                f.p05, f.acuity_at_p05, f.pixels_per_degree
            ),
        )
    } else {
        (
            true,
            format!(
                "applied: at the 5th-percentile adaptation {:.3e} cd/m² the eye resolves only \
                 {:.1} cycles/°, below the picture's {:.1} pixels/°",
                f.p05, f.acuity_at_p05, f.pixels_per_degree
            ),
        )
    };
    let color_auto = if f.p05 >= f.top_mesopic {
        (
            false,
            format!(
                "skipped: the 5th-percentile adaptation {:.3e} cd/m² is photopic (>= {} cd/m²)",
                f.p05, f.top_mesopic
            ),
        )
    } else {
        (
            true,
            format!(
                "applied: the 5th-percentile adaptation {:.3e} cd/m² is below the photopic \
                 {} cd/m²",
                f.p05, f.top_mesopic
            ),
        )
    };
    EffectsPlan {
        veil: decide_one(veil, veil_auto),
        acuity: decide_one(acuity, acuity_auto),
        color: decide_one(color, color_auto),
    }
}

/// pcond's 5th percentile: the centre of the bin where the cumulative count
/// first reaches 5% of the total (`check2do`), as a luminance.
pub fn histogram_percentile(counts: &[f64], bw_min: f64, bw_max: f64, q: f64) -> f64 {
    let total: f64 = counts.iter().sum();
    let n = counts.len().max(1);
    let mut left = total * q;
    let mut bin = n - 1;
    for (i, c) in counts.iter().enumerate() {
        left -= c;
        if left <= 0.0 {
            bin = i;
            break;
        }
    }
    (bw_min + (bin as f64 + 0.5) * (bw_max - bw_min) / n as f64).exp()
}

/// The figures pcond's `check2do` looks at.
pub fn scene_facts(
    hist: Option<&LogHistogram>,
    view: &View,
    w: usize,
    h: usize,
    top_mesopic: f64,
) -> SceneFacts {
    let (ln_range, p05) = match hist {
        Some(hg) => (
            hg.bw_max() - hg.bw_min(),
            histogram_percentile(hg.counts(), hg.bw_min(), hg.bw_max(), 0.05),
        ),
        None => (0.0, 0.0),
    };
    // pcond: (xres/sqrt(hn2) + yres/sqrt(vn2)) / (2·180/π), pixels per degree.
    let ppd = (w as f64 / view.plane_width() + h as f64 / view.plane_height())
        / (2.0 * 180.0 / std::f64::consts::PI);
    SceneFacts {
        ln_range,
        p05,
        acuity_at_p05: vismatch_acuity::acuity(p05).get(),
        pixels_per_degree: ppd,
        top_mesopic,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facts(ln_range: f64, p05: f64, acuity: f64, ppd: f64) -> SceneFacts {
        SceneFacts {
            ln_range,
            p05,
            acuity_at_p05: acuity,
            pixels_per_degree: ppd,
            top_mesopic: 5.62,
        }
    }

    #[test]
    fn pcond_rules_both_ways() {
        let bright_narrow =
            plan(Effect::Auto, Effect::Auto, Effect::Auto, &facts(3.0, 50.0, 48.0, 8.0));
        assert!(!bright_narrow.veil.applied, "20:1 scene: no veil");
        assert!(!bright_narrow.acuity.applied, "eye out-resolves the picture");
        assert!(!bright_narrow.color.applied, "photopic");
        assert!(bright_narrow.veil.reason.contains("90:1"), "{}", bright_narrow.veil.reason);
        let dark_wide = plan(Effect::Auto, Effect::Auto, Effect::Auto, &facts(9.0, 0.01, 5.0, 8.0));
        assert!(
            dark_wide.veil.applied && dark_wide.acuity.applied && dark_wide.color.applied,
            "all"
        );
        let forced = plan(Effect::On, Effect::Off, Effect::On, &facts(1.0, 100.0, 50.0, 8.0));
        assert!(forced.veil.applied && !forced.acuity.applied && forced.color.applied, "forced");
        assert_eq!(forced.acuity.reason, "not requested", "reason for off");
    }

    #[test]
    fn percentile_is_the_bin_centre_reaching_q() {
        let counts = [1.0, 1.0, 8.0, 10.0];
        // 5% of 20 = 1: reached in bin 0.
        let l = histogram_percentile(&counts, 0.0, 4.0, 0.05);
        assert!((l - 0.5f64.exp()).abs() < 1e-12, "bin 0 centre: {l}");
        let l = histogram_percentile(&counts, 0.0, 4.0, 0.5);
        assert!((l - 2.5f64.exp()).abs() < 1e-12, "median in bin 2: {l}");
    }
}
