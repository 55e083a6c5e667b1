//! RADIANCE's own regression test of pcond (`test-pcond` in RADIANCE's test/px/Makefile):
//! `pcond -h` on its 544 × 544 test picture, a fisheye capture of a sunset, must stay within
//! `radcompare -h -rms 0.03 -rel 0.007 -max 0.2` of its reference output, ref/pcondh.hdr.
//! `vismatch pcond -h` is held to the same test, with its default (grouped) veil sum and with
//! every pair (`--veil-opening 0`).
//!
//! The picture and its reference are RADIANCE's and are not shipped here. Point
//! `VISMATCH_RADIANCE_TEST_PX` at a folder holding `ref/test.hdr` and `ref/pcondh.hdr` (RADIANCE's
//! test/px, from a checkout of LBNL-ETA/Radiance) to run the test; without it the test says so
//! on standard error and passes.

use crate::measure::{pictures, Measured};
use std::path::PathBuf;
use std::process::Command;

/// RADIANCE's bar (test/px/Makefile's `IMG_CMP`).
const RMS: f64 = 0.03;
const MAX: f64 = 0.2;

#[test]
fn vismatch_pcond_h_passes_radiances_own_pcond_test() {
    let Some(dir) = std::env::var_os("VISMATCH_RADIANCE_TEST_PX").map(PathBuf::from) else {
        eprintln!(
            "radiance test/px: not run (set VISMATCH_RADIANCE_TEST_PX to RADIANCE's test/px folder)"
        );
        return;
    };
    let (input, reference) = (dir.join("ref/test.hdr"), dir.join("ref/pcondh.hdr"));
    let out = tempfile::tempdir().expect("temporary folder");
    for (what, extra) in [("grouped veil (default)", None), ("every pair", Some("0"))] {
        let pic = out.path().join("pcondh.hdr");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_vismatch"));
        cmd.arg("pcond");
        if let Some(r) = extra {
            cmd.args(["--veil-opening", r]);
        }
        let status = cmd.arg("-h").arg(&input).arg(&pic).status().expect("vismatch runs");
        assert!(status.success(), "{what}: vismatch pcond -h failed: {status}");
        let mut m = Measured::default();
        pictures(&reference, &pic, &mut m).unwrap_or_else(|e| panic!("{what}: {e}"));
        eprintln!(
            "radiance test/px, {what}: radcompare RMS {:.4} (limit {RMS}), max {:.3} (limit {MAX})",
            m.rad_rms, m.rad_max
        );
        assert!(m.rad_rms <= RMS && m.rad_max <= MAX, "{what}: {m:?}");
    }
}
