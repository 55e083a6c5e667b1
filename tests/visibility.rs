//! The visibility analysis (docs/visibility.md) against published thresholds: targets just
//! under and just over Table 1's threshold on backgrounds from 10⁻³ to 10⁴ cd/m², a glare
//! source that an old observer's eye scatters enough to hide a target a young one sees, and the
//! command line's maps and targets.

use crate::util::{vismatch, write_hdr};
use ndarray::Array3;
use vismatch::io::{read_picture, HdrPicture, Limits, PictureFormat, PictureInfo};
use vismatch::pipeline::visibility::{NamedRect, TargetReport, VisibilityRequest};
use vismatch::pipeline::{run, Config, Effect, RunOptions, Target};

const K: f32 = 179.0;

/// Table 1's threshold at `la` cd/m², as an f32 picture value.
fn threshold(la: f64) -> f32 {
    vismatch::core::cast::to_f32(vismatch::tvi::threshold(la))
}
/// 256×192 pixels over 16°×12°: 16 pixels a degree.
const VIEW: &str = "-vtv -vh 16 -vv 12";
const TARGET: [usize; 4] = [126, 94, 4, 4];

/// A uniform background of `bg` cd/m² with a 4×4 target of `target` cd/m² at the centre and,
/// when given, a glare source of `glare` cd/m² (a 6×6 disc) `offset` pixels to its right.
fn scene(bg: f32, target: f32, glare: Option<(f32, usize)>) -> HdrPicture {
    let [tx, ty, tw, th] = TARGET;
    let pixels = Array3::from_shape_fn((192, 256, 3), |(y, x, _)| {
        let in_target = x >= tx && x < tx + tw && y >= ty && y < ty + th;
        let l = match glare {
            Some((g, off))
                if (x as i64 - (tx + off) as i64).pow(2) + (y as i64 - 96).pow(2) < 9 =>
            {
                g
            }
            _ if in_target => target,
            _ => bg,
        };
        l / K
    });
    let mut info = PictureInfo::new(PictureFormat::RadianceRgbe);
    info.view = Some(VIEW.to_string());
    HdrPicture { pixels, info }
}

fn config(veil: Effect, age: Option<f64>) -> Config {
    Config {
        veil,
        acuity: Effect::Off,
        color: Effect::Off,
        age,
        visibility: VisibilityRequest {
            maps: false,
            targets: vec![NamedRect { name: "target".into(), rect: TARGET }],
        },
        ..Config::default()
    }
}

fn target_of(pic: HdrPicture, config: &Config) -> TargetReport {
    let r = run(pic, config, Target::Srgb, RunOptions::default()).expect("maps");
    r.report.targets.into_iter().next().expect("one target")
}

#[test]
fn targets_either_side_of_table_1s_threshold() {
    for log_bg in -3..=4 {
        let bg = 10f32.powi(log_bg);
        let th = threshold(f64::from(bg));
        for (k, visible) in [(0.8f32, false), (1.25, true)] {
            let t = target_of(scene(bg, bg + k * th, None), &config(Effect::Off, None));
            assert_eq!(
                t.visible.scene, visible,
                "{k} thresholds on {bg} cd/m²: {:.3} JND ({t:?})",
                t.contrast_jnd
            );
            // The adaptation is the 1° around the target, a little above the background.
            let near = (t.contrast_jnd / f64::from(k) - 1.0).abs();
            assert!(near < 0.2, "{k} thresholds on {bg}: {:.3} JND", t.contrast_jnd);
            // The display never shows it more visibly than the scene (the JND ceiling), to the
            // precision of the JND tables (10⁻⁵).
            assert!(t.display.contrast_jnd <= t.contrast_jnd * (1.0 + 1e-5), "{t:?}");
        }
    }
}

