//! Readers refuse oversized declarations before allocating, and a short file declaring a large
//! picture costs only what it contains. Measured with the process's peak virtual memory
//! (`VmPeak`, which counts even untouched allocations), so this is its own test binary with a
//! single test: nothing else runs in the process meanwhile. Linux only; skips elsewhere.

use vismatch_io::{read_pfm, read_picture, read_radiance, IoError, Limits};

fn vm_peak_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmPeak:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn declared_sizes_do_not_allocate() {
    let Some(before) = vm_peak_kib() else {
        eprintln!("note: skipping: no /proc/self/status");
        return;
    };
    let limits = Limits::default();
    // Over the limits: refused outright.
    let huge = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n";
    assert!(
        matches!(read_radiance(&huge[..], &limits), Err(IoError::Limits { .. })),
        "RADIANCE limit"
    );
    let huge = b"PF\n100000 100000\n-1.0\n";
    assert!(matches!(read_pfm(&huge[..], &limits), Err(IoError::Limits { .. })), "PFM limit");
    // Within the limits (16000² pixels would need ~4 GB) but truncated after a few bytes.
    let mut short = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 16000 +X 16000\n".to_vec();
    short.extend([2, 2, 0x3e, 0x80, 128 + 100, 7]);
    assert!(
        matches!(read_radiance(&short[..], &limits), Err(IoError::Invalid(_))),
        "RADIANCE truncated"
    );
    let mut short = b"PF\n16000 16000\n-1.0\n".to_vec();
    short.extend([0; 1000]);
    assert!(matches!(read_pfm(&short[..], &limits), Err(IoError::Invalid(_))), "PFM truncated");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("short.hdr");
    std::fs::write(&path, b"#?RADIANCE\n\n-Y 16000 +X 16000\n\x02\x02").expect("saves");
    assert!(matches!(read_picture(&path, &limits), Err(IoError::Invalid(_))), "file truncated");

    // An OpenEXR whose data window was patched from 1×1 to 16000×16000.
    let exr_path = dir.path().join("short.exr");
    let mut exr = tiny_exr(dir.path());
    for name in [&b"dataWindow\0box2i\0"[..], &b"displayWindow\0box2i\0"[..]] {
        let at =
            exr.windows(name.len()).position(|w| w == name).expect("attribute") + name.len() + 4;
        exr[at + 8..at + 16].copy_from_slice(&[0x7f, 0x3e, 0, 0, 0x7f, 0x3e, 0, 0]);
    }
    std::fs::write(&exr_path, exr).expect("saves");
    let r = read_picture(&exr_path, &limits);
    assert!(matches!(r, Err(IoError::Invalid(_))), "EXR truncated: {r:?}");

    let after = vm_peak_kib().expect("still readable");
    let grown_mib = after.saturating_sub(before) / 1024;
    // Worker threads reserve stacks and malloc arenas (64 MiB each with glibc); the readers
    // would need 1 GB (RADIANCE) to 3 GB (PFM, OpenEXR) if they trusted the header.
    assert!(grown_mib < 512, "peak virtual memory grew by {grown_mib} MiB");
}

/// A valid 1×1 RGB f32 OpenEXR file.
fn tiny_exr(dir: &std::path::Path) -> Vec<u8> {
    let path = dir.join("tiny.exr");
    let pic = ndarray::Array3::from_elem((1, 1, 3), 1.0f32);
    vismatch_io::write_picture(
        &path,
        pic.view(),
        vismatch_io::OutputFormat::Exr,
        &Default::default(),
    )
    .expect("writes");
    std::fs::read(path).expect("reads")
}
