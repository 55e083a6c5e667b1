//! Property tests of the whole operator over generated pictures (the ceilings themselves are
//! proved on generated histograms in `crates/vismatch-histogram/tests/properties.rs`, the
//! readers' round trips in `crates/vismatch-io/tests/io/props.rs`).
//!
//! Case counts are small so CI stays fast; for a longer local run set `PROPTEST_CASES`, e.g.
//! `PROPTEST_CASES=2000 cargo test --release --test integration properties` (every property
//! test in the workspace honours it). A failure's seed is saved in
//! `tests/properties.proptest-regressions` (proptest's default persistence) and replayed
//! first on every later run: commit it with the fix. (Issue 19: one failure of
//! `linear_ceiling_picture_is_unchanged_by_scaling_the_world` was seen with failures not
//! persisted, so its seed was lost; 43 000 further cases, 40 000 of them in one release run of
//! 896 s, did not fail again. A later CI failure of a histogram property, the JND curve's
//! slope at a table-piece boundary, did keep its seed: see
//! `crates/vismatch-histogram/tests/ceilings_hold.proptest-regressions` and its fix.)

use glam::DVec3;
use ndarray::Array3;
use proptest::prelude::*;
use vismatch::glare::{veil, VeilParams, VeilWeight};
use vismatch::io::{HdrPicture, PictureFormat, PictureInfo};
use vismatch::pipeline::fovea::sample_geometry;
use vismatch::pipeline::{
    run, Compat, Config, Contrast, Effect, OperatorKind, Projection, Rendered, RunOptions, Target,
    View, ViewOptions,
};

/// `PROPTEST_CASES` when set, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// A raw value (cd/m² / 179) spread log-uniformly over `decades` from 10^`lo`, with exact zeros
/// one time in `1 + zeros` when `zeros` > 0.
/// Without zeros the strategy has no zero branch at all: a weight-0 branch would still be what
/// proptest shrinks toward, reporting pictures the strategy never generates.
fn value(lo: f64, decades: f64, zeros: u32) -> BoxedStrategy<f32> {
    let positive = (0.0f64..1.0).prop_map(move |t| {
        #[expect(clippy::cast_possible_truncation, reason = "10^±12 / 179 is well inside f32")]
        let v = (10f64.powf(lo + decades * t) / 179.0) as f32;
        v
    });
    if zeros == 0 {
        return positive.boxed();
    }
    prop_oneof![1 => Just(0.0f32), zeros => positive].boxed()
}

/// A grey or coloured picture of 1 to 24 pixels a side (see [`value`]).
fn picture(lo: f64, decades: f64, zeros: u32) -> impl Strategy<Value = Array3<f32>> {
    (1usize..=24, 1usize..=24, any::<bool>()).prop_flat_map(move |(h, w, grey)| {
        prop::collection::vec(value(lo, decades, zeros), h * w * 3).prop_map(move |mut v| {
            if grey {
                for px in v.chunks_exact_mut(3) {
                    px[1] = px[0];
                    px[2] = px[0];
                }
            }
            Array3::from_shape_vec((h, w, 3), v).expect("shape")
        })
    })
}

fn effect() -> impl Strategy<Value = Effect> {
    prop_oneof![Just(Effect::Auto), Just(Effect::On), Just(Effect::Off)]
}

