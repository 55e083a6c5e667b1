//! Criterion benches of the human-vision stages, each alone: the veil for
//! both weights on grids up to a 180° fisheye (180×180 samples), the
//! acuity pyramid and per-pixel filter, the paper's mip-map against the exact spatially
//! varying Gaussian (`acuity-filter-*`, by adaptation luminance), and the mesopic colour pass.
//! `cargo bench --bench human -- veil`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ndarray::Array3;
use std::hint::black_box;
use vismatch::acuity::{blur_to_acuity, blur_to_acuity_using, AcuityFilter, LevelRule, Pyramid};
use vismatch::color::{apply_mesopic, rgb_to_xyz, Mesopic, Primaries};
use vismatch::glare::{veil, VeilParams, VeilWeight};
use vismatch::pipeline::{fovea::sample_geometry, View, ViewOptions};

fn grid(view: &str, n: usize) -> (Vec<Option<glam::DVec3>>, Vec<[f32; 3]>) {
    let o = ViewOptions::parse(view).expect("view");
    let v = View::resolve(&o, None, None, n, n, 1.0).expect("valid").expect("given");
    let (dirs, _) = sample_geometry(&v, n, n);
    // A bright source in one corner of an otherwise textured field.
    let colors = (0..n * n)
        .map(|k| {
            let l = if k % n < n / 8 && k / n < n / 8 { 5000.0 } else { 10.0 + (k % 7) as f32 };
            [l, l * 0.9, l * 0.8]
        })
        .collect();
    (dirs, colors)
}

fn picture(w: usize, h: usize) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        let v = if (x / 3 + y / 3) % 2 == 0 { 0.02 } else { 0.005 };
        v * [1.0, 0.8, 0.6][c]
    })
}

fn human(c: &mut Criterion) {
    let mut g = c.benchmark_group("veil");
    g.sample_size(10);
    for (name, view, n) in [
        ("perspective-60x60", "-vtv -vh 60 -vv 60", 60),
        ("perspective-90x90", "-vtv -vh 90 -vv 90", 90),
        ("fisheye-180x180", "-vta -vh 180 -vv 180", 180),
    ] {
        let (dirs, colors) = grid(view, n);
        for weight in [VeilWeight::Paper, VeilWeight::Exact] {
            let params = VeilParams { weight, ..VeilParams::PAPER };
            g.bench_with_input(BenchmarkId::new(format!("{weight:?}"), name), &params, |b, p| {
                b.iter(|| veil(black_box(&dirs), &colors, p).expect("veil"))
            });
        }
    }
    g.finish();

    let mut g = c.benchmark_group("acuity");
    g.sample_size(10);
    let (w, h) = (2048, 1536);
    let pic = picture(w, h);
    g.bench_function("pyramid-2048x1536", |b| {
        b.iter(|| Pyramid::new(black_box(pic.view())).expect("pyramid"))
    });
    let (fw, fh) = (64, 48);
    for (name, la) in [("scotopic", 0.005), ("photopic", 100.0)] {
        let las = vec![la; fw * fh];
        let ppd = vec![32.0; fw * fh];
        g.bench_function(BenchmarkId::new("blur-2048x1536", name), |b| {
            b.iter(|| blur_to_acuity(black_box(pic.view()), &las, &ppd, fw, fh).expect("blur"))
        });
    }
    g.finish();

    // Accuracy as a parameter: the same 512×384 picture at 32 pixels/degree, wholly blurred at
    // three adaptation levels (boxes of 3.0, 5.3 and 8.6 pixels; exact σ = 0.87, 1.5, 2.5).
    // The mip-map's time hardly depends on the blur; the exact sum grows as σ².
    let (w2, h2) = (512, 384);
    let pic2 = picture(w2, h2);
    for filter in [AcuityFilter::MipMap, AcuityFilter::ExactGaussian] {
        let mut g = c.benchmark_group(format!("acuity-filter-{filter:?}-512x384"));
        g.sample_size(10);
        for la in [1e-2, 1e-3, 1e-4] {
            let las = vec![la; fw * fh];
            let ppd = vec![32.0; fw * fh];
            g.bench_with_input(BenchmarkId::from_parameter(la), &las, |b, las| {
                b.iter(|| {
                    blur_to_acuity_using(
                        black_box(pic2.view()),
                        las,
                        &ppd,
                        fw,
                        fh,
                        LevelRule::Paper,
                        filter,
                    )
                    .expect("blur")
                })
            });
        }
        g.finish();
    }

    let mut g = c.benchmark_group("color");
    g.sample_size(10);
    let to_xyz = rgb_to_xyz(&Primaries::RADIANCE).expect("matrix");
    let coef = [0.265 * 179.0, 0.670 * 179.0, 0.065 * 179.0];
    let las = vec![0.1; fw * fh];
    for (name, m) in [("paper", Mesopic::paper()), ("pcond", Mesopic::pcond())] {
        g.bench_function(BenchmarkId::new("mesopic-2048x1536", name), |b| {
            b.iter_batched(
                || pic.clone(),
                |mut p| {
                    apply_mesopic(&mut p, coef, &to_xyz, Some((&las, fw, fh)), &m).expect("mesopic")
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

#[allow(missing_docs, reason = "criterion's macros generate undocumented items")]
mod group {
    use super::*;
    criterion_group!(benches, human);
}
criterion_main!(group::benches);
