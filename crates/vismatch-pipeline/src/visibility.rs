//! Who can see what (docs/visibility.md): the scene's local contrast in JNDs at the eye's
//! adaptation, pixel by pixel and for named targets, in the scene and on the display.
//!
//! A pixel's contrast is the difference between what the eye resolves there (the mean over the
//! finest detail its acuity at the adaptation resolves, eq 15) and its surround (the mean over
//! the 1° around it, the adaptation field), both as they reach the eye (the direct light and
//! the veil, eq 11-12), over the threshold ΔLt at the adaptation La (Table 1, veil included)
//! times the observer's age factor (Adrian's). The veil adds the same light to both and lowers
//! the count through the threshold it raises.
//!
//! On the display the count is the scene's times the share of its just-noticeable differences
//! the display keeps: the JNDs between the two luminances as the display shows them (the
//! integral of dL/ΔLt(L)) over the JNDs between them in the scene. That share is what the JND
//! ceiling (eq 7) bounds by one, so a display can never show a target more visibly than the
//! scene does; for a small difference it is the mapping's slope times ΔLt(Lw)/ΔLt(Ld).

use crate::mapping::Mapping;
use serde::Serialize;
use vismatch_core::cast::floor_index;

pub use crate::config::{NamedRect, VisibilityRequest};

/// The per-pixel contrast in JNDs, row-major.
#[derive(Clone, Debug)]
pub struct VisibilityMaps {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The scene's contrast in the observer's JNDs.
    pub scene_jnd: Vec<f32>,
    /// The display's contrast in the viewer's JNDs.
    pub display_jnd: Vec<f32>,
    /// The scene's luminance as read, cd/m² (for the false-colour luminance map).
    pub luminance: Vec<f32>,
}

impl VisibilityMaps {
    /// Where the display shows less than the scene: scene JNDs less display JNDs, at least 0.
    pub fn loss(&self) -> Vec<f32> {
        self.scene_jnd.iter().zip(&self.display_jnd).map(|(s, d)| (s - d).max(0.0)).collect()
    }
}

/// One side (scene or display) of a target's figures.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Side {
    /// The target's mean luminance, cd/m² (in the scene, the light reaching the eye: the
    /// direct part and the veil).
    pub luminance: f64,
    /// Its surround's, cd/m².
    pub surround: f64,
    /// The adaptation luminance, cd/m².
    pub adaptation: f64,
    /// The threshold at the adaptation, ΔLt(La) × the age factor, cd/m².
    pub threshold: f64,
    /// The contrast in JNDs: in the scene |target − surround| / threshold; on the display the
    /// scene's times the share of JNDs the display keeps.
    pub contrast_jnd: f64,
}

/// Whether a target is visible (one JND or more).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Visible {
    /// To the observer in the scene.
    pub scene: bool,
    /// To the viewer of the display.
    pub display: bool,
}

/// A target's visibility (the JSON report's `"targets"`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetReport {
    /// The target's name.
    pub name: String,
    /// `[x, y, width, height]` as given, clipped to the picture.
    pub rect: [usize; 4],
    /// The target's mean luminance in the scene, cd/m² (as the picture holds it).
    pub luminance: f64,
    /// The surround's, cd/m²: the band around the rectangle half its smaller side wide (at
    /// least 2 pixels).
    pub surround: f64,
    /// The veil at the target, cd/m² (0 when the veil is not applied).
    pub veil: f64,
    /// The scene's contrast in the observer's JNDs.
    pub contrast_jnd: f64,
    /// Visible in the scene and on the display.
    pub visible: Visible,
    /// The scene's figures.
    pub scene: Side,
    /// The display's figures.
    pub display: Side,
}

/// The facts of a run the analysis reads.
pub(crate) struct Inputs<'a> {
    /// World luminance of each pixel as read, cd/m², row-major.
    pub(crate) lum: &'a [f32],
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// The foveal adaptation (veil included; a sequence's state in a sequence), cd/m².
    pub(crate) la: &'a [f64],
    /// The foveal veil's luminance, cd/m², when the veil applies.
    pub(crate) veil: Option<&'a [f64]>,
    /// Pixels per degree on the foveal grid.
    pub(crate) ppd: &'a [f64],
    pub(crate) fw: usize,
    pub(crate) fh: usize,
    /// Share of a pixel's light reaching the eye unscattered when the veil applies (eq 11).
    pub(crate) direct: f64,
    /// Each foveal sample's share instead, where the veil's normalisation made them differ.
    pub(crate) directs: Option<&'a [f64]>,
    /// The observer's threshold factor (Adrian's; 1 for the paper's observer).
    pub(crate) age_factor: f64,
    pub(crate) mapping: &'a Mapping,
}

