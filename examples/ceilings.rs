//! How far each mapping runs above its contrast ceiling, per scene and rule (docs/ceilings.md).
//!
//! ```sh
//! cargo run --release --example ceilings -- OUT.svg NAME=PICTURE.hdr...
//! ```
//!
//! For every picture, with the effects off (so the ceiling is the only thing shaping the
//! curve), the operator runs under the human ceiling with `--ceiling-rule paper` (the
//! published algorithm: the trimming's stopping tolerance, Ward's factor as the fallback) and
//! `strict` (the default). For each interval between neighbouring bin centres it takes the
//! largest ratio of the mapping's slope dLd/dLw to the JND bound ΔLt(Ld)/ΔLt(Lw) (Table 1) at
//! 32 points inside, and counts the pixels whose world luminance falls in intervals where the
//! ratio exceeds 1.1 and 2. It prints one markdown table row per scene and rule, and draws the
//! first picture's two curves and their ratios to the bound into OUT.svg.
//! `tests/scenes/update-ceilings-doc.sh` runs it on the project's dim scenes.

use plotters::prelude::*;
use std::path::Path;
use std::process::ExitCode;
use vismatch::io::{read_picture, HdrPicture, Limits};
use vismatch::pipeline::{
    census, luminance_coefficients, run, CeilingRule, Config, Effect, Rendered, RunOptions, Target,
};

/// Probes per interval between bin centres.
const PROBES: usize = 32;

/// One scene under one rule.
struct Row {
    operator: String,
    over_10: f64,
    over_2x: f64,
    worst: f64,
    /// (log10 Lw, log10 Ld, slope ÷ bound) along the histogram range.
    curve: Vec<(f64, f64, f64)>,
}

fn config(rule: CeilingRule) -> Config {
    Config {
        veil: Effect::Off,
        acuity: Effect::Off,
        color: Effect::Off,
        ceiling_rule: Some(rule),
        ..Config::default()
    }
}

/// The mapping's slope over the JND bound at `lw` (0 where the slope is 0).
fn ratio(r: &Rendered, lw: f64) -> f64 {
    let ld = r.mapping.display_luminance(lw);
    let s = r.mapping.slope(lw);
    if s > 0.0 {
        s / vismatch::tvi::ceiling_ratio(ld, lw)
    } else {
        0.0
    }
}

fn measure(pic: &HdrPicture, rule: CeilingRule) -> Result<Row, String> {
    let config = config(rule);
    let lum = census::luminances(pic.pixels.view(), luminance_coefficients(&pic.info, &config));
    let r = run(pic.clone(), &config, Target::Srgb, RunOptions::default())
        .map_err(|e| e.to_string())?;
    let centres: Vec<f64> = r.report.mapping.iter().map(|[lw, _]| *lw).collect();
    // The worst ratio in each interval between neighbouring bin centres.
    let worst: Vec<f64> = centres
        .windows(2)
        .map(|w| {
            (0..=PROBES)
                .map(|k| {
                    let t = k as f64 / PROBES as f64;
                    ratio(&r, (w[0].ln() + t * (w[1] / w[0]).ln()).exp())
                })
                .fold(0.0, f64::max)
        })
        .collect();
    let (mut n10, mut n2, mut n, mut top) = (0usize, 0usize, 0usize, 0.0f64);
    for &l in &lum {
        let l = f64::from(l);
        let Some(i) = centres.windows(2).position(|w| l >= w[0] && l < w[1]) else { continue };
        n += 1;
        n10 += usize::from(worst[i] > 1.1);
        n2 += usize::from(worst[i] > 2.0);
        top = top.max(worst[i]);
    }
    let share = |k: usize| 100.0 * k as f64 / n.max(1) as f64;
    let [lo, hi] = r.report.contrast.histogram_range;
    let curve = (0..=400)
        .map(|k| {
            let lw = (lo.ln() + k as f64 / 400.0 * (hi / lo).ln()).exp();
            (lw.log10(), r.mapping.display_luminance(lw).log10(), ratio(&r, lw))
        })
        .collect();
    Ok(Row {
        operator: r.report.contrast.operator.name().to_string(),
        over_10: share(n10),
        over_2x: share(n2),
        worst: top,
        curve,
    })
}