#[test]
fn an_old_eye_loses_a_target_to_glare_that_a_young_eye_sees() {
    // A target 8 thresholds over a 1 cd/m² background, and a 20 000 cd/m² lamp 2° away.
    let bg = 1.0f32;
    let th = threshold(1.0);
    let target = bg + 8.0 * th;
    let glare = Some((2e4f32, 32));
    let young = target_of(scene(bg, target, glare), &config(Effect::On, Some(25.0)));
    let old = target_of(scene(bg, target, glare), &config(Effect::On, Some(75.0)));
    let old_no_glare = target_of(scene(bg, target, None), &config(Effect::On, Some(75.0)));
    assert!(young.visible.scene, "a 25-year-old sees it: {young:?}");
    assert!(old_no_glare.visible.scene, "a 75-year-old sees it without the lamp: {old_no_glare:?}");
    assert!(!old.visible.scene, "but not beside the lamp: {old:?}");
    assert!(
        old.veil > 2.0 * young.veil,
        "the old eye scatters more: {} vs {}",
        old.veil,
        young.veil
    );
}

#[test]
fn the_maps_and_the_targets_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = scene(1.0, 1.0 + 3.0 * threshold(1.0), None);
    let input = write_hdr(dir.path(), "t.hdr", &p.pixels, Some(VIEW));
    let targets = dir.path().join("targets.json");
    std::fs::write(&targets, r#"[{"name": "sign", "rect": [126, 94, 4, 4]}]"#).unwrap();
    let (png, pfm, fc, json) = (
        dir.path().join("v.png"),
        dir.path().join("v.pfm"),
        dir.path().join("fc.pfm"),
        dir.path().join("r.json"),
    );
    let o = vismatch()
        .arg(&input)
        .arg("-o")
        .arg(dir.path().join("o.png"))
        .arg("--visibility")
        .arg(&png)
        .arg("--visibility-loss")
        .arg(&pfm)
        .arg("--falsecolor")
        .arg(&fc)
        .arg("--targets")
        .arg(&targets)
        .arg("--json")
        .arg(&json)
        .arg("--explain")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("target sign:") && err.contains("visible"), "explained: {err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let t = &report["targets"][0];
    assert_eq!(t["name"], "sign", "{t}");
    assert_eq!(t["visible"]["scene"], true, "{t}");
    assert!((t["contrast_jnd"].as_f64().unwrap() - 3.0).abs() < 0.5, "{t}");
    assert!(t["luminance"].as_f64().unwrap() > t["surround"].as_f64().unwrap(), "{t}");
    assert_eq!(report["observer"]["veil_fraction"], 0.087, "the paper's observer");
    // The false-colour PNG has the legend at its left; the PFMs hold the numbers.
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (356, 192), "100 pixels of legend");
    let lum = read_picture(&fc, &Limits::default()).unwrap();
    let corner = lum.pixels[[0, 0, 0]];
    assert!((corner - 1.0).abs() < 0.01, "cd/m² (RGBE-rounded), not picture units: {corner}");
    let loss = read_picture(&pfm, &Limits::default()).unwrap();
    assert!(loss.pixels.iter().all(|v| v.is_finite() && *v >= 0.0), "losses are counts");

    // Bad targets are the targets file's error, and nothing is written.
    std::fs::write(&targets, r#"[{"name": "sign", "rect": [1, 2]}]"#).unwrap();
    let out = dir.path().join("none.png");
    let o =
        vismatch().arg(&input).arg("-o").arg(&out).arg("--targets").arg(&targets).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("targets.json"), "named");
    assert!(!out.exists(), "nothing written");
    for (args, why) in
        [(&["--age", "150"][..], "invalid age"), (&["--pigment=-1"][..], "invalid pigmentation")]
    {
        let o = vismatch().arg(&input).arg("-o").arg(&out).args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(why), "{args:?}");
    }
}

#[test]
fn the_cie_model_ages_the_veil() {
    let p = || scene(1.0, 1.0, Some((2e4, 32)));
    let veil_at = |model, age| {
        let c = Config { veil_model: model, age, ..config(Effect::On, None) };
        target_of(p(), &c).veil
    };
    use vismatch::pipeline::VeilModel::{Cie, Paper};
    let (paper, cie25, cie70) =
        (veil_at(Paper, None), veil_at(Cie, Some(25.0)), veil_at(Cie, Some(70.0)));
    assert!(paper > 0.0 && cie25 > 0.0, "{paper} {cie25}");
    assert!(cie70 > 1.5 * cie25, "older, more veil: {cie25} -> {cie70}");
    let aged = veil_at(Paper, Some(70.0));
    assert!(
        (aged / paper - 2.0).abs() < 0.05,
        "Stiles-Holladay at 70 doubles it: {paper} -> {aged}"
    );
}
