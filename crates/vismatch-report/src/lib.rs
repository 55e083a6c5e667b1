//! The self-contained HTML report of a run (docs/report.md): the input and the output side by
//! side, the adaptation histogram with its ceiling and what the trimming cut, the tone curve
//! against the linear operator, each effect's decision and map, the view, the timings, and the
//! run's JSON report embedded, so that the page is also the record of the run.
//!
//! One file, nothing fetched: charts are inline SVG (plotters' SVG backend, which needs no font
//! files: text is left to the browser), pictures PNG `data:` URIs, the style inline, no script.

use base64::Engine;
use ndarray::{Array3, ArrayView3};
use plotters::prelude::*;
use vismatch_pipeline::falsecolor::{self, LogScale};
use vismatch_pipeline::insight::{EffectMaps, HistogramChart, Insight};
use vismatch_pipeline::{Mapping, Report};

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A chart could not be drawn.
    #[error("chart: {0}")]
    Chart(String),
    /// A picture could not be encoded.
    #[error("picture: {0}")]
    Picture(String),
}

/// Widest picture the page embeds, pixels (larger ones are box-filtered down).
pub const PREVIEW_WIDTH: usize = 720;

/// What the page is made of.
pub struct Page<'a> {
    /// The input's name.
    pub title: &'a str,
    /// The input at a plain exposure, display-relative linear values (sRGB-encoded here).
    pub input: ArrayView3<'a, f32>,
    /// The output, display-relative linear values.
    pub output: ArrayView3<'a, f32>,
    /// The run's report.
    pub report: &'a Report,
    /// The mapping the picture was mapped with.
    pub mapping: &'a Mapping,
    /// The histogram and the maps.
    pub insight: &'a Insight,
    /// The report as JSON (`--json`'s text).
    pub json: &'a str,
}

/// A plain exposure of raw picture values: each value × `scale` (cd/m² per raw unit over the
/// luminance shown as mid grey, 0.18), box-filtered to at most [`PREVIEW_WIDTH`] wide.
pub fn plain_exposure(pixels: ArrayView3<'_, f32>, scale: f64) -> Array3<f32> {
    let small = shrink(pixels);
    small.mapv(|v| vismatch_core::cast::to_f32_saturating(f64::from(v) * scale))
}

/// `pixels` box-filtered by a whole factor to at most [`PREVIEW_WIDTH`] wide.
pub fn shrink(pixels: ArrayView3<'_, f32>) -> Array3<f32> {
    let (h, w, _) = pixels.dim();
    let k = w.div_ceil(PREVIEW_WIDTH).max(1);
    let (sw, sh) = ((w / k).max(1), (h / k).max(1));
    Array3::from_shape_fn((sh, sw, 3), |(y, x, c)| {
        let mut sum = 0.0f64;
        let mut n = 0.0f64;
        for yy in y * k..((y + 1) * k).min(h) {
            for xx in x * k..((x + 1) * k).min(w) {
                let v = pixels[[yy, xx, c]];
                if v.is_finite() {
                    sum += f64::from(v);
                }
                n += 1.0;
            }
        }
        vismatch_core::cast::to_f32_saturating(sum / n.max(1.0))
    })
}

/// An f64 as the f32 a picture holds (saturating; 0 for NaN).
pub fn to_f32(v: f64) -> f32 {
    vismatch_core::cast::to_f32_saturating(v)
}

/// A PNG `data:` URI of display-relative linear values (sRGB-encoded, clipped).
pub fn png_uri(pixels: ArrayView3<'_, f32>) -> Result<String, ReportError> {
    let (h, w, _) = pixels.dim();
    let codes: Vec<u8> = pixels
        .iter()
        .map(|&v| {
            let c = f64::from(vismatch_io::srgb_encode(v)) * 255.0 + 0.5;
            u8::try_from(vismatch_core::cast::floor_index(c)).unwrap_or(u8::MAX)
        })
        .collect();
    png_uri_of_codes(&codes, w, h)
}

