//! Time and difference of the mip-map and the exact Gaussian on 512×384 and 1024×768 pictures
//! of the same 16°×12° view (32 and 64 pixels/degree), wholly blurred at three adaptation
//! levels; the figures of docs/accuracy-acuity.md, "Time and difference of the filters alone".
//!
//! `cargo run --release -p vismatch-acuity --example mip_map_vs_exact`
//! (criterion benches: `cargo bench --bench human -- acuity-filter`).

use ndarray::Array3;
use std::time::Instant;
use vismatch_acuity::{acuity, blur_to_acuity_using, gaussian_sigma, AcuityFilter, LevelRule};

/// The benches' picture: a checker of 3-pixel squares, 0.02 and 0.005, tinted.
fn picture(w: usize, h: usize) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        let v = if (x / 3 + y / 3) % 2 == 0 { 0.02 } else { 0.005 };
        v * [1.0, 0.8, 0.6][c]
    })
}

fn run(p: &Array3<f32>, la: f64, ppd: f64, filter: AcuityFilter) -> (Array3<f32>, f64) {
    let (fw, fh) = (16, 12);
    let t = Instant::now();
    let out = blur_to_acuity_using(
        p.view(),
        &vec![la; fw * fh],
        &vec![ppd; fw * fh],
        fw,
        fh,
        LevelRule::Paper,
        filter,
    )
    .expect("valid");
    (out, t.elapsed().as_secs_f64())
}

fn main() {
    println!("{} threads", rayon::current_num_threads());
    for (w, h, ppd) in [(512, 384, 32.0), (1024, 768, 64.0)] {
        let p = picture(w, h);
        for la in [1e-2, 1e-3, 1e-4] {
            let size = ppd / (2.0 * acuity(la).get());
            let (mip, t_mip) = run(&p, la, ppd, AcuityFilter::MipMap);
            let (exact, t_exact) = run(&p, la, ppd, AcuityFilter::ExactGaussian);
            let (mut sum2, mut worst) = (0.0f64, 0.0f64);
            for (&a, &b) in mip.iter().zip(&exact) {
                let d = (f64::from(a) - f64::from(b)).abs() / f64::from(b);
                sum2 += d * d;
                worst = worst.max(d);
            }
            let rms = (sum2 / mip.len() as f64).sqrt();
            println!(
                "{w}x{h} La {la:e}: box {size:.2} px (sigma {:.2}); mip-map {:.1} ms, exact {:.1} ms \
                 ({:.0}x); relative difference RMS {rms:.4}, max {worst:.4}",
                gaussian_sigma(size),
                t_mip * 1e3,
                t_exact * 1e3,
                t_exact / t_mip,
            );
        }
    }
}
