//! False-colour pictures of a quantity on a log scale with a legend, as RADIANCE's `falsecolor
//! -log` draws them (the legend on the left, one band of colour per step, each labelled with
//! its lower value): the luminance map and the JND maps (docs/visibility.md).
//!
//! The legend's text is drawn from an 8×8 bitmap font (`font8x8`), so the maps need no font
//! file and no other tool.

use font8x8::UnicodeFonts;
use ndarray::Array3;
use vismatch_core::cast::floor_index;

/// A log scale: `decades` decades up to `10^top`, in `steps` bands, with a unit for the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct LogScale {
    /// log10 of the top of the scale.
    pub top: f64,
    /// Decades it spans.
    pub decades: f64,
    /// Bands of the legend.
    pub steps: usize,
    /// The legend's title ("cd/m2", "JND").
    pub unit: String,
}

impl LogScale {
    /// The scale for `values` (finite, positive ones): its top at the decade above the 99.9th
    /// percentile, `decades` below it.
    pub fn fitting(values: &[f32], decades: f64, unit: &str) -> Self {
        let mut v: Vec<f32> =
            values.iter().copied().filter(|x| x.is_finite() && *x > 0.0).collect();
        v.sort_by(f32::total_cmp);
        let high = v.get(v.len().saturating_sub(1 + v.len() / 1000)).copied().unwrap_or(1.0);
        let top = f64::from(high).log10().ceil();
        LogScale {
            top: if top.is_finite() { top } else { 0.0 },
            decades,
            steps: 8,
            unit: unit.to_string(),
        }
    }

    /// Where `v` lies on the scale, 0 (its bottom and below) to 1 (its top and above).
    pub fn position(&self, v: f64) -> f64 {
        if v.is_nan() || v <= 0.0 {
            return 0.0;
        }
        let t = (v.log10() - (self.top - self.decades)) / self.decades;
        if t.is_nan() {
            0.0
        } else {
            t.clamp(0.0, 1.0)
        }
    }
}

