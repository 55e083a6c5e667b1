//! No crate of the workspace has an import cycle among its top-level modules, so no module
//! reaches back into the one that orchestrates it.
//!
//! A module's references are its non-test `use crate::…` trees (nested groups included),
//! `crate::Y::…` paths anywhere (macro arguments too) and `super::` paths that climb back to the
//! crate root from a nested module; nested modules count as part of their top-level module. Code
//! under `#[cfg(test)]` is left out. `crate::Item` where the root re-exports an item is an edge
//! to the root, which is not a module, so it is not followed; nor are names brought in by a glob
//! of the root (`use crate::*`). `#[path]` module files are refused rather than guessed.
//!
//! The sources are parsed with `syn` rather than scanned as text: the parser already knows
//! comments, doc comments, raw strings, char literals against lifetimes and nested `use` groups,
//! which a scanner would have to re-implement and could get wrong at the edges; what is left
//! here is resolving the paths and the graph. `proc-macro2`'s `span-locations` gives each
//! reference its line.

use proc_macro2::{Ident, TokenStream, TokenTree};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use syn::visit::{self, Visit};

/// Where a reference is written: the module the source text is (`census`, or `a::b` for a
/// nested module's file) and the line in it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Site {
    pub(crate) source: String,
    pub(crate) line: usize,
}

/// One import cycle of `krate`: `modules` starts and ends with the same module, and `sites[i]`
/// are the references that make the edge `modules[i] → modules[i + 1]`.
#[derive(Debug)]
pub(crate) struct Cycle {
    pub(crate) krate: String,
    pub(crate) modules: Vec<String>,
    pub(crate) sites: Vec<Vec<Site>>,
}

impl Cycle {
    /// `krate: a → b → a`, then each edge with the file and lines of its references;
    /// `file` names the file of a source module.
    fn describe(&self, file: impl Fn(&str) -> String) -> String {
        let mut out = format!("{}: {}\n", self.krate, self.modules.join(" → "));
        for (pair, sites) in self.modules.windows(2).zip(&self.sites) {
            let mut at: Vec<(&str, Vec<String>)> = Vec::new();
            for site in sites {
                match at.last_mut() {
                    Some((source, lines)) if *source == site.source => {
                        lines.push(site.line.to_string());
                    }
                    _ => at.push((&site.source, vec![site.line.to_string()])),
                }
            }
            let at: Vec<String> = at
                .iter()
                .map(|(source, lines)| format!("{}:{}", file(source), lines.join(",")))
                .collect();
            writeln!(out, "    {} → {}  {}", pair[0], pair[1], at.join("; ")).expect("to a String");
        }
        out
    }
}

/// The import cycles among the top-level modules of crate `krate`, given the text of each
/// module file as (module path, source): `"a"` for `src/a.rs`, `"a::b"` for `src/a/b.rs`.
/// For each edge that lies on a cycle, the shortest cycle through it (once each), shortest
/// first, so every reference that has to go is shown.
pub(crate) fn import_cycles(krate: &str, sources: &[(&str, &str)]) -> Result<Vec<Cycle>, String> {
    let top = |module: &str| module.split("::").next().unwrap_or(module).to_owned();
    let modules: BTreeSet<String> = sources.iter().map(|(module, _)| top(module)).collect();
    let mut edges: BTreeMap<(String, String), Vec<Site>> = BTreeMap::new();
    for (module, text) in sources {
        let file = syn::parse_file(text)
            .map_err(|e| format!("{krate}: {module}: line {}: {e}", e.span().start().line))?;
        let mut refs =
            References { modules: &modules, depth: module.matches("::").count(), found: vec![] };
        refs.visit_file(&file);
        let from = top(module);
        for (to, line) in refs.found.into_iter().filter(|(to, _)| *to != from) {
            let site = Site { source: (*module).to_owned(), line };
            edges.entry((from.clone(), to)).or_default().push(site);
        }
    }

    let mut next: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (from, to) in edges.keys() {
        next.entry(from).or_default().push(to);
    }
    let mut cycles = BTreeSet::new();
    for component in components(&modules, &next).into_iter().filter(|c| c.len() > 1) {
        for (from, to) in
            edges.keys().filter(|(f, t)| component.contains(&**f) && component.contains(&**t))
        {
            let mut cycle = vec![from.as_str()];
            cycle.extend(shortest_path(to, from, &component, &next));
            // Start every cycle at its smallest module, so each is found once.
            cycle.pop();
            let start = (0..cycle.len()).min_by_key(|&i| cycle[i]).unwrap_or(0);
            cycle.rotate_left(start);
            cycle.push(cycle[0]);
            cycles.insert((cycle.len(), cycle));
        }
    }
    Ok(cycles
        .into_iter()
        .map(|(_, cycle)| Cycle {
            krate: krate.to_owned(),
            modules: cycle.iter().map(|m| (*m).to_owned()).collect(),
            sites: cycle
                .windows(2)
                .map(|p| edges[&(p[0].to_owned(), p[1].to_owned())].clone())
                .collect(),
        })
        .collect())
}

