//! Scene analysis for `auto` effects in the paper mode: decide each human-vision effect by what
//! it would visibly do to the output, in 8-bit sRGB code values, and say why.
//!
//! pcond's `check2do` rules (kept for `--compat pcond` in [`crate::pcond_rules`]) look at the
//! scene's range and its 5th-percentile luminance. They simulate a veil on every scene wider
//! than 90:1, whether or not a bright source is near anything dark, and miss the blur and the
//! colour loss of a dark region smaller than 5% of the view. Here each effect is predicted
//! where it acts, through the same tone curve and display encoding as the output, and skipped
//! only when no pixel would change by more than [`VISIBLE_STEP_CODES`]:
//!
//! - **Veil** (eq 9-12): the veil of the foveal samples (the O(n²) sum, kept for the veil stage
//!   when it applies). Each cell's darkest to brightest pixel luminance is mapped with and
//!   without the veil interpolated from its neighbourhood (the least and the most of it), with
//!   the tone curves of the veiled and unveiled adaptation histograms, and through each
//!   cell's most saturated channel; the largest code change is the prediction. Skipping saves
//!   the picture pass and everything it would change downstream. The sum itself is what the
//!   analysis pays: bounds on the veil cheap enough to save time are too loose to decide
//!   (docs/auto-effects.md, "What `auto` costs and saves").
//! - **Acuity** (eq 15): the filter's own test first ([`vismatch_acuity::blur_sizes`]: is the
//!   eye's acuity R(La) below the picture's Nyquist limit ppd/2 anywhere?). If it is, the blur
//!   runs where it acts and its code change is measured; the result is kept when applied.
//! - **Colour** (eq 13, §5.2): no adaptation sample below the top of the mesopic range means no
//!   change at all; otherwise the ramp runs and its code change is measured, kept when applied.

use crate::census::{pixel_luminance, CellStats};
use crate::decision::{EffectDecision, Prediction};
use crate::fovea::FovealImage;
use crate::map_pass::PixelMap;
use crate::mapping::Mapping;
use ndarray::{Array3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};
use vismatch_histogram::DisplayRange;

pub use crate::decision::VISIBLE_STEP_CODES;

/// The smallest Table 1 JND on the default display (Ldmax 100 cd/m², range 100:1), in 8-bit
/// sRGB code values: ΔLt(Ld)/(Ldmax − Ldmin) through the sRGB encoding (a step down where a
/// step up would leave the display), least over the display's levels: 4.68 codes at display
/// value 0.146 (Ld = 15.5 cd/m²), checked by the unit test
/// `display_jnd_exceeds_one_code_everywhere`.
pub const MIN_DISPLAY_JND_CODES: f64 = 4.6;

/// Luminances tried between the darkest and brightest pixel of a foveal cell when predicting
/// the veil's change (log-spaced, ends included): the code change need not be monotonic in the
/// pixel's luminance, since the tone curve is steepest where the histogram is densest.
const VEIL_PROBES: usize = 5;

/// Entries of the table behind [`code`], uniform in linear light over [0, 1].
const CODE_TABLE: usize = 4096;

/// 255 · sRGB(i / (CODE_TABLE − 1)) for every entry, from the output path's own encoder.
fn code_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..CODE_TABLE)
            .map(|i| {
                let v = i as f64 / (CODE_TABLE - 1) as f64;
                255.0 * f64::from(vismatch_io::srgb_encode(to_f32(v)))
            })
            .collect()
    })
}

/// Codes of a display-relative linear value, unrounded: 255 · sRGB(v), interpolated linearly in
/// a table of [`CODE_TABLE`] entries (within 0.005 code values of the encoder: the table step is
/// 2.4·10⁻⁴, and the worst error is at the kink where the sRGB curve leaves its linear segment).
/// NaN and values ≤ 0 give 0, values ≥ 1 give 255.
fn code(v: f64) -> f64 {
    if v.is_nan() || v <= 0.0 {
        return 0.0;
    }
    let t = code_table();
    let x = v.min(1.0) * (CODE_TABLE - 1) as f64;
    let i = floor_index(x).min(CODE_TABLE - 2);
    let f = x - i as f64;
    t[i] + f * (t[i + 1] - t[i])
}

