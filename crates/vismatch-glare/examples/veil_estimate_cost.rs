//! Time of `veil_estimate` against the exact every-pair sum it stands in for, on the grids the
//! `auto` veil decision sees: 42×31 and 83×62 perspective grids and a 180×180 grid of a 180°
//! fisheye, seeded dim noise with 2% bright sources, pcond's parameters. The figures behind
//! the pipeline's `ESTIMATE_MIN_SAMPLES` (docs/auto-effects.md, "What `auto` costs and saves").
//!
//! `cargo run --release -p vismatch-glare --example veil_estimate_cost`

use glam::DVec3;
use std::time::Instant;
use vismatch_core::cast::to_f32;
use vismatch_glare::{veil, veil_estimate, VeilParams};

/// Directions of a `fw`×`fh` grid 1° apart (perspective) or an angular fisheye of `fov`°,
/// with seeded dim noise and 2% bright sources (the estimate's unit tests' scenes).
fn grid(
    fw: usize,
    fh: usize,
    fisheye: Option<f64>,
    seed: u64,
) -> (Vec<Option<DVec3>>, Vec<[f32; 3]>) {
    let mut s = seed;
    let mut next = || {
        s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        f64::from(u32::try_from(s >> 40).unwrap_or(0)) / f64::from(1u32 << 24)
    };
    let mut dirs = Vec::new();
    let mut cols = Vec::new();
    for y in 0..fh {
        for x in 0..fw {
            let d = match fisheye {
                None => {
                    let ax = (x as f64 - fw as f64 / 2.0).to_radians();
                    let ay = (y as f64 - fh as f64 / 2.0).to_radians();
                    Some(DVec3::new(ax.tan(), ay.tan(), 1.0))
                }
                Some(fov) => {
                    let u = 2.0 * (x as f64 + 0.5) / fw as f64 - 1.0;
                    let v = 2.0 * (y as f64 + 0.5) / fh as f64 - 1.0;
                    let rho = u.hypot(v);
                    (rho <= 1.0).then(|| {
                        let t = rho * (fov / 2.0).to_radians();
                        let phi = v.atan2(u);
                        DVec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos())
                    })
                }
            };
            dirs.push(d);
            let v = if next() < 0.02 { 1000.0 * next() } else { next() };
            cols.push([to_f32(v), to_f32(v * next()), to_f32(0.5 * v)]);
        }
    }
    (dirs, cols)
}

fn main() {
    println!("{} threads", rayon::current_num_threads());
    for (fw, fh, fisheye) in [(42, 31, None), (83, 62, None), (180, 180, Some(180.0))] {
        let (dirs, cols) = grid(fw, fh, fisheye, 6);
        let p = VeilParams::PCOND;
        let t = Instant::now();
        let _ = veil(&dirs, &cols, &p).expect("exact sum");
        let exact = t.elapsed();
        let t = Instant::now();
        let _ = veil_estimate(&dirs, &cols, fw, fh, &p).expect("estimate");
        let estimate = t.elapsed();
        println!(
            "{fw}x{fh}: exact {exact:?}, estimate {estimate:?} ({:.0}% of the exact sum)",
            100.0 * estimate.as_secs_f64() / exact.as_secs_f64()
        );
    }
}
