//! Time of `veil_estimate` against the exact every-pair sum it stands in for, on the grids the
//! `auto` veil decision sees: 42×31 and 83×62 perspective grids and a 180×180 grid of a 180°
//! fisheye, seeded dim noise with 2% bright sources, pcond's parameters. The figures behind
//! the pipeline's `ESTIMATE_MIN_SAMPLES` (docs/auto-effects.md, "What `auto` costs and saves").
//!
//! `cargo run --release -p vismatch-glare --example veil_estimate_cost`

use std::time::Instant;
use vismatch_glare::{veil, veil_estimate, VeilParams};

#[path = "support/grid.rs"]
mod grid;
use grid::grid;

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
