//! Hard cases (DESIGN §4): each corpus picture under `tests/data/valid` through the operator,
//! asserting the behaviour that is right for it, not only that it runs.
//!
//! Pictures are grey, so with the native target every channel of an output pixel is its
//! display-relative luminance.

use crate::corpus::{data_dir, HOT_PIXELS};
use ndarray::Array3;
use vismatch::io::{read_picture, HdrPicture, Limits, PictureFormat, PictureInfo};
use vismatch::pipeline::{
    run, CeilingRule, Config, Effect, OperatorKind, Projection, Rendered, RunOptions, Target,
};

/// A corpus picture from `tests/data/valid`.
fn load(name: &str) -> HdrPicture {
    read_picture(&data_dir().join("valid").join(name), &Limits::default()).expect("corpus reads")
}

/// `name` mapped with `config` to display-relative values (native target).
fn render(name: &str, config: &Config) -> Rendered {
    map(load(name), config, Target::Native)
}

fn map(pic: HdrPicture, config: &Config, target: Target) -> Rendered {
    let r = run(pic, config, target, RunOptions::default()).expect("maps");
    assert!(r.pixels.iter().all(|v| v.is_finite() && *v >= 0.0), "finite, non-negative output");
    r
}

/// Display-relative value of pixel (row, column).
fn v(r: &Rendered, y: usize, x: usize) -> f32 {
    r.pixels[[y, x, 1]]
}

/// World luminance of pixel (row, column) of a corpus picture, cd/m².
fn world(p: &HdrPicture, y: usize, x: usize) -> f64 {
    f64::from(p.pixels[[y, x, 1]]) * 179.0
}

fn no_veil() -> Config {
    Config { veil: Effect::Off, ..Config::default() }
}

/// The published algorithm, whose fallback is Ward's factor (`--ceiling-rule paper`).
fn paper_rule(config: Config) -> Config {
    Config { ceiling_rule: Some(CeilingRule::Paper), ..config }
}

/// Ward's linear scale for the human ceiling: ΔLt(√(Ldmin·Ldmax))/ΔLt(Lw) (DESIGN §1.11).
fn ward_scale(lw: f64) -> f64 {
    vismatch::tvi::threshold(10.0) / vismatch::tvi::threshold(lw)
}

/// The display value of a uniform scene at `lw` under the default rule: the JND-preserving
/// curve passes through Ward's display luminance at the log-average (the scene's own level)
/// and shows it in the display model of the histogram curve, (Ld − Ldmin)/(Ldmax − Ldmin), on
/// the default 1-100 cd/m² display.
fn jnd_value(lw: f64) -> f64 {
    ((ward_scale(lw) * lw).clamp(1.0, 100.0) - 1.0) / 99.0
}

#[test]
fn all_black_stays_black_and_says_so() {
    let r = render("black.hdr", &Config::default());
    assert!(r.pixels.iter().all(|&x| x == 0.0), "black in, black out");
    assert_eq!(r.report.contrast.operator, OperatorKind::Black, "no mapping for nothing visible");
    assert!(r.report.mapping.is_empty(), "no bins");
}

#[test]
fn constant_field_is_uniform_at_wards_scale() {
    let p = load("constant.hdr");
    let lw = world(&p, 0, 0);
    let r = map(p.clone(), &paper_rule(Config::default()), Target::Native);
    assert!(r.report.contrast.linear_fallback, "a constant field fits any display");
    let want = ward_scale(lw) * lw / 100.0;
    assert!(r.pixels.iter().all(|&x| (f64::from(x) - want).abs() < 1e-5 * want), "uniform {want}");
    // The default maps it with the JND curve, through Ward's display luminance.
    let r = map(p, &Config::default(), Target::Native);
    assert_eq!(r.report.contrast.operator, OperatorKind::Jnd, "the JND-preserving fallback");
    let want = jnd_value(lw);
    assert!(r.pixels.iter().all(|&x| (f64::from(x) - want).abs() < 1e-5 * want), "uniform {want}");
}