/// The display JND at display-relative value `v`, in code values (Table 1 at Ld).
pub(crate) fn display_jnd_codes(v: f64, display: &DisplayRange) -> f64 {
    let (lo, hi) = (display.ld_min(), display.ld_max());
    let v = v.clamp(0.0, 1.0);
    let ld = lo + v * (hi - lo);
    let dv = vismatch_tvi::threshold(ld) / (hi - lo);
    // Near white the step up leaves the display; the step down is the visible one.
    if v + dv <= 1.0 {
        code(v + dv) - code(v)
    } else {
        code(v) - code(v - dv)
    }
}

/// The tone curves the veil prediction compares, of the adaptation histogram without the veil
/// and with it, on the run's display: each luminance is mapped exactly
/// ([`Mapping::display_value`], as [`PixelMap::display_value`] maps it), so no per-pixel table
/// is made for them.
pub(crate) struct VeilCurves<'a> {
    /// The picture's own curve.
    pub(crate) off: &'a Mapping,
    /// With the veil in the adaptation samples.
    pub(crate) on: &'a Mapping,
    /// Ldmin and Ldmax, cd/m².
    pub(crate) ld: (f64, f64),
}

impl VeilCurves<'_> {
    /// The display value of a grey of luminance `l` under `m` (0 for no light), before any
    /// saturation and clamping: a channel `sat` times brighter shows (value · sat) clamped to
    /// [0, 1].
    fn display_of(&self, m: &Mapping, l: f64) -> f64 {
        if l.is_nan() || l <= 0.0 {
            return 0.0;
        }
        m.display_value(l, self.ld.0, self.ld.1)
    }
}

/// The veil's predicted change, in code values, over the foveal cells.
pub(crate) struct VeilPrediction {
    /// Largest change, allowing the veil to be `spread` off either way: what a skip rests on.
    pub(crate) high: f64,
    /// A change that some cell shows even then (at its own veil, the less visible of the two
    /// extremes): when it is visible, the veil is. Only for a veil known to within a spread
    /// (`None` for the exact sum, whose `high` decides alone).
    pub(crate) low: Option<f64>,
    /// Share of the foveal cells whose `high` change is visible, percent.
    pub(crate) area: f64,
    /// Local adaptation (cd/m²) and the veil's share of it where `high` is largest.
    pub(crate) la: f64,
    pub(crate) ratio: f64,
    /// The display JND there, code values.
    pub(crate) jnd: f64,
}

