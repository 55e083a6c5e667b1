//! What the strict ceilings (issue 20) cost and change, on realistic histograms: for each
//! scene, rule and ceiling, the trimming loop's passes, `FinalStep::Enforce`'s sweeps, the time
//! of one adjustment without and with it, and the worst ratio of the curve's slope to its
//! bound over nine points in every bin (above 1: the curve is steeper than its ceiling there).
//! Then the `JndPreserving` fallback's table sizes and build time.
//!
//! `cargo run --release -p vismatch-histogram --example ceiling_cost`

use std::time::Instant;

use vismatch_histogram::{
    adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, FinalStep, HistogramSpec,
    JndPreserving, ToneCurve,
};

#[path = "../benches/support/scenes.rs"]
mod scenes;

/// Mean time of `f` over enough calls to take about 20 ms, µs.
fn time<T>(mut f: impl FnMut() -> T) -> f64 {
    let start = Instant::now();
    let mut calls = 0u32;
    while calls < 3 || start.elapsed().as_secs_f64() < 0.02 {
        std::hint::black_box(f());
        calls += 1;
    }
    start.elapsed().as_secs_f64() * 1e6 / f64::from(calls)
}

/// The largest slope/bound over nine points in each bin.
fn worst(curve: &ToneCurve, human: bool) -> f64 {
    let w = curve.bin_width();
    let mut worst = 0.0f64;
    for i in 0..curve.bins() {
        for k in 0..9 {
            let lw = (curve.bin_center(i) + (f64::from(k) / 8.0 - 0.5) * w).exp();
            let ld = curve.display_luminance(lw);
            let bound = if human { vismatch_tvi::ceiling_ratio(ld, lw) } else { ld / lw };
            worst = worst.max(curve.slope(lw) / bound);
        }
    }
    worst
}

/// Passes, sweeps and worst slope/bound of an adjustment, as table cells.
fn describe(a: &Adjustment, human: bool) -> (usize, usize, String) {
    match a {
        Adjustment::Compressed { curve, iterations, .. } => {
            (*iterations, curve.convergence().final_sweeps, format!("{:.3}", worst(curve, human)))
        }
        Adjustment::NoCompressionNeeded { iterations } => (*iterations, 0, "no compression".into()),
    }
}

fn main() {
    let display = DisplayRange::default();
    let ratio = vismatch_tvi::ceiling_ratio;
    println!("| scene | rule | ceiling | passes | sweeps | µs: none → enforce | worst slope/bound: none → enforce |");
    println!("|---|---|---|---|---|---|---|");
    for (name, samples) in scenes::scenes() {
        for (rule, spec) in [("paper", HistogramSpec::paper()), ("pcond", HistogramSpec::pcond())] {
            let hist = scenes::histogram(&samples, &spec);
            for (ceiling_name, ceiling) in
                [("linear", Ceiling::Linear), ("human", Ceiling::Human(&ratio))]
            {
                let human = ceiling_name == "human";
                let base = if rule == "paper" {
                    AdjustOptions::paper(ceiling)
                } else {
                    AdjustOptions::pcond(ceiling)
                };
                let strict = AdjustOptions { final_step: FinalStep::Enforce, ..base };
                let run = |o: &AdjustOptions<'_>| adjust(&hist, &display, o).expect("adjusts");
                let (t0, t1) = (time(|| run(&base)), time(|| run(&strict)));
                let (passes, _, w0) = describe(&run(&base), human);
                let (_, sweeps, w1) = describe(&run(&strict), human);
                println!(
                    "| {name} | {rule} | {ceiling_name} | {passes} | {sweeps} | {t0:.0} → {t1:.0} | {w0} → {w1} |"
                );
            }
        }
    }
    println!();
    println!("| fallback scene | world range, cd/m² | pieces (world, display) | build, µs | map, ns/pixel |");
    println!("|---|---|---|---|---|");
    for (name, avg, range) in [
        ("panel", 0.1, [0.01, 1.0]),
        ("scotopic", 3e-5, [1e-6, 1e-4]),
        ("daylight", 300.0, [30.0, 3000.0]),
        ("1e-4..1e4", 1.0, [1e-4, 1e4]),
    ] {
        let build = || JndPreserving::new(avg, range, &display, &ratio).expect("curve");
        let curve = build();
        let t = time(build);
        let lum: Vec<f64> = (0..4096)
            .map(|k| range[0] * (range[1] / range[0]).powf(f64::from(k) / 4096.0))
            .collect();
        let map = time(|| lum.iter().map(|&l| curve.display_luminance(l)).sum::<f64>()) * 1e3
            / lum.len() as f64;
        let [w, d] = curve.pieces();
        println!("| {name} | {:e}..{:e} | {w}, {d} | {t:.0} | {map:.0} |", range[0], range[1]);
    }
}