/// Collects the crate-root modules one file refers to, as (module, line).
struct References<'m> {
    modules: &'m BTreeSet<String>,
    /// How many modules deep the code being visited is below its top-level module.
    depth: usize,
    found: Vec<(String, usize)>,
}

impl References<'_> {
    /// Records `name` if it is reached by `up` levels of `super` (`crate` counting as all the way
    /// up) and so names an item of the crate root, and that item is a module.
    fn resolve(&mut self, up: usize, name: &Ident) {
        let name_text = name.to_string();
        if up == self.depth + 1 && self.modules.contains(&name_text) {
            self.found.push((name_text, name.span().start().line));
        }
    }

    /// A path given as its segments: `crate::y::…`, `super::super::y::…`.
    fn path<'i>(&mut self, segments: impl IntoIterator<Item = &'i Ident>) {
        let mut up = 0;
        for ident in segments {
            if ident == "crate" && up == 0 {
                up = self.depth + 1;
            } else if ident == "super" && up <= self.depth {
                up += 1;
            } else {
                return self.resolve(up, ident);
            }
        }
    }

    /// A `use` tree; `up` is how far its prefix so far has climbed, `None` before any prefix.
    fn use_tree(&mut self, tree: &syn::UseTree, up: Option<usize>) {
        match (tree, up) {
            (syn::UseTree::Path(p), None) if p.ident == "crate" => {
                self.use_tree(&p.tree, Some(self.depth + 1));
            }
            (syn::UseTree::Path(p), None) if p.ident == "super" => self.use_tree(&p.tree, Some(1)),
            (syn::UseTree::Path(p), Some(k)) if p.ident == "super" && k <= self.depth => {
                self.use_tree(&p.tree, Some(k + 1));
            }
            (syn::UseTree::Path(p), Some(k)) => self.resolve(k, &p.ident),
            (syn::UseTree::Name(n), Some(k)) => self.resolve(k, &n.ident),
            (syn::UseTree::Rename(r), Some(k)) => self.resolve(k, &r.ident),
            (syn::UseTree::Group(g), _) => g.items.iter().for_each(|t| self.use_tree(t, up)),
            _ => {}
        }
    }

    /// Macro arguments are tokens, not syntax: look for `crate ::` and `super ::` paths
    /// (`$crate` included) in them.
    fn tokens(&mut self, stream: TokenStream) {
        let tokens: Vec<TokenTree> = stream.into_iter().collect();
        for (i, token) in tokens.iter().enumerate() {
            match token {
                TokenTree::Group(group) => self.tokens(group.stream()),
                TokenTree::Ident(ident) if ident == "crate" || ident == "super" => {
                    let mut segments = vec![ident];
                    let mut rest = &tokens[i + 1..];
                    while let [TokenTree::Punct(a), TokenTree::Punct(b), TokenTree::Ident(next), ..] =
                        rest
                    {
                        if a.as_char() != ':' || b.as_char() != ':' {
                            break;
                        }
                        segments.push(next);
                        rest = &rest[3..];
                    }
                    self.path(segments);
                }
                _ => {}
            }
        }
    }
}