/// The cumulative JND count of luminance, ∫ dL/ΔLt(L) from 10⁻⁹ cd/m² (Table 1), tabulated on
/// ln L, so that the count between two luminances is a difference of two look-ups.
struct JndCount {
    lo: f64,
    step: f64,
    cumulative: Vec<f64>,
}

impl JndCount {
    /// The table, made once: it depends on nothing but Table 1.
    fn shared() -> &'static JndCount {
        static TABLE: std::sync::OnceLock<JndCount> = std::sync::OnceLock::new();
        TABLE.get_or_init(JndCount::new)
    }

    /// The table over 10⁻⁹-10¹⁰ cd/m², 0.002 apart in ln L (the integrand L/ΔLt(L) is smooth
    /// there: the trapezoid rule's error is below 10⁻⁶ relative).
    fn new() -> Self {
        let (lo, hi, step) = (1e-9f64.ln(), 1e10f64.ln(), 0.002);
        let n = floor_index((hi - lo) / step) + 2;
        let f = |u: f64| {
            let l = u.exp();
            l / vismatch_tvi::threshold(l)
        };
        let mut cumulative = vec![0.0f64; n];
        let mut prev = f(lo);
        for i in 1..n {
            let next = f(lo + step * i as f64);
            cumulative[i] = cumulative[i - 1] + 0.5 * (prev + next) * step;
            prev = next;
        }
        JndCount { lo, step, cumulative }
    }

    /// The count up to `l` cd/m² (0 below the table, its end above).
    fn at(&self, l: f64) -> f64 {
        if l.is_nan() || l <= 0.0 {
            return 0.0;
        }
        let t = ((l.ln() - self.lo) / self.step).max(0.0);
        let i = floor_index(t).min(self.cumulative.len() - 2);
        let f = (t - i as f64).min(1.0);
        self.cumulative[i] * (1.0 - f) + self.cumulative[i + 1] * f
    }

    /// JNDs between `a` and `b` cd/m².
    fn between(&self, a: f64, b: f64) -> f64 {
        (self.at(a) - self.at(b)).abs()
    }
}

/// A summed-area table of a picture's luminance, for box means in constant time.
struct Integral {
    w: usize,
    h: usize,
    sums: Vec<f64>,
}

impl Integral {
    fn new(lum: &[f32], w: usize, h: usize) -> Self {
        let mut sums = vec![0.0f64; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0.0;
            for x in 0..w {
                let v = f64::from(lum[y * w + x]);
                row += if v.is_finite() && v > 0.0 { v } else { 0.0 };
                sums[(y + 1) * (w + 1) + x + 1] = sums[y * (w + 1) + x + 1] + row;
            }
        }
        Integral { w, h, sums }
    }

