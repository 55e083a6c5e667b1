//! Conformance with RADIANCE's `pcond`, checked against the real pcond (pyradiance 1.3.1's
//! RADIANCE 6.0a binaries) on the scenes of `tests/scenes/`.
//!
//! For every scene and every option set of [`OPTION_SETS`], pcond and `vismatch pcond` run
//! with the same options; the test compares their mappings (`-x`), their pictures and their
//! headers, and fails when a figure exceeds its tolerance ([`tolerance::for_case`], each with
//! its reason). A second test runs both on malformed input and checks that vismatch fails as
//! docs/robustness.md ("The rules") says. The measured table goes to `target/conformance/`
//! and, with `VISMATCH_UPDATE_COMPAT_DOC=1`, into docs/pcond-compat.md. A third, [`golden`],
//! hashes every output of the corpus and the scenes against tests/data/golden/hashes.tsv. A fourth,
//! [`radiance_px`], runs RADIANCE's own regression test of `pcond -h` on its own test picture
//! when `VISMATCH_RADIANCE_TEST_PX` points at RADIANCE's test/px folder.
//!
//! RADIANCE is found through `VISMATCH_RADIANCE_BIN` or the venv `.ci/run` makes
//! (`$VISMATCH_VENV`, default `<repo>/.venv`). Without it the tests print a notice and pass,
//! except under CI (`CI` set), where a missing oracle is a failure.

mod golden;
mod malformed;
mod measure;
mod oracle;
mod radiance_px;
mod ran2tiff;
mod report;
mod reports;
mod tolerance;

use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// The option sets the issue names, run for every scene.
pub(crate) const OPTION_SETS: [&str; 10] =
    ["", "-h", "-l", "-s", "-v", "-a", "-c", "-w", "-h -u 300 -d 1000", "-e +2"];

#[test]
fn vismatch_pcond_agrees_with_pcond_on_every_scene_and_option_set() {
    let Some(tools) = oracle::Radiance::find() else {
        return;
    };
    let t0 = Instant::now();
    let scenes = oracle::render_scenes(&tools);
    let rendered = t0.elapsed();
    let cases: Vec<(String, PathBuf, &str)> = scenes
        .iter()
        .flat_map(|(name, path)| OPTION_SETS.iter().map(|o| (name.clone(), path.clone(), *o)))
        .collect();
    let rows: Vec<report::Row> = cases
        .par_iter()
        .map(|(scene, pic, opts)| {
            let run = oracle::run_both(&tools, pic, opts)
                .unwrap_or_else(|e| panic!("{scene} `{opts}`: {e}"));
            let m = measure::compare(&run).unwrap_or_else(|e| panic!("{scene} `{opts}`: {e}"));
            let tol = tolerance::for_case(scene, opts);
            let failures = tol.check(&m);
            report::Row { scene: scene.clone(), opts: opts.to_string(), m, tol, failures }
        })
        .collect();
    let table = report::conformance_table(&rows);
    report::save("pcond-conformance.md", &table);
    report::update_doc("CONFORMANCE TABLE", &table);
    eprintln!(
        "conformance: {} cases on {} scenes in {:.1} s (rendering or reusing the scenes: {:.1} s)",
        rows.len(),
        scenes.len(),
        t0.elapsed().as_secs_f64(),
        rendered.as_secs_f64()
    );
    let failed: Vec<String> = rows
        .iter()
        .flat_map(|r| r.failures.iter().map(move |f| format!("{} `{}`: {f}", r.scene, r.opts)))
        .collect();
    assert!(
        failed.is_empty(),
        "{} tolerance(s) exceeded (table in target/conformance/pcond-conformance.md):\n{}",
        failed.len(),
        failed.join("\n")
    );
}