/// The palette, 0 to 1: dark blue through blue, cyan, green and yellow to red, as
/// `falsecolor`'s default spectrum runs (8-bit sRGB codes).
pub fn palette(t: f64) -> [u8; 3] {
    // Knots of the spectrum, low to high.
    const KNOTS: [[f64; 3]; 7] = [
        [0.10, 0.00, 0.35],
        [0.00, 0.10, 0.90],
        [0.00, 0.70, 1.00],
        [0.00, 0.85, 0.25],
        [0.85, 0.95, 0.00],
        [1.00, 0.55, 0.00],
        [0.90, 0.00, 0.00],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * (KNOTS.len() - 1) as f64;
    let i = vismatch_core::cast::floor_index(t).min(KNOTS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (KNOTS[i], KNOTS[i + 1]);
    [0, 1, 2].map(|c| {
        let v = (a[c] + (b[c] - a[c]) * f).clamp(0.0, 1.0) * 255.0 + 0.5;
        u8::try_from(vismatch_core::cast::floor_index(v)).unwrap_or(u8::MAX)
    })
}

/// Width of the legend, pixels (falsecolor's default `-lw 100`).
pub const LEGEND_WIDTH: usize = 100;
/// Smallest height of the legend, pixels: room for eight labelled bands.
pub const LEGEND_MIN_HEIGHT: usize = 160;

/// The false-colour picture of `values` (`width` × `height`, row-major) on `scale`, with the
/// legend on its left: 8-bit sRGB codes, shape (rows, columns, 3).
pub fn render(values: &[f32], width: usize, height: usize, scale: &LogScale) -> Array3<u8> {
    let rows = height.max(LEGEND_MIN_HEIGHT);
    let mut out = Array3::<u8>::zeros((rows, LEGEND_WIDTH + width, 3));
    for y in 0..height {
        for x in 0..width {
            let c = palette(scale.position(f64::from(values[y * width + x])));
            for (k, &v) in c.iter().enumerate() {
                out[[y, LEGEND_WIDTH + x, k]] = v;
            }
        }
    }
    // The legend: a title row, then the bands from the top of the scale down.
    let title = 12;
    let band = (rows - title) / scale.steps.max(1);
    draw_text(&mut out, 4, 2, &scale.unit, [255, 255, 255]);
    for i in 0..scale.steps {
        let k = scale.steps - 1 - i; // band k from the bottom
        let t = (k as f64 + 0.5) / scale.steps as f64;
        let c = palette(t);
        let y0 = title + i * band;
        for y in y0..(y0 + band).min(rows) {
            for x in 0..LEGEND_WIDTH - 4 {
                for (ch, &v) in c.iter().enumerate() {
                    out[[y, x, ch]] = v;
                }
            }
        }
        let low = scale.top - scale.decades + scale.decades * k as f64 / scale.steps as f64;
        let label = format_value(10f64.powf(low));
        // Dark text on the bright bands, light on the dark ones.
        let ink = if c.iter().map(|&v| u32::from(v)).sum::<u32>() > 380 {
            [0, 0, 0]
        } else {
            [255, 255, 255]
        };
        draw_text(&mut out, 4, y0 + band.saturating_sub(10), &label, ink);
    }
    out
}

/// A value as the legend prints it: three significant digits.
fn format_value(v: f64) -> String {
    if (0.01..10_000.0).contains(&v) {
        // Three significant digits: 4 decimals below 0.1, 3 below 1, ... none from 100 up.
        let k = floor_index(v.log10().floor() + 2.0); // 0 for 0.01-0.1, 5 for 1000-10000
        format!("{v:.*}", 4usize.saturating_sub(k))
    } else {
        format!("{v:.2e}")
    }
}

/// Draws `text` with the 8×8 font, top-left at (x, y), clipped to the picture.
fn draw_text(out: &mut Array3<u8>, x: usize, y: usize, text: &str, ink: [u8; 3]) {
    let (rows, cols, _) = out.dim();
    for (i, ch) in text.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else { continue };
        for (gy, bits) in glyph.iter().enumerate() {
            for gx in 0..8 {
                let (px, py) = (x + i * 8 + gx, y + gy);
                if bits & (1 << gx) != 0 && px < cols && py < rows {
                    for (k, &v) in ink.iter().enumerate() {
                        out[[py, px, k]] = v;
                    }
                }
            }
        }
    }
}

/// 8-bit sRGB codes as the linear values the PNG writer encodes back to the same codes.
pub fn to_linear(codes: &Array3<u8>) -> Array3<f32> {
    codes.mapv(|c| {
        let v = f64::from(c) / 255.0;
        let lin = if v <= 0.040_45 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) };
        vismatch_core::cast::to_f32(lin)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_positions_and_labels() {
        let s = LogScale { top: 3.0, decades: 4.0, steps: 8, unit: "cd/m2".into() };
        assert_eq!(s.position(1e3), 1.0, "top");
        assert_eq!(s.position(0.1), 0.0, "bottom");
        assert!((s.position(10.0) - 0.5).abs() < 1e-12, "middle");
        assert_eq!(s.position(0.0), 0.0, "zero");
        assert_eq!(s.position(f64::NAN), 0.0, "NaN");
        assert_eq!(format_value(0.316), "0.316", "three digits");
        assert_eq!(format_value(31.6), "31.6", "three digits");
        assert_eq!(format_value(3160.0), "3160", "no decimals");
        assert_eq!(format_value(1e5), "1.00e5", "large");
        let f = LogScale::fitting(&[0.5, 20.0, 900.0, f32::NAN], 4.0, "x");
        assert_eq!(f.top, 3.0, "the decade above the top");
    }

    #[test]
    fn the_picture_has_its_legend_and_its_colours() {
        let s = LogScale { top: 2.0, decades: 2.0, steps: 8, unit: "JND".into() };
        let values = vec![1.0f32, 100.0, 10.0, 0.0];
        let out = render(&values, 2, 2, &s);
        assert_eq!(out.dim(), (LEGEND_MIN_HEIGHT, LEGEND_WIDTH + 2, 3), "legend beside");
        let px = |x: usize, y: usize| [0, 1, 2].map(|k| out[[y, LEGEND_WIDTH + x, k]]);
        assert_eq!(px(0, 0), palette(0.0), "bottom of the scale");
        assert_eq!(px(1, 0), palette(1.0), "top");
        assert_eq!(px(0, 1), palette(0.5), "middle");
        assert_ne!(palette(0.0), palette(1.0), "a scale");
        let lin = to_linear(&out);
        let back = vismatch_io::srgb_encode(lin[[0, LEGEND_WIDTH + 1, 0]]) * 255.0;
        assert!((back - f32::from(px(1, 0)[0])).abs() < 0.01, "codes survive the writer");
    }
}
