//! Applying the veil to the picture (eq 11): bilinear between foveal sample centres.

use ndarray::Array3;
use vismatch_glare::{apply_to_picture, GlareError, VeilParams};

const P: VeilParams = VeilParams::PAPER;

/// A veil that is linear in the sample indices, a + b·i + c·j, per channel.
fn ramp(fw: usize, fh: usize) -> Vec<[f32; 3]> {
    (0..fh)
        .flat_map(|j| {
            (0..fw).map(move |i| {
                [1.0 + 2.0 * i as f32 + 3.0 * j as f32, 10.0 * i as f32, 5.0 * j as f32]
            })
        })
        .collect()
}

#[test]
fn hits_sample_values_at_sample_centres() {
    // 3 pixels per sample: sample (i, j) is centred on pixel (3j + 1, 3i + 1).
    let (fw, fh) = (4, 3);
    let veil = ramp(fw, fh);
    let mut pic = Array3::from_elem((3 * fh, 3 * fw, 3), 2.0f32);
    apply_to_picture(&mut pic, &veil, fw, fh, &P).expect("ok");
    for j in 0..fh {
        for i in 0..fw {
            for c in 0..3 {
                let want = 0.913 * 2.0 + veil[j * fw + i][c];
                let got = pic[[3 * j + 1, 3 * i + 1, c]];
                assert!(
                    (got - want).abs() < 1e-5,
                    "sample ({i}, {j}) channel {c}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn reproduces_a_linear_veil_and_clamps_at_the_edges() {
    let (fw, fh) = (5, 4);
    let veil = ramp(fw, fh);
    let (rows, cols) = (23, 37);
    let mut pic = Array3::zeros((rows, cols, 3));
    apply_to_picture(&mut pic, &veil, fw, fh, &P).expect("ok");
    for y in 0..rows {
        for x in 0..cols {
            // Position in sample units, clamped to the outermost centres.
            let sx = ((x as f64 + 0.5) / cols as f64 * fw as f64 - 0.5).clamp(0.0, (fw - 1) as f64);
            let sy = ((y as f64 + 0.5) / rows as f64 * fh as f64 - 0.5).clamp(0.0, (fh - 1) as f64);
            let want = [1.0 + 2.0 * sx + 3.0 * sy, 10.0 * sx, 5.0 * sy];
            for c in 0..3 {
                let got = f64::from(pic[[y, x, c]]);
                assert!(
                    (got - want[c]).abs() < 1e-4,
                    "pixel ({x}, {y}) channel {c}: {got} vs {}",
                    want[c]
                );
            }
        }
    }
    // Corners hold the corner samples.
    assert_eq!(pic[[0, 0, 0]], 1.0, "top left");
    assert_eq!(pic[[rows - 1, cols - 1, 1]], 40.0, "bottom right");
}

#[test]
fn is_continuous_between_samples() {
    let (fw, fh) = (6, 5);
    let veil: Vec<[f32; 3]> = (0..fw * fh).map(|k| [((k * 7919) % 13) as f32; 3]).collect();
    let (rows, cols) = (50, 60);
    let mut pic = Array3::zeros((rows, cols, 3));
    apply_to_picture(&mut pic, &veil, fw, fh, &P).expect("ok");
    // Neighbouring pixels are fw/cols = 0.1 sample apart; samples differ by at most 12, so a
    // step exceeds 1.2 only if the interpolation jumps.
    for y in 0..rows {
        for x in 1..cols {
            let d = (pic[[y, x, 0]] - pic[[y, x - 1, 0]]).abs();
            assert!(d <= 1.2 + 1e-4, "jump {d} at ({x}, {y})");
        }
    }
    for y in 1..rows {
        for x in 0..cols {
            let d = (pic[[y, x, 0]] - pic[[y - 1, x, 0]]).abs();
            assert!(d <= 12.0 * 5.0 / 50.0 + 1e-4, "jump {d} at ({x}, {y})");
        }
    }
}

#[test]
fn works_for_grids_larger_than_the_picture_and_single_samples() {
    let mut pic = Array3::from_elem((1, 1, 3), 10.0f32);
    apply_to_picture(&mut pic, &[[1.0, 2.0, 3.0]], 1, 1, &VeilParams::PCOND).expect("ok");
    assert_eq!(pic.as_slice().expect("standard layout"), &[10.2, 11.2, 12.2], "0.92·10 + Lv");
    let mut pic = Array3::zeros((2, 2, 3));
    apply_to_picture(&mut pic, &ramp(8, 8), 8, 8, &P).expect("ok");
    assert!(pic.iter().all(|v| v.is_finite()), "finite");
}

#[test]
fn bad_grids_and_shapes_are_errors() {
    let mut pic = Array3::zeros((4, 4, 3));
    let veil = vec![[0.0f32; 3]; 6];
    for (fw, fh) in [(2, 2), (0, 6), (6, 0), (usize::MAX, 2)] {
        assert!(
            matches!(
                apply_to_picture(&mut pic, &veil, fw, fh, &P),
                Err(GlareError::GridMismatch { .. })
            ),
            "{fw}x{fh}"
        );
    }
    let mut rgba = Array3::zeros((4, 4, 4));
    assert_eq!(
        apply_to_picture(&mut rgba, &veil, 3, 2, &P),
        Err(GlareError::ChannelCount { channels: 4 }),
        "RGBA"
    );
    let mut empty = Array3::zeros((0, 0, 3));
    assert_eq!(apply_to_picture(&mut empty, &veil, 3, 2, &P), Ok(()), "empty picture");
}