#[test]
fn one_pixel_and_three_by_two_pictures() {
    let p = load("one-pixel.hdr");
    let lw = world(&p, 0, 0);
    let r = map(p, &Config::default(), Target::Native);
    assert_eq!((r.report.fovea.width, r.report.fovea.height), (2, 2), "at least 2×2 samples");
    let want = jnd_value(lw);
    assert!((f64::from(v(&r, 0, 0)) - want).abs() < 1e-5 * want, "{} vs {want}", v(&r, 0, 0));

    // Six luminances over four decades: brighter in the world stays brighter on the display.
    let p = load("three-by-two.hdr");
    let mut order: Vec<(f64, (usize, usize))> = (0..2)
        .flat_map(|y| (0..3).map(move |x| (y, x)))
        .map(|(y, x)| (world(&p, y, x), (y, x)))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Strictly brighter under Ward's factor; never darker under the default JND curve, which
    // shows the darkest levels at the display's black (they hold fewer JNDs than the display
    // has below its anchor).
    for (config, strict) in [(paper_rule(Config::default()), true), (Config::default(), false)] {
        let r = map(p.clone(), &config, Target::Native);
        assert_eq!((r.report.fovea.width, r.report.fovea.height), (3, 2), "one sample a pixel");
        for w in order.windows(2) {
            let (a, b) = (v(&r, w[0].1 .0, w[0].1 .1), v(&r, w[1].1 .0, w[1].1 .1));
            let kept = if strict { b > a } else { b >= a };
            assert!(kept, "{} cd/m² → {a}, {} cd/m² → {b}: order kept", w[0].0, w[1].0);
        }
    }
}

#[test]
fn one_by_4000_is_the_transpose_of_4000_by_1() {
    let (wide, tall) = (
        render("wide-4000x1.hdr", &Config::default()),
        render("tall-1x4000.hdr", &Config::default()),
    );
    // The same histogram and mapping, up to the order in which the grouped veil sum visits
    // the sources (its tree splits a row and a column differently): relative 1e-6.
    assert_eq!(wide.report.mapping.len(), tall.report.mapping.len(), "the same bins");
    for (a, b) in wide.report.mapping.iter().zip(&tall.report.mapping) {
        for k in 0..2 {
            assert!((a[k] - b[k]).abs() <= 1e-6 * a[k].abs(), "mapping {a:?} vs {b:?}");
        }
    }
    for i in 0..4000 {
        let (a, b) = (v(&wide, 0, i), v(&tall, i, 0));
        assert!((a - b).abs() <= 1e-5 * a.max(1e-3), "pixel {i}: {a} vs {b}");
        if i > 0 {
            assert!(a >= v(&wide, 0, i - 1) - 1e-6, "monotonic along the ramp at {i}");
        }
    }
    assert!(v(&wide, 0, 3999) > 10.0 * v(&wide, 0, 0), "the ramp stays a ramp");
}

#[test]
fn a_picture_smaller_than_one_foveal_sample_is_mapped_linearly() {
    // Half a degree across: every foveal sample averages the 10/1000 cd/m² checker to the same
    // adaptation level, so the scene "fits" and the linear operator keeps the checker's 100:1.
    // The mapping alone: at 0.002° a pixel the eye resolves none of the checker, so `auto`
    // blurs it away (the `auto` analysis), which is right but not what this case is about.
    // Under the published rule, Ward's factor keeps ratios; the default's JND curve keeps JND
    // counts instead (docs/ceilings.md).
    let config = paper_rule(Config {
        fov: Some((0.5, Some(0.375))),
        veil: Effect::Off,
        acuity: Effect::Off,
        color: Effect::Off,
        ..Config::default()
    });
    let r = render("smaller-than-fovea.hdr", &config);
    assert_eq!((r.report.fovea.width, r.report.fovea.height), (2, 2), "the 2×2 minimum");
    assert_eq!(r.report.input.fov_deg, [0.5, 0.375], "the view asked for");
    assert!(r.report.contrast.linear_fallback, "uniform adaptation: linear operator");
    let ratio = v(&r, 0, 0) / v(&r, 0, 1);
    assert!((ratio / 100.0 - 1.0).abs() < 0.01, "checker contrast kept: {ratio}");
    // With its header's 0.5° view, pcond's rule (views of 5° or less are unusable) gives 40°.
    let r = render("smaller-than-fovea.hdr", &Config::default());
    assert_eq!(r.report.input.fov_deg[0], 40.0, "pcond's fallback view");
}

#[test]
fn two_level_scene_veils_the_dark_half() {
    let p = load("two-level.hdr");
    let r = map(p.clone(), &Config::default(), Target::Native);
    assert!(r.report.effects.veil.applied, "10⁸:1 calls for glare");
    // Without the veil the 10⁻³ cd/m² half is below everything the display shows; the light
    // scattered from the 10⁵ half is what makes it visible, brightest next to the boundary.
    let dark = v(&r, 8, 15);
    assert!(dark > 0.0 && dark < v(&r, 8, 16), "dark half veiled but darker: {dark}");
    assert!(v(&r, 8, 0) < dark, "veil falls off away from the bright half");
    assert!(v(&r, 8, 31) >= 0.99, "bright half at display white: {}", v(&r, 8, 31));
    let r = map(p, &no_veil(), Target::Native);
    assert!(v(&r, 8, 15) < 1e-3, "no veil: the dark half black ({})", v(&r, 8, 15));
}

