// The seeded foveal grids the veil estimate is tested and timed on, included by
// `src/estimate.rs`'s tests and `examples/veil_estimate_cost.rs` (plain comments: the file is
// also `include!`d).

use glam::DVec3;
use vismatch_core::cast::to_f32;

/// Directions of a `fw`×`fh` grid 1° apart (perspective) or an angular fisheye of `fov`°,
/// with seeded dim noise and 2% bright sources: the scenes of the estimate's unit tests and of
/// the `veil_estimate_cost` example.
pub(crate) fn grid(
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
