//! The operator end to end on pictures built here: the behaviour a user
//! would check by eye, as numbers.

use crate::util::*;
use ndarray::Array3;
use vismatch::io::{HdrPicture, PictureFormat, PictureInfo};
use vismatch::pipeline::{
    run, CeilingRule, Config, Contrast, Effect, OperatorKind, Rendered, RunOptions, Target,
};

fn info(view: Option<&str>) -> PictureInfo {
    let mut i = PictureInfo::new(PictureFormat::RadianceRgbe);
    i.view = view.map(str::to_string);
    i
}

fn map(p: Array3<f32>, config: &Config, target: Target) -> Rendered {
    run(
        HdrPicture { pixels: p, info: info(Some("-vtv -vh 60 -vv 45")) },
        config,
        target,
        RunOptions::default(),
    )
    .expect("run")
}

/// Display-relative luminance of an output pixel (linear sRGB).
fn y(r: &Rendered, row: usize, col: usize) -> f32 {
    let p = &r.pixels;
    0.2126 * p[[row, col, 0]] + 0.7152 * p[[row, col, 1]] + 0.0722 * p[[row, col, 2]]
}

#[test]
fn constant_field_uses_linear_operator_at_mid_display() {
    let paper = Config { ceiling_rule: Some(CeilingRule::Paper), ..Config::default() };
    let r = map(constant(40, 30, 50.0), &paper, Target::Srgb);
    assert!(r.report.contrast.linear_fallback, "a constant field fits any display");
    assert_eq!(r.report.contrast.operator, OperatorKind::Linear, "linear operator");
    // Human ceiling: Ward's factor ΔLt(√(Ldmin·Ldmax))/ΔLt(Lw) maps 50 cd/m² to
    // a display luminance; the output is uniform and strictly inside (0, 1).
    let v = y(&r, 10, 10);
    assert!(v > 0.0 && v < 1.0, "visible, not clipped: {v}");
    assert!(r.pixels.iter().all(|&c| (c - r.pixels[[0, 0, 0]]).abs() < 1e-6), "uniform");
    // The default (strict) rule maps it with the JND-preserving curve instead: uniform too.
    let r = map(constant(40, 30, 50.0), &Config::default(), Target::Srgb);
    assert_eq!(r.report.contrast.operator, OperatorKind::Jnd, "the JND-preserving fallback");
    let v = y(&r, 10, 10);
    assert!(v > 0.0 && v < 1.0, "visible, not clipped: {v}");
    assert!(r.pixels.iter().all(|&c| (c - r.pixels[[0, 0, 0]]).abs() < 1e-6), "uniform");
    // Linear ceiling: log average maps to √(1·100) = 10 cd/m², i.e. 0.1 of white.
    let cfg = Config { contrast: Contrast::Linear, ..Config::default() };
    let r = map(constant(40, 30, 50.0), &cfg, Target::Srgb);
    assert!((y(&r, 3, 3) - 0.1).abs() < 1e-3, "log-average to mid display: {}", y(&r, 3, 3));
}

#[test]
fn window_scene_keeps_detail_in_room_and_view() {
    let r = map(window_scene(160, 120, 20.0, 5000.0), &Config::default(), Target::Srgb);
    assert_eq!(r.report.contrast.operator, OperatorKind::Histogram, "needs compression");
    // Mid-wall and window: neighbouring texture squares stay distinguishable.
    // (The darkest samples map to Ldmin, i.e. black, by construction of eq 4.)
    let (wall_a, wall_b) = (y(&r, 100, 40), y(&r, 100, 48));
    let (win_a, win_b) = (y(&r, 20, 100), y(&r, 20, 108));
    assert!(win_a.max(win_b) > wall_a.max(wall_b), "window brighter than wall");
    let contrast = |a: f32, b: f32| (a.max(b) / a.min(b).max(1e-6)) - 1.0;
    assert!(contrast(wall_a, wall_b) > 0.05, "wall texture visible: {wall_a} {wall_b}");
    assert!(contrast(win_a, win_b) > 0.05, "window texture visible: {win_a} {win_b}");
    assert!(wall_a.min(wall_b) > 0.01, "wall not crushed to black");
    assert!(win_a.max(win_b) <= 1.0, "in gamut");
}

#[test]
fn gradient_maps_monotonically() {
    // The tone mapping alone (the variable-acuity blur may reorder
    // neighbouring pixels of a ramp where it switches levels).
    for contrast in [Contrast::Human, Contrast::Linear, Contrast::None] {
        let cfg = Config {
            contrast,
            veil: Effect::Off,
            acuity: Effect::Off,
            color: Effect::Off,
            ..Config::default()
        };
        let r = map(gradient(400, 4, 0.01, 1e5), &cfg, Target::Native);
        let mut last = -1.0f32;
        for x in 0..400 {
            let v = r.pixels[[1, x, 1]];
            assert!(
                v.is_finite() && v >= last - 1e-6,
                "{contrast:?}: monotonic at {x}: {v} < {last}"
            );
            last = v;
        }
        assert!(last > 0.9, "{contrast:?}: brightest reaches white: {last}");
    }
}

#[test]
fn linear_ceiling_is_scale_invariant() {
    // Scaling the world by k shifts the log histogram; the display picture is the same.
    // (Evaluated exactly: the per-pixel table's entries sit at fixed luminances, so its
    // ≤ 7e-4 interpolation error does not scale with the picture; tests/accuracy.rs bounds it.)
    let cfg = Config { contrast: Contrast::Linear, map_exact: true, ..Config::default() };
    let base = window_scene(96, 64, 2.0, 800.0);
    let a = map(base.clone(), &cfg, Target::Native);
    let b = map(base.mapv(|v| v * 37.0), &cfg, Target::Native);
    let worst =
        a.pixels.iter().zip(b.pixels.iter()).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "display picture unchanged by world scale: {worst}");
}

#[test]
fn xyz_and_rgb_pictures_agree() {
    // Equal-energy grey: RADIANCE RGB (1,1,1)·L/179 is XYZ (1,1,1)·L.
    let rgb = window_scene(64, 48, 10.0, 3000.0);
    let xyz = rgb.mapv(|v| v * K);
    let mut xi = PictureInfo::new(PictureFormat::RadianceXyze);
    xi.view = Some("-vtv -vh 60 -vv 45".into());
    let a = map(rgb, &Config::default(), Target::Srgb);
    let b = run(
        HdrPicture { pixels: xyz, info: xi },
        &Config::default(),
        Target::Srgb,
        RunOptions::default(),
    )
    .unwrap();
    let worst =
        a.pixels.iter().zip(b.pixels.iter()).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst < 2e-3, "XYZE and RGBE give the same display picture: {worst}");
}

#[test]
fn same_output_for_any_thread_count() {
    let pic = window_scene(200, 150, 5.0, 20000.0);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let a = one.install(|| map(pic.clone(), &Config::default(), Target::Srgb));
    let b = two.install(|| map(pic, &Config::default(), Target::Srgb));
    assert_eq!(a.pixels, b.pixels, "bit-identical");
    assert_eq!(a.report.mapping, b.report.mapping, "same mapping");
}
