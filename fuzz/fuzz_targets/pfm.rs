//! The PFM reader on arbitrary bytes: never a panic, and what it accepts writes back and reads
//! again bit for bit (except non-finite values, which the writer, being an output, makes 0).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vismatch_fuzz::{check_error, single_thread, FUZZ_LIMITS};
use vismatch_io::{read_pfm, write_pfm};

fuzz_target!(init: single_thread(), |data: &[u8]| {
    match read_pfm(data, &FUZZ_LIMITS) {
        Ok(pic) => {
            let mut bytes = Vec::new();
            write_pfm(&mut bytes, pic.pixels.view()).expect("an accepted picture writes");
            let back = read_pfm(&bytes[..], &FUZZ_LIMITS).expect("what we wrote reads");
            let finite = |v: &f32| if v.is_finite() { v.to_bits() } else { 0 };
            let (a, b): (Vec<u32>, Vec<u32>) = (
                pic.pixels.iter().map(finite).collect(),
                back.pixels.iter().map(|v| v.to_bits()).collect(),
            );
            assert_eq!(a, b, "PFM round trip is exact for finite values");
        }
        Err(e) => check_error(&e),
    }
});
