//! The veil normalised by the centre's weights ([`VeilNorm::Reference`]) against eq 9's own.

mod common;

use common::{at, grid, noise, rel};
use vismatch_glare::{
    grid_solid_angles, veil, veil_normalised, Veil, VeilNorm, VeilParams, VeilSum,
};

const SUMS: [VeilSum; 2] = [VeilSum::Direct, VeilSum::Tree { opening: 0.25 }];

/// A strip of `n` samples 1° apart along the horizon, centred on the axis.
fn strip(n: usize) -> Vec<Option<glam::DVec3>> {
    (0..n).map(|k| at(k as f64 - (n as f64 - 1.0) / 2.0)).collect()
}

/// Normalised by sample `centre` of the `w`-wide grid `dirs`, with the grid's solid angles.
fn centred(
    dirs: &[Option<glam::DVec3>],
    w: usize,
    colors: &[[f32; 3]],
    centre: usize,
    sum: VeilSum,
) -> Veil {
    let omega = grid_solid_angles(dirs, w, dirs.len() / w);
    let norm = VeilNorm::Reference { index: centre, solid_angle: &omega };
    veil_normalised(dirs, colors, &VeilParams::PAPER, sum, norm).expect("valid input")
}

#[test]
fn a_uniform_field_is_unchanged_and_its_centre_keeps_the_papers_veil() {
    let (w, h) = (15, 11);
    let dirs = grid(w, h, 1.0);
    let colors = vec![[2.0f32, 30.0, 500.0]; dirs.len()];
    let centre = h / 2 * w + w / 2;
    for sum in SUMS {
        let v = centred(&dirs, w, &colors, centre, sum);
        for (c, (&got, &l)) in v.light[centre].iter().zip(&colors[centre]).enumerate() {
            let want = 0.087 * f64::from(l);
            assert!(rel(f64::from(got), want) < 1e-5, "{sum:?} centre {c}");
        }
        for (i, la) in v.adapt(&colors).expect("lengths").iter().enumerate() {
            for c in 0..3 {
                assert!(
                    rel(f64::from(la[c]), f64::from(colors[i][c])) < 1e-5,
                    "{sum:?} sample {i}"
                );
            }
        }
        // The corners have the fewest neighbours: the least veil, the most direct light.
        assert!(v.light[0][0] < v.light[centre][0] && v.direct[0] > v.direct[centre]);
        assert!((v.direct[centre] - 0.913).abs() < 1e-12, "centre: the paper's 0.913");
    }
}

#[test]
fn no_sample_is_veiled_more_than_eq_9_and_the_centre_exactly_as_eq_9() {
    let (w, h) = (21, 13);
    let dirs = grid(w, h, 1.3);
    let colors: Vec<[f32; 3]> = noise(dirs.len() * 3, 7)
        .chunks_exact(3)
        .map(|c| [10f32.powf(6.0 * c[0]), 10f32.powf(6.0 * c[1]), 10f32.powf(6.0 * c[2])])
        .collect();
    let centre = h / 2 * w + w / 2;
    let eq9 = veil(&dirs, &colors, &VeilParams::PAPER).expect("valid input");
    let v = centred(&dirs, w, &colors, centre, VeilSum::Direct);
    for (i, (a, b)) in v.light.iter().zip(&eq9).enumerate() {
        for c in 0..3 {
            assert!(a[c] <= b[c] * (1.0 + 1e-6), "sample {i}: {} above eq 9's {}", a[c], b[c]);
        }
    }
    assert_eq!(v.light[centre], eq9[centre], "the centre is eq 9's");
    // The border loses about half its surround: the left edge's middle gets 40-70% of eq 9.
    let edge = h / 2 * w;
    let share = f64::from(v.light[edge][1]) / f64::from(eq9[edge][1]);
    assert!((0.4..0.7).contains(&share), "edge share {share}");
}

/// La along a strip whose right `bright` samples are 10⁶ and the rest 1: a monotone step.
/// Equal cells, for a strip of `n`.
fn equal(n: usize) -> Vec<f64> {
    grid_solid_angles(&strip(n), n, 1)
}

fn step_adaptation(n: usize, bright: usize, norm: VeilNorm) -> Vec<f32> {
    let dirs = strip(n);
    let colors: Vec<[f32; 3]> =
        (0..n).map(|k| if k + bright >= n { [1e6; 3] } else { [1.0; 3] }).collect();
    let v = veil_normalised(&dirs, &colors, &VeilParams::PAPER, VeilSum::Direct, norm)
        .expect("valid input");
    v.adapt(&colors).expect("lengths").iter().map(|c| c[1]).collect()
}

