//! The docs name files and cargo targets that exist. README.md, docs/*.md and the other
//! Markdown files of the repository point readers at sources, pictures, scripts and `cargo`
//! commands; when code moves, nothing else notices that a pointer went stale (issue 26).
//!
//! Each Markdown file (outside ignored and hidden folders) is read line by line:
//!
//! - **Repository paths**: a word (cut at whitespace, backticks, brackets, quotes and `,;|=`)
//!   that starts with a top-level entry of the repository ([`TOP`]) is a path from the root; a
//!   Markdown link's target (`](…)`, web addresses and `#anchors` aside) is a path from the
//!   document's own folder. `#anchor`, `:line` and trailing punctuation are cut off. Two rules
//!   skip what is not a file of the repository: a path with a placeholder or a glob (`<`, `>`,
//!   `*`, `…`, `{`, `}`, `$`, `~`) names many files or none, and a path a `.gitignore` of the
//!   repository ignores is generated (`fuzz/corpus/…`, `target/…`).
//! - **Cargo targets**: `cargo run|test|bench [-p CRATE] --example|--test|--bench NAME` must
//!   name a target of that package (the root without `-p`): one its Cargo.toml declares, or
//!   one auto-discovered from `examples/`, `tests/` or `benches/` (`NAME.rs`, `NAME/main.rs`)
//!   unless the manifest turns discovery off.
//!
//! A failure lists every stale reference as `doc:line: what`; `cargo test --test integration
//! docs_paths` runs this alone.

use std::collections::BTreeSet;
use std::fs;
use std::path::Path;

/// Where a path from the root must start to count as one: the repository's top-level folders
/// (with their `/`) and files.
const TOP: &str = "crates/ tests/ docs/ benches/ examples/ fuzz/ src/ .ci/ \
                   Cargo.toml Cargo.lock README.md clippy.toml rustfmt.toml";

/// Characters of placeholders and globs: a path holding one is illustrative.
const PLACEHOLDER: &[char] = &['<', '>', '*', '…', '{', '}', '$', '~'];

/// Whether a `.gitignore` of the repository ignores `path` (from the root), as git would:
/// the matchers of the `ignore` crate (ripgrep's), one for each `.gitignore` on the way.
fn ignored(root: &Path, path: &str) -> bool {
    let full = root.join(path);
    full.ancestors().skip(1).take_while(|dir| dir.starts_with(root)).any(|dir| {
        let (matcher, _) = ignore::gitignore::Gitignore::new(dir.join(".gitignore"));
        matcher.matched_path_or_any_parents(&full, full.is_dir()).is_ignore()
    })
}

/// `word` with `#anchor`, `:line` and trailing punctuation cut off.
fn clean(word: &str) -> &str {
    let word = word.split(['#', ':']).next().unwrap_or_default();
    word.trim_end_matches(['.', ',', ';', '!', '?'])
}

/// Whether `path` (from the root) is stale: not illustrative, not ignored, and not there.
fn missing(root: &Path, path: &str) -> bool {
    !path.is_empty()
        && !path.contains(PLACEHOLDER)
        && !ignored(root, path)
        && !root.join(path).exists()
}

/// Whether the package in `dir` has the `kind` target (`example`, `test`, `bench`) `name`:
/// declared in its Cargo.toml, or discovered in `folder` unless `auto<kind>s = false`.
fn has_target(dir: &Path, kind: &str, folder: &str, name: &str) -> bool {
    let manifest = fs::read_to_string(dir.join("Cargo.toml")).unwrap_or_default();
    let (mut table, mut auto, mut declared) = (String::new(), true, false);
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            table = line.to_string();
            continue;
        }
        let Some((key, value)) = line.split_once('=') else { continue };
        let (key, value) = (key.trim(), value.trim().trim_matches('"'));
        if table == "[package]" && key == format!("auto{kind}s") && value == "false" {
            auto = false;
        }
        declared |= table == format!("[[{kind}]]") && key == "name" && value == name;
    }
    let found = dir.join(folder).join(format!("{name}.rs")).is_file()
        || dir.join(folder).join(name).join("main.rs").is_file();
    declared || (auto && found)
}

/// The stale cargo targets of the command `cmd` (the words after `cargo`).
fn stale_targets(root: &Path, cmd: &str) -> Vec<String> {
    let words: Vec<&str> = cmd.split_whitespace().take_while(|w| *w != "--").collect();
    let cmd = words.join(" ");
    if !matches!(words.first(), Some(&("run" | "test" | "bench" | "build"))) {
        return Vec::new();
    }
    let value = |flags: &[&str]| -> Vec<&str> {
        let at = words.windows(2).filter(|w| flags.contains(&w[0]));
        at.map(|w| w[1]).collect()
    };
    let package = value(&["-p", "--package"]).first().copied().unwrap_or("vismatch");
    let dir =
        if package == "vismatch" { root.to_path_buf() } else { root.join("crates").join(package) };
    if !dir.join("Cargo.toml").is_file() {
        return vec![format!("`cargo {cmd}`: no package {package}")];
    }
    let mut stale = Vec::new();
    for (flag, kind, folder) in [
        ("--example", "example", "examples"),
        ("--test", "test", "tests"),
        ("--bench", "bench", "benches"),
    ] {
        for name in value(&[flag]) {
            if !has_target(&dir, kind, folder, name) {
                stale.push(format!("`cargo {cmd}`: package {package} has no {kind} {name}"));
            }
        }
    }
    stale
}

