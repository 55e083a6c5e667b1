//! Realistic histograms for the final step's cost (`benches/ceilings.rs` and
//! `examples/ceiling_cost.rs`): the pcond conformance scene and scenes built from log-normal
//! bumps of weighted samples, as foveal samples of such scenes would fill them.

use vismatch_histogram::{HistogramBuilder, HistogramSpec, LogHistogram};

/// Weighted samples at `centre`·10^(σ·t) for t over ±3, weights a Gaussian in t: a smooth bump.
fn bump(samples: &mut Vec<(f64, f64)>, centre: f64, sigma: f64, weight: f64) {
    for k in 0..=120 {
        let t = -3.0 + 0.05 * f64::from(k);
        samples.push((centre * 10f64.powf(sigma * t), weight * (-0.5 * t * t).exp()));
    }
}

/// The 42×42 picture of `tests/pcond_x.rs` (its pixels ×179 cd/m²), weight 1 each.
fn scene3() -> Vec<(f64, f64)> {
    include_str!("../../tests/data/scene3_pixels.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| (179.0 * l.trim().parse::<f64>().expect("number"), 1.0))
        .collect()
}

/// The scenes, by name.
pub(crate) fn scenes() -> Vec<(&'static str, Vec<(f64, f64)>)> {
    let mut office = Vec::new();
    bump(&mut office, 30.0, 0.5, 10.0);
    bump(&mut office, 5000.0, 0.3, 2.0);
    let mut dim = Vec::new();
    bump(&mut dim, 0.05, 0.6, 10.0);
    bump(&mut dim, 20.0, 0.2, 0.5);
    let mut night = Vec::new();
    bump(&mut night, 3e-4, 0.7, 10.0);
    bump(&mut night, 50.0, 0.3, 0.3);
    let mut spikes = Vec::new();
    bump(&mut spikes, 1.0, 1.5, 1.0);
    for l in [0.01, 3.0, 200.0, 1e5] {
        spikes.push((l, 400.0));
    }
    let mut wide = Vec::new();
    bump(&mut wide, 1e-3, 1.0, 5.0);
    bump(&mut wide, 1e2, 1.0, 5.0);
    bump(&mut wide, 1e7, 0.5, 1.0);
    vec![
        ("scene3", scene3()),
        ("office-window", office),
        ("dim-interior", dim),
        ("night-exterior", night),
        ("spikes", spikes),
        ("1e-5..1e8", wide),
    ]
}

/// The histogram of `samples` under `spec`.
pub(crate) fn histogram(samples: &[(f64, f64)], spec: &HistogramSpec) -> LogHistogram {
    let lo = samples.iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let hi = samples.iter().map(|s| s.0).fold(0.0, f64::max);
    let mut b = HistogramBuilder::new(lo, hi, spec).expect("layout");
    for &(l, w) in samples {
        b.add(l, w);
    }
    b.build()
}