impl<'ast> Visit<'ast> for References<'_> {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        if !test_only(item_attrs(item)) {
            visit::visit_item(self, item);
        }
    }

    fn visit_impl_item(&mut self, item: &'ast syn::ImplItem) {
        let attrs: &[syn::Attribute] = match item {
            syn::ImplItem::Const(i) => &i.attrs,
            syn::ImplItem::Fn(i) => &i.attrs,
            syn::ImplItem::Type(i) => &i.attrs,
            syn::ImplItem::Macro(i) => &i.attrs,
            _ => &[],
        };
        if !test_only(attrs) {
            visit::visit_impl_item(self, item);
        }
    }

    fn visit_item_mod(&mut self, module: &'ast syn::ItemMod) {
        self.depth += 1;
        visit::visit_item_mod(self, module);
        self.depth -= 1;
    }

    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        if item.leading_colon.is_none() {
            self.use_tree(&item.tree, None);
        }
    }

    fn visit_path(&mut self, path: &'ast syn::Path) {
        if path.leading_colon.is_none() {
            self.path(path.segments.iter().map(|s| &s.ident));
        }
        visit::visit_path(self, path);
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        visit::visit_macro(self, mac);
        self.tokens(mac.tokens.clone());
    }
}

/// The attributes of an item (syn has no accessor common to all kinds).
fn item_attrs(item: &syn::Item) -> &[syn::Attribute] {
    match item {
        syn::Item::Const(i) => &i.attrs,
        syn::Item::Enum(i) => &i.attrs,
        syn::Item::ExternCrate(i) => &i.attrs,
        syn::Item::Fn(i) => &i.attrs,
        syn::Item::ForeignMod(i) => &i.attrs,
        syn::Item::Impl(i) => &i.attrs,
        syn::Item::Macro(i) => &i.attrs,
        syn::Item::Mod(i) => &i.attrs,
        syn::Item::Static(i) => &i.attrs,
        syn::Item::Struct(i) => &i.attrs,
        syn::Item::Trait(i) => &i.attrs,
        syn::Item::TraitAlias(i) => &i.attrs,
        syn::Item::Type(i) => &i.attrs,
        syn::Item::Union(i) => &i.attrs,
        syn::Item::Use(i) => &i.attrs,
        _ => &[],
    }
}

/// Whether the attributes include `#[cfg(test)]`.
fn test_only(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        matches!(&a.meta, syn::Meta::List(l) if l.path.is_ident("cfg") && l.tokens.to_string() == "test")
    })
}

/// The strongly connected components of the graph `next` over `nodes` (Tarjan, 1972).
/// Hand-written: it is thirty lines, and a graph crate would be a dependency for only this.
fn components<'g>(
    nodes: &'g BTreeSet<String>,
    next: &'g BTreeMap<&'g str, Vec<&'g str>>,
) -> Vec<BTreeSet<&'g str>> {
    struct Tarjan<'g> {
        next: &'g BTreeMap<&'g str, Vec<&'g str>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        out: Vec<BTreeSet<&'g str>>,
    }
    impl<'g> Tarjan<'g> {
        fn connect(&mut self, v: &'g str) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            let next = self.next;
            for &w in next.get(v).into_iter().flatten() {
                if !self.index.contains_key(w) {
                    self.connect(w);
                    let low = self.low[v].min(self.low[w]);
                    self.low.insert(v, low);
                } else if self.stack.contains(&w) {
                    let low = self.low[v].min(self.index[w]);
                    self.low.insert(v, low);
                }
            }
            if self.low[v] == self.index[v] {
                let at = self.stack.iter().rposition(|&s| s == v).expect("v is on the stack");
                self.out.push(self.stack.drain(at..).collect());
            }
        }
    }
    let mut tarjan =
        Tarjan { next, index: BTreeMap::new(), low: BTreeMap::new(), stack: vec![], out: vec![] };
    for node in nodes {
        if !tarjan.index.contains_key(node.as_str()) {
            tarjan.connect(node);
        }
    }
    tarjan.out
}

/// The shortest path `from` … `to` inside `within` (breadth first), both ends included.
fn shortest_path<'g>(
    from: &'g str,
    to: &'g str,
    within: &BTreeSet<&'g str>,
    next: &BTreeMap<&'g str, Vec<&'g str>>,
) -> Vec<&'g str> {
    let mut came_from: BTreeMap<&str, &str> = BTreeMap::from([(from, from)]);
    let mut queue = VecDeque::from([from]);
    while let Some(v) = queue.pop_front() {
        if v == to {
            let mut path = vec![to];
            while *path.last().expect("not empty") != from {
                path.push(came_from[path.last().expect("not empty")]);
            }
            path.reverse();
            return path;
        }
        for &w in next.get(v).into_iter().flatten().filter(|w| within.contains(*w)) {
            if !came_from.contains_key(w) {
                came_from.insert(w, v);
                queue.push_back(w);
            }
        }
    }
    unreachable!("{from} and {to} are in one strongly connected component")
}