fn png_uri_of_codes(codes: &[u8], w: usize, h: usize) -> Result<String, ReportError> {
    use image::ImageEncoder;
    let bad = |e: String| ReportError::Picture(e);
    let (w32, h32) = (
        u32::try_from(w).map_err(|e| bad(e.to_string()))?,
        u32::try_from(h).map_err(|e| bad(e.to_string()))?,
    );
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(codes, w32, h32, image::ExtendedColorType::Rgb8)
        .map_err(|e| bad(e.to_string()))?;
    Ok(format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes)))
}

/// A map on the foveal grid in false colour with its legend, each cell `scale` pixels: 8-bit
/// sRGB codes.
pub fn map_picture(values: &[f64], (w, h): (usize, usize), scale: &LogScale) -> Array3<u8> {
    let k = (480 / w.max(1)).clamp(1, 16);
    let (bw, bh) = (w * k, h * k);
    let big: Vec<f32> = (0..bw * bh)
        .map(|i| vismatch_core::cast::to_f32_saturating(values[(i / bw / k) * w + (i % bw) / k]))
        .collect();
    falsecolor::render(&big, bw, bh, scale)
}

/// The maps an effect report shows: (file stem, title, values, scale).
pub fn maps(m: &EffectMaps) -> Vec<(&'static str, String, Vec<f64>, LogScale)> {
    let f32s = |v: &[f64]| {
        v.iter().map(|&x| vismatch_core::cast::to_f32_saturating(x)).collect::<Vec<f32>>()
    };
    let mut out = vec![(
        "adaptation",
        "Adaptation luminance (veil included), cd/m²".to_string(),
        m.adaptation.clone(),
        LogScale::fitting(&f32s(&m.adaptation), 4.0, "cd/m2"),
    )];
    if let Some(v) = &m.veil {
        out.push((
            "veil",
            "Veiling luminance, cd/m² (eq 9)".to_string(),
            v.clone(),
            LogScale::fitting(&f32s(v), 3.0, "cd/m2"),
        ));
    }
    out.push((
        "acuity",
        "Acuity at the adaptation, cycles/° (eq 15)".to_string(),
        m.acuity.clone(),
        LogScale { top: 2.0, decades: 2.0, steps: 8, unit: "c/deg".to_string() },
    ));
    out.push((
        "colour",
        "Share of colour kept (the mesopic ramp, §5.2)".to_string(),
        m.colour.iter().map(|&c| c.max(1e-3)).collect(),
        LogScale { top: 0.0, decades: 2.0, steps: 8, unit: "share".to_string() },
    ));
    out
}

/// The histogram chart: the counts as sampled, as trimmed, and the ceiling, on log10 cd/m².
pub fn histogram_svg(h: &HistogramChart) -> Result<String, ReportError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(chart)?;
        let xs: Vec<f64> = h.centres.iter().map(|c| c.log10()).collect();
        let (x0, x1) = (xs.first().copied().unwrap_or(0.0), xs.last().copied().unwrap_or(1.0));
        let pad = ((x1 - x0) / h.centres.len().max(1) as f64).max(1e-3);
        let top = h
            .counts
            .iter()
            .chain(h.ceiling.iter().flatten())
            .copied()
            .filter(|v| v.is_finite())
            .fold(1.0f64, f64::max)
            * 1.05;
        let top = top.min(h.counts.iter().copied().fold(1.0, f64::max) * 3.0);
        let mut c = ChartBuilder::on(&root)
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(x0 - pad..x1 + pad, 0.0..top)
            .map_err(chart)?;
        c.configure_mesh()
            .x_desc("log10 adaptation luminance, cd/m²")
            .y_desc("samples")
            .draw()
            .map_err(chart)?;
        let half = pad * 0.45;
        let bars = |counts: &[f64], color: RGBColor| {
            xs.iter()
                .zip(counts.iter())
                .map(move |(&x, &n)| {
                    Rectangle::new([(x - half, 0.0), (x + half, n)], color.filled())
                })
                .collect::<Vec<_>>()
        };
        c.draw_series(bars(&h.counts, RGBColor(230, 160, 160)))
            .map_err(chart)?
            .label("cut by the ceiling")
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 5), (x + 10, y + 5)], RGBColor(230, 160, 160).filled())
            });
        c.draw_series(bars(&h.trimmed, RGBColor(70, 110, 200)))
            .map_err(chart)?
            .label("counts the tone curve uses")
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 5), (x + 10, y + 5)], RGBColor(70, 110, 200).filled())
            });
        if let Some(ceiling) = &h.ceiling {
            let pts = xs.iter().zip(ceiling).map(|(&x, &v)| (x, v.min(top)));
            c.draw_series(LineSeries::new(pts, BLACK.stroke_width(2)))
                .map_err(chart)?
                .label("the ceiling")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 12, y)], BLACK.stroke_width(2)));
        }
        finish(&mut c)?;
        root.present().map_err(chart)?;
    }
    Ok(svg)
}

