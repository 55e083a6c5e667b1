//! The measured table: saved under target/, and written into docs/pcond-compat.md on request.

use crate::measure::Measured;
use crate::oracle::repo;
use crate::tolerance::Tolerance;

/// One case's figures, bounds and verdict.
pub(crate) struct Row {
    pub(crate) scene: String,
    pub(crate) opts: String,
    pub(crate) m: Measured,
    pub(crate) tol: Tolerance,
    pub(crate) failures: Vec<String>,
}

fn opts_cell(opts: &str) -> String {
    if opts.is_empty() {
        "(none)".into()
    } else {
        format!("`{opts}`")
    }
}

/// The Markdown table of every case.
pub(crate) fn conformance_table(rows: &[Row]) -> String {
    let mut rows: Vec<&Row> = rows.iter().collect();
    rows.sort_by(|a, b| (&a.scene, &a.opts).cmp(&(&b.scene, &b.opts)));
    let mut t = String::from(
        "| scene | options | map pts | map max Δlog10 | px | p50 / p99 / max Δlog10 | radcompare RMS / max | Δu'v' p99 / max | headers | tolerance | result |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---|---|---|\n",
    );
    for r in rows {
        let m = &r.m;
        let tol = if r.tol.why.is_empty() {
            "default".to_string()
        } else {
            format!(
                "map {} · p99 {} · rc {} / {} · Δu'v' {} — {}",
                r.tol.map_max,
                r.tol.dlog_p99,
                r.tol.rad_rms,
                r.tol.rad_max,
                r.tol.duv_max,
                r.tol.why
            )
        };
        t.push_str(&format!(
            "| {} | {} | {}{} | {:.4} | {} | {:.4} / {:.4} / {:.4} | {:.4} / {:.3} | {:.4} / {:.4} | {} | {} | {} |\n",
            r.scene,
            opts_cell(&r.opts),
            m.map_points,
            if m.linear { "ᴸ" } else { "" },
            m.map_max,
            m.pixels,
            m.dlog_p50,
            m.dlog_p99,
            m.dlog_max,
            m.rad_rms,
            m.rad_max,
            m.duv_p99,
            m.duv_max,
            if m.header_diffs.is_empty() { "same".into() } else { m.header_diffs.join("; ") },
            tol,
            if r.failures.is_empty() { "pass".into() } else { format!("**FAIL**: {}", r.failures.join("; ")) },
        ));
    }
    t
}

/// Writes `text` to target/conformance/`name`.
pub(crate) fn save(name: &str, text: &str) {
    let dir = repo().join("target/conformance");
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::write(dir.join(name), text);
    }
}

/// With `VISMATCH_UPDATE_COMPAT_DOC=1`, replaces the text between `<!-- KEY START -->` and
/// `<!-- KEY END -->` in docs/pcond-compat.md with `table`.
pub(crate) fn update_doc(key: &str, table: &str) {
    if std::env::var_os("VISMATCH_UPDATE_COMPAT_DOC").is_none() {
        return;
    }
    let path = repo().join("docs/pcond-compat.md");
    let text = std::fs::read_to_string(&path).expect("docs/pcond-compat.md");
    let (a, b) = (format!("<!-- {key} START -->"), format!("<!-- {key} END -->"));
    let (head, rest) = text.split_once(&a).unwrap_or_else(|| panic!("no {a} in the doc"));
    let (_, tail) = rest.split_once(&b).unwrap_or_else(|| panic!("no {b} in the doc"));
    let new = format!("{head}{a}\n{}\n{b}{tail}", table.trim_end());
    std::fs::write(&path, new).expect("writes docs/pcond-compat.md");
    eprintln!("conformance: updated {key} in {}", path.display());
}