/// One module file of a crate.
struct ModuleFile {
    /// Its module path: `a` for `src/a.rs`, `a::b` for `src/a/b.rs`.
    module: String,
    file: PathBuf,
    text: String,
}

/// Adds the files of module `m`, declared in `file` (text `text`) inside module `parent`
/// (empty at the crate root); `dir` holds `m`'s own file (`name.rs` or `name/mod.rs`).
fn add_module(
    m: &syn::ItemMod,
    parent: &str,
    file: &Path,
    text: &str,
    dir: &Path,
    out: &mut Vec<ModuleFile>,
) {
    if test_only(&m.attrs) {
        return;
    }
    let name = m.ident.to_string();
    assert!(
        !m.attrs.iter().any(|a| a.path().is_ident("path")),
        "{}: `#[path] mod {name}`: the module-graph check does not follow #[path]",
        file.display()
    );
    let module = if parent.is_empty() { name.clone() } else { format!("{parent}::{name}") };
    let child_dir = dir.join(&name);
    match &m.content {
        Some((brace, items)) => {
            if parent.is_empty() {
                // An inline top-level module is a source of its own: its body, after as many
                // newlines as precede it, so that lines still count from the top of `file`.
                let (open, close) = (brace.span.open(), brace.span.close());
                let body = &text[open.byte_range().end..close.byte_range().start];
                let text = "\n".repeat(open.start().line - 1) + body;
                out.push(ModuleFile { module: module.clone(), file: file.to_owned(), text });
            }
            for item in items {
                if let syn::Item::Mod(sub) = item {
                    add_module(sub, &module, file, text, &child_dir, out);
                }
            }
        }
        None => {
            let own = [dir.join(format!("{name}.rs")), child_dir.join("mod.rs")]
                .into_iter()
                .find(|f| f.is_file())
                .unwrap_or_else(|| panic!("{}: no file for `mod {name}`", file.display()));
            let own_text = fs::read_to_string(&own).expect("module file reads");
            let parsed =
                syn::parse_file(&own_text).unwrap_or_else(|e| panic!("{}: {e}", own.display()));
            if test_only(&parsed.attrs) {
                return; // `#![cfg(test)]` at the top of the file
            }
            for item in &parsed.items {
                if let syn::Item::Mod(sub) = item {
                    add_module(sub, &module, &own, &own_text, &child_dir, out);
                }
            }
            out.push(ModuleFile { module, file: own, text: own_text });
        }
    }
}

