//! What the fuzz targets share: tight limits, the error check, and the decoding of fuzz bytes
//! into a small picture and a configuration for the pipeline target.

use ndarray::Array3;
use vismatch_io::{HdrPicture, IoError, Limits, PictureFormat, PictureInfo};
use vismatch_pipeline::{
    run, Compat, Config, Contrast, Effect, PipelineError, Projection, RunOptions, Target,
};

/// Limits small enough that a fuzzed header cannot make a run slow or large: 2¹⁵ pixels (one
/// more than the longest run-length-encoded scanline, so the flat fallback for longer ones is
/// reachable) and 512 KiB, exactly what the RADIANCE reader needs for a picture at the pixel
/// limit, so its budget for the encoded data runs out too. With 2²⁰ pixels and 64 MiB a few
/// bytes of old-style run-length repeats declared a picture that took milliseconds to decode;
/// the limit logic itself is tested in vismatch-io.
pub const FUZZ_LIMITS: Limits = Limits { max_pixels: 1 << 15, max_alloc_bytes: 1 << 19 };

/// Makes rayon's global pool the calling thread alone, so the readers' and the operator's
/// parallel loops run inline on libFuzzer's thread: no hand-off to a worker and back on every
/// input, and coverage that does not depend on scheduling. Called by each target's `init`.
pub fn single_thread() {
    // An error means the pool was already built; it is then used as it is.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).use_current_thread().build_global();
}

/// A reader's error must be one non-empty line (the CLI prints it after the file name).
pub fn check_error(e: &IoError) {
    let msg = e.to_string();
    assert!(!msg.is_empty() && !msg.contains('\n'), "error message is one line: {msg:?}");
}

/// A picture and a configuration for [`run_case`].
#[derive(Debug)]
pub struct Case {
    /// Raw RGB values, shape (rows, columns, 3), any f32 bit pattern.
    pub pixels: Array3<f32>,
    /// A valid configuration.
    pub config: Config,
    /// Output colour space.
    pub target: Target,
}

fn effect(b: u8) -> Effect {
    [Effect::Auto, Effect::On, Effect::Off][usize::from(b % 3)]
}

/// Six bytes of options, then the pixels as little-endian f32 (missing ones are 0): at most
/// 16×16 pixels, so one run takes milliseconds. `None` when there are not six bytes.
pub fn decode_case(data: &[u8]) -> Option<Case> {
    let (head, rest) = data.split_at_checked(6)?;
    let (w, h) = (1 + usize::from(head[0] % 16), 1 + usize::from(head[1] % 16));
    let flags = head[2];
    let pcond = flags & 4 != 0;
    // pcond's foveal grid follows the view, not the picture: a wide view of a tiny picture
    // would be a grid of 10⁵-10⁶ samples and an O(n²) veil (as in pcond), a hang rather than a
    // finding; pcond cases keep to perspective views of at most 40° both ways (a 36° view of a
    // 1×14 picture is 155° tall: 19 000 samples, 23 s).
    let (projection, fov) = if pcond {
        let a = 1.0 + f64::from(head[5] % 40);
        (Projection::Perspective, (a, Some(a)))
    } else {
        let p = Projection::ALL[usize::from(head[4]) % Projection::ALL.len()];
        (p, (1.0 + f64::from(head[5]), None))
    };
    let config = Config {
        contrast: [Contrast::Human, Contrast::Linear, Contrast::None][usize::from(flags % 3)],
        compat: if pcond { Compat::Pcond } else { Compat::Paper },
        linear: flags & 8 != 0,
        veil: effect(head[3]),
        acuity: effect(head[3] / 3),
        color: effect(head[3] / 9),
        projection: Some(projection),
        fov: Some(fov),
        ..Config::default()
    };
    let target = if flags & 16 == 0 { Target::Srgb } else { Target::Native };
    let mut values = rest.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let pixels = Array3::from_shape_fn((h, w, 3), |_| values.next().unwrap_or(0.0));
    Some(Case { pixels, config, target })
}

/// Runs the operator on `case`; panics on a failure that valid input must not produce or on a
/// non-finite (or, for 8/16-bit targets, out-of-range) output value.
pub fn run_case(case: Case) {
    let pic = HdrPicture { pixels: case.pixels, info: PictureInfo::new(PictureFormat::Pfm) };
    match run(pic, &case.config, case.target, RunOptions::default()) {
        Ok(r) => {
            for v in &r.pixels {
                assert!(v.is_finite(), "non-finite output {v} for {:?}", case.config);
                if case.target == Target::Srgb {
                    assert!((0.0..=1.0).contains(v), "sRGB output {v} outside [0, 1]");
                }
            }
            for [lw, ld] in &r.report.mapping {
                assert!(lw.is_finite() && ld.is_finite(), "mapping ({lw}, {ld})");
            }
        }
        // A field of view the projection cannot show is a refusal, not a failure.
        Err(PipelineError::View(_)) => {}
        Err(e) => panic!("valid configuration failed: {e} ({:?})", case.config),
    }
}
