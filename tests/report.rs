//! The HTML report (`--report`, docs/report.md) and the effect maps (`--effect-maps`): made on
//! the project's capture and a glare scene, self-contained, and loaded in headless Chromium
//! with every request leaving the file refused: no failed request, no console error, every
//! chart and map present.

use crate::util::{vismatch, window_scene, write_hdr};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Makes the report of `input` (and its effect maps) and returns its path.
fn report_of(dir: &Path, input: &Path, extra: &[&str]) -> PathBuf {
    let html = dir.join("r.html");
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    let o = vismatch()
        .arg(input)
        .arg("-o")
        .arg(dir.join("o.png"))
        .arg("--report")
        .arg(&html)
        .arg("--effect-maps")
        .arg(&maps)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    html
}

/// The things every report holds.
fn check_self_contained(html: &str) {
    for external in ["src=\"http", "href=\"http", "url(http", "src=\"//", "<link", "@import"] {
        assert!(!html.contains(external), "nothing fetched: {external}");
    }
    for id in [
        "id=\"histogram\"",
        "id=\"curve\"",
        "id=\"map-adaptation\"",
        "id=\"map-acuity\"",
        "id=\"map-colour\"",
        "id=\"report\"",
    ] {
        assert!(html.contains(id), "{id}");
    }
    let json = html.split("<script type=\"application/json\" id=\"report\">").nth(1).unwrap();
    let json = json.split("</script>").next().unwrap().replace("<\\/", "</");
    let v: serde_json::Value = serde_json::from_str(&json).expect("the embedded report is JSON");
    assert!(v["mapping"].as_array().is_some_and(|m| !m.is_empty()), "the record of the run");
}

#[test]
fn reports_are_made_and_hold_everything() {
    let dir = tempfile::tempdir().unwrap();
    let capture =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/valid/sunny-office.hdr"));
    let html = std::fs::read_to_string(report_of(dir.path(), capture, &[])).unwrap();
    check_self_contained(&html);
    // A glare scene: the veil applies and its map is there too.
    let glare = write_hdr(
        dir.path(),
        "glare.hdr",
        &window_scene(256, 192, 30.0, 30_000.0),
        Some("-vtv -vh 60 -vv 45"),
    );
    let html = std::fs::read_to_string(report_of(dir.path(), &glare, &["--veil", "on"])).unwrap();
    check_self_contained(&html);
    assert!(html.contains("id=\"map-veil\""), "the veil's map");
    for stem in ["adaptation", "veil", "acuity", "colour"] {
        let pfm = vismatch::io::read_picture(
            &dir.path().join(format!("maps/{stem}.pfm")),
            &vismatch::io::Limits::default(),
        )
        .unwrap();
        assert!(pfm.pixels.iter().all(|v| v.is_finite()), "{stem}: numbers");
        assert!(dir.path().join(format!("maps/{stem}.png")).exists(), "{stem}: picture");
    }
    // A report's name must be .html; and with many pictures there is none.
    let o = vismatch().arg(capture).args(["-o", "x.png", "--report", "r.txt"]).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "not html");
}

/// Chromium from Debian (`.ci/run` installs it): `None`, with a notice, when it is missing
/// outside CI; under CI a missing browser fails the test.
fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser"].iter().find_map(|b| {
        Command::new(b)
            .arg("--version")
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|_| PathBuf::from(b))
    });
    if found.is_none() {
        assert!(std::env::var_os("CI").is_none(), "CI must install chromium");
        eprintln!("SKIPPED: the report's browser test (apt-get install chromium)");
    }
    found
}

#[test]
fn the_report_loads_in_a_browser_with_nothing_fetched() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let capture =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/valid/sunny-office.hdr"));
    let html = report_of(dir.path(), capture, &[]);
    let shot = dir.path().join("shot.png");
    let url = format!("file://{}", html.display());
    let netlog = dir.path().join("net.json");
    let run = |args: &[&str]| {
        Command::new(&browser)
            .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"])
            // Nothing can leave the machine: every request goes to a closed local port. The
            // page's own requests are in the net log, under the file's isolation key.
            .args(["--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND"])
            .args(["--disable-background-networking", "--no-first-run", "--disable-extensions"])
            .args(["--enable-logging=stderr", "--v=0"])
            .arg(format!("--user-data-dir={}", dir.path().join("profile").display()))
            .args(args)
            .arg(&url)
            .output()
            .unwrap()
    };
    let log_arg = format!("--log-net-log={}", netlog.display());
    let o = run(&["--dump-dom", &log_arg]);
    let (dom, log) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{log}");
    assert!(!log.contains("CONSOLE"), "console messages: {log}");
    let net: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&netlog).expect("the net log"))
            .expect("json");
    let fetched: Vec<String> = net["events"]
        .as_array()
        .expect("events")
        .iter()
        .map(|e| &e["params"])
        .filter(|p| p["network_isolation_key"].as_str().is_some_and(|k| k.starts_with("file://")))
        .filter_map(|p| p["url"].as_str())
        .filter(|u| !u.starts_with("file:") && !u.starts_with("data:"))
        .map(str::to_string)
        .collect();
    assert!(fetched.is_empty(), "the page fetched {fetched:?}");
    assert_eq!(dom.matches("<svg").count(), 2, "both charts");
    assert!(dom.matches("<img").count() >= 5, "the input, the output and the maps");
    let o = run(&["--window-size=1400,2600", &format!("--screenshot={}", shot.display())]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&shot).expect("a screenshot").to_rgb8();
    let distinct: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(
        distinct.len() > 1000,
        "the page shows pictures and charts, not a blank: {}",
        distinct.len()
    );
}
