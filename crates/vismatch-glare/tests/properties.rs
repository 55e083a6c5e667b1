//! Property tests: eq 9 is a weighted mean, linear in the colours.

mod common;

use common::azel;
use glam::DVec3;
use proptest::collection::vec;
use proptest::prelude::*;
use vismatch_glare::{veil, VeilParams, VeilWeight};

/// Up to 40 samples inside a 50° cone (every pair within 90°), colours 0..1e6.
fn scene() -> impl Strategy<Value = (Vec<Option<DVec3>>, Vec<[f32; 3]>)> {
    vec((-25.0f64..25.0, -25.0f64..25.0, 0.0f32..1e6, 0.0f32..1.0, 0.0f32..1.0), 2..40)
        .prop_map(|s| s.iter().map(|&(az, el, l, g, b)| (azel(az, el), [l, l * g, l * b])).unzip())
}

fn weights() -> impl Strategy<Value = VeilParams> {
    prop_oneof![
        Just(VeilParams::PAPER),
        Just(VeilParams::PCOND),
        Just(VeilParams { weight: VeilWeight::Paper, ..VeilParams::PAPER })
    ]
}

proptest! {
    #[test]
    fn veil_lies_between_the_fraction_of_the_darkest_and_brightest_other_sample(
        (dirs, colors) in scene(), params in weights()
    ) {
        let lv = veil(&dirs, &colors, &params).expect("valid input");
        for (i, v) in lv.iter().enumerate() {
            for c in 0..3 {
                let others = colors.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, col)| f64::from(col[c]));
                let (lo, hi) = others.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
                let f = params.veil_fraction;
                let v = f64::from(v[c]);
                prop_assert!(v.is_finite() && v >= f * lo * (1.0 - 1e-6) && v <= f * hi * (1.0 + 1e-6),
                    "sample {} channel {}: {} not in [{}, {}]", i, c, v, f * lo, f * hi);
            }
        }
    }

    #[test]
    fn veil_is_linear_in_the_colours((dirs, colors) in scene(), k in 1e-3f32..1e3) {
        let scaled: Vec<[f32; 3]> = colors.iter().map(|c| c.map(|x| x * k)).collect();
        let (a, b) = (veil(&dirs, &colors, &VeilParams::PAPER).expect("ok"), veil(&dirs, &scaled, &VeilParams::PAPER).expect("ok"));
        for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
            let want = f64::from(*x) * f64::from(k);
            prop_assert!((f64::from(*y) - want).abs() <= 1e-5 * want.abs() + 1e-30, "{} vs {}", y, want);
        }
    }
}
