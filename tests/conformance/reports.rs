//! `--report` on every rendered scene of tests/scenes (the capture and synthetic scenes are in
//! the integration tests, with the browser check): the page is made, holds both charts, a map of
//! each effect and the run's JSON, and fetches nothing.

use crate::oracle::{render_scenes, Radiance};

#[test]
fn every_scene_gets_a_report() {
    let Some(tools) = Radiance::find() else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, pic) in render_scenes(&tools) {
        let html = dir.path().join(format!("{name}.html"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_vismatch"))
            .arg(&pic)
            .arg("-o")
            .arg(dir.path().join(format!("{name}.png")))
            .arg("--report")
            .arg(&html)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&html).expect("the page");
        for id in [
            "id=\"histogram\"",
            "id=\"curve\"",
            "id=\"map-acuity\"",
            "id=\"map-colour\"",
            "id=\"report\"",
        ] {
            assert!(text.contains(id), "{name}: {id}");
        }
        assert!(!text.contains("src=\"http") && !text.contains("href=\"http"), "{name}: fetches");
    }
}