/// The two rules' curves (log Ld against log Lw) and their slope-to-bound ratios.
fn plot(out: &Path, name: &str, rows: &[(CeilingRule, Row)]) -> Result<(), String> {
    let root = SVGBackend::new(out, (900, 380)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (left, right) = root.split_horizontally(450);
    let xs = rows.iter().flat_map(|(_, r)| r.curve.iter().map(|p| p.0));
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let colour = |rule: CeilingRule| if rule == CeilingRule::Strict { BLUE } else { RED };
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let mut c = ChartBuilder::on(&left)
        .caption(format!("{name}: tone curve"), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(x0..x1, 0.0f64..2.05)
        .map_err(err)?;
    c.configure_mesh()
        .x_desc("log10 world cd/m²")
        .y_desc("log10 display cd/m²")
        .draw()
        .map_err(err)?;
    for (rule, r) in rows {
        c.draw_series(LineSeries::new(r.curve.iter().map(|p| (p.0, p.1)), colour(*rule)))
            .map_err(err)?
            .label(format!("--ceiling-rule {}", rule.name()))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour(*rule)));
    }
    c.configure_series_labels().border_style(BLACK).draw().map_err(err)?;
    let top = rows.iter().flat_map(|(_, r)| r.curve.iter().map(|p| p.2)).fold(1.5, f64::max);
    let mut c = ChartBuilder::on(&right)
        .caption("slope ÷ JND bound ΔLt(Ld)/ΔLt(Lw)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(x0..x1, 0.0f64..top * 1.05)
        .map_err(err)?;
    c.configure_mesh().x_desc("log10 world cd/m²").y_desc("ratio").draw().map_err(err)?;
    c.draw_series(LineSeries::new([(x0, 1.0), (x1, 1.0)], BLACK.mix(0.6))).map_err(err)?;
    for (rule, r) in rows {
        c.draw_series(LineSeries::new(r.curve.iter().map(|p| (p.0, p.2)), colour(*rule)))
            .map_err(err)?;
    }
    root.present().map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((svg, scenes)) = args.split_first().filter(|(_, s)| !s.is_empty()) else {
        eprintln!("usage: ceilings OUT.svg NAME=PICTURE.hdr...");
        return ExitCode::from(1);
    };
    println!("| scene | rule | operator | pixels where the slope exceeds the JND ceiling by > 10% | by > 2× | worst |");
    println!("|---|---|---|---|---|---|");
    for (k, scene) in scenes.iter().enumerate() {
        let (name, path) = scene.split_once('=').unwrap_or((scene, scene));
        let pic = match read_picture(Path::new(path), &Limits::default()) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("ceilings: {path}: {e}");
                return ExitCode::from(2);
            }
        };
        let mut rows = Vec::new();
        for rule in [CeilingRule::Paper, CeilingRule::Strict] {
            match measure(&pic, rule) {
                Ok(row) => {
                    println!(
                        "| {name} | {} | {} | {:.0}% | {:.0}% | {:.3}× |",
                        rule.name(),
                        row.operator,
                        row.over_10,
                        row.over_2x,
                        row.worst
                    );
                    rows.push((rule, row));
                }
                Err(e) => {
                    eprintln!("ceilings: {path}: {e}");
                    return ExitCode::from(2);
                }
            }
        }
        if k == 0 {
            if let Err(e) = plot(Path::new(svg), name, &rows) {
                eprintln!("ceilings: {svg}: {e}");
                return ExitCode::from(3);
            }
        }
    }
    ExitCode::SUCCESS
}
