//! Hostile and broken files: the right error variant, never a panic.

use std::io::Cursor;

use vismatch_io::{
    read_pfm, read_picture, read_radiance, write_pfm, write_radiance, IoError, LimitKind, Limits,
    WriteOptions,
};

use crate::common::{hdr_file, ramp, Rng};

fn small_rle_picture() -> Vec<u8> {
    let opts = WriteOptions {
        header_lines: vec!["EXPOSURE=2".into(), "VIEW= -vtv".into(), "some program -x 20".into()],
        ..WriteOptions::default()
    };
    let mut bytes = Vec::new();
    // 20 wide: new RLE; 3 rows.
    write_radiance(&mut bytes, ramp(3, 20).view(), &opts).expect("writes");
    bytes
}

#[test]
fn radiance_truncated_anywhere_is_invalid() {
    let bytes = small_rle_picture();
    read_radiance(&bytes[..], &Limits::default()).expect("the whole file reads");
    // Every proper prefix: inside the magic, the header, the resolution line, each scanline.
    for n in 0..bytes.len() {
        match read_radiance(&bytes[..n], &Limits::default()) {
            Err(IoError::Invalid(msg)) => assert!(!msg.contains('\n'), "one-line message: {msg:?}"),
            other => panic!("prefix of {n} bytes: expected Invalid, got {other:?}"),
        }
    }
    // Flat (old-style) scanlines too.
    let mut flat = Vec::new();
    write_radiance(&mut flat, ramp(3, 5).view(), &WriteOptions::default()).expect("writes");
    for n in 0..flat.len() {
        assert!(
            matches!(read_radiance(&flat[..n], &Limits::default()), Err(IoError::Invalid(_))),
            "flat prefix {n}"
        );
    }
}

#[test]
fn radiance_truncation_messages_say_where() {
    let bytes = small_rle_picture();
    let header_end = bytes.windows(2).position(|w| w == b"\n\n").expect("blank line");
    let msg = |n: usize| {
        read_radiance(&bytes[..n], &Limits::default()).expect_err("truncated").to_string()
    };
    assert!(msg(0).contains("empty"), "{}", msg(0));
    assert!(msg(header_end).contains("header"), "{}", msg(header_end));
    assert!(msg(header_end + 5).contains("resolution line"), "{}", msg(header_end + 5));
    assert!(msg(bytes.len() - 1).contains("scanline 2 of 3"), "{}", msg(bytes.len() - 1));
}