    /// The mean over columns `x0..x1` and rows `y0..y1` (clipped; at least one pixel).
    fn mean(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> f64 {
        let (x1, y1) = (x1.min(self.w).max(x0 + 1), y1.min(self.h).max(y0 + 1));
        let (x0, y0) = (x0.min(x1 - 1), y0.min(y1 - 1));
        let s = |x: usize, y: usize| self.sums[y * (self.w + 1) + x];
        let area = ((x1 - x0) * (y1 - y0)) as f64;
        (s(x1, y1) - s(x0, y1) - s(x1, y0) + s(x0, y0)) / area
    }

    /// The mean over the square of side `side` pixels centred on pixel (x, y).
    fn around(&self, x: usize, y: usize, side: f64) -> f64 {
        let r = floor_index((side.max(1.0) - 1.0) * 0.5 + 0.5);
        self.mean(x.saturating_sub(r), y.saturating_sub(r), x + r + 1, y + r + 1)
    }

    /// The mean of the band of width `band` around the rectangle, without the rectangle.
    fn ring(&self, [x, y, w, h]: [usize; 4], band: usize) -> f64 {
        let (ox0, oy0) = (x.saturating_sub(band), y.saturating_sub(band));
        let (ox1, oy1) = ((x + w + band).min(self.w), (y + h + band).min(self.h));
        let area = |x0: usize, y0: usize, x1: usize, y1: usize| ((x1 - x0) * (y1 - y0)) as f64;
        let (outer, inner) = (area(ox0, oy0, ox1, oy1), area(x, y, x + w, y + h));
        if outer <= inner {
            return self.mean(x, y, x + w, y + h);
        }
        let total = |x0, y0, x1, y1| self.mean(x0, y0, x1, y1) * area(x0, y0, x1, y1);
        (total(ox0, oy0, ox1, oy1) - total(x, y, x + w, y + h)) / (outer - inner)
    }
}

/// `values` on the foveal grid, interpolated bilinearly between cell centres at pixel (x, y).
fn foveal_at(values: &[f64], fw: usize, fh: usize, (w, h): (usize, usize), x: f64, y: f64) -> f64 {
    let gx = ((x + 0.5) / w as f64 * fw as f64 - 0.5).clamp(0.0, (fw - 1) as f64);
    let gy = ((y + 0.5) / h as f64 * fh as f64 - 0.5).clamp(0.0, (fh - 1) as f64);
    let (x0, y0) = (floor_index(gx), floor_index(gy));
    let (x1, y1) = ((x0 + 1).min(fw - 1), (y0 + 1).min(fh - 1));
    let (tx, ty) = (gx - x0 as f64, gy - y0 as f64);
    let v = |x: usize, y: usize| values[y * fw + x];
    let top = v(x0, y0) * (1.0 - tx) + v(x1, y0) * tx;
    let bottom = v(x0, y1) * (1.0 - tx) + v(x1, y1) * tx;
    top * (1.0 - ty) + bottom * ty
}

impl Inputs<'_> {
    fn foveal(&self, values: &[f64], x: f64, y: f64) -> f64 {
        foveal_at(values, self.fw, self.fh, (self.width, self.height), x, y)
    }

    /// Both sides' figures for a target of mean `t` in a surround of mean `s` at (x, y).
    fn sides(&self, jnd: &JndCount, t: f64, s: f64, x: f64, y: f64) -> (Side, Side, f64) {
        let la = self.foveal(self.la, x, y);
        let lv = self.veil.map_or(0.0, |v| self.foveal(v, x, y));
        let direct = match (self.veil, self.directs) {
            (None, _) => 1.0,
            (Some(_), Some(d)) => self.foveal(d, x, y),
            (Some(_), None) => self.direct,
        };
        let (rt, rs) = (direct * t + lv, direct * s + lv);
        let th = vismatch_tvi::threshold(la) * self.age_factor;
        let finite = |c: f64| if c.is_finite() { c } else { 0.0 };
        let c = finite((rt - rs).abs() / th);
        let scene =
            Side { luminance: rt, surround: rs, adaptation: la, threshold: th, contrast_jnd: c };
        let m = self.mapping;
        let (dt, ds, da) =
            (m.display_luminance(rt), m.display_luminance(rs), m.display_luminance(la));
        let (kept, had) = (jnd.between(dt, ds), jnd.between(rt, rs));
        let share = if had > 0.0 { finite(kept / had) } else { 0.0 };
        let dth = vismatch_tvi::threshold(da) * self.age_factor;
        let display = Side {
            luminance: dt,
            surround: ds,
            adaptation: da,
            threshold: dth,
            contrast_jnd: c * share,
        };
        (scene, display, lv)
    }

    /// The per-pixel maps.
    pub(crate) fn maps(&self) -> VisibilityMaps {
        use rayon::prelude::*;
        let (w, h) = (self.width, self.height);
        let integral = Integral::new(self.lum, w, h);
        let jnd = JndCount::shared();
        let rows: Vec<(Vec<f32>, Vec<f32>)> = (0..h)
            .into_par_iter()
            .map(|y| {
                let (mut scene, mut display) = (Vec::new(), Vec::new());
                for x in 0..w {
                    let (fx, fy) = (x as f64, y as f64);
                    let ppd = self.foveal(self.ppd, fx, fy);
                    let la = self.foveal(self.la, fx, fy);
                    // The finest detail resolved: half a cycle at the acuity of eq 15.
                    let detail = ppd / (2.0 * vismatch_acuity::acuity(la).get());
                    let t = integral.around(x, y, detail);
                    let s = integral.around(x, y, ppd);
                    let (sc, di, _) = self.sides(jnd, t, s, fx, fy);
                    scene.push(vismatch_core::cast::to_f32_saturating(sc.contrast_jnd));
                    display.push(vismatch_core::cast::to_f32_saturating(di.contrast_jnd));
                }
                (scene, display)
            })
            .collect();
        let (scene_jnd, display_jnd) =
            rows.into_iter().fold((Vec::new(), Vec::new()), |mut acc, (s, d)| {
                acc.0.extend(s);
                acc.1.extend(d);
                acc
            });
        VisibilityMaps { width: w, height: h, scene_jnd, display_jnd, luminance: self.lum.to_vec() }
    }