/// Predict the veil's change over the foveal cells from a foveal `veil` known to within a
/// relative `spread` (0 for the exact sum).
#[allow(clippy::too_many_arguments, reason = "the prediction's inputs, each a different kind")]
pub(crate) fn predict_veil(
    fovea: &FovealImage,
    stats: &CellStats,
    veil: &vismatch_glare::Veil,
    spread: f64,
    coef: [f64; 3],
    curves: &VeilCurves<'_>,
    display: &DisplayRange,
) -> VeilPrediction {
    let (fw, fh) = (fovea.width, fovea.height);
    let lum = |c: [f32; 3]| {
        (coef[0] * f64::from(c[0]) + coef[1] * f64::from(c[1]) + coef[2] * f64::from(c[2])).max(0.0)
    };
    let lv: Vec<f64> = veil.light.iter().map(|&c| lum(c)).collect();
    // The exact sum needs no `low`: only an estimate's spread leaves the decision to it.
    let bounded = spread > 0.0;
    // Each cell's pixels take veil and direct share interpolated, with the same weights, from
    // its own and its neighbours' centres: a pixel of luminance l adapts to a convex
    // combination of the neighbours' d_j·l + Lv_j, so their least and greatest bound it.
    let neighbours = |k: usize| {
        let (x, y) = (k % fw, k / fw);
        (y.saturating_sub(1)..=(y + 1).min(fh - 1)).flat_map(move |yy| {
            (x.saturating_sub(1)..=(x + 1).min(fw - 1)).map(move |xx| yy * fw + xx)
        })
    };
    let bounds = |k: usize, l: f64| -> (f64, f64) {
        neighbours(k).fold((f64::INFINITY, 0.0f64), |(lo, hi), j| {
            let d = veil.direct[j] * l;
            (lo.min(d + lv[j] * (1.0 - spread)), hi.max(d + lv[j] * (1.0 + spread)))
        })
    };
    // Per cell: (high, low, luminance and display value where high is largest).
    let per_cell: Vec<(f64, f64, f64)> = (0..fw * fh)
        .into_par_iter()
        .map(|k| {
            let own = [lv[k] * (1.0 - spread), lv[k] * (1.0 + spread)];
            let (mut high, mut low, mut at) = (0.0f64, 0.0f64, 0.0f64);
            let (l0, l1) = (stats.min[k], stats.max[k]);
            let direct = veil.direct[k];
            if l0 > l1 {
                return (high, low, at);
            }
            // A uniform cell's probes are all the same luminance: one tells what all five do.
            let probes = if l0.to_bits() == l1.to_bits() { 1 } else { VEIL_PROBES };
            for p in 0..probes {
                let t = p as f64 / (VEIL_PROBES - 1) as f64;
                // x^0 = 1 and x^1 = x exactly: the ends need no power.
                let l = match (l0 > 0.0, p) {
                    (true, 0) => l0,
                    (true, p) if p + 1 == VEIL_PROBES => l0 * (l1 / l0),
                    (true, _) => l0 * (l1 / l0).powf(t),
                    (false, _) => l1 * t,
                };
                // Each luminance through each tone curve once (the curves cost a logarithm
                // and an exponential; the channel's saturation only scales the result).
                let off = curves.display_of(curves.off, l);
                let on_at = |v: f64| curves.display_of(curves.on, direct * l + v);
                let (la_lo, la_hi) = bounds(k, l);
                let on_lo = curves.display_of(curves.on, la_lo);
                let on_hi = if la_hi.to_bits() == la_lo.to_bits() {
                    on_lo
                } else {
                    curves.display_of(curves.on, la_hi)
                };
                let (on, own) = ([on_lo, on_hi], bounded.then(|| own.map(on_at)));
                let sat_k = stats.sat[k];
                for sat in [1.0, sat_k].into_iter().take(if sat_k > 1.001 { 2 } else { 1 }) {
                    let at_sat = |d: f64| (d * sat).clamp(0.0, 1.0);
                    let before = code(at_sat(off));
                    let change = |d: f64| (code(at_sat(d)) - before).abs();
                    for d in on {
                        let c = change(d);
                        if c > high {
                            (high, at) = (c, off.clamp(0.0, 1.0));
                        }
                    }
                    if let Some([a, b]) = own {
                        low = low.max(change(a).min(change(b)));
                    }
                }
            }
            (high, low, at)
        })
        .collect();
    let (mut best_k, mut best) = (0, (0.0, 0.0, 0.0));
    for (k, c) in per_cell.iter().enumerate() {
        if c.0 > best.0 {
            (best_k, best) = (k, *c);
        }
    }
    let over = per_cell.iter().filter(|c| c.0 > VISIBLE_STEP_CODES).count();
    let la = fovea.luminance[best_k];
    VeilPrediction {
        high: best.0,
        low: bounded.then(|| per_cell.iter().map(|c| c.1).fold(0.0, f64::max)),
        area: 100.0 * over as f64 / (fw * fh) as f64,
        la,
        ratio: if la > 0.0 { lv[best_k] / la } else { 0.0 },
        jnd: display_jnd_codes(best.2, display),
    }
}

/// The veil decision from a prediction; `estimated` when the foveal veil was the estimate.
pub(crate) fn veil_decision(p: &VeilPrediction, applied: bool, estimated: bool) -> EffectDecision {
    let (la, jnd, area) = (p.la, p.jnd, p.area);
    let how = if estimated {
        format!("the estimated veil, ±{:.0}%; ", 100.0 * vismatch_glare::ESTIMATE_ERROR)
    } else {
        String::new()
    };
    let reason = if applied {
        let low = match (estimated, p.low) {
            (true, Some(low)) => format!("at least {low:.1} and "),
            _ => String::new(),
        };
        format!(
            "applied: the veil would change the picture by {low}up to {:.1} code values \
             ({how}where it adds {:.1}% to the local adaptation of {la:.3e} cd/m²), more than the \
             visibility threshold of {VISIBLE_STEP_CODES} on {area:.1}% of the view (the \
             display's JND there is {jnd:.1} codes)",
            p.high,
            100.0 * p.ratio
        )
    } else {
        format!(
            "skipped: the largest predicted change is {:.2} code values ({how}where the veil \
             adds {:.2}% to the local adaptation of {la:.3e} cd/m²), within the visibility \
             threshold of {VISIBLE_STEP_CODES} code value (the display's JND there is {jnd:.1} \
             codes)",
            p.high,
            100.0 * p.ratio
        )
    };
    EffectDecision::auto(applied, reason, Prediction::new(p.high, area))
}

