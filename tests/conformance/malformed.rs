//! pcond and `vismatch pcond` on malformed input: vismatch must fail as docs/robustness.md says
//! (exit 2, one line naming the file, the existing output left as it was); pcond's
//! behaviour is recorded beside it.

use crate::oracle::Radiance;
use crate::report;
use ndarray::Array3;
use std::path::Path;
use std::process::Command;
use vismatch::io::{write_picture, ColorEncoding, OutputFormat, WriteOptions};

const KEEP: &[u8] = b"an output file that must survive a failed run\n";

/// (name, what it is, the file's bytes; `None` = no such file).
fn cases(dir: &Path) -> Vec<(&'static str, &'static str, Option<Vec<u8>>)> {
    let good = dir.join("good.hdr");
    let pixels = Array3::from_shape_fn((48, 64, 3), |(y, x, c)| (1 + x + y + c) as f32 / 50.0);
    let opts = WriteOptions { encoding: ColorEncoding::Rgb, ..WriteOptions::default() };
    write_picture(&good, pixels.view(), OutputFormat::Radiance, &opts).expect("writes a picture");
    let good = std::fs::read(&good).expect("reads it back");
    let header = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n".to_vec();
    let with = |tail: &[u8]| [header.as_slice(), tail].concat();
    vec![
        ("empty", "a zero-byte file", Some(Vec::new())),
        (
            "garbage",
            "bytes that are no picture",
            Some(b"PK\x03\x04 not a picture at all\n".repeat(40)),
        ),
        ("header-cut", "ends inside the header", Some(header.clone())),
        ("no-resolution", "header, blank line, then nothing", Some(with(b"\n"))),
        ("zero-size", "resolution line -Y 0 +X 0", Some(with(b"\n-Y 0 +X 0\n"))),
        (
            "huge",
            "declares 100000 x 100000 pixels",
            Some(with(b"\n-Y 100000 +X 100000\n\x02\x02\x00")),
        ),
        (
            "scanline-cut",
            "a 64 x 48 picture cut at 60% of its bytes",
            Some(good[..good.len() * 6 / 10].to_vec()),
        ),
        ("missing", "no such file", None),
    ]
}

struct Outcome {
    code: Option<i32>,
    stderr: String,
    output: String,
}

fn outcome(mut cmd: Command, out: &Path) -> Outcome {
    std::fs::write(out, KEEP).expect("pre-creates the output");
    let o = cmd.output().expect("runs");
    let output = match std::fs::read(out) {
        Ok(b) if b == KEEP => "left intact".to_string(),
        Ok(b) if b.is_empty() => "truncated to 0 bytes".to_string(),
        Ok(b) => format!("overwritten ({} bytes)", b.len()),
        Err(_) => "deleted".to_string(),
    };
    Outcome {
        code: o.status.code(),
        stderr: String::from_utf8_lossy(&o.stderr).trim().to_string(),
        output,
    }
}

#[test]
fn malformed_input_fails_cleanly_where_pcond_fails_quietly() {
    let Some(tools) = Radiance::find() else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut table = String::from(
        "| input | what it is | pcond exit | pcond says | pcond's output | vismatch exit | vismatch says | vismatch's output |\n\
         |---|---|---:|---|---|---:|---|---|\n",
    );
    let mut problems = Vec::new();
    for (name, what, bytes) in cases(dir.path()) {
        let input = dir.path().join(format!("{name}.hdr"));
        if let Some(b) = &bytes {
            std::fs::write(&input, b).expect("writes the case");
        }
        let (out_a, out_b) =
            (dir.path().join("pcond-out.hdr"), dir.path().join("vismatch-out.hdr"));
        let mut pcond = tools.command("pcond");
        pcond.arg(&input).arg(&out_a);
        let a = outcome(pcond, &out_a);
        let mut vis = Command::new(env!("CARGO_BIN_EXE_vismatch"));
        vis.arg("pcond").arg(&input).arg(&out_b);
        let b = outcome(vis, &out_b);
        let short = |s: &str| s.replace(&dir.path().display().to_string(), "…").replace('|', "\\|");
        table.push_str(&format!(
            "| {name} | {what} | {} | {} | {} | {} | {} | {} |\n",
            a.code.map_or("signal".into(), |c| c.to_string()),
            short(a.stderr.lines().next().unwrap_or("(nothing)")),
            a.output,
            b.code.map_or("signal".into(), |c| c.to_string()),
            short(&b.stderr),
            b.output,
        ));
        let file = input.display().to_string();
        if b.code != Some(2) {
            problems.push(format!("{name}: vismatch exit {:?}, expected 2", b.code));
        }
        if b.stderr.lines().count() != 1
            || !b.stderr.starts_with("vismatch: error: ")
            || !b.stderr.contains(&file)
        {
            problems.push(format!(
                "{name}: vismatch's message is not one line naming the file: {:?}",
                b.stderr
            ));
        }
        if b.output != "left intact" {
            problems.push(format!("{name}: vismatch's existing output was {}", b.output));
        }
    }
    report::save("pcond-malformed.md", &table);
    report::update_doc("MALFORMED TABLE", &table);
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