#[test]
fn eighteen_decades_map_monotonically_into_the_display() {
    for config in [Config::default(), no_veil()] {
        let r = render("extreme-range.hdr", &config);
        // Eq 9 divides by the weights of the samples in the picture, so there the leftmost
        // column, with neighbours on one side only, weighs the 10⁹ cd/m² end more and is
        // veiled more than the next few (as in pcond's `compveil`); normalised by the
        // centre's weights (the paper mode's rule) the output follows the ramp from the edge.
        let mut last = -1.0f32;
        for x in 0..64 {
            assert!(v(&r, 4, x) >= last, "{:?} veil: monotonic at column {x}", config.veil);
            last = v(&r, 4, x);
        }
        assert!((0.99..=1.0).contains(&last), "10⁹ cd/m² at white: {last}");
        for [lw, ld] in &r.report.mapping {
            assert!(lw.is_finite() && (1.0..=100.0).contains(ld), "mapping ({lw}, {ld})");
        }
        if config.veil == Effect::Off {
            // Below the paper's 10⁻⁴ cd/m² visibility floor: black.
            assert_eq!(v(&r, 4, 0), 0.0, "10⁻⁹ cd/m² is black");
            assert!(v(&r, 4, 40) > 0.0, "10² cd/m² is not");
        }
    }
}

#[test]
fn hot_pixels_are_white_and_glare_around_them() {
    let r = render("hot-pixels.hdr", &Config::default());
    for (y, x) in HOT_PIXELS {
        // White to the last bit of f32: the colour times its multiplier rounds once.
        let white = v(&r, y, x);
        assert!(
            (white - 1.0).abs() <= f32::EPSILON,
            "hot pixel ({y}, {x}) at display white: {white}"
        );
    }
    // The veil of a 10⁸ cd/m² source: next to it the room is lit up, far from it it is not.
    let (near, far) = (v(&r, 11, 11), v(&r, 45, 60));
    assert!(near > 10.0 * far, "glare near the hot pixel: {near} vs {far}");
    // Without the veil three samples cannot steal the display: no compression is needed, and
    // the linear operator keeps the room's ±20% texture (1.2/0.8 = 1.5) everywhere.
    let r = render("hot-pixels.hdr", &paper_rule(no_veil()));
    assert!(r.report.contrast.linear_fallback, "three samples do not need compression");
    let ratio = v(&r, 40, 12) / v(&r, 40, 5);
    assert!((ratio / 1.5 - 1.0).abs() < 0.02, "room texture kept: {ratio}");
    assert!(v(&r, 40, 5) > 0.01, "room visible, not crushed: {}", v(&r, 40, 5));
    for (y, x) in HOT_PIXELS {
        assert!(v(&r, y, x) > 1.0, "beyond display white in a float output");
    }
    let srgb = map(load("hot-pixels.hdr"), &no_veil(), Target::Srgb);
    assert!(srgb.pixels.iter().all(|&c| c <= 1.0), "an 8/16-bit output clips at white");
}

#[test]
fn a_scene_that_fits_the_display_is_mapped_linearly() {
    let p = load("fits-display.hdr");
    let want = world(&p, 5, 31) / world(&p, 5, 0);
    // Without the veil, which `auto` applies here (it adds 8.7% to the adaptation next to the
    // bright end: 26 code values; pcond's 90:1 rule would skip it): the mapping alone.
    let r = map(p, &paper_rule(no_veil()), Target::Native);
    assert!(r.report.contrast.linear_fallback, "50:1 fits 100:1");
    let got = f64::from(v(&r, 5, 31) / v(&r, 5, 0));
    assert!((got / want - 1.0).abs() < 1e-4, "contrast kept exactly: {got} vs {want}");
    // With the human ceiling the linear operator is Ward's threshold-matching factor, which does
    // not promise to fit the range: here 500 cd/m² shows at 132 cd/m², above white, as pcond's
    // does; float outputs keep it and 8/16-bit outputs clip it. The linear ceiling's
    // log-average to √(Ldmin·Ldmax) keeps this scene inside the display.
    let srgb = map(load("fits-display.hdr"), &Config::default(), Target::Srgb);
    assert!(srgb.pixels.iter().all(|&c| c <= 1.0), "8/16-bit outputs clip");
    let linear = Config { contrast: vismatch::pipeline::Contrast::Linear, ..Config::default() };
    let r = render("fits-display.hdr", &linear);
    assert!(v(&r, 5, 31) < 1.0 && v(&r, 5, 0) > 0.0, "linear ceiling: inside the display");
}

