//! The full operator on a dimmed scene: darker, greyer and blurrier than the
//! same scene at full light, as the paper's Figures 14-18 show.

use ndarray::Array3;
use vismatch::io::{HdrPicture, PictureFormat, PictureInfo};
use vismatch::pipeline::{run, Config, Rendered, RunOptions, Target};

/// A 240×160 scene 12° wide (20 pixels per degree): a coloured 1-pixel
/// checkerboard wall (red/green, so fine detail and colour both show) lit at
/// `l` cd/m², with a window at 300·`l`.
fn scene(l: f32) -> Array3<f32> {
    Array3::from_shape_fn((160, 240, 3), |(y, x, c)| {
        let window = x > 150 && y < 60;
        let base = if window { 300.0 * l } else { l * (0.4 + x as f32 / 240.0) };
        let rgb = if (x + y) % 2 == 0 { [1.0, 0.35, 0.3] } else { [0.3, 0.9, 0.35] };
        base * rgb[c] / 179.0
    })
}

fn render(l: f32) -> Rendered {
    let mut info = PictureInfo::new(PictureFormat::RadianceRgbe);
    info.view = Some("-vtv -vh 12 -vv 8".into());
    run(
        HdrPicture { pixels: scene(l), info },
        &Config::default(),
        Target::Srgb,
        RunOptions::default(),
    )
    .expect("run")
}

/// Mean display luminance, mean saturation (max−min channel) and mean
/// neighbour difference (detail) over the wall region.
fn measures(r: &Rendered) -> (f32, f32, f32) {
    let p = &r.pixels;
    let (mut lum, mut sat, mut detail, mut n) = (0.0, 0.0, 0.0, 0.0);
    for y in 80..150 {
        for x in 10..140 {
            let px = [p[[y, x, 0]], p[[y, x, 1]], p[[y, x, 2]]];
            let l = 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2];
            let l2 =
                0.2126 * p[[y, x + 1, 0]] + 0.7152 * p[[y, x + 1, 1]] + 0.0722 * p[[y, x + 1, 2]];
            lum += l;
            sat += px.iter().cloned().fold(f32::MIN, f32::max)
                - px.iter().cloned().fold(f32::MAX, f32::min);
            detail += (l - l2).abs();
            n += 1.0;
        }
    }
    (lum / n, sat / n, detail / n)
}

#[test]
fn dimmed_scene_is_darker_greyer_and_blurrier() {
    let bright = render(50.0);
    let dim = render(50.0e-4);
    let (lb, sb, db) = measures(&bright);
    let (ld, sd, dd) = measures(&dim);
    for (name, r) in [("bright", &bright), ("dim", &dim)] {
        assert!(
            r.pixels.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{name}: in range"
        );
    }
    let e = &dim.report.effects;
    assert!(e.acuity.applied && e.color.applied, "dim scene calls for acuity and colour: {e:?}");
    let e = &bright.report.effects;
    assert!(!e.acuity.applied && !e.color.applied, "bright scene does not: {e:?}");
    assert!(ld < 0.7 * lb, "darker: {ld} vs {lb}");
    assert!(sd < 0.2 * sb, "greyer: saturation {sd} vs {sb}");
    assert!(dd < 0.5 * db, "blurrier: detail {dd} vs {db}");
}
