//! Property tests: random pictures survive every HDR format within its precision.

use ndarray::Array3;
use proptest::prelude::*;
use vismatch_io::{
    read_pfm, read_picture, read_radiance, write_pfm, write_picture, write_radiance, Limits,
    OutputFormat, WriteOptions,
};

/// Non-negative magnitudes spread over ±60 binary orders, with exact zeros and runs of
/// repeated values (so that RLE runs appear).
fn rgbe_value() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        1 => Just(0.0f32),
        1 => Just(1.0f32),
        6 => (-60.0f64..60.0).prop_map(|e| {
            #[expect(clippy::cast_possible_truncation, reason = "2^±60 is well inside f32")]
            let v = 2f64.powf(e) as f32;
            v
        }),
    ]
}

/// Any finite f32, negatives, zeros and subnormals included.
fn finite_value() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        4 => prop::num::f32::NORMAL | prop::num::f32::ZERO | prop::num::f32::SUBNORMAL,
        1 => -1.0e3f32..1.0e3,
    ]
}

fn picture<S: Strategy<Value = f32> + Clone>(value: S) -> impl Strategy<Value = Array3<f32>> {
    (1usize..20, 1usize..40).prop_flat_map(move |(h, w)| {
        prop::collection::vec(value.clone(), h * w * 3)
            .prop_map(move |v| Array3::from_shape_vec((h, w, 3), v).expect("shape"))
    })
}

/// `PROPTEST_CASES` when set (a longer local run), else `default`: an explicit case count would
/// otherwise override the variable.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(24), failure_persistence: None, ..ProptestConfig::default() })]

    /// Each component comes back within 1/256 of its pixel's largest component (RGBE shares
    /// one exponent per pixel; RADIANCE truncates on write and adds half a unit on read).
    #[test]
    fn rgbe_round_trip(pic in picture(rgbe_value())) {
        let mut bytes = Vec::new();
        write_radiance(&mut bytes, pic.view(), &WriteOptions::default()).expect("writes");
        let back = read_radiance(&bytes[..], &Limits::default()).expect("reads").pixels;
        prop_assert_eq!(back.dim(), pic.dim());
        for (a, b) in pic.outer_iter().zip(back.outer_iter()) {
            for (pa, pb) in a.outer_iter().zip(b.outer_iter()) {
                let max = pa.iter().fold(0f32, |m, &v| m.max(v));
                for (&x, &y) in pa.iter().zip(pb.iter()) {
                    prop_assert!((x - y).abs() <= max / 256.0 * 1.000_01, "{} → {} (max {})", x, y, max);
                }
            }
        }
    }

    #[test]
    fn pfm_round_trip_is_exact(pic in picture(finite_value())) {
        let mut bytes = Vec::new();
        write_pfm(&mut bytes, pic.view()).expect("writes");
        let back = read_pfm(&bytes[..], &Limits::default()).expect("reads").pixels;
        prop_assert_eq!(back, pic);
    }

    #[test]
    fn exr_round_trip_is_exact(pic in picture(finite_value())) {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("p.exr");
        write_picture(&path, pic.view(), OutputFormat::Exr, &WriteOptions::default()).expect("writes");
        let back = read_picture(&path, &Limits::default()).expect("reads").pixels;
        prop_assert_eq!(back, pic);
    }
}
