//! Shared helpers: deterministic pictures, RADIANCE file builders, tool lookup.

use std::path::PathBuf;

use ndarray::{Array3, Axis};

/// A deterministic picture spanning several decades, different in every pixel and channel.
pub(crate) fn ramp(height: usize, width: usize) -> Array3<f32> {
    Array3::from_shape_fn((height, width, 3), |(r, c, ch)| {
        let i = (r * width + c) as f32;
        let decade = ((r + 2 * c + ch) % 9) as f32 - 4.0;
        (1.0 + 0.37 * ((i * 0.71 + ch as f32 * 1.3).sin() + 1.0)) * 10f32.powf(decade)
    })
}

/// Whether `b` is `a` after an RGBE round trip: every component within 1/256 of its pixel's
/// largest component (RADIANCE truncates on write, adds half a unit on read), so the largest
/// component is within 0.4% relative.
pub(crate) fn rgbe_close(a: &Array3<f32>, b: &Array3<f32>) -> bool {
    a.dim() == b.dim()
        && a.lanes(Axis(2)).into_iter().zip(b.lanes(Axis(2))).all(|(pa, pb)| {
            let max = pa.iter().fold(0f32, |m, &v| m.max(v));
            pa.iter().zip(pb.iter()).all(|(&x, &y)| (x - y).abs() <= max / 256.0 * 1.000_01)
        })
}

/// The three channels of one pixel.
pub(crate) fn pixel(a: &Array3<f32>, row: usize, col: usize) -> Vec<f32> {
    (0..3).map(|c| a[[row, col, c]]).collect()
}

/// A RADIANCE file: `#?RADIANCE`, `header` lines, blank line, `resolution`, `body`.
pub(crate) fn hdr_file(header: &[&str], resolution: &str, body: &[u8]) -> Vec<u8> {
    let mut out = b"#?RADIANCE\n".to_vec();
    for line in header {
        out.extend_from_slice(line.as_bytes());
        out.push(b'\n');
    }
    out.extend_from_slice(format!("\n{resolution}\n").as_bytes());
    out.extend_from_slice(body);
    out
}

/// New-style RLE for one scanline, written with literal stretches only (no runs), so that
/// it is independent of the crate's encoder.
pub(crate) fn new_rle_literals(px: &[[u8; 4]]) -> Vec<u8> {
    let len = px.len();
    let mut out = vec![2, 2, byte(len >> 8), byte(len & 255)];
    for comp in 0..4 {
        for chunk in px.chunks(128) {
            out.push(byte(chunk.len()));
            out.extend(chunk.iter().map(|p| p[comp]));
        }
    }
    out
}

/// A RADIANCE binary from pyradiance, or `None` (with a note) when none is installed.
///
/// Looks in `$VISMATCH_RADIANCE_BIN` (set by `.ci/run`, which installs pyradiance), then in
/// the repository's `.venv` (made by `tests/scenes/render.sh`).
pub(crate) fn radiance_tool(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("VISMATCH_RADIANCE_BIN").map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../.venv/lib/python3.11/site-packages/pyradiance/bin")
    });
    let path = dir.join(name);
    if path.is_file() {
        Some(path)
    } else {
        eprintln!("note: skipping: RADIANCE tool {name} not found at {}", path.display());
        None
    }
}

/// Deterministic pseudo-random bytes (xorshift), for fuzz-style tests without a dependency.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    pub(crate) fn below(&mut self, n: usize) -> usize {
        usize::try_from(self.next() % n as u64).expect("below n")
    }
}

/// `v` as a byte; panics (a test bug) when it does not fit.
pub(crate) fn byte(v: usize) -> u8 {
    u8::try_from(v).expect("fits in a byte")
}