/// Any valid configuration: ceiling, rules, effects, projection and field of view, display.
///
/// pcond's rules size the foveal grid by the view alone (no cap at the picture size), so a
/// 170° view of a 2×2 picture means a 1309×1309 grid and an O(n²) veil of days, as in pcond
/// itself; its cases keep to perspective views of at most 40°.
fn config() -> impl Strategy<Value = Config> {
    let view = prop_oneof![
        (10.0f64..170.0, 10.0f64..170.0).prop_map(|a| (Projection::Perspective, a)),
        (10.0f64..=360.0, 10.0f64..=360.0).prop_map(|a| (Projection::Angular, a)),
        (10.0f64..=180.0, 10.0f64..=180.0).prop_map(|a| (Projection::Hemispherical, a)),
        Just((Projection::Equirect, (360.0, 180.0))),
    ];
    let contrast = prop_oneof![Just(Contrast::Human), Just(Contrast::Linear), Just(Contrast::None)];
    (
        contrast,
        any::<bool>(),
        any::<bool>(),
        (effect(), effect(), effect()),
        view,
        2.0f64..1e4,
        2.0f64..1e4,
    )
        .prop_map(
            |(contrast, pcond, linear, (veil, acuity, color), (projection, (h, v)), max, range)| {
                Config {
                    contrast,
                    compat: if pcond { Compat::Pcond } else { Compat::Paper },
                    linear,
                    veil,
                    acuity,
                    color,
                    projection: Some(if pcond { Projection::Perspective } else { projection }),
                    fov: Some(if pcond { (h.min(40.0), Some(v.min(40.0))) } else { (h, Some(v)) }),
                    display_max: max,
                    display_range: range,
                    ..Config::default()
                }
            },
        )
}

fn render(pixels: Array3<f32>, config: &Config, target: Target) -> Rendered {
    let pic = HdrPicture { pixels, info: PictureInfo::new(PictureFormat::RadianceRgbe) };
    run(pic, config, target, RunOptions::default()).expect("a valid configuration maps any picture")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), ..ProptestConfig::default() })]

    /// Twenty-four decades of finite input, any valid configuration: every output is finite,
    /// 8/16-bit targets lie in [0, 1], and the mapping table is monotonic inside the display.
    #[test]
    fn no_finite_input_gives_a_non_finite_output(
        p in picture(-12.0, 24.0, 8), config in config(), srgb in any::<bool>()
    ) {
        let target = if srgb { Target::Srgb } else { Target::Native };
        let r = render(p, &config, target);
        for &v in &r.pixels {
            prop_assert!(v.is_finite() && v >= 0.0, "output {}", v);
            prop_assert!(!srgb || v <= 1.0, "sRGB output {} above 1", v);
        }
        let (hi, lo) = (config.display_max, config.display_max / config.display_range);
        let mut last = 0.0;
        for &[lw, ld] in &r.report.mapping {
            prop_assert!(lw.is_finite() && ld.is_finite(), "mapping ({}, {})", lw, ld);
            if r.report.contrast.operator == OperatorKind::Histogram {
                prop_assert!(ld >= lo * (1.0 - 1e-12) && ld <= hi * (1.0 + 1e-12), "Ld {} outside [{}, {}]", ld, lo, hi);
                prop_assert!(ld >= last, "mapping not monotonic at {}", lw);
            }
            last = ld;
        }
    }

    /// Under the linear ceiling (eq 5c), and with the linear operator it falls back to, the
    /// display picture depends on luminance ratios only: scaling the world by k changes nothing.
    /// The veil is linear in luminance, so it may run; acuity and colour loss depend on
    /// absolute levels and are off. There are no black pixels: the histogram of a picture with
    /// black starts at the absolute 10⁻⁴ cd/m² visibility floor, which does not scale. k is a
    /// power of two so that the f32 scaling is exact
    /// (otherwise a sample rounding across a bin edge changes P by one sample); every
    /// luminance stays above the 10⁻⁴ cd/m² floor. The mapping is evaluated exactly: the
    /// table of `vismatch_pipeline::lut` holds its 7·10⁻⁴ relative error but its nodes need
    /// not fall at the same place in a world scaled by k, which near black is more than the
    /// 10⁻⁷ asked here (seen once in ~10⁴ cases: 4.2·10⁻⁷ against 0).
    #[test]
    fn linear_ceiling_picture_is_unchanged_by_scaling_the_world(
        p in picture(0.0, 4.0, 0), n in -6i32..=8, veil in any::<bool>()
    ) {
        let config = Config {
            contrast: Contrast::Linear,
            veil: if veil { Effect::On } else { Effect::Off },
            acuity: Effect::Off,
            color: Effect::Off,
            fov: Some((60.0, None)),
            map_exact: true,
            ..Config::default()
        };
        let k = 2f32.powi(n);
        let a = render(p.clone(), &config, Target::Native);
        let b = render(p.mapv(|v| v * k), &config, Target::Native);
        for (x, y) in a.pixels.iter().zip(b.pixels.iter()) {
            prop_assert!((x - y).abs() <= 1e-5 * x.abs().max(1e-2), "{} vs {} after ×{}", x, y, k);
        }
    }
}