#[test]
fn a_step_stays_monotone_under_the_centres_normalisation_and_not_under_eq_9() {
    for (n, bright) in [(41, 5), (41, 20), (9, 1), (64, 2)] {
        let omega = equal(n);
        let norm = VeilNorm::Reference { index: n / 2, solid_angle: &omega };
        let la = step_adaptation(n, bright, norm);
        for k in 1..n {
            assert!(
                la[k] >= la[k - 1],
                "{n}/{bright}: La falls at {k}: {} then {}",
                la[k - 1],
                la[k]
            );
        }
    }
    // Eq 9: the dark end, with neighbours on one side only, weighs the bright end more than
    // the sample beside it does.
    let la = step_adaptation(41, 5, VeilNorm::Eq9);
    assert!(
        la[0] > la[1],
        "eq 9's dark edge is brighter than its neighbour: {} vs {}",
        la[0],
        la[1]
    );
}

#[test]
fn without_a_usable_reference_it_is_eq_9() {
    let mut dirs = strip(7);
    dirs[3] = None;
    let colors: Vec<[f32; 3]> = (0..7).map(|k| [k as f32; 3]).collect();
    let eq9 = veil(&dirs, &colors, &VeilParams::PAPER).expect("valid input");
    let omega = equal(7);
    let beyond = VeilNorm::Reference { index: 99, solid_angle: &omega };
    for norm in [VeilNorm::Eq9, VeilNorm::Reference { index: 3, solid_angle: &omega }, beyond] {
        let v = veil_normalised(&dirs, &colors, &VeilParams::PAPER, VeilSum::Direct, norm)
            .expect("valid input");
        assert_eq!(v.light, eq9, "{norm:?}");
        assert!(v.direct.iter().all(|&d| d == 0.913), "{norm:?}");
    }
}

#[test]
fn the_picture_gets_the_interpolated_direct_share() {
    // 1×4 picture of 10 under a 2×1 grid: direct 0.913 on the left sample, 0.95 on the right.
    let veil = Veil { light: vec![[0.0; 3], [1.0; 3]], direct: vec![0.913, 0.95] };
    let mut pixels = ndarray::Array3::<f32>::from_elem((1, 4, 3), 10.0);
    vismatch_glare::apply_veil_to_picture(&mut pixels, &veil, 2, 1, Default::default())
        .expect("valid input");
    // Pixels 0 and 3 hold the edge samples; 1 and 2 are ¼ and ¾ of the way.
    for (x, t) in [0.0, 0.25, 0.75, 1.0].into_iter().enumerate() {
        let want = (0.913 + t * (0.95 - 0.913)) * 10.0 + t;
        assert!((f64::from(pixels[[0, x, 0]]) - want).abs() < 1e-5, "pixel {x}");
    }
    let short = Veil { light: vec![[0.0; 3]; 2], direct: vec![0.9] };
    let mut p = ndarray::Array3::<f32>::zeros((1, 4, 3));
    assert!(
        vismatch_glare::apply_veil_to_picture(&mut p, &short, 2, 1, Default::default()).is_err()
    );
}

#[test]
fn solid_angles_follow_the_grid_and_refuse_nothing() {
    // 1° steps: about (π/180)² sr per cell, smaller off-axis in elevation (cos el).
    let dirs = grid(9, 7, 1.0);
    let omega = grid_solid_angles(&dirs, 9, 7);
    let one = (1f64.to_radians()).powi(2);
    assert!(rel(omega[3 * 9 + 4], one) < 1e-3, "centre cell {}", omega[3 * 9 + 4]);
    assert!(omega[0] < omega[3 * 9 + 4], "corner cells are smaller here");
    // A strip uses its one step squared; a lone sample or one without a direction gets 0.
    assert!(rel(grid_solid_angles(&strip(5), 5, 1)[2], one) < 1e-3);
    assert_eq!(grid_solid_angles(&strip(1), 1, 1), vec![0.0]);
    let mut holes = dirs.clone();
    holes[10] = None;
    let o = grid_solid_angles(&holes, 9, 7);
    assert_eq!(o[10], 0.0);
    assert!(o[11] > 0.0 && o[1] > 0.0, "neighbours use one-sided differences");
    assert_eq!(grid_solid_angles(&dirs, 8, 7), vec![0.0; dirs.len()], "wrong shape: all 0");
    // A wrong length of solid angles is an error, not a panic.
    let colors = vec![[1.0f32; 3]; dirs.len()];
    let norm = VeilNorm::Reference { index: 0, solid_angle: &omega[..5] };
    assert!(veil_normalised(&dirs, &colors, &VeilParams::PAPER, VeilSum::Direct, norm).is_err());
}