/// A display whose white (1.1·10⁻⁶ cd/m²) lies far below vision's absolute threshold
/// (ΔLt = 10^−2.86 cd/m², Table 1): Ward's factor ΔLt(Ld,mid)/ΔLt(Lw,avg) would show every
/// pixel hundreds to 10⁸ times above white. Every rule keeps the scene on the display: the
/// JND-preserving curve (the default) inside [0, 1], Ward's factor (the paper's rule, and the
/// linear operator asked for) capped so the log-average shows at white, with darker pixels
/// below it; pcond's rules keep pcond's uncapped factor.
#[test]
fn a_display_dimmer_than_vision_keeps_the_scene_on_the_display() {
    let dim = |c: Config| Config { display_max: 1.1e-6, display_range: 1e8, ..c };
    for name in ["two-level.hdr", "fits-display.hdr", "constant.hdr"] {
        let r = render(name, &dim(Config::default()));
        let (lo, hi) = r.pixels.iter().fold((f32::MAX, 0f32), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(lo >= 0.0 && hi <= 1.0 + 1e-6, "{name} default: {lo}…{hi} outside the display");
        for config in
            [dim(paper_rule(Config::default())), dim(Config { linear: true, ..Config::default() })]
        {
            let r = render(name, &config);
            let decisions = r.report.decisions.join("; ");
            assert!(decisions.contains("capped to show it at white"), "{name}: {decisions}");
            let (lo, hi) =
                r.pixels.iter().fold((f32::MAX, 0f32), |(a, b), &v| (a.min(v), b.max(v)));
            if name == "constant.hdr" {
                // The log-average is the field itself: at white.
                assert!((lo - 1.0).abs() < 1e-4 && (hi - 1.0).abs() < 1e-4, "{name}: {lo}…{hi}");
            } else {
                // Darker than the log-average below white, brighter above it (8/16-bit
                // outputs clip these; float outputs keep them, as the linear operator's do).
                assert!(lo < 1.0 && hi > 1.0, "{name} Ward capped: {lo}…{hi}");
            }
        }
        // The cap never binds on an ordinary display (1-100 cd/m²).
        let r = render(name, &Config { linear: true, ..Config::default() });
        let decisions = r.report.decisions.join("; ");
        assert!(!decisions.contains("capped"), "{name}: {decisions}");
    }
    // pcond's rules: its factor, uncapped (its answer, which `vismatch pcond` reproduces).
    let pcond = dim(Config {
        compat: vismatch::pipeline::Compat::Pcond,
        linear: true,
        ..Config::default()
    });
    let r = render("fits-display.hdr", &pcond);
    assert!(r.pixels.iter().all(|&v| v > 1.0), "pcond: the whole scene above white");
}

#[test]
fn a_single_populated_bin_needs_no_compression() {
    let p = load("single-bin.hdr");
    let lw = world(&p, 0, 15);
    let r = map(p.clone(), &paper_rule(no_veil()), Target::Native);
    assert!(r.report.contrast.linear_fallback, "one bin: trimmed away, linear operator");
    assert_eq!(r.report.contrast.operator, OperatorKind::Linear, "linear");
    let want = ward_scale(lw) * lw / 100.0;
    for y in 0..8 {
        assert_eq!(v(&r, y, 3), 0.0, "black stays black");
        assert!((f64::from(v(&r, y, 12)) - want).abs() < 1e-5 * want, "uniform at Ward's scale");
    }
    // The default: the JND curve, through Ward's display luminance at the bright level.
    let r = map(p, &no_veil(), Target::Native);
    assert_eq!(r.report.contrast.operator, OperatorKind::Jnd, "the JND-preserving fallback");
    let bright = f64::from(v(&r, 0, 12));
    assert!(v(&r, 0, 3) < v(&r, 0, 12), "black below the bright level");
    assert!(bright > 0.0 && bright <= 1.0, "on the display: {bright}");
}

#[test]
fn a_scene_above_pcond_top_is_mapped_by_the_paper_and_black_under_pcond() {
    // 10⁸ cd/m² everywhere fits any display: the paper's rules map it with the JND curve,
    // through Ward's display luminance.
    let p = load("all-sun.hdr");
    let lw = world(&p, 0, 0);
    let r = map(p.clone(), &Config::default(), Target::Native);
    let want = jnd_value(lw);
    assert!((f64::from(v(&r, 0, 0)) - want).abs() < 1e-5 * want, "{} vs {want}", v(&r, 0, 0));
    // pcond's histogram stops at LMAX = 10⁷ cd/m², so nothing is inside it: pcond shows a
    // near-black uniform picture (docs/robustness.md), and --compat pcond a black one.
    let pcond = Config { compat: vismatch::pipeline::Compat::Pcond, ..Config::default() };
    let r = map(p, &pcond, Target::Native);
    assert_eq!(r.report.contrast.operator, OperatorKind::Black, "nothing inside pcond's histogram");
    assert!(r.pixels.iter().all(|&x| x == 0.0), "black");
}

#[test]
fn bad_pixels_follow_the_one_rule_and_are_counted() {
    // The veil (auto: the repaired zeros make the field span over 90:1) would add glare to the
    // repaired pixels; without it the rule itself shows.
    let r = render("bad-pixels.pfm", &no_veil());
    let l = &r.report.luminance;
    assert_eq!((l.nonfinite_pixels, l.negative_pixels), (3, 2), "counted before repair");
    let normal = v(&r, 0, 0);
    assert_eq!(v(&r, 2, 3), 0.0, "NaN → 0");
    assert_eq!(v(&r, 7, 9), 0.0, "−∞ → 0");
    assert_eq!(v(&r, 5, 5), normal, "+∞ → the channel's largest finite value");
    assert_eq!(r.pixels[[9, 2, 1]], 0.0, "a negative channel → 0");
    assert!(r.pixels[[9, 2, 0]] > 0.0, "the pixel's other channels stay");
    let strict = run(
        load("bad-pixels.pfm"),
        &Config::default(),
        Target::Native,
        RunOptions { strict: true },
    );
    let e = strict.expect_err("--strict refuses").to_string();
    assert_eq!(e, "3 non-finite and 2 negative pixels (refused by --strict)", "message");
}

/// A small picture with every pixel non-finite or negative, mapped with every target.
#[test]
fn a_picture_of_only_bad_pixels_is_black() {
    let bad = [f32::NAN, f32::NEG_INFINITY, -1.0, -0.0];
    let pixels = Array3::from_shape_fn((3, 4, 3), |(y, x, c)| bad[(y + x + c) % 4]);
    for target in [Target::Native, Target::Srgb] {
        let pic = HdrPicture { pixels: pixels.clone(), info: PictureInfo::new(PictureFormat::Pfm) };
        let r = map(pic, &Config::default(), target);
        assert!(r.pixels.iter().all(|&x| x == 0.0), "{target:?}: nothing visible");
    }
}

#[test]
fn panorama_veil_is_continuous_across_the_seam() {
    let config = Config { projection: Some(Projection::Equirect), ..Config::default() };
    let r = render("panorama.hdr", &config);
    assert_eq!((r.report.fovea.width, r.report.fovea.height), (72, 36), "5° samples over 360×180");
    // The sun is in columns 0 and 1: column 71, across the seam, is 5° from it like column 2.
    for y in [4, 8, 12, 20] {
        let (left, right) = (v(&r, y, 71), v(&r, y, 2));
        assert!((left / right - 1.0).abs() < 0.02, "row {y}: column 71 {left} vs column 2 {right}");
        assert!(v(&r, y, 36) < right, "row {y}: the far side of the sphere is darker");
    }
    // The top row's 72 samples all lie within 2.5° of the pole: their veil, and so their
    // output, must agree (a grid treated as flat would spread them over 360° of azimuth).
    let top: Vec<f32> = (0..72).map(|x| v(&r, 0, x)).collect();
    let (lo, hi) = top.iter().fold((f32::MAX, 0.0f32), |(a, b), &t| (a.min(t), b.max(t)));
    assert!(hi / lo - 1.0 < 0.01, "continuous across the pole: {lo}…{hi}");
}

#[test]
fn fisheye_window_glares_onto_the_room_and_the_black_surround() {
    let r = render("fisheye.hdr", &Config::default());
    assert_eq!(r.report.input.projection, "angular", "VIEW= -vta");
    assert!(v(&r, 20, 20) >= 0.99, "window at white");
    let (near, far) = (v(&r, 26, 20), v(&r, 50, 50));
    assert!(near > far && far > 0.0, "room lit by the window's glare near it: {near} vs {far}");
    // The corners of an angular fisheye look beyond 90° (RADIANCE's -vta is valid up to 180°
    // from the axis): a black surround there, which receives the veil like any dark surface.
    let corner = v(&r, 0, 0);
    assert!(corner > 0.0 && corner < far, "veiled black surround: {corner}");
}