/// The mapping of `r` at world luminance `lw`: within the display, and its slope at most the
/// ceiling's bound, ΔLt(Ld)/ΔLt(Lw) (Table 1) or Ld/Lw, with float rounding as the only
/// allowance. Returns Ld.
fn check_ceiling_at(
    r: &Rendered,
    human: bool,
    lw: f64,
    ld_range: (f64, f64),
) -> Result<f64, TestCaseError> {
    let ld = r.mapping.display_luminance(lw);
    let (lo, hi) = ld_range;
    prop_assert!(
        ld >= lo * (1.0 - 1e-12) && ld <= hi * (1.0 + 1e-12),
        "Ld {} outside [{}, {}]",
        ld,
        lo,
        hi
    );
    let slope = r.mapping.slope(lw);
    let bound = if human { vismatch::tvi::ceiling_ratio(ld, lw) } else { ld / lw };
    prop_assert!(
        slope <= bound * (1.0 + 1e-9),
        "{:?}: slope {} above the bound {} at Lw {} (Ld {}), {:.6}×",
        r.report.contrast.operator,
        slope,
        bound,
        lw,
        ld,
        slope / bound
    );
    Ok(ld)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), ..ProptestConfig::default() })]

    /// The ceilings hold strictly through the whole operator (issue 20): on any picture, for
    /// either ceiling and any display, whatever the effects decide, the mapping's slope is at
    /// most the ceiling's bound at every world luminance probed — at and between the bin
    /// centres and beyond both ends of the histogram — with no tolerance derived from the
    /// trimming's convergence; and the mapping is monotonic and within [Ldmin, Ldmax].
    #[test]
    fn r20_the_mapping_never_exceeds_its_ceiling(
        p in picture(-6.0, 14.0, 4),
        human in any::<bool>(),
        ld_max in 10.0f64..2000.0,
        range in 10.0f64..1e5,
        veil in effect(),
        probes in prop::collection::vec(-0.1f64..1.1, 64),
    ) {
        let config = Config {
            contrast: if human { Contrast::Human } else { Contrast::Linear },
            display_max: ld_max,
            display_range: range,
            veil,
            fov: Some((60.0, None)),
            ..Config::default()
        };
        let r = render(p, &config, Target::Srgb);
        if r.report.contrast.operator == OperatorKind::Black {
            return Ok(());
        }
        let [lo, hi] = r.report.contrast.histogram_range;
        let (blo, bhi) = (lo.ln(), hi.ln());
        let ld_range = (ld_max / range, ld_max);
        let mut xs: Vec<f64> = probes.iter().map(|t| blo + t * (bhi - blo)).collect();
        xs.extend(r.report.mapping.iter().map(|[lw, _]| lw.ln()));
        xs.sort_by(f64::total_cmp);
        let mut last = 0.0;
        for x in xs {
            let ld = check_ceiling_at(&r, human, x.exp(), ld_range)?;
            prop_assert!(ld >= last, "not monotonic at Lw {}", x.exp());
            last = ld;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(12), ..ProptestConfig::default() })]

    /// Same bytes for any thread count (rayon pools of 1 and 2 threads).
    #[test]
    fn one_and_two_threads_give_the_same_bits(p in picture(-3.0, 9.0, 8), config in config()) {
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("pool");
        let a = one.install(|| render(p.clone(), &config, Target::Srgb));
        let b = two.install(|| render(p, &config, Target::Srgb));
        let bits = |r: &Rendered| r.pixels.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(&a), bits(&b), "pixels");
        prop_assert_eq!(&a.report.mapping, &b.report.mapping, "mapping");
    }
}

