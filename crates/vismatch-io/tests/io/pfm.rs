//! PFM: colour and grey, both byte orders, bottom-up rows.

use vismatch_io::{
    read_pfm, read_picture, write_picture, Limits, OutputFormat, PictureFormat, WriteOptions,
};

use crate::common::{pixel, ramp};

/// A PFM file by hand: `rows_bottom_up[k]` is the k-th stored row.
fn pfm(magic: &str, w: usize, h: usize, scale: &str, values: &[f32], little: bool) -> Vec<u8> {
    let mut out = format!("{magic}\n{w} {h}\n{scale}\n").into_bytes();
    for v in values {
        out.extend(if little { v.to_le_bytes() } else { v.to_be_bytes() });
    }
    out
}

#[test]
fn rows_are_stored_bottom_up_in_either_byte_order() {
    // 2 wide, 2 high: stored bottom row (1, 2) first, then top row (3, 4).
    let values: Vec<f32> =
        [1.0f32, 2.0, 3.0, 4.0].iter().flat_map(|&v| [v, v * 10.0, -v]).collect();
    for (scale, little) in [("-1.0", true), ("1.0", false), ("-0.5", true), ("2", false)] {
        let pic = read_pfm(&pfm("PF", 2, 2, scale, &values, little)[..], &Limits::default())
            .expect("reads");
        assert_eq!(
            pic.pixels[[0, 0, 0]],
            3.0,
            "top-left is the first pixel of the last stored row ({scale})"
        );
        assert_eq!(pic.pixels[[0, 1, 1]], 40.0, "top-right green ({scale})");
        assert_eq!(pic.pixels[[1, 0, 2]], -1.0, "bottom-left blue, negatives kept ({scale})");
        assert_eq!(pic.pixels[[1, 1, 0]], 2.0, "bottom-right ({scale})");
        assert_eq!(pic.info.format, PictureFormat::Pfm, "format");
    }
}

#[test]
fn grey_is_replicated() {
    let pic = read_pfm(&pfm("Pf", 3, 1, "-1", &[0.5, 7.0, 1e6], true)[..], &Limits::default())
        .expect("reads");
    for (c, v) in [0.5, 7.0, 1e6].into_iter().enumerate() {
        assert_eq!(pixel(&pic.pixels, 0, c), [v; 3], "pixel {c}");
    }
}

#[test]
fn big_picture_with_odd_rows_round_trips_exactly() {
    // Larger than the reader's 32 KB chunk and an odd number of rows (the middle row stays).
    let pic = ramp(101, 77);
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("x.pfm");
    write_picture(&path, pic.view(), OutputFormat::Pfm, &WriteOptions::default()).expect("writes");
    let bytes = std::fs::read(&path).expect("read back");
    assert!(bytes.starts_with(b"PF\n77 101\n-1.0\n"), "little-endian colour header");
    assert_eq!(bytes.len(), 15 + 77 * 101 * 12, "size");
    let back = read_picture(&path, &Limits::default()).expect("reads");
    assert_eq!(back.pixels, pic, "exact");
}

#[test]
fn writer_zeroes_non_finite_and_keeps_negatives() {
    let mut pic = ramp(2, 2);
    pic[[0, 0, 0]] = f32::NAN;
    pic[[0, 1, 1]] = f32::NEG_INFINITY;
    pic[[1, 0, 2]] = -3.5;
    let mut bytes = Vec::new();
    vismatch_io::write_pfm(&mut bytes, pic.view()).expect("writes");
    let back = read_pfm(&bytes[..], &Limits::default()).expect("reads").pixels;
    assert_eq!((back[[0, 0, 0]], back[[0, 1, 1]], back[[1, 0, 2]]), (0.0, 0.0, -3.5), "cleaned");
}
