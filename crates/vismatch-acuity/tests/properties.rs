//! Property tests: for any non-negative picture, adaptation grid and resolution, either filter's
//! output is finite, non-negative and bounded by the input's range (every output is a convex
//! combination of input pixels), and the pyramid keeps the mean at every level.

use ndarray::Array3;
use proptest::collection::vec;
use proptest::prelude::*;
use vismatch_acuity::{blur_to_acuity_using, AcuityFilter, LevelRule, Pyramid};

fn picture() -> impl Strategy<Value = Array3<f32>> {
    (1usize..24, 1usize..24).prop_flat_map(|(h, w)| {
        vec(prop_oneof![1 => Just(0.0f32), 4 => 0.0f32..1e4], h * w * 3)
            .prop_map(move |v| Array3::from_shape_vec((h, w, 3), v).expect("shape"))
    })
}

fn grid() -> impl Strategy<Value = (usize, usize, Vec<f64>, Vec<f64>)> {
    (1usize..5, 1usize..5).prop_flat_map(|(fw, fh)| {
        let la = prop_oneof![1 => Just(0.0), 4 => (-12.0f64..6.0).prop_map(|e| 10f64.powf(e))];
        (Just(fw), Just(fh), vec(la, fw * fh), vec(0.5f64..400.0, fw * fh))
    })
}

/// `PROPTEST_CASES` when set (a longer local run), else `default`: an explicit case count would
/// otherwise override the variable.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(96)))]

    #[test]
    fn output_is_finite_nonnegative_and_within_input_range(
        p in picture(), (fw, fh, la, ppd) in grid(), pcond in any::<bool>(), exact in any::<bool>()
    ) {
        let rule = if pcond { LevelRule::Pcond } else { LevelRule::Paper };
        let filter = if exact { AcuityFilter::ExactGaussian } else { AcuityFilter::MipMap };
        let out = blur_to_acuity_using(p.view(), &la, &ppd, fw, fh, rule, filter)
            .expect("valid input");
        prop_assert_eq!(out.dim(), p.dim(), "shape");
        for c in 0..3 {
            let ch = p.slice(ndarray::s![.., .., c]);
            let hi = ch.iter().copied().fold(0.0f32, f32::max);
            let lo = ch.iter().copied().fold(f32::INFINITY, f32::min);
            for &v in out.slice(ndarray::s![.., .., c]) {
                prop_assert!(v.is_finite() && v >= 0.0, "output {}", v);
                prop_assert!(v <= hi * (1.0 + 1e-5) && v >= lo * (1.0 - 1e-5), "{} outside [{}, {}]", v, lo, hi);
            }
        }
    }

    #[test]
    fn pyramid_keeps_the_mean(p in picture()) {
        let pyr = Pyramid::new(p.view()).expect("valid");
        let mean = |a: ndarray::ArrayView3<f32>| a.iter().map(|&v| f64::from(v)).sum::<f64>() / a.len() as f64;
        let m0 = mean(p.view());
        for k in 1..pyr.levels() {
            let mk = mean(pyr.level(k));
            prop_assert!((mk - m0).abs() <= 1e-6 * m0.max(1.0), "level {}: {} vs {}", k, mk, m0);
        }
    }
}