/// A view of `projection` spanning `h`° by `v`°.
fn view(projection: Projection, h: f64, v: f64, w: usize, ht: usize) -> View {
    View::resolve(&ViewOptions::default(), Some(projection), Some((h, Some(v))), w, ht, 1.0)
        .expect("valid view")
        .expect("a view")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(64), ..ProptestConfig::default() })]

    /// Eq 9 is a weighted mean of the other samples: over a uniform field of luminance L the
    /// veil is 0.087·L at every sample with another sample less than 90° away, whatever the
    /// projection — near the panorama's poles and seam, at the fisheye rim — and the weights.
    #[test]
    fn uniform_field_veil_is_0_087_l(
        projection in prop_oneof![Just(Projection::Perspective), Just(Projection::Angular), Just(Projection::Equirect)],
        h in 20.0f64..170.0, fw in 2usize..30, fh in 2usize..30, l in 1e-6f32..1e9, exact in any::<bool>()
    ) {
        let v = match projection {
            Projection::Equirect => view(projection, 360.0, 180.0, fw, fh),
            _ => view(projection, h, (h * fh as f64 / fw as f64).clamp(5.0, 170.0), fw, fh),
        };
        let (dirs, _) = sample_geometry(&v, fw, fh);
        let params = VeilParams { weight: if exact { VeilWeight::Exact } else { VeilWeight::Paper }, ..VeilParams::PAPER };
        let lv = veil(&dirs, &vec![[l; 3]; dirs.len()], &params).expect("veil");
        for (i, d) in dirs.iter().enumerate() {
            let Some(d) = d else { continue };
            let nearest = dirs.iter().enumerate().filter(|&(j, _)| j != i).flat_map(|(_, e)| e.map(|e| d.dot(e))).fold(-1.0f64, f64::max);
            if nearest.abs() < 1e-9 {
                continue; // the nearest other sample exactly at 90°: either answer is right
            }
            let want = if nearest > 0.0 { 0.087 * f64::from(l) } else { 0.0 };
            let got = f64::from(lv[i][1]);
            prop_assert!((got - want).abs() <= 1e-6 * want.max(1e-30), "sample {}: veil {} vs {}", i, got, want);
        }
    }
}

#[test]
fn panorama_samples_cover_the_sphere_once() {
    let (fw, fh) = (72, 36);
    let v = view(Projection::Equirect, 360.0, 180.0, fw, fh);
    let (dirs, omega) = sample_geometry(&v, fw, fh);
    let total: f64 = omega.iter().sum();
    let sphere = 4.0 * std::f64::consts::PI;
    assert!((total / sphere - 1.0).abs() < 5e-3, "solid angles sum to 4π: {total}");
    let up = DVec3::Z;
    for (k, d) in dirs.iter().enumerate() {
        let d = d.expect("every panorama cell has a direction");
        let (row, col) = (k / fw, k % fw);
        // Row r is centred at latitude 90° − (r + ½)·5°.
        let lat = d.dot(up).asin().to_degrees();
        let want = 90.0 - (row as f64 + 0.5) * 5.0;
        assert!((lat - want).abs() < 1e-9, "cell ({row}, {col}) at latitude {lat}, not {want}");
        // Across the seam, column 71 is the neighbour of column 0.
        if col == 0 {
            let across = dirs[k + fw - 1].expect("direction");
            let step = d.dot(across).acos().to_degrees();
            let along = d.dot(dirs[k + 1].expect("direction")).acos().to_degrees();
            assert!((step - along).abs() < 1e-9, "row {row}: seam step {step}° vs {along}°");
        }
    }
}

#[test]
fn fisheye_samples_cover_the_hemisphere() {
    // A 180° angular fisheye: the cells whose centres look less than 90° from the axis cover the
    // hemisphere in front (the corners look behind, RADIANCE's -vta being valid to 180°).
    let n = 90;
    let v = view(Projection::Angular, 180.0, 180.0, n, n);
    let (dirs, omega) = sample_geometry(&v, n, n);
    let axis = v.frame().0;
    let front: f64 = dirs
        .iter()
        .zip(&omega)
        .filter(|(d, _)| d.is_some_and(|d| d.dot(axis) > 0.0))
        .map(|(_, w)| w)
        .sum();
    let half = 2.0 * std::f64::consts::PI;
    assert!((front / half - 1.0).abs() < 0.02, "inside the circle: 2π, got {front}");
}