    /// The report on each of `targets` (rectangles clipped to the picture; an empty one is
    /// reported as its nearest pixel).
    pub(crate) fn targets(&self, targets: &[NamedRect]) -> Vec<TargetReport> {
        let integral = Integral::new(self.lum, self.width, self.height);
        let jnd = JndCount::shared();
        targets
            .iter()
            .map(|t| {
                let [x, y, w, h] = t.rect;
                let x = x.min(self.width - 1);
                let y = y.min(self.height - 1);
                let w = w.clamp(1, self.width - x);
                let h = h.clamp(1, self.height - y);
                let rect = [x, y, w, h];
                let mean = integral.mean(x, y, x + w, y + h);
                let band = (w.min(h) / 2).max(2);
                let surround = integral.ring(rect, band);
                let (cx, cy) = (x as f64 + w as f64 / 2.0 - 0.5, y as f64 + h as f64 / 2.0 - 0.5);
                let (scene, display, veil) = self.sides(jnd, mean, surround, cx, cy);
                TargetReport {
                    name: t.name.clone(),
                    rect,
                    luminance: mean,
                    surround,
                    veil,
                    contrast_jnd: scene.contrast_jnd,
                    visible: Visible {
                        scene: scene.contrast_jnd >= 1.0,
                        display: display.contrast_jnd >= 1.0,
                    },
                    scene,
                    display,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_means_and_rings() {
        let (w, h) = (6, 4);
        let lum: Vec<f32> = (0..w * h).map(|i| if i % w >= 3 { 10.0 } else { 2.0 }).collect();
        let s = Integral::new(&lum, w, h);
        assert!((s.mean(0, 0, 3, 4) - 2.0).abs() < 1e-12, "left half");
        assert!((s.mean(0, 0, 6, 4) - 6.0).abs() < 1e-12, "all");
        assert!((s.around(0, 0, 1.0) - 2.0).abs() < 1e-12, "one pixel");
        // The ring around the right column block [3, 1, 3, 2] of width 1: rows 0 and 3 of
        // columns 2-5 and column 2 of rows 1-2: six tens and four twos.
        let ring = s.ring([3, 1, 3, 2], 1);
        assert!((ring - (6.0 * 10.0 + 4.0 * 2.0) / 10.0).abs() < 1e-12, "ring {ring}");
    }

    #[test]
    fn jnd_counts_are_small_differences_over_the_threshold() {
        let jnd = JndCount::shared();
        // A small difference counts as ΔL/ΔLt(L) (a hundredth of a threshold: a hundredth).
        for l in [1e-3, 0.1, 10.0, 1e4] {
            let th = vismatch_tvi::threshold(l);
            let n = jnd.between(l, l + 0.01 * th);
            assert!((n / 0.01 - 1.0).abs() < 0.02, "a hundredth of a threshold above {l}: {n}");
        }
        // In daylight, where ΔLt is nearly proportional to L, one threshold is about one JND.
        let n = jnd.between(1e3, 1e3 + vismatch_tvi::threshold(1e3));
        assert!((n - 1.0).abs() < 0.05, "one threshold at 1000 cd/m²: {n}");
        assert_eq!(jnd.between(5.0, 5.0), 0.0, "none");
        assert_eq!(jnd.between(0.0, f64::NAN), 0.0, "nothing from nothing");
    }

    #[test]
    fn foveal_values_interpolate_between_centres() {
        let v = [0.0, 10.0];
        assert_eq!(foveal_at(&v, 2, 1, (4, 1), 0.0, 0.0), 0.0, "left of the first centre");
        assert!((foveal_at(&v, 2, 1, (4, 1), 1.5, 0.0) - 5.0).abs() < 1e-12, "half way");
        assert_eq!(foveal_at(&v, 2, 1, (4, 1), 3.0, 0.0), 10.0, "right of the last");
    }
}