/// Every crate of the workspace (the root package and `crates/*`, each library and binary
/// target under `src/`), as its name and its module files.
fn workspace_crates() -> Vec<(String, Vec<ModuleFile>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut packages: Vec<PathBuf> = fs::read_dir(root.join("crates"))
        .expect("crates/ lists")
        .map(|e| e.expect("crates/ entry").path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    packages.sort();
    packages.insert(0, root.to_owned());
    let mut crates = Vec::new();
    for package in packages {
        let manifest = fs::read_to_string(package.join("Cargo.toml")).expect("manifest reads");
        let name = manifest
            .lines()
            .skip_while(|l| l.trim() != "[package]")
            .find_map(|l| l.trim().strip_prefix("name = "))
            .expect("[package] has a name")
            .trim_matches('"')
            .to_owned();
        let src = package.join("src");
        let mut roots = vec![
            (name.clone(), src.join("lib.rs")),
            (format!("{name} (bin)"), src.join("main.rs")),
        ];
        if let Ok(bins) = fs::read_dir(src.join("bin")) {
            let mut bins: Vec<PathBuf> = bins.map(|e| e.expect("src/bin entry").path()).collect();
            bins.sort();
            for bin in bins.into_iter().filter(|b| b.extension().is_some_and(|e| e == "rs")) {
                let stem = bin.file_stem().expect("a file name").to_string_lossy().into_owned();
                roots.push((format!("{name} (bin {stem})"), bin));
            }
        }
        for (krate, root_file) in roots.into_iter().filter(|(_, f)| f.is_file()) {
            let text = fs::read_to_string(&root_file).expect("crate root reads");
            let parsed =
                syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", root_file.display()));
            let mut files = Vec::new();
            let dir = root_file.parent().expect("src/");
            for item in &parsed.items {
                if let syn::Item::Mod(m) = item {
                    add_module(m, "", &root_file, &text, dir, &mut files);
                }
            }
            crates.push((krate, files));
        }
    }
    crates
}

#[test]
fn no_crate_has_an_import_cycle_among_its_modules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let crates = workspace_crates();
    assert!(crates.iter().map(|(_, files)| files.len()).sum::<usize>() > 0, "found module files");
    let mut report = String::new();
    for (krate, files) in &crates {
        let sources: Vec<(&str, &str)> =
            files.iter().map(|f| (f.module.as_str(), f.text.as_str())).collect();
        let file_of = |module: &str| {
            let f = files.iter().find(|f| f.module == module).expect("a source module");
            f.file.strip_prefix(root).unwrap_or(&f.file).display().to_string()
        };
        for cycle in import_cycles(krate, &sources).unwrap_or_else(|e| panic!("{e}")) {
            report += &cycle.describe(file_of);
        }
    }
    assert!(
        report.is_empty(),
        "modules that import each other in a cycle; \
         move what both need below them, or pass it in:\n{report}"
    );
}

/// A crate with one planted cycle (a ↔ b, one edge written through a macro and a nested module's
/// `super::super`) and references that must not count (comments, strings, `#[cfg(test)]`, the
/// crate root, the module itself) which would close more cycles if they did.
#[test]
fn the_detector_finds_exactly_the_planted_cycle() {
    let a = r##"//! Not crate::c::C: a doc comment.
/* use crate::c; */ // nor crate::c here
const S: &str = "crate::c::C";
const R: &str = r#"crate::c::C"#;
use crate::{Root, b::{self, inner::{B}}};
fn f<'c>(x: &'c u8) -> crate::d::D { let _q = '"'; crate::a::f(x); todo!() }
#[cfg(test)]
mod tests { use crate::c::C; fn t() { crate::c::t(); } }
struct T;
impl T { #[cfg(test)] fn only_in_tests() -> crate::c::C { todo!() } }
"##;
    let a_inner = "use super::Local;\nuse super::super::b::B;\npub(super) fn h() {}\n";
    let b = "use std::fmt;\nmod inner {\n    fn g() { vec![crate::a::A]; }\n}\n";
    let b_no_back = "use std::fmt;\nmod inner {\n    fn g() { vec![\"crate::a::A\"]; }\n}\n";
    let c = "use crate::a::A;\n";
    let d = "mod inner {\n    mod deeper { use super::super::super::e::E; }\n    use super::super::e::E;\n}\n";
    let e = "macro_rules! m { () => { $crate::Root }; }\n#[cfg(test)]\nfn t() { crate::d::D; }\n";

    let planted = [("a", a), ("a::inner", a_inner), ("b", b), ("c", c), ("d", d), ("e", e)];
    let cycles = import_cycles("planted", &planted).expect("sources parse");
    let found: Vec<&Vec<String>> = cycles.iter().map(|c| &c.modules).collect();
    assert_eq!(found, [&["a", "b", "a"]], "exactly the planted cycle");
    let site = |source: &str, line| Site { source: source.into(), line };
    assert_eq!(
        cycles[0].sites,
        [vec![site("a", 5), site("a::inner", 2)], vec![site("b", 3)]],
        "sites"
    );
    let text = cycles[0].describe(|m| format!("src/{}.rs", m.replace("::", "/")));
    assert_eq!(
        text,
        "planted: a → b → a\n    a → b  src/a.rs:5; src/a/inner.rs:2\n    b → a  src/b.rs:3\n"
    );

    let acyclic = [("a", a), ("a::inner", a_inner), ("b", b_no_back), ("c", c), ("d", d), ("e", e)];
    let cycles = import_cycles("acyclic", &acyclic).expect("sources parse");
    assert!(cycles.is_empty(), "no cycle without b → a: {cycles:?}");
}