/// The tone curve against the linear operator (the log-average at the display's log middle),
/// log10 cd/m² both ways.
pub fn curve_svg(
    h: &HistogramChart,
    mapping: &Mapping,
    display: (f64, f64),
) -> Result<String, ReportError> {
    let (ld_min, ld_max) = display;
    let (lo, hi) =
        (h.centres.first().copied().unwrap_or(1e-3), h.centres.last().copied().unwrap_or(1e3));
    let (x0, x1) = (lo.log10() - 0.5, hi.log10() + 0.5);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(chart)?;
        let (y0, y1) = (ld_min.log10() - 0.2, ld_max.log10() + 0.2);
        let mut c = ChartBuilder::on(&root)
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(chart)?;
        c.configure_mesh()
            .x_desc("log10 world luminance, cd/m²")
            .y_desc("log10 display luminance, cd/m²")
            .draw()
            .map_err(chart)?;
        let n = 200;
        let xs: Vec<f64> = (0..=n).map(|i| x0 + (x1 - x0) * f64::from(i) / f64::from(n)).collect();
        let curve = xs
            .iter()
            .map(|&x| (x, mapping.display_luminance(10f64.powf(x)).max(ld_min * 0.5).log10()));
        c.draw_series(LineSeries::new(curve, RGBColor(70, 110, 200).stroke_width(3)))
            .map_err(chart)?
            .label("the mapping")
            .legend(|(x, y)| {
                PathElement::new([(x, y), (x + 12, y)], RGBColor(70, 110, 200).stroke_width(3))
            });
        if let Some(avg) = h.log_average {
            let k = (ld_min * ld_max).sqrt() / avg;
            let lin = xs.iter().map(|&x| (x, (10f64.powf(x) * k).clamp(ld_min, ld_max).log10()));
            c.draw_series(DashedLineSeries::new(
                lin,
                6,
                4,
                RGBColor(120, 120, 120).stroke_width(2),
            ))
            .map_err(chart)?
            .label("the linear operator")
            .legend(|(x, y)| {
                PathElement::new([(x, y), (x + 12, y)], RGBColor(120, 120, 120).stroke_width(2))
            });
        }
        finish(&mut c)?;
        root.present().map_err(chart)?;
    }
    Ok(svg)
}

/// Every chart's legend, the same look on each.
fn finish<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    c: &mut ChartContext<'a, DB, CT>,
) -> Result<(), ReportError> {
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(chart)
}

fn chart<E: std::fmt::Display>(e: E) -> ReportError {
    ReportError::Chart(e.to_string())
}