/// The sRGB transfer function (IEC 61966-2-1) in f64, clamped to [0, 1]: the reference the
/// integer outputs are checked against.
fn srgb(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(16), ..ProptestConfig::default() })]

    /// The integer outputs round-trip too: PNG (8 and 16 bit) and TIFF (8 and 16 bit) store
    /// round(sRGB(v) · max) for every channel, and read back as exactly that code. (RADIANCE,
    /// OpenEXR and PFM round trips are in vismatch-io's properties; JPEG is lossy by design.)
    #[test]
    fn png_and_tiff_store_the_srgb_code_of_every_value(
        w in 1usize..20, h in 1usize..12, values in prop::collection::vec(-0.1f32..1.2, 20 * 12 * 3)
    ) {
        use vismatch::io::{write_picture, OutputFormat, WriteOptions};
        let p = Array3::from_shape_fn((h, w, 3), |(y, x, c)| values[(y * w + x) * 3 + c]);
        let dir = tempfile::tempdir().expect("tempdir");
        for (format, ext, depth) in [(OutputFormat::Png, "png", 8u8), (OutputFormat::Png, "png", 16), (OutputFormat::Tiff, "tif", 8), (OutputFormat::Tiff, "tif", 16)] {
            let path = dir.path().join(format!("o{depth}.{ext}"));
            let opts = WriteOptions { depth: Some(depth), ..WriteOptions::default() };
            write_picture(&path, p.view(), format, &opts).expect("writes");
            let img = image::open(&path).expect("reads back").into_rgb16();
            let max = if depth == 8 { 255.0 } else { 65535.0 };
            for ((x, y, px), c) in img.enumerate_pixels().flat_map(|(x, y, px)| (0..3).map(move |c| ((x, y, px), c))) {
                let v = p[[y as usize, x as usize, c]];
                #[expect(clippy::cast_possible_truncation, reason = "a code of at most 65535")]
                let want = (srgb(f64::from(v)) * max).round() as u16;
                // image widens 8-bit codes to 16 bits as k·257.
                let got = if depth == 8 { px[c] / 257 } else { px[c] };
                prop_assert_eq!(got, want, "{} {}-bit at ({}, {}) channel {}: value {}", ext, depth, x, y, c, v);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(24), ..ProptestConfig::default() })]

    /// The ceilings hold through a sequence too (docs/sequences.md): frames of one picture
    /// scaled up and down by up to four decades (a light switched, the sun behind a cloud), some
    /// of them black, mapped with their temporal state: every frame's mapping keeps under its
    /// ceiling, is monotonic and within the display, and every output is finite.
    #[test]
    fn sequences_keep_under_the_ceiling(
        p in picture(-3.0, 8.0, 4),
        human in any::<bool>(),
        scales in prop::collection::vec(prop_oneof![1 => Just(0.0f32), 6 => -4.0f32..4.0], 2..5),
        probes in prop::collection::vec(-0.1f64..1.1, 32),
    ) {
        use vismatch::pipeline::temporal::{Adapter, FovealLevels, TemporalModel};
        use vismatch::pipeline::{run_adapted, Adaptation};
        let config = Config {
            contrast: if human { Contrast::Human } else { Contrast::Linear },
            fov: Some((60.0, None)),
            ..Config::default()
        };
        let mut adapter = Adapter::for_config(TemporalModel::default(), &config).expect("valid");
        for s in scales {
            let k = if s == 0.0 { 0.0 } else { 10f32.powf(s) };
            let pic = HdrPicture {
                pixels: p.mapv(|v| v * k),
                info: PictureInfo::new(PictureFormat::RadianceRgbe),
            };
            let mut follow = |own: &FovealLevels| Ok((adapter.next(own).0, String::new()));
            let r = run_adapted(pic, &config, Target::Srgb, RunOptions::default(), Adaptation::Follow(&mut follow))
                .expect("a frame maps");
            prop_assert!(r.pixels.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)), "pixels in [0, 1]");
            if r.report.contrast.operator == OperatorKind::Black {
                continue;
            }
            let [lo, hi] = r.report.contrast.histogram_range;
            let (blo, bhi) = (lo.ln(), hi.ln());
            let mut xs: Vec<f64> = probes.iter().map(|t| blo + t * (bhi - blo)).collect();
            xs.extend(r.report.mapping.iter().map(|[lw, _]| lw.ln()));
            xs.sort_by(f64::total_cmp);
            let mut last = 0.0;
            for x in xs {
                let ld = check_ceiling_at(&r, human, x.exp(), (1.0, 100.0))?;
                prop_assert!(ld >= last, "not monotonic at Lw {}", x.exp());
                last = ld;
            }
        }
    }
}

