//! Times the variable-acuity filter on a 4096×3072 picture, in the worst case (every pixel
//! blurred: scotopic adaptation everywhere) and the best (photopic: the fast path copies).
//!
//! `cargo run --release -p vismatch-acuity --example timing`

use std::time::Instant;

use ndarray::Array3;
use vismatch_acuity::{blur_to_acuity_with, AcuityError, LevelRule, Pyramid};

fn main() -> Result<(), AcuityError> {
    let (h, w) = (3072, 4096);
    let p = Array3::from_shape_fn((h, w, 3), |(y, x, c)| ((x * 7 + y * 13 + c) % 251) as f32);
    // A 45°-wide view: about 45×34 foveal samples at ~91 pixels/degree.
    let (fw, fh) = (45, 34);
    let ppd = vec![91.0; fw * fh];
    let t = Instant::now();
    let pyr = Pyramid::new(p.view())?;
    println!("pyramid ({} levels): {:.0} ms", pyr.levels(), t.elapsed().as_secs_f64() * 1e3);
    for (name, la) in
        [("scotopic 0.001 cd/m²", 1e-3), ("mesopic 0.1", 0.1), ("photopic 100", 100.0)]
    {
        for rule in [LevelRule::Paper, LevelRule::Pcond] {
            let grid = vec![la; fw * fh];
            let t = Instant::now();
            let out = blur_to_acuity_with(p.view(), &grid, &ppd, fw, fh, rule)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            println!(
                "{name:>22} {rule:?}: {ms:.0} ms ({} threads), out[0] = {}",
                rayon::current_num_threads(),
                out[[0, 0, 0]]
            );
        }
    }
    Ok(())
}
