//! Timing of the O(n²) sum on a 180×180 angular fisheye (32 400 samples, 1.05·10⁹ pairs).
//! `cargo test --release -p vismatch-glare --test timing -- --ignored --nocapture`

use glam::DVec3;
use std::time::Instant;
use vismatch_glare::{veil, VeilParams, VeilWeight};

#[test]
#[ignore = "timing, run in release"]
fn fisheye_180_by_180() {
    let n = 180;
    let mut dirs = Vec::new();
    let mut colors = Vec::new();
    for j in 0..n {
        for i in 0..n {
            // Angular fisheye, 180° across: radius in the image is the angle from the axis.
            let (u, v) =
                ((i as f64 + 0.5) / n as f64 * 2.0 - 1.0, 1.0 - (j as f64 + 0.5) / n as f64 * 2.0);
            let r = u.hypot(v);
            let d = (r <= 1.0).then(|| {
                let t = r * std::f64::consts::FRAC_PI_2;
                let (s, c) = t.sin_cos();
                DVec3::new(s * u / r.max(1e-12), s * v / r.max(1e-12), c)
            });
            dirs.push(d);
            colors.push(if i == 90 && j == 60 { [1e5f32; 3] } else { [1.0; 3] });
        }
    }
    for weight in [VeilWeight::Paper, VeilWeight::Exact] {
        let params = VeilParams { weight, ..VeilParams::PAPER };
        let t = Instant::now();
        let lv = veil(&dirs, &colors, &params).expect("ok");
        let s = t.elapsed().as_secs_f64();
        eprintln!(
            "{weight:?}: {s:.2} s for {} samples, {:.2} ns per pair on {} threads",
            dirs.len(),
            s * 1e9 / (dirs.len() as f64).powi(2),
            rayon::current_num_threads()
        );
        assert!(lv.iter().flatten().all(|v| v.is_finite()), "finite");
    }
}
