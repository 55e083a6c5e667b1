//! The cost of the strict ceilings (issue 20): the histogram adjustment with and without
//! `FinalStep::Enforce` on realistic histograms, for both ceilings, and the JND-preserving
//! fallback's construction and per-pixel mapping. `examples/ceiling_cost.rs` prints the passes
//! and sweeps these take.
//!
//! `cargo bench -p vismatch-histogram --bench ceilings`

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use vismatch_histogram::{
    adjust, AdjustOptions, Ceiling, DisplayRange, FinalStep, HistogramSpec, JndPreserving,
};

#[path = "support/scenes.rs"]
mod scenes;

fn ceilings(c: &mut Criterion) {
    let display = DisplayRange::default();
    let ratio = vismatch_tvi::ceiling_ratio;
    let mut g = c.benchmark_group("final-step");
    g.sample_size(20);
    for (name, samples) in scenes::scenes() {
        let hist = scenes::histogram(&samples, &HistogramSpec::paper());
        for (ceiling_name, ceiling) in
            [("linear", Ceiling::Linear), ("human", Ceiling::Human(&ratio))]
        {
            for (step_name, final_step) in
                [("none", FinalStep::None), ("enforce", FinalStep::Enforce)]
            {
                let opts = AdjustOptions { final_step, ..AdjustOptions::paper(ceiling) };
                let id = BenchmarkId::new(format!("{ceiling_name}/{step_name}"), name);
                g.bench_with_input(id, &opts, |b, opts| {
                    b.iter(|| adjust(black_box(&hist), &display, opts).expect("adjusts"))
                });
            }
        }
    }
    g.finish();

    // Scenes that fit the display: the emergency-lit panel, a scotopic room, daylight.
    let fits = [
        ("panel", 0.1, [0.01, 1.0]),
        ("scotopic", 3e-5, [1e-6, 1e-4]),
        ("daylight", 300.0, [30.0, 3000.0]),
    ];
    let mut g = c.benchmark_group("jnd-preserving");
    g.sample_size(20);
    for (name, avg, range) in fits {
        g.bench_function(BenchmarkId::new("build", name), |b| {
            b.iter(|| JndPreserving::new(black_box(avg), range, &display, &ratio).expect("curve"))
        });
    }
    // Built over the whole world range of the pipeline, and only where a scene's luminances
    // need it (`JndPreserving::within`, the pipeline's 10⁴ margin around 0.3-30 cd/m²).
    let world = [1e-9, 1e10];
    for (name, needed) in [("whole-range", world), ("needed-range", [3e-5, 3e5])] {
        g.bench_function(BenchmarkId::new("build-office", name), |b| {
            b.iter(|| {
                JndPreserving::within(black_box(3.0), world, needed, &display, &ratio)
                    .expect("curve")
            })
        });
    }
    let (_, avg, range) = fits[0];
    let curve = JndPreserving::new(avg, range, &display, &ratio).expect("curve");
    let lum: Vec<f64> = (0..4096).map(|k| 0.01 * 100f64.powf(f64::from(k) / 4096.0)).collect();
    g.throughput(Throughput::Elements(lum.len() as u64));
    g.bench_function("map/panel", |b| {
        b.iter(|| lum.iter().map(|&l| curve.display_luminance(l)).sum::<f64>())
    });
    g.finish();
}

#[allow(missing_docs, reason = "criterion's macros generate undocumented items")]
mod group {
    use super::*;
    criterion_group!(benches, ceilings);
}
criterion_main!(group::benches);