/// What one effect did to the output: the largest change and how many pixels changed by more
/// than [`VISIBLE_STEP_CODES`], from the pixels the effect touched (bitwise different); counts
/// are estimates for the whole picture when only some rows were measured.
pub(crate) struct Change {
    /// Largest change of any channel, code values.
    pub(crate) max_codes: f64,
    /// Pixels changed by more than the threshold.
    pub(crate) over: usize,
    /// Pixels the effect touched at all.
    pub(crate) touched: usize,
    /// Display value (unchanged picture) where the change is largest.
    pub(crate) at_value: f64,
}

/// Rows a first, quick [`measure`] looks at: one in this many. When even they show a visible
/// change the effect is applied and the figures are those of the sampled rows; otherwise every
/// row is measured, so a skip rests on every pixel.
pub(crate) const MEASURE_ROW_STRIDE: usize = 4;

/// Compare `before` and `after` through the output path `m()`, asked for when the first
/// changed pixel needs it (made then, once: an effect that changes nothing costs no output
/// table, [`crate::context::EffectContext::srgb_of`]): first on every
/// [`MEASURE_ROW_STRIDE`]th row, then, unless that already shows a visible change, on the
/// others (each row is measured once).
/// `after(y)` gives the effect for row `y` (what it needs of the row computed once), whose
/// value at column `x` for input `px` is the output: the changed picture need not exist as a
/// whole. Returns the change and whether it comes from the sampled rows only.
pub(crate) fn measure<'m, F, R>(
    before: &Array3<f32>,
    after: F,
    m: impl Fn() -> &'m PixelMap + Sync,
    c: [f32; 3],
) -> (Change, bool)
where
    F: Fn(usize) -> R + Sync,
    R: Fn(usize, [f32; 3]) -> [f32; 3],
{
    let sampled = |y: usize| y.is_multiple_of(MEASURE_ROW_STRIDE);
    let quick = measure_rows(before, &after, &m, c, sampled);
    let change = total(quick.iter(), MEASURE_ROW_STRIDE);
    if change.max_codes > VISIBLE_STEP_CODES {
        return (change, true);
    }
    let rest = measure_rows(before, &after, &m, c, |y| !sampled(y));
    // Every row in order, as one pass over all of them would see them.
    let mut all: Vec<&(usize, RowChange)> = quick.iter().chain(&rest).collect();
    all.sort_unstable_by_key(|r| r.0);
    (total(all.into_iter(), 1), false)
}

/// One row's figures: largest change, pixels over the threshold, pixels touched, and the
/// display value where the change is largest.
type RowChange = (f64, usize, usize, f64);

/// The [`Change`] of `rows` taken in order (the first of equal largest changes gives the
/// display value); counts scaled by `stride` to the whole picture.
fn total<'r>(rows: impl Iterator<Item = &'r (usize, RowChange)>, stride: usize) -> Change {
    let mut out = Change { max_codes: 0.0, over: 0, touched: 0, at_value: 0.0 };
    for (_, r) in rows {
        out.over += r.1 * stride;
        out.touched += r.2 * stride;
        if r.0 > out.max_codes {
            out.max_codes = r.0;
            out.at_value = r.3;
        }
    }
    out
}

/// The figures of the rows `pick` chooses, in increasing row order.
fn measure_rows<'m, F, R>(
    before: &Array3<f32>,
    after: &F,
    m: &(impl Fn() -> &'m PixelMap + Sync),
    c: [f32; 3],
    pick: impl Fn(usize) -> bool + Sync,
) -> Vec<(usize, RowChange)>
where
    F: Fn(usize) -> R + Sync,
    R: Fn(usize, [f32; 3]) -> [f32; 3],
{
    before
        .axis_iter(Axis(0))
        .into_par_iter()
        .enumerate()
        .filter(|(y, _)| pick(*y))
        .map(|(y, b)| {
            let mut acc = (0.0f64, 0usize, 0usize, 0.0f64);
            let after = after(y);
            for (x, pb) in b.outer_iter().enumerate() {
                let pb = [pb[0], pb[1], pb[2]];
                let pa = after(x, pb);
                if pb.map(f32::to_bits) == pa.map(f32::to_bits) {
                    continue;
                }
                acc.2 += 1;
                let m = m();
                let ob = m.map(pb, f64::from(pixel_luminance(pb, c)));
                let oa = m.map(pa, f64::from(pixel_luminance(pa, c)));
                let d = (0..3)
                    .map(|i| (code(f64::from(oa[i])) - code(f64::from(ob[i]))).abs())
                    .fold(0.0f64, f64::max);
                if d > VISIBLE_STEP_CODES {
                    acc.1 += 1;
                }
                if d > acc.0 {
                    let y = [0.2126, 0.7152, 0.0722];
                    acc.0 = d;
                    acc.3 = (0..3).map(|i| y[i] * f64::from(ob[i])).sum();
                }
            }
            (y, acc)
        })
        .collect()
}