/// `text` safe inside HTML.
fn esc(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em auto;max-width:1500px;color:#222}\
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}\
.pair{display:flex;gap:1em;flex-wrap:wrap}.pair figure{margin:0}figcaption{font-size:.9em;color:#555}\
img{max-width:100%}img.map{image-rendering:pixelated}table{border-collapse:collapse}\
td,th{border:1px solid #ccc;padding:.2em .6em;text-align:left}code{font-size:.9em}\
.effect{margin:1em 0}.reason{font-size:.92em}";

/// The page.
pub fn html(page: &Page<'_>) -> Result<String, ReportError> {
    let r = page.report;
    let mut out = String::new();
    let push = |out: &mut String, s: &str| out.push_str(s);
    push(&mut out, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    push(
        &mut out,
        &format!("<title>vismatch: {}</title><style>{STYLE}</style></head><body>", esc(page.title)),
    );
    push(&mut out, &format!("<h1>vismatch: {}</h1>", esc(page.title)));
    let i = &r.input;
    push(
        &mut out,
        &format!(
            "<p>{}×{} {} picture, {} view {:.1}°×{:.1}°, foveal grid {}×{}; display {} cd/m², {}:1.</p>",
            i.width, i.height, esc(i.format), esc(i.projection), i.fov_deg[0], i.fov_deg[1],
            r.fovea.width, r.fovea.height, r.display.max, r.display.range
        ),
    );
    push(&mut out, "<div class=\"pair\">");
    for (caption, pixels) in
        [("The input at a plain exposure", page.input), ("The output", page.output)]
    {
        push(&mut out, &format!("<figure><img alt=\"{caption}\" src=\"{}\"><figcaption>{caption}</figcaption></figure>", png_uri(pixels)?));
    }
    push(&mut out, "</div>");
    push(&mut out, "<h2>What was decided, and why</h2><ul>");
    for line in r.explain() {
        push(&mut out, &format!("<li>{}</li>", esc(&line)));
    }
    push(&mut out, "</ul>");
    if let Some(h) = &page.insight.histogram {
        push(&mut out, "<h2>The adaptation histogram and its ceiling</h2>");
        push(
            &mut out,
            &format!("<figure class=\"chart\" id=\"histogram\">{}</figure>", histogram_svg(h)?),
        );
        push(&mut out, "<h2>The tone curve</h2>");
        let d = (r.display.max / r.display.range, r.display.max);
        push(
            &mut out,
            &format!(
                "<figure class=\"chart\" id=\"curve\">{}</figure>",
                curve_svg(h, page.mapping, d)?
            ),
        );
    }
    push(&mut out, "<h2>The effects</h2>");
    let e = &r.effects;
    for (name, d) in [("Veil", &e.veil), ("Acuity", &e.acuity), ("Colour", &e.color)] {
        push(
            &mut out,
            &format!(
                "<div class=\"effect\"><b>{name}</b>: {} <span class=\"reason\">({})</span></div>",
                if d.applied { "applied" } else { "not applied" },
                esc(&d.reason)
            ),
        );
    }
    let m = &page.insight.maps;
    push(&mut out, "<div class=\"pair\">");
    for (stem, title, values, scale) in maps(m) {
        let pic = map_picture(&values, (m.width, m.height), &scale);
        let (h, w, _) = pic.dim();
        let uri = png_uri_of_codes(pic.as_standard_layout().as_slice().unwrap_or(&[]), w, h)?;
        push(&mut out, &format!("<figure><img class=\"map\" id=\"map-{stem}\" alt=\"{}\" src=\"{uri}\"><figcaption>{}</figcaption></figure>", esc(&title), esc(&title)));
    }
    push(&mut out, "</div>");
    push(&mut out, "<h2>Stage timings</h2><table><tr><th>stage</th><th>ms</th></tr>");
    let t = &r.timings_ms;
    for (name, v) in [
        ("read", t.read),
        ("census", t.census),
        ("fovea", t.fovea),
        ("analysis", t.analysis),
        ("veil", t.veil),
        ("acuity", t.acuity),
        ("colour", t.color),
        ("histogram", t.histogram),
        ("map", t.map),
        ("write", t.write),
        ("total", t.total),
    ] {
        if let Some(v) = v {
            push(&mut out, &format!("<tr><td>{name}</td><td>{v:.1}</td></tr>"));
        }
    }
    push(&mut out, "</table>");
    push(&mut out, "<h2>The record</h2><p>The run's JSON report is embedded in this page (<code>script#report</code>).</p>");
    // `</` would end the script element: JSON allows `<\/`.
    let json = page.json.replace("</", "<\\/");
    push(&mut out, &format!("<script type=\"application/json\" id=\"report\">{json}</script>"));
    push(&mut out, "</body></html>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shrinking_and_escaping() {
        let p = Array3::<f32>::from_elem((10, 2000, 3), 0.5);
        let s = shrink(p.view());
        assert_eq!(s.dim(), (3, 666, 3), "a factor of 3");
        assert!((s[[0, 0, 0]] - 0.5).abs() < 1e-6, "a mean");
        assert_eq!(esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;", "escaped");
        let uri = png_uri(Array3::<f32>::zeros((2, 2, 3)).view()).expect("a PNG");
        assert!(uri.starts_with("data:image/png;base64,iVBORw0KGgo"), "{uri}");
    }
}