/// Which way a ramp rises.
#[derive(Clone, Copy, Debug)]
enum Rise {
    Right,
    Left,
    Down,
    Up,
}

/// A `w`×`h` grey ramp rising as `rise` says, log-uniform from 10^`lo` cd/m² over `decades`,
/// its last `lamp` columns (or rows) along the rise a glare source `jump` decades brighter.
fn ramp(
    w: usize,
    h: usize,
    rise: Rise,
    lo: f64,
    decades: f64,
    lamp: usize,
    jump: f64,
) -> Array3<f32> {
    let along = |x: usize, y: usize| -> (f64, bool) {
        let fx = |x: usize| if w > 1 { x as f64 / (w - 1) as f64 } else { 0.0 };
        let fy = |y: usize| if h > 1 { y as f64 / (h - 1) as f64 } else { 0.0 };
        let (t, lit) = match rise {
            Rise::Right => (fx(x), x + lamp >= w),
            Rise::Left => (1.0 - fx(x), x < lamp),
            Rise::Down => (fy(y), y + lamp >= h),
            Rise::Up => (1.0 - fy(y), y < lamp),
        };
        (t, lit)
    };
    Array3::from_shape_fn((h, w, 3), |(y, x, _)| {
        let (t, lit) = along(x, y);
        let log = lo + decades * t + if lit { jump } else { 0.0 };
        #[expect(clippy::cast_possible_truncation, reason = "10^±15 / 179 is well inside f32")]
        let v = (10f64.powf(log) / 179.0) as f32;
        v
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(40), ..ProptestConfig::default() })]

    /// Issue 19: a monotone picture maps to a monotone 8-bit picture through the default
    /// operator — veil, acuity and colour as `auto` decides — in every direction, with a glare
    /// source at the bright end or none. Eq 9's own normalisation fails this at the dark edge
    /// (its border samples weigh distant light up to twice as much); the centre's
    /// normalisation (`vismatch_glare::VeilNorm::Reference`) keeps it.
    #[test]
    fn monotone_ramps_map_to_monotone_8_bit_pictures(
        w in 2usize..48, h in 2usize..48,
        rise in prop_oneof![Just(Rise::Right), Just(Rise::Left), Just(Rise::Down), Just(Rise::Up)],
        lo in -9.0f64..4.0, decades in 0.3f64..18.0,
        lamp in 0usize..4, jump in 1.0f64..6.0,
    ) {
        let p = ramp(w, h, rise, lo, decades, lamp, jump);
        let r = render(p, &Config::default(), Target::Srgb);
        // 8-bit codes of the grey channel.
        let code = |y: usize, x: usize| (f64::from(r.pixels[[y, x, 1]]) * 255.0).round();
        let rows_rise = matches!(rise, Rise::Right | Rise::Left);
        let cols_rise = matches!(rise, Rise::Down | Rise::Up);
        let sign = if matches!(rise, Rise::Left | Rise::Up) { -1.0 } else { 1.0 };
        if rows_rise {
            for y in 0..h {
                for x in 1..w {
                    prop_assert!(sign * (code(y, x) - code(y, x - 1)) >= 0.0,
                        "{:?}: row {} not monotone at column {}: {} then {}", rise, y, x, code(y, x - 1), code(y, x));
                }
            }
        }
        if cols_rise {
            for x in 0..w {
                for y in 1..h {
                    prop_assert!(sign * (code(y, x) - code(y - 1, x)) >= 0.0,
                        "{:?}: column {} not monotone at row {}: {} then {}", rise, x, y, code(y - 1, x), code(y, x));
                }
            }
        }
    }
}
