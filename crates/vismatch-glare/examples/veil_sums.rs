//! Timing and accuracy of the veil sums on large grids: a 180×180 angular fisheye (32 400
//! samples, 1.05·10⁹ pairs) and a 360×180 equirectangular panorama (64 800 samples): the
//! every-pair sum, then the grouped sum at openings 0.05 to 0.3 with its largest relative error.
//!
//! `cargo run --release -p vismatch-glare --example veil_sums`
//! (criterion benches: `cargo bench --bench human`).

use glam::DVec3;
use std::time::Instant;
use vismatch_glare::{veil_with, VeilParams, VeilSum, VeilWeight};

/// Angular fisheye, 180° across: radius in the image is the angle from the axis.
fn fisheye(n: usize) -> Vec<Option<DVec3>> {
    let mut dirs = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (u, v) =
                ((i as f64 + 0.5) / n as f64 * 2.0 - 1.0, 1.0 - (j as f64 + 0.5) / n as f64 * 2.0);
            let r = u.hypot(v);
            dirs.push((r <= 1.0).then(|| {
                let t = r * std::f64::consts::FRAC_PI_2;
                let (s, c) = t.sin_cos();
                DVec3::new(s * u / r.max(1e-12), s * v / r.max(1e-12), c)
            }));
        }
    }
    dirs
}

/// Equirectangular 360°×180°, one sample per degree.
fn panorama() -> Vec<Option<DVec3>> {
    let mut dirs = Vec::new();
    for j in 0..180 {
        for i in 0..360 {
            let lat = (90.0 - (j as f64 + 0.5)).to_radians();
            let lon = ((i as f64 + 0.5) - 180.0).to_radians();
            dirs.push(Some(DVec3::new(lat.cos() * lon.sin(), lat.sin(), lat.cos() * lon.cos())));
        }
    }
    dirs
}

fn time(
    name: &str,
    dirs: &[Option<DVec3>],
    colors: &[[f32; 3]],
    sum: VeilSum,
    reference: Option<&[[f32; 3]]>,
) -> Vec<[f32; 3]> {
    let params = VeilParams { weight: VeilWeight::Paper, ..VeilParams::PAPER };
    let t = Instant::now();
    let lv = veil_with(dirs, colors, &params, sum).expect("ok");
    let s = t.elapsed().as_secs_f64();
    let err = reference.map(|r| {
        r.iter()
            .zip(&lv)
            .flat_map(|(a, b)| {
                (0..3).map(move |c| if a[c] > 0.0 { ((b[c] - a[c]) / a[c]).abs() } else { 0.0 })
            })
            .fold(0.0f32, f32::max)
    });
    println!(
        "{name} {sum:?}: {s:.3} s for {} samples on {} threads{}",
        dirs.len(),
        rayon::current_num_threads(),
        err.map_or(String::new(), |e| format!(", max relative error {e:.2e}"))
    );
    lv
}

fn main() {
    for (name, dirs) in [("fisheye 180x180", fisheye(180)), ("equirect 360x180", panorama())] {
        let colors: Vec<[f32; 3]> = (0..dirs.len())
            .map(|k| if k % 997 == 3 { [1e5f32; 3] } else { [1.0 + (k % 13) as f32; 3] })
            .collect();
        let exact = time(name, &dirs, &colors, VeilSum::Direct, None);
        for opening in [0.05, 0.1, 0.15, 0.2, 0.25, 0.3] {
            time(name, &dirs, &colors, VeilSum::Tree { opening }, Some(&exact));
        }
    }
}
