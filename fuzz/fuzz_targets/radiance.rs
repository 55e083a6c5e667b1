//! The RADIANCE reader on arbitrary bytes: never a panic, never an unbounded allocation, and a
//! picture it accepts has the shape it declared and finite, non-negative values (RGBE and XYZE
//! cannot encode anything else).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vismatch_fuzz::{check_error, single_thread, FUZZ_LIMITS};
use vismatch_io::read_radiance;

fuzz_target!(init: single_thread(), |data: &[u8]| {
    match read_radiance(data, &FUZZ_LIMITS) {
        Ok(pic) => {
            let (h, w, c) = pic.pixels.dim();
            assert!(h > 0 && w > 0 && c == 3, "accepted a {w}x{h}x{c} picture");
            assert!(
                pic.pixels.iter().all(|v| v.is_finite() && *v >= 0.0),
                "RGBE decoded to a non-finite or negative value"
            );
        }
        Err(e) => check_error(&e),
    }
});
