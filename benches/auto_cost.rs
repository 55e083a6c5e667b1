//! What `auto` costs against the run it decides on (issue 13, item 4): each synthetic scene of
//! docs/auto-effects.md (`tests/auto_scenes.rs`) through the whole operator (`run`) with every
//! effect `auto`, and with the effects forced as `auto` decides them (`forced`: on where it
//! applies them, off elsewhere). Their ratio is what the analysis costs beyond what the stages
//! reuse of it. `cargo bench --bench auto_cost -- dark-checker`.

#[path = "../tests/auto_scenes.rs"]
#[allow(dead_code, reason = "the scene file is shared with the tests, which use all of it")]
mod auto_scenes;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use vismatch::io::{HdrPicture, PictureFormat, PictureInfo};
use vismatch::pipeline::{decide_effects, run, Config, Effect, RunOptions, Target};

fn auto_cost(c: &mut Criterion) {
    let mut g = c.benchmark_group("auto-cost");
    g.sample_size(20);
    for scene in auto_scenes::all() {
        let info = PictureInfo {
            view: Some(scene.view.to_string()),
            ..PictureInfo::new(PictureFormat::RadianceRgbe)
        };
        let picture = || HdrPicture { pixels: scene.pixels.clone(), info: info.clone() };
        let auto = Config::default();
        let plan = decide_effects(picture(), &auto).expect("decide");
        let as_decided = |applied: bool| if applied { Effect::On } else { Effect::Off };
        let forced = Config {
            veil: as_decided(plan.veil.applied),
            acuity: as_decided(plan.acuity.applied),
            color: as_decided(plan.color.applied),
            ..Config::default()
        };
        for (name, config) in [("auto", &auto), ("forced", &forced)] {
            g.bench_with_input(BenchmarkId::new(name, scene.name), config, |b, config| {
                b.iter_batched(
                    picture,
                    |p| run(p, config, Target::Srgb, RunOptions::default()).expect("run"),
                    criterion::BatchSize::LargeInput,
                )
            });
        }
    }
    g.finish();
}

#[allow(missing_docs, reason = "criterion's macros generate undocumented items")]
mod group {
    use super::*;
    criterion_group!(benches, auto_cost);
}
criterion_main!(group::benches);
