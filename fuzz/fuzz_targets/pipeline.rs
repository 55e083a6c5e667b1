//! The whole operator on a small decoded picture built from arbitrary bytes (any f32 bit
//! pattern, NaN and infinities included) and options chosen by the first bytes: a valid
//! configuration on any picture maps without error, and every output value is finite (and in
//! [0, 1] for 8/16-bit targets).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vismatch_fuzz::{decode_case, run_case, single_thread};

fuzz_target!(init: single_thread(), |data: &[u8]| {
    if let Some(case) = decode_case(data) {
        run_case(case);
    }
});