#[test]
fn radiance_garbage_and_zero_size() {
    let cases: [(&[u8], &str); 6] = [
        (b"garbage that is not a picture", "magic"),
        (b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\nnot a resolution\n", "resolution"),
        (b"#?RADIANCE\n\n-Y 0 +X 10\n", "zero height"),
        (b"#?RADIANCE\n\n-Y 10 +X 0\n", "zero width"),
        (b"#?RADIANCE\n\n-Y 1 -Y 1\n", "two Y axes"),
        (b"#?RADIANCE\nEXPOSURE=-1\n\n-Y 1 +X 1\n\x80\x80\x80\x80", "negative exposure"),
    ];
    for (bytes, what) in cases {
        assert!(
            matches!(read_radiance(bytes, &Limits::default()), Err(IoError::Invalid(_))),
            "{what}"
        );
    }
    let unknown = b"#?RADIANCE\nFORMAT=Radiance_spectral\n\n-Y 1 +X 1\n";
    let err = read_radiance(&unknown[..], &Limits::default()).expect_err("refused");
    assert!(matches!(err, IoError::Unsupported(_)), "unknown FORMAT= is Unsupported: {err}");
    assert!(err.to_string().contains("Radiance_spectral"), "names the format: {err}");
}

#[test]
fn radiance_huge_declared_size_is_refused() {
    let bytes = hdr_file(&["FORMAT=32-bit_rle_rgbe"], "-Y 100000 +X 100000", &[]);
    let err = read_radiance(&bytes[..], &Limits::default()).expect_err("refused");
    match err {
        IoError::Limits {
            width: 100_000,
            height: 100_000,
            kind: LimitKind::Pixels,
            requested,
            limit,
        } => {
            assert_eq!((requested, limit), (10_000_000_000, 1 << 28), "size and limit");
        }
        other => panic!("expected Limits, got {other:?}"),
    }
    // Inside the pixel limit but over a tight byte limit.
    let tight = Limits { max_pixels: 1 << 28, max_alloc_bytes: 1 << 20 };
    let bytes = hdr_file(&[], "-Y 1000 +X 1000", &[]);
    assert!(
        matches!(
            read_radiance(&bytes[..], &tight),
            Err(IoError::Limits { kind: LimitKind::AllocBytes, .. })
        ),
        "byte limit"
    );
}

#[test]
fn radiance_corrupted_bytes_never_panic() {
    let good = small_rle_picture();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..3000 {
        let mut bytes = good.clone();
        for _ in 0..1 + rng.below(4) {
            let i = rng.below(bytes.len());
            bytes[i] = u8::try_from(rng.next() & 0xff).expect("byte");
        }
        // Any outcome but a panic; errors must be one line.
        if let Err(e) = read_radiance(&bytes[..], &Limits::default()) {
            assert!(!e.to_string().contains('\n'), "one-line message: {e}");
        }
    }
    // Random tails after a valid header and resolution line.
    for _ in 0..500 {
        let len = rng.below(300);
        let tail: Vec<u8> =
            (0..len).map(|_| u8::try_from(rng.next() & 0xff).expect("byte")).collect();
        let _ = read_radiance(&hdr_file(&[], "-Y 7 +X 30", &tail)[..], &Limits::default());
    }
}

fn small_pfm() -> Vec<u8> {
    let mut bytes = Vec::new();
    write_pfm(&mut bytes, ramp(3, 4).view()).expect("writes");
    bytes
}

#[test]
fn pfm_truncated_anywhere_is_invalid() {
    let bytes = small_pfm();
    read_pfm(&bytes[..], &Limits::default()).expect("whole file reads");
    for n in 0..bytes.len() {
        assert!(
            matches!(read_pfm(&bytes[..n], &Limits::default()), Err(IoError::Invalid(_))),
            "PFM prefix {n}"
        );
    }
}

#[test]
fn pfm_garbage_zero_size_and_huge() {
    let cases: [&[u8]; 7] = [
        b"P6\n1 1\n255\n",
        b"PF\n0 5\n-1.0\n",
        b"PF\n5 0\n-1.0\n",
        b"PF\n2 2\n0\n",
        b"PF\nx 2\n-1\n",
        b"PF\n2 2\nnan\n",
        b"PFgarbage",
    ];
    for bytes in cases {
        let r = read_pfm(bytes, &Limits::default());
        assert!(
            matches!(r, Err(IoError::Invalid(_))),
            "{:?}: {r:?}",
            String::from_utf8_lossy(bytes)
        );
    }
    let huge = b"PF\n100000 100000\n-1.0\n";
    assert!(
        matches!(
            read_pfm(&huge[..], &Limits::default()),
            Err(IoError::Limits { kind: LimitKind::Pixels, .. })
        ),
        "huge PFM"
    );
    let long_token = format!("PF\n{} 1\n-1\n", "9".repeat(100));
    assert!(
        matches!(read_pfm(long_token.as_bytes(), &Limits::default()), Err(IoError::Invalid(_))),
        "long token"
    );
}

#[test]
fn read_picture_sorts_files_by_signature() {
    let dir = tempfile::tempdir().expect("tempdir");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).expect("saves");
        p
    };
    type Check = fn(&IoError) -> bool;
    let cases: [(&str, &[u8], Check); 6] = [
        ("empty.hdr", b"", |e| matches!(e, IoError::Invalid(_))),
        ("junk.hdr", b"hello world", |e| matches!(e, IoError::Invalid(_))),
        ("pic.png", b"\x89PNG\r\n\x1a\n....", |e| matches!(e, IoError::Unsupported(_))),
        ("pic.jpg", b"\xff\xd8\xff\xe0....", |e| matches!(e, IoError::Unsupported(_))),
        ("cut.exr", b"\x76\x2f\x31\x01\x02\x00", |e| matches!(e, IoError::Invalid(_))),
        ("huge.pfm", b"Pf\n100000 100000\n-1\n", |e| matches!(e, IoError::Limits { .. })),
    ];
    for (name, bytes, want) in cases {
        let err = read_picture(&write(name, bytes), &Limits::default()).expect_err(name);
        assert!(want(&err), "{name}: {err:?}");
    }
    let missing =
        read_picture(&dir.path().join("missing.hdr"), &Limits::default()).expect_err("missing");
    assert!(
        matches!(missing, IoError::Io(ref e) if e.kind() == std::io::ErrorKind::NotFound),
        "{missing:?}"
    );
}

#[test]
fn pfm_corrupted_bytes_never_panic() {
    let good = small_pfm();
    let mut rng = Rng(12345);
    for _ in 0..2000 {
        let mut bytes = good.clone();
        let i = rng.below(20.min(bytes.len()));
        bytes[i] = u8::try_from(rng.next() & 0xff).expect("byte");
        let _ = read_pfm(Cursor::new(&bytes), &Limits::default());
    }
}