/// Said of figures measured on some rows only.
pub(crate) fn sampled_note(sampled: bool) -> String {
    if sampled {
        format!(", measured on every {MEASURE_ROW_STRIDE}th row")
    } else {
        String::new()
    }
}

/// `part` of `whole`, percent (0 of nothing).
pub(crate) fn percent(part: usize, whole: usize) -> f64 {
    100.0 * part as f64 / whole.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_jnd_exceeds_one_code_everywhere() {
        let d = DisplayRange::new(100.0, 100.0).unwrap();
        let least = (0..=1000)
            .map(|i| display_jnd_codes(f64::from(i) / 1000.0, &d))
            .fold(f64::INFINITY, f64::min);
        assert!(least >= MIN_DISPLAY_JND_CODES, "least JND {least} codes");
        assert!(least > VISIBLE_STEP_CODES, "one code is below the JND: {least}");
    }

    /// Through a linear mapping where raw 0.1 (17.9 cd/m²) shows at display value 0.179.
    fn with_probe(f: impl for<'a> FnOnce(&'a (dyn Fn() -> &'a PixelMap + Sync + 'a))) {
        let display = DisplayRange::new(100.0, 100.0).unwrap();
        let mapping = crate::mapping::Mapping::Linear(
            vismatch_histogram::LinearOperator::with_scale(1.0, &display).unwrap(),
        );
        let coef = [0.265 * 179.0, 0.670 * 179.0, 0.065 * 179.0];
        let lum_out = [0.2126, 0.7152, 0.0722];
        let output = crate::plan::OutputSpace {
            matrix: crate::display::IDENTITY,
            primaries: vismatch_io::Primaries::SRGB,
            clip: crate::plan::GamutClip::TowardGrey(lum_out),
        };
        let lazy = std::sync::OnceLock::new();
        f(&|| {
            lazy.get_or_init(|| {
                PixelMap::new(&mapping, &display, coef.iter().sum(), &output, 1 << 20)
            })
        });
    }

    fn px(a: &Array3<f32>, x: usize, y: usize) -> [f32; 3] {
        [a[[y, x, 0]], a[[y, x, 1]], a[[y, x, 2]]]
    }

    #[test]
    fn measure_sees_only_changed_pixels_and_samples_only_to_apply() {
        with_probe(|m| {
            let c = [0.265 * 179.0f32, 0.670 * 179.0, 0.065 * 179.0];
            let before = Array3::<f32>::from_elem((8, 8, 3), 0.1);
            let (same, sampled) = measure(&before, |_| |_, p| p, m, c);
            assert_eq!((same.touched, same.over, same.max_codes), (0, 0, 0.0), "no change");
            assert!(!sampled, "a skip rests on every row");
            // A faint change on row 5 (not a sampled row): found by the full pass.
            let mut faint = before.clone();
            faint[[5, 3, 1]] = 0.1001;
            let (ch, sampled) = measure(
                &before,
                |y| {
                    let a = &faint;
                    move |x, _| px(a, x, y)
                },
                m,
                c,
            );
            assert!(!sampled && ch.touched == 1 && ch.over == 0, "one faint pixel: {}", ch.touched);
            assert!(ch.max_codes > 0.0 && ch.max_codes < VISIBLE_STEP_CODES, "{}", ch.max_codes);
            // A plain change on row 4 (sampled): decided from the sampled rows.
            let mut plain = before.clone();
            plain[[4, 2, 0]] = 0.2;
            let (ch, sampled) = measure(
                &before,
                |y| {
                    let a = &plain;
                    move |x, _| px(a, x, y)
                },
                m,
                c,
            );
            assert!(sampled && ch.max_codes > 10.0, "visible: {} {sampled}", ch.max_codes);
        });
    }

    #[test]
    fn codes_follow_srgb() {
        assert_eq!(code(0.0), 0.0, "black");
        assert_eq!(code(f64::NAN), 0.0, "NaN is black");
        assert!((code(1.0) - 255.0).abs() < 1e-3, "white");
        for i in 0..=20_000 {
            let v = f64::from(i) / 20_000.0;
            let exact = 255.0 * f64::from(vismatch_io::srgb_encode(to_f32(v)));
            assert!((code(v) - exact).abs() < 0.005, "code({v}) = {} vs {exact}", code(v));
        }
    }
}
