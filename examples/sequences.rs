//! The figures of `docs/sequences.md`: flicker under render noise and a blinking lamp, each
//! frame mapped on its own against the sequence's temporal adaptation, and the step response
//! of a light switched off and on (its plot, `docs/sequences-step.svg`).
//!
//! `cargo run --release --example sequences -- [DOC_DIR]` prints the Markdown tables on standard
//! output and writes the plot into DOC_DIR (default `docs`). The scenes are those of
//! `tests/sequence_scenes.rs`, which the tests in `tests/sequences.rs` hold to the same bounds.

#[path = "../tests/sequence_scenes.rs"]
mod sequence_scenes;

use plotters::prelude::*;
use sequence_scenes::*;
use vismatch::pipeline::temporal::TemporalModel;
use vismatch::pipeline::{Config, Effect};

/// Frames of each flicker run (two seconds at 30 frames a second).
const FRAMES: usize = 60;
/// The discrimination threshold of a tone curve's change, log10 units (Mantiuk, Daly &
/// Kerofsky 2008, display-adaptive tone mapping).
const THRESHOLD: f64 = 0.0043;

fn stats(v: &[f64]) -> (f64, f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let median = s.get(s.len() / 2).copied().unwrap_or(0.0);
    let max = s.last().copied().unwrap_or(0.0);
    let over = v.iter().filter(|&&x| x > THRESHOLD).count() as f64 / v.len().max(1) as f64;
    (median, max, over)
}

fn main() {
    let doc_dir = std::env::args().nth(1).unwrap_or_else(|| "docs".to_string());
    let config = Config::default();
    let model = TemporalModel::default();
    let fps = model.fps;

    // 1. Render noise: ±8% in 1° blocks, independent in every frame.
    let mut rng = Lcg::new(1);
    let noisy: Vec<_> = (0..FRAMES).map(|_| office(1.0, 0.0, 0.08, &mut rng)).collect();
    let own = map_frames(noisy.clone(), &config, None);
    let seq = map_frames(noisy, &config, Some(model));
    println!("<!-- NOISE START -->");
    println!(
        "| ±8% render noise, {FRAMES} frames | tone-curve change, first frame to second | \
         later frames: median | max | share over 0.0043 |"
    );
    println!("|---|---|---|---|---|");
    for (name, run) in [("each frame on its own", &own), ("`--sequence`", &seq)] {
        let changes = curve_changes(run);
        let (median, max, over) = stats(&changes[1..]);
        println!(
            "| {name} | {:.4} log10 | {median:.4} log10 | {max:.4} log10 | {:.0}% |",
            changes[0],
            over * 100.0
        );
    }
    println!("<!-- NOISE END -->");

    // 2. A lamp (2% of the view, 5 000 cd/m²) on and off every other frame: with the effects
    // off (the measurement) and with `auto` (the veil then flickers with the lamp).
    let mut rng = Lcg::new(2);
    let blinking: Vec<_> = (0..FRAMES)
        .map(|i| office(1.0, if i % 2 == 0 { 5000.0 } else { 0.0 }, 0.0, &mut rng))
        .collect();
    let off =
        Config { veil: Effect::Off, acuity: Effect::Off, color: Effect::Off, ..config.clone() };
    println!("<!-- LAMP START -->");
    println!(
        "| lamp blinking at {:.0} Hz, {FRAMES} frames | effects | the rest of the picture's change \
         a frame, mean code values: median | max | tone-curve change, median |",
        fps / 2.0
    );
    println!("|---|---|---|---|---|");
    for (effects, cfg) in [("off", &off), ("auto (the veil applies)", &config)] {
        let own = map_frames(blinking.clone(), cfg, None);
        let seq = map_frames(blinking.clone(), cfg, Some(model));
        for (name, run) in [("each frame on its own", &own), ("`--sequence`", &seq)] {
            // The sequence's first frames adapt to the blinking; the figures are of the rest.
            let pulse = pulse_outside_lamp(&run[10..]);
            let (median, max, _) = stats(&pulse);
            let (curve, _, _) = stats(&curve_changes(&run[10..]));
            println!("| {name} | {effects} | {median:.2} | {max:.2} | {curve:.4} log10 |");
        }
    }
    println!("<!-- LAMP END -->");

    // 3. Steps: the light switched off (everything ÷ 1000) after 10 frames, and on again.
    let steps: [(&str, f32, f32, usize); 2] =
        [("off (÷1000)", 1.0, 0.001, 90), ("on (×1000)", 0.001, 1.0, 60)];
    let mut curves = Vec::new();
    println!("<!-- STEP START -->");
    println!("| light switched | mean code before | steady state after | settled within 1 code value after | the model's adaptation level within 0.01 log10 after |");
    println!("|---|---|---|---|---|");
    for (name, from, to, n) in steps {
        let mut rng = Lcg::new(3);
        let frames: Vec<_> = (0..10 + n)
            .map(|i| office(if i < 10 { from } else { to }, 0.0, 0.0, &mut rng))
            .collect();
        let steady =
            mean_code(&map_frames(vec![frames[frames.len() - 1].clone()], &config, None)[0]);
        let run = map_frames(frames, &config, Some(model));
        let means: Vec<f64> = run.iter().map(mean_code).collect();
        let settle = settled_at(&means, steady, 10).map(|i| i - 10);
        let wall = 50.0;
        let la = model.frames_to_settle(wall * f64::from(from), wall * f64::from(to), 0.01);
        let fmt = |f: Option<usize>| {
            f.map_or("not within the run".to_string(), |f| {
                format!("{f} frames ({:.2} s)", f as f64 / fps)
            })
        };
        println!("| {name} | {:.1} | {steady:.1} | {} | {} |", means[9], fmt(settle), fmt(la));
        curves.push((name, means, steady));
    }
    println!("<!-- STEP END -->");
    plot(&format!("{doc_dir}/sequences-step.svg"), &curves, fps);
}

/// The step responses: mean code value against time, with each steady state dashed.
fn plot(path: &str, curves: &[(&str, Vec<f64>, f64)], fps: f64) {
    let root = SVGBackend::new(path, (760, 360)).into_drawing_area();
    root.fill(&WHITE).expect("background");
    let panels = root.split_evenly((1, curves.len()));
    for (area, (name, means, steady)) in panels.iter().zip(curves) {
        let t_max = (means.len() as f64 - 10.0) / fps;
        let mut chart = ChartBuilder::on(area)
            .caption(format!("light switched {name}"), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(-10.0 / fps..t_max, 0.0..255.0)
            .expect("axes");
        chart
            .configure_mesh()
            .x_desc("time after the switch, s")
            .y_desc("mean 8-bit code value")
            .draw()
            .expect("mesh");
        let pts = means.iter().enumerate().map(|(i, &m)| ((i as f64 - 10.0) / fps, m));
        chart.draw_series(LineSeries::new(pts, BLUE.stroke_width(2))).expect("response");
        let flat = [(-10.0 / fps, *steady), (t_max, *steady)];
        chart
            .draw_series(DashedLineSeries::new(flat, 4, 4, RED.stroke_width(1)))
            .expect("steady state");
    }
    root.present().expect("write the plot");
}
