//! Shared helpers for the integration tests.

#![allow(dead_code, reason = "each test binary uses a different subset")]

use glam::DVec3;

/// The direction `deg` degrees from the view axis +z, in the x-z plane.
pub(crate) fn at(deg: f64) -> Option<DVec3> {
    let t = deg.to_radians();
    Some(DVec3::new(t.sin(), 0.0, t.cos()))
}

/// The direction at azimuth `az` and elevation `el` (degrees) around the view axis +z.
pub(crate) fn azel(az: f64, el: f64) -> Option<DVec3> {
    let (a, e) = (az.to_radians(), el.to_radians());
    Some(DVec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos()))
}

/// A w×h grid of directions, `step` degrees apart, centred on +z.
pub(crate) fn grid(w: usize, h: usize, step: f64) -> Vec<Option<DVec3>> {
    let mut v = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let az = (i as f64 - (w as f64 - 1.0) / 2.0) * step;
            let el = ((h as f64 - 1.0) / 2.0 - j as f64) * step;
            v.push(azel(az, el));
        }
    }
    v
}

/// A small deterministic pseudo-random sequence in [0, 1) (xorshift), for colours.
pub(crate) fn noise(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        })
        .collect()
}

/// Relative difference, safe at 0.
pub(crate) fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}
