//! Criterion benches of the accuracy knobs that trade time for error (issue 7), each swept
//! over its variants: the veil sum (every pair against grouping at several opening ratios) on
//! a 180° fisheye and a 360°×180° panorama grid; the foveal grid spacing (1°, ½°, ¼°: the
//! foveal averages and the veil on them, for a 60° view of 2048 × 1536); the histogram bins
//! (50, 100, 1000) and the convergence tolerance (2.5% against 0.1%) of the adjustment; and the
//! per-pixel mapping (exact against the table) on 4096 × 3072 luminances. The veil weights
//! (eq 9 against eq 10) are in benches/human.rs, the acuity filters too. The errors that go
//! with these times are in docs/accuracy-vs-time.md. `cargo bench --bench knobs`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use vismatch::glare::{veil_with, VeilParams, VeilSum};
use vismatch::histogram::{
    adjust, AdjustOptions, Adjustment, Ceiling, DisplayRange, HistogramSpec, LogHistogram,
};
use vismatch::pipeline::fovea::{foveal_size_at, sample_geometry, FoveaRule, FovealImage};
use vismatch::pipeline::{lut::PixelScale, Mapping, View, ViewOptions};

/// Directions of a `w`×`h` foveal grid over `view`, and a textured field with bright patches.
fn grid(view: &str, w: usize, h: usize) -> (Vec<Option<glam::DVec3>>, Vec<[f32; 3]>) {
    let o = ViewOptions::parse(view).expect("view");
    let v = View::resolve(&o, None, None, w, h, 1.0).expect("valid").expect("given");
    let (dirs, _) = sample_geometry(&v, w, h);
    let colors = (0..w * h)
        .map(|k| {
            let l = if k % 997 == 5 { 5e4 } else { 10.0 + (k % 13) as f32 };
            [l, l * 0.9, l * 0.8]
        })
        .collect();
    (dirs, colors)
}

fn knobs(c: &mut Criterion) {
    let mut g = c.benchmark_group("veil-sum");
    g.sample_size(10);
    let grids = [
        ("fisheye-180x180", grid("-vta -vh 180 -vv 180", 180, 180)),
        ("equirect-360x180", panorama()),
    ];
    for (name, (dirs, colors)) in &grids {
        for opening in [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3] {
            if opening == 0.0 && name.starts_with("equirect") {
                continue; // 4.2e9 pairs, seconds per iteration: timed by the glare crate's timing test
            }
            let sum = if opening > 0.0 { VeilSum::Tree { opening } } else { VeilSum::Direct };
            g.bench_with_input(BenchmarkId::new(*name, opening), &sum, |b, &s| {
                b.iter(|| veil_with(black_box(dirs), colors, &VeilParams::PAPER, s).expect("veil"))
            });
        }
    }
    g.finish();

    // The foveal grid: averaging a 2048×1536 picture into 1°, ½° or ¼° samples, and the veil
    // on them at the default grouping.
    let (w, h) = (2048, 1536);
    let o = ViewOptions::parse("-vtv -vh 60 -vv 46.8").expect("view");
    let view = View::resolve(&o, None, None, w, h, 1.0).expect("valid").expect("given");
    let picture = ndarray::Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        let lamp = (x / 64 + y / 64) % 37 == 0;
        let l = if lamp { 300.0 } else { 0.05 + (x as f32 / w as f32) * (1.0 + (y % 7) as f32) };
        l * [1.0, 0.9, 0.8][c]
    });
    let coef = [0.2651 * 179.0, 0.6701 * 179.0, 0.0648 * 179.0];
    let opening = vismatch::pipeline::DEFAULT_VEIL_OPENING;
    let mut g = c.benchmark_group("foveal-grid");
    g.sample_size(10);
    for deg in [1.0, 0.5, 0.25] {
        let size = foveal_size_at(&view, w, h, FoveaRule::Paper, deg);
        g.bench_with_input(BenchmarkId::new("fovea+veil", deg), &size, |b, &size| {
            b.iter(|| {
                let f = FovealImage::new(black_box(picture.view()), &view, size, coef);
                veil_with(&f.direction, &f.colors(), &VeilParams::PAPER, VeilSum::Tree { opening })
                    .expect("veil")
            })
        });
    }
    g.finish();

    // The histogram adjustment: bins and tolerance, on 2000 samples over six decades.
    let samples: Vec<f64> = (0..2000).map(|k| 1e-2 * 1e6f64.powf(f64::from(k) / 2000.0)).collect();
    let display = DisplayRange::new(100.0, 100.0).expect("display");
    let tvi = vismatch::tvi::ceiling_ratio;
    let mut g = c.benchmark_group("histogram");
    for bins in [50, 100, 1000] {
        let spec = HistogramSpec { bins, ..HistogramSpec::paper() };
        g.bench_with_input(BenchmarkId::new("bins", bins), &spec, |b, spec| {
            b.iter(|| {
                let hist = LogHistogram::from_samples(black_box(&samples), spec).expect("hist");
                adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&tvi))).expect("adj")
            })
        });
    }
    let hist = LogHistogram::from_samples(&samples, &HistogramSpec::paper()).expect("hist");
    for tolerance in [0.025, 0.001] {
        let options = AdjustOptions { tolerance, ..AdjustOptions::paper(Ceiling::Human(&tvi)) };
        g.bench_with_input(BenchmarkId::new("tolerance", tolerance), &options, |b, o| {
            b.iter(|| adjust(black_box(&hist), &display, o).expect("adjust"))
        });
    }
    g.finish();

    // The per-pixel multiplier: exact against the table, over a spread of luminances.
    let lum: Vec<f32> =
        (0..4096 * 3072).map(|k| 1e-2 * 1e6f32.powf((k % 10007) as f32 / 10007.0)).collect();
    let curve = match adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&tvi)))
        .expect("adjust")
    {
        Adjustment::Compressed { curve, .. } => curve,
        other => panic!("needs compression: {other:?}"),
    };
    let mapping = Mapping::Histogram(curve);
    let mut g = c.benchmark_group("pixel-multiplier");
    g.sample_size(10);
    g.throughput(Throughput::Elements(lum.len() as u64));
    for exact in [true, false] {
        let scale = PixelScale::new(&mapping, &display, 179.0, exact);
        let label = if exact { "exact" } else { "table" };
        g.bench_with_input(BenchmarkId::from_parameter(label), &scale, |b, s| {
            b.iter(|| black_box(&lum).iter().map(|&l| s.get(l)).sum::<f32>())
        });
    }
    g.finish();
}

/// A 360°×180° equirectangular grid, one sample per degree.
fn panorama() -> (Vec<Option<glam::DVec3>>, Vec<[f32; 3]>) {
    let mut dirs = Vec::new();
    for j in 0..180 {
        for i in 0..360 {
            let lat = (90.0 - (f64::from(j) + 0.5)).to_radians();
            let lon = ((f64::from(i) + 0.5) - 180.0).to_radians();
            dirs.push(Some(glam::DVec3::new(
                lat.cos() * lon.sin(),
                lat.sin(),
                lat.cos() * lon.cos(),
            )));
        }
    }
    let colors = (0..dirs.len())
        .map(|k| {
            let l = if k % 997 == 5 { 5e4 } else { 10.0 + (k % 13) as f32 };
            [l, l * 0.9, l * 0.8]
        })
        .collect();
    (dirs, colors)
}

mod group {
    use super::*;
    criterion_group!(benches, knobs);
}
criterion_main!(group::benches);
