//! pcond's full-resolution point samples, drawn exactly as pcond draws them.
//!
//! pcond (`getlumsamp` in pcond3.c) adds to its histogram `16 × foveal samples` pixel
//! luminances (at most one per pixel), picked by a sequential sampling walk over the file's
//! scanlines driven by `drand48()`, never seeded (RADIANCE's `frandom()` on Unix).
//! Reproducing that walk makes `--compat pcond` count the very pixels pcond counts, so the
//! comparison with pcond is not limited by sampling noise: on the tiny-sources scene the
//! mapping difference under the linear ceiling fell from 0.076 to 0.004 log10 (measured in
//! docs/pcond-compat.md). The walk is sequential by nature; it visits each pixel position
//! once, so it costs about one pass over the luminances.

use drand48::DRAND48;
use vismatch_io::ScanOrder;

/// The state an unseeded `drand48()` starts from in GNU libc, which the Linux builds of
/// RADIANCE (pyradiance's among them) use. POSIX documents 0x1234ABCD330E, which BSD and
/// macOS libcs use; glibc zero-fills its state until `srand48` is called, so its first draw
/// is 11 / 2^48. pcond never seeds it.
pub const GLIBC_DRAND48_INITIAL_STATE: i64 = 0;

/// pcond's point samples per foveal sample (`comphist`: `nlumsamp = fvxr*fvyr*16`).
pub const PCOND_POINTS_PER_FOVEAL_SAMPLE: usize = 16;

/// pcond's point sampler: one `drand48()` stream for the whole run.
///
/// pcond draws a first set of samples for the histogram and, when it simulates the veil, a
/// second set when it recomputes the histogram after veiling (`compveil` calls `comphist`
/// again), continuing the same stream. Drawing twice from one sampler reproduces both.
pub struct PcondPointSampler {
    rng: DRAND48,
}

impl Default for PcondPointSampler {
    fn default() -> Self {
        Self::new()
    }
}

impl PcondPointSampler {
    /// A sampler in the state pcond starts in.
    pub fn new() -> Self {
        Self { rng: DRAND48::seed(GLIBC_DRAND48_INITIAL_STATE) }
    }

    /// The luminances of `n` pixels (capped at the pixel count) chosen as pcond chooses them.
    ///
    /// `lum` is the picture's luminance in standard layout (`height` rows of `width`);
    /// `order` is the order its pixels had in the file, which is the order pcond walks. pcond
    /// stores the samples from the last slot down; so does this, so sums run in its order.
    pub fn draw(
        &mut self,
        lum: &[f32],
        width: usize,
        height: usize,
        order: ScanOrder,
        n: usize,
    ) -> Vec<f64> {
        let total = width * height;
        let n = n.min(total).min(lum.len());
        let mut out = vec![0.0; n];
        if n == 0 {
            return out;
        }
        let scan_len = order.scan_len(width, height);
        let scans = total / scan_len.max(1);
        let mut need = n; // samples still to draw (pcond's `n`)
        let mut pixels_left = total as f64; // pixels not yet passed (`npleft`)
        let mut remaining = 0usize; // pixels left of the current scanline (`x`)
        let mut scan = 0usize; // scanlines read so far
        while need > 0 {
            if remaining == 0 {
                if scan == scans {
                    break; // pcond would report a read error; every sample is drawn by then
                }
                scan += 1;
                remaining = scan_len;
            }
            // Skip ahead by the distance to the next sample: the smallest `skip` whose
            // cumulative probability reaches a uniform draw, each pixel being chosen with
            // probability need / pixels_left given that none before it was.
            let draw = self.rng.drand48();
            let mut skip = 0usize;
            let mut cumulative = 0.0f64;
            loop {
                let left = pixels_left - skip as f64;
                if left <= 0.0 {
                    break;
                }
                cumulative += (1.0 - cumulative) * need as f64 / left;
                if cumulative >= draw {
                    break;
                }
                skip += 1;
            }
            let step = skip + 1;
            if remaining < step {
                // Past the end of this scanline: pcond drops the draw and reads the next line.
                pixels_left -= remaining as f64;
                remaining = 0;
                continue;
            }
            remaining -= step;
            let (row, col) = order.pixel(width, height, (scan - 1) * scan_len + remaining);
            need -= 1;
            out[need] = f64::from(lum[row * width + col]);
            pixels_left -= step as f64;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One set of samples from a fresh stream (pcond's first draw).
    fn pcond_point_samples(
        lum: &[f32],
        w: usize,
        h: usize,
        order: ScanOrder,
        n: usize,
    ) -> Vec<f64> {
        PcondPointSampler::new().draw(lum, w, h, order, n)
    }

    #[test]
    fn drand48_is_the_c_library_sequence() {
        // glibc's drand48() after no srand48(), printed with Python's ctypes (repr).
        let mut g = DRAND48::seed(GLIBC_DRAND48_INITIAL_STATE);
        let expected = [3.907985046680551e-14, 0.0009853946746503084, 0.04163100159461308];
        for (i, e) in expected.into_iter().enumerate() {
            assert_eq!(g.drand48(), e, "draw {i}");
        }
    }

    #[test]
    fn samples_are_distinct_pixels_spread_over_the_picture() {
        // Each pixel's luminance is its own file index, so the samples name the pixels.
        let (w, h) = (64, 48);
        let lum: Vec<f32> = (0..w * h).map(|i| i as f32).collect();
        let s = pcond_point_samples(&lum, w, h, ScanOrder::default(), 300);
        assert_eq!(s.len(), 300, "all samples drawn");
        let mut sorted = s.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        assert_eq!(sorted.len(), 300, "no pixel twice");
        let top_half = s.iter().filter(|&&v| v < (w * h / 2) as f64).count();
        assert!((100..200).contains(&top_half), "both halves sampled: {top_half} in the top");
    }

    #[test]
    fn file_order_decides_which_pixels() {
        // The same walk over a bottom-to-top file lands on the mirrored rows.
        let (w, h) = (16, 8);
        let lum: Vec<f32> = (0..w * h).map(|i| i as f32).collect();
        let std = pcond_point_samples(&lum, w, h, ScanOrder::default(), 20);
        let flipped = ScanOrder { bottom_to_top: true, ..ScanOrder::default() };
        let up = pcond_point_samples(&lum, w, h, flipped, 20);
        for (a, b) in std.iter().zip(&up) {
            let (ia, ib) =
                (vismatch_core::cast::floor_index(*a), vismatch_core::cast::floor_index(*b));
            let (ra, ca) = (ia / w, ia % w);
            let (rb, cb) = (ib / w, ib % w);
            assert_eq!((rb, cb), (h - 1 - ra, ca), "sample {a} mirrored to {b}");
        }
    }

    #[test]
    fn a_second_draw_continues_the_stream() {
        let (w, h) = (64, 48);
        let lum: Vec<f32> = (0..w * h).map(|i| i as f32).collect();
        let mut s = PcondPointSampler::new();
        let first = s.draw(&lum, w, h, ScanOrder::default(), 200);
        let second = s.draw(&lum, w, h, ScanOrder::default(), 200);
        assert_eq!(first, pcond_point_samples(&lum, w, h, ScanOrder::default(), 200), "fresh");
        assert_ne!(first, second, "the second set comes from later draws");
    }

    #[test]
    fn never_more_samples_than_pixels() {
        let lum = [1.0f32; 6];
        let s = pcond_point_samples(&lum, 3, 2, ScanOrder::default(), 100);
        assert_eq!(s, vec![1.0; 6], "every pixel once");
    }
}
