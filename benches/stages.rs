//! One criterion group per stage of the operator (read, census, fovea,
//! histogram, map, write), on a generated 4096×3072 window scene, so each
//! stage can be timed alone: `cargo bench --bench stages -- fovea`. `run/*` is
//! the whole operator, whose map pass fuses the effects (veil add, acuity
//! sampling, colour) with the mapping: `run/effects-on` against `run/effects-off`
//! is what the effects' per-pixel work costs inside it; `analysis/auto` is the `auto`
//! analysis alone (`decide_effects`: the stages up to the effects) and `veil/picture-pass` the
//! veil's own pass over the picture (eq 11). `map/*` is the map pass exactly as the run calls
//! it (`map_picture`), with no effect pending.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ndarray::Array3;
use std::hint::black_box;
use vismatch::glare::{VeilEdges, VeilParams};
use vismatch::histogram::{
    adjust, AdjustOptions, Ceiling, DisplayRange, HistogramSpec, LogHistogram,
};
use vismatch::io::{
    read_picture, write_picture, HdrPicture, Limits, OutputFormat, PictureFormat, PictureInfo,
    WriteOptions,
};
use vismatch::pipeline::{
    census, decide_effects, fovea::FovealImage, luminance_coefficients, lut::PixelScale,
    map_picture, output_space, run, Config, Effect, Mapping, Pending, RunOptions, Target, View,
    ViewOptions,
};

const W: usize = 4096;
const H: usize = 3072;

/// A window scene with smooth gradients and texture, 0.5…30000 cd/m², raw RADIANCE units.
fn scene() -> Array3<f32> {
    Array3::from_shape_fn((H, W, 3), |(y, x, c)| {
        let in_window = x > W / 2 && x < W * 9 / 10 && y > H / 8 && y < H / 2;
        let l = if in_window {
            3000.0 * (1.0 + 9.0 * y as f32 / (H as f32 / 2.0))
        } else {
            0.5 + 300.0 * (x as f32 / W as f32).powi(3)
        };
        let tex = if ((x / 16) + (y / 16)) % 2 == 0 { 1.15 } else { 0.85 };
        let tint = [1.0, 0.95, 0.85][c];
        l * tex * tint / 179.0
    })
}

fn view() -> View {
    let o = ViewOptions::parse("-vtv -vh 60 -vv 46.8").expect("view");
    View::resolve(&o, None, None, W, H, 1.0).expect("valid").expect("given")
}

