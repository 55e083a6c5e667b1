//! Output bytes and decoded pixels do not depend on the number of threads (the parallel
//! encoders and decoders split the work in fixed chunks).

use std::path::Path;

use ndarray::Array3;
use vismatch_io::{
    read_picture, write_picture, Limits, OutputFormat, PngCompression, WriteOptions,
};

/// Runs `f` on a private rayon pool of `threads` threads.
fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool").install(f)
}

/// A picture with flat areas (RLE runs, PNG zero runs) and texture, tall enough to span
/// several of the writers' batches, values in [0, 1.2] so the 8-bit writers clip some.
fn picture() -> Array3<f32> {
    Array3::from_shape_fn((611, 300, 3), |(r, c, ch)| {
        if (r / 40 + c / 50) % 3 == 0 {
            0.25
        } else {
            let t = (r * 300 + c) as f32;
            0.6 * (1.0 + (t * 0.013 + ch as f32).sin()) * (c as f32 / 300.0)
        }
    })
}

fn written(dir: &Path, name: &str, threads: usize, opts: &WriteOptions) -> Vec<u8> {
    let path = dir.join(format!("{threads}-{name}"));
    let format = OutputFormat::from_path(&path).expect("known extension");
    let pixels = picture();
    with_threads(threads, || write_picture(&path, pixels.view(), format, opts)).expect("writes");
    std::fs::read(&path).expect("reads back")
}

#[test]
fn written_bytes_are_the_same_for_any_thread_count() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fast = WriteOptions::default();
    let sixteen = WriteOptions { depth: Some(16), ..WriteOptions::default() };
    let balanced =
        WriteOptions { png_compression: PngCompression::Balanced, ..WriteOptions::default() };
    let best = WriteOptions { png_compression: PngCompression::Best, ..WriteOptions::default() };
    for (name, opts) in [
        ("a.hdr", &fast),
        ("a.png", &fast),
        ("b.png", &sixteen),
        ("c.png", &balanced),
        ("d.png", &best),
        ("a.jpg", &fast),
        ("a.tif", &fast),
    ] {
        let one = written(dir.path(), name, 1, opts);
        assert!(one.len() > 1000, "{name}: {} bytes", one.len());
        for threads in [2, 3, 5] {
            assert!(one == written(dir.path(), name, threads, opts), "{name}: {threads} threads");
        }
    }
}

#[test]
fn decoded_pixels_are_the_same_for_any_thread_count() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("in.hdr");
    write_picture(&path, picture().view(), OutputFormat::Radiance, &WriteOptions::default())
        .expect("writes");
    let one = with_threads(1, || read_picture(&path, &Limits::default())).expect("reads");
    for threads in [2, 3, 5] {
        let many =
            with_threads(threads, || read_picture(&path, &Limits::default())).expect("reads");
        assert!(one.pixels == many.pixels, "{threads} threads");
    }
    assert!(crate::common::rgbe_close(&picture(), &one.pixels), "and they are the picture");
}