/// Every stale reference of the Markdown `text` of `doc` (its path from the root), as
/// `doc:line: what`.
fn check(root: &Path, doc: &str, text: &str) -> Vec<String> {
    let folder = Path::new(doc).parent().unwrap_or(Path::new(""));
    let mut stale = BTreeSet::new();
    let lines: Vec<&str> = text.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        let mut report = |what: String| {
            stale.insert((i + 1, what));
        };
        let cuts = |c: char| c.is_whitespace() || "`()[]\"',;|=".contains(c);
        for word in line.split(cuts).map(clean) {
            let mut top = TOP.split_whitespace();
            let from_root = top.any(|t| word.starts_with(t) && (t.ends_with('/') || word == t));
            if from_root && missing(root, word) {
                report(format!("{word} does not exist"));
            }
        }
        for (at, _) in line.match_indices("](") {
            let target = line[at + 2..].split([')', ' ']).next().unwrap_or_default();
            if target.starts_with('#') || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let path = folder.join(target.split('#').next().unwrap_or_default());
            let path = path.to_string_lossy().replace('\\', "/");
            let Some(path) = normalise(&path) else {
                report(format!("link {target} leaves the repository"));
                continue;
            };
            if missing(root, &path) {
                report(format!("link {target} names {path}, which does not exist"));
            }
        }
        for (at, _) in line.match_indices("cargo ") {
            // Inside an inline code span (an odd number of backticks before it) the command
            // ends at the span's closing backtick, perhaps on a later line; elsewhere at the end
            // of its line, unless that ends in a shell's `\`.
            let in_span = line[..at].matches('`').count() % 2 == 1;
            let mut cmd = line[at + 6..].to_string();
            for next in lines[i + 1..].iter().take(3) {
                let open =
                    if in_span { !cmd.contains('`') } else { cmd.trim_end().ends_with('\\') };
                if !open {
                    break;
                }
                cmd = format!("{} {next}", cmd.trim_end().trim_end_matches('\\'));
            }
            let cmd = cmd.split(['`', '|', ';', '&', ')']).next().unwrap_or_default();
            for what in stale_targets(root, cmd) {
                report(what);
            }
        }
    }
    stale.into_iter().map(|(line, what)| format!("{doc}:{line}: {what}")).collect()
}

/// `path` with `.` and `..` resolved; `None` when it climbs above the root.
fn normalise(path: &str) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split('/').filter(|p| !p.is_empty() && *p != ".") {
        if part == ".." {
            parts.pop()?;
        } else {
            parts.push(part);
        }
    }
    Some(parts.join("/"))
}

/// The repository's Markdown files, from the root, outside hidden and ignored folders (the
/// `ignore` crate's walk, which reads every `.gitignore` on the way, in or out of a git
/// checkout), sorted.
fn markdown_files(root: &Path) -> Vec<String> {
    let mut out: Vec<String> = ignore::WalkBuilder::new(root)
        .require_git(false)
        .build()
        .map(|e| e.expect("a file of the repository can be listed"))
        .filter(|e| e.file_type().is_some_and(|t| t.is_file()))
        .filter_map(|e| {
            let rel = e.path().strip_prefix(root).ok()?.to_str()?.to_string();
            rel.ends_with(".md").then_some(rel)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn docs_name_paths_and_targets_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = markdown_files(root);
    assert!(docs.iter().any(|d| d == "README.md"), "README.md is among the docs: {docs:?}");
    assert!(docs.iter().any(|d| d.starts_with("docs/")), "docs/*.md are among the docs: {docs:?}");
    let stale: Vec<String> = docs
        .iter()
        .flat_map(|doc| check(root, doc, &fs::read_to_string(root.join(doc)).expect("readable")))
        .collect();
    assert!(stale.is_empty(), "stale references in the docs:\n  {}", stale.join("\n  "));
}

#[test]
fn the_checker_reports_what_is_missing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Line 1: a missing path, and a link relative to docs/ that exists; line 2: a glob, an
    // ignored path, a `:line` suffix and an anchor, all fine; lines 3-4: an example that exists,
    // a bench that does not (its command continued on the next line), a missing image.
    let sample =
        "See `crates/vismatch-core/src/nope.rs`, [core](../crates/vismatch-core/src/lib.rs).
not `tests/data/valid/*.hdr` or `fuzz/corpus/pfm/x` (`tests/cli.rs:12`, [a](#b)).
Run `cargo run --release -p vismatch-io --example convert`, `cargo bench
-p vismatch-io --bench nope -- png` and ![x](images/none.png).";
    let stale = check(root, "docs/sample.md", sample);
    let bench = "`cargo bench -p vismatch-io --bench nope`: package vismatch-io has no bench nope";
    let expected = [
        "docs/sample.md:1: crates/vismatch-core/src/nope.rs does not exist".to_string(),
        format!("docs/sample.md:3: {bench}"),
        "docs/sample.md:4: link images/none.png names docs/images/none.png, which does not exist"
            .to_string(),
    ];
    assert_eq!(stale, expected, "the checker finds exactly the stale references of the sample");
}