fn stages(c: &mut Criterion) {
    let pixels = scene();
    let dir = tempfile::tempdir().expect("tempdir");
    let hdr = dir.path().join("scene.hdr");
    write_picture(&hdr, pixels.view(), OutputFormat::Radiance, &WriteOptions::default())
        .expect("write");
    let info = PictureInfo::new(PictureFormat::RadianceRgbe);
    let pic = HdrPicture { pixels: pixels.clone(), info: info.clone() };
    let config = Config::default();
    let coef = luminance_coefficients(&pic.info, &config);
    let v = view();
    let fsize = vismatch::pipeline::fovea::foveal_size(
        &v,
        W,
        H,
        vismatch::pipeline::fovea::FoveaRule::Paper,
    );
    let fov = FovealImage::new(pixels.view(), &v, fsize, coef);
    let display = DisplayRange::new(100.0, 100.0).expect("display");
    let tvi = vismatch::tvi::ceiling_ratio;
    let hist = LogHistogram::from_samples(&fov.luminance, &HistogramSpec::paper()).expect("hist");
    let lum = census::luminances(pixels.view(), coef);
    let curve = match adjust(&hist, &display, &AdjustOptions::paper(Ceiling::Human(&tvi)))
        .expect("adjust")
    {
        vismatch::histogram::Adjustment::Compressed { curve, .. } => curve,
        other => panic!("the bench scene needs compression, got {other:?}"),
    };
    let mapping = Mapping::Histogram(curve);

    let mut g = c.benchmark_group("stages");
    g.sample_size(10);
    g.throughput(Throughput::Elements((W * H) as u64));
    g.bench_function("read/hdr", |b| {
        b.iter(|| read_picture(black_box(&hdr), &Limits::default()).expect("read"))
    });
    g.bench_function("census", |b| {
        b.iter_batched(
            || pixels.clone(),
            |mut p| census::repair(&mut p),
            criterion::BatchSize::LargeInput,
        )
    });
    g.bench_function("luminance", |b| {
        b.iter(|| census::luminances(black_box(pixels.view()), coef))
    });
    g.bench_function("luminance-stats", |b| b.iter(|| census::stats(black_box(&lum))));
    g.bench_function("fovea", |b| {
        b.iter(|| FovealImage::new(black_box(pixels.view()), &v, fsize, coef))
    });
    for (name, ceiling) in [("linear", Ceiling::Linear), ("human", Ceiling::Human(&tvi))] {
        g.bench_with_input(BenchmarkId::new("histogram", name), &ceiling, |b, ceiling| {
            b.iter(|| {
                let h =
                    LogHistogram::from_samples(black_box(&fov.luminance), &HistogramSpec::paper())
                        .expect("hist");
                adjust(&h, &display, &AdjustOptions::paper(*ceiling)).expect("adjust")
            })
        });
    }
    for target in [Target::Srgb, Target::Native] {
        // The map pass as the run calls it, with no effect pending.
        let output =
            output_space(info.encoding, vismatch::io::Primaries::RADIANCE, target).expect("space");
        let c = coef.map(vismatch::core::cast::to_f32);
        g.bench_with_input(BenchmarkId::new("map", format!("{target:?}")), &target, |b, _| {
            let scale = PixelScale::new(&mapping, &display, coef.iter().sum(), false);
            b.iter_batched(
                || pixels.clone(),
                |mut p| map_picture(&mut p, &Pending::default(), c, &scale, &output),
                criterion::BatchSize::LargeInput,
            )
        });
    }
    for (name, effect) in [("effects-off", Effect::Off), ("effects-on", Effect::On)] {
        let config = Config { veil: effect, acuity: effect, color: effect, ..Config::default() };
        let info = PictureInfo { view: Some("-vtv -vh 60 -vv 46.8".into()), ..info.clone() };
        g.bench_function(BenchmarkId::new("run", name), |b| {
            b.iter_batched(
                || HdrPicture { pixels: pixels.clone(), info: info.clone() },
                |p| run(p, &config, Target::Srgb, RunOptions::default()).expect("run"),
                criterion::BatchSize::LargeInput,
            )
        });
    }
    // The `auto` analysis alone (the stages up to the effects, as the run makes them), and the
    // veil's pass over the picture (eq 11) on its own.
    let viewed = PictureInfo { view: Some("-vtv -vh 60 -vv 46.8".into()), ..info.clone() };
    g.bench_function("analysis/auto", |b| {
        b.iter_batched(
            || HdrPicture { pixels: pixels.clone(), info: viewed.clone() },
            |p| decide_effects(p, &Config::default()).expect("decide"),
            criterion::BatchSize::LargeInput,
        )
    });
    let veil = vismatch::glare::veil(&fov.direction, &fov.colors(), &VeilParams::PAPER)
        .expect("foveal veil");
    g.bench_function("veil/picture-pass", |b| {
        b.iter_batched(
            || pixels.clone(),
            |mut p| {
                vismatch::glare::apply_to_picture_with(
                    &mut p,
                    &veil,
                    fov.width,
                    fov.height,
                    &VeilParams::PAPER,
                    VeilEdges::Clamp,
                )
                .expect("veil pass")
            },
            criterion::BatchSize::LargeInput,
        )
    });
    let display_pixels = pixels.mapv(|v| (v * 0.02).min(1.0));
    for (name, fmt) in
        [("png8", OutputFormat::Png), ("hdr", OutputFormat::Radiance), ("exr", OutputFormat::Exr)]
    {
        let out = dir.path().join(format!("out.{}", if name == "png8" { "png" } else { name }));
        g.bench_function(BenchmarkId::new("write", name), |b| {
            b.iter(|| {
                write_picture(&out, display_pixels.view(), fmt, &WriteOptions::default())
                    .expect("write")
            })
        });
    }
    g.finish();
}

#[allow(missing_docs, reason = "criterion's macros generate undocumented items")]
mod group {
    use super::*;
    criterion_group!(benches, stages);
}
criterion_main!(group::benches);
