//! Picture decoding and encoding alone (issue 7): RADIANCE read, RADIANCE write, and the 8-bit
//! writers at each PNG compression setting, on a 4096×3072 picture.
//!
//! `cargo bench -p vismatch-io --bench io` uses `VISMATCH_BENCH_PICTURE` (a RADIANCE file) if
//! set, else the office render cached in `~/.cache/vismatch-scenes/derived`, else a
//! generated scene. The 8-bit writers get the picture under a simple global tone curve
//! (x / (1 + x) of the value scaled to a median of 0.18), which compresses like a real
//! tone-mapped picture; the time of the operator itself is in the root `stages` bench.
//! Thread count: `RAYON_NUM_THREADS` (`write/png-fast-1-thread` runs on one thread whatever it
//! says).

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ndarray::Array3;
use vismatch_io::{
    read_picture, write_picture, Limits, OutputFormat, PngCompression, WriteOptions,
};

/// The picture to read: the environment's, the cached office render, or a generated one
/// written to `dir`.
fn input(dir: &Path) -> PathBuf {
    if let Some(p) = std::env::var_os("VISMATCH_BENCH_PICTURE") {
        return PathBuf::from(p);
    }
    let home = std::env::var_os("HOME").map(PathBuf::from).unwrap_or_default();
    let office = home.join(".cache/vismatch-scenes/derived/office-17e0c4015399-4096.hdr");
    if office.is_file() {
        return office;
    }
    let (w, h) = (4096, 3072);
    let scene = Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        let window = x > w / 2 && x < w * 9 / 10 && y > h / 8 && y < h / 2;
        let l = if window { 30.0 } else { 0.01 + 2.0 * (x as f32 / w as f32).powi(3) };
        let texture = 1.0 + 0.15 * ((x as f32 * 0.05).sin() * (y as f32 * 0.07).cos());
        l * texture * [1.0, 0.95, 0.85][c]
    });
    let path = dir.join("generated.hdr");
    write_picture(&path, scene.view(), OutputFormat::Radiance, &WriteOptions::default())
        .expect("write generated scene");
    path
}

/// The picture under a global curve, in [0, 1): a stand-in for tone-mapped output.
fn display(pixels: &Array3<f32>) -> Array3<f32> {
    let mut sorted: Vec<f32> = pixels.iter().step_by(97).copied().collect();
    sorted.sort_by(f32::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(1.0).max(1e-9);
    pixels.mapv(|v| {
        let x = v * 0.18 / median;
        x / (1.0 + x)
    })
}

fn io(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = input(dir.path());
    let picture = read_picture(&path, &Limits::default()).expect("read the input");
    let (h, w, _) = picture.pixels.dim();
    let shown = display(&picture.pixels);

    let mut g = c.benchmark_group("io");
    g.sample_size(10);
    g.throughput(Throughput::Elements((w * h) as u64));
    g.bench_function("read/hdr", |b| {
        b.iter(|| read_picture(black_box(&path), &Limits::default()).expect("read"))
    });
    let out = dir.path().join("out.hdr");
    g.bench_function("write/hdr", |b| {
        b.iter(|| {
            write_picture(
                &out,
                picture.pixels.view(),
                OutputFormat::Radiance,
                &WriteOptions::default(),
            )
            .expect("write")
        })
    });
    let settings = [
        ("png-fast", PngCompression::Fast),
        ("png-balanced", PngCompression::Balanced),
        ("png-best", PngCompression::Best),
    ];
    for (name, png_compression) in settings {
        let out = dir.path().join("out.png");
        let opts = WriteOptions { png_compression, ..WriteOptions::default() };
        // The size each setting buys, once, whichever benches the filter selects.
        let sized = dir.path().join(format!("{name}.png"));
        write_picture(&sized, shown.view(), OutputFormat::Png, &opts).expect("write");
        let size = std::fs::metadata(&sized).map(|m| m.len()).unwrap_or(0);
        eprintln!("io/write/{name}: {size} bytes");
        g.bench_function(BenchmarkId::new("write", name), |b| {
            b.iter(|| write_picture(&out, shown.view(), OutputFormat::Png, &opts).expect("write"))
        });
    }
    // The PNG writer's bands on one thread, beside the run above on every thread: what the
    // parallel bands buy (the bytes are the same).
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    let out = dir.path().join("out.png");
    g.bench_function(BenchmarkId::new("write", "png-fast-1-thread"), |b| {
        b.iter(|| {
            one.install(|| {
                write_picture(&out, shown.view(), OutputFormat::Png, &WriteOptions::default())
            })
            .expect("write")
        })
    });
    for (name, format, depth) in
        [("png16", OutputFormat::Png, Some(16)), ("jpeg", OutputFormat::Jpeg, None)]
    {
        let out = dir.path().join(format!("out.{}", if depth.is_some() { "png" } else { "jpg" }));
        let opts = WriteOptions { depth, ..WriteOptions::default() };
        g.bench_function(BenchmarkId::new("write", name), |b| {
            b.iter(|| write_picture(&out, shown.view(), format, &opts).expect("write"))
        });
    }
    g.finish();
}

#[allow(missing_docs, reason = "criterion's macros generate undocumented items")]
mod group {
    use super::*;
    criterion_group!(benches, io);
}
criterion_main!(group::benches);
