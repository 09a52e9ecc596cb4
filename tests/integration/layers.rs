//! The crate's layers: no import goes round in a cycle, neither between the
//! top-level modules of `src/` nor between the files of `src/control`.
//!
//! The sources are read as text: every `crate::NAME` (and `crate::{A, B}`)
//! outside comments and `#[cfg(test)]` modules is an edge from the file's
//! module to NAME; a name the crate root (or `control/mod.rs`) re-exports
//! with `pub use` counts as the module it comes from. Inside `src/control`,
//! `super::NAME` and `crate::control::NAME` are edges between its files.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> =
        std::fs::read_dir(dir).expect("src is readable").map(|e| e.expect("a directory entry").path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without comment lines and without its test modules
/// (`#[cfg(test)] mod …` to the end of the file, where they are kept).
fn code(text: &str) -> String {
    let end = text.find("#[cfg(test)]\nmod ").unwrap_or(text.len());
    text[..end].lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

fn ident_at(s: &str) -> &str {
    let n = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    &s[..n]
}

/// The first path segment of every item named after `prefix` (`crate::` or
/// `super::`): `prefix NAME` and each `NAME` of `prefix {NAME, NAME::…}`.
fn names_after(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices(prefix) {
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &code[i + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => start = true,
                    c if start && depth == 1 && (c.is_alphanumeric() || c == '_') => {
                        out.insert(ident_at(&group[k..]).to_string());
                        start = false;
                    }
                    c if c.is_whitespace() => {}
                    _ => start = false,
                }
            }
        } else {
            let name = ident_at(rest);
            if !name.is_empty() {
                out.insert(name.to_string());
            }
        }
    }
    out
}

/// What a facade file re-exports: item name → the module it comes from
/// (`pub use MODULE::{A, B}` and `pub use MODULE::A`).
fn re_exports(facade: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for stmt in code(facade).split(';') {
        let s = stmt.trim();
        let Some(path) = s.strip_prefix("pub use ") else { continue };
        let module = ident_at(path).to_string();
        let items = &path[module.len()..];
        let items = items.strip_prefix("::").unwrap_or(items);
        for item in names_after(&format!("x::{items}"), "x::") {
            out.insert(item, module.clone());
        }
    }
    out
}

/// The graph's edges after `resolve` (a name to a node, None to drop it),
/// without self-edges.
fn add_edges(graph: &mut Graph, from: &str, names: BTreeSet<String>, resolve: impl Fn(&str) -> Option<String>) {
    let edges = graph.entry(from.to_string()).or_default();
    for n in names {
        if let Some(to) = resolve(&n) {
            if to != from {
                edges.insert(to);
            }
        }
    }
}

/// A cycle of `graph` (its nodes in order, the first repeated at the end),
/// if there is one.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(n: &str, graph: &Graph, state: &mut BTreeMap<String, u8>, path: &mut Vec<String>) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        path.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            match state.get(m.as_str()) {
                Some(1) => {
                    let k = path.iter().position(|p| p == m).unwrap_or(0);
                    let mut cycle = path[k..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(m, graph, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if !state.contains_key(n.as_str()) {
            if let Some(c) = visit(n, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// The two graphs: top-level modules, and the files of `src/control`.
fn graphs() -> (Graph, Graph) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let root_exports = re_exports(&read(&src.join("lib.rs")));
    let control_exports = re_exports(&read(&src.join("control/mod.rs")));
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let tops: BTreeSet<String> = files
        .iter()
        .filter_map(|p| p.strip_prefix(&src).ok())
        .filter_map(|r| r.components().next())
        .map(|c| c.as_os_str().to_string_lossy().trim_end_matches(".rs").to_string())
        .filter(|t| t != "lib" && t != "bin")
        .collect();
    let control_files: BTreeSet<String> = files
        .iter()
        .filter(|p| p.parent() == Some(&src.join("control")))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .filter(|s| s != "mod")
        .collect();
    let (mut top_graph, mut control_graph) = (Graph::new(), Graph::new());
    for path in &files {
        let rel = path.strip_prefix(&src).expect("under src");
        let top = rel.components().next().map(|c| c.as_os_str().to_string_lossy().trim_end_matches(".rs").to_string());
        let Some(top) = top.filter(|t| tops.contains(t)) else { continue };
        if path.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let text = code(&read(path));
        add_edges(&mut top_graph, &top, names_after(&text, "crate::"), |n| {
            if tops.contains(n) {
                Some(n.to_string())
            } else if let Some(m) = root_exports.get(n) {
                Some(m.clone())
            } else {
                panic!("{}: `crate::{n}` is neither a module nor a re-export of lib.rs", rel.display())
            }
        });
        if path.parent() == Some(&src.join("control")) && rel.file_stem().is_some_and(|s| s != "mod") {
            let file = rel.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let mut names = names_after(&text, "super::");
            names.extend(names_after(&text, "crate::control::"));
            add_edges(&mut control_graph, &file, names, |n| {
                if control_files.contains(n) {
                    Some(n.to_string())
                } else {
                    control_exports.get(n).cloned()
                }
            });
        }
    }
    (top_graph, control_graph)
}

fn render(graph: &Graph) -> String {
    graph.iter().map(|(k, v)| format!("  {k} -> {}\n", v.iter().cloned().collect::<Vec<_>>().join(", "))).collect()
}

#[test]
fn the_top_level_modules_import_each_other_without_a_cycle() {
    let (top, _) = graphs();
    // The reader sees the imports it must (else an empty graph would pass).
    for (from, to) in
        [("algorithms", "model"), ("control", "algorithms"), ("experiment", "control"), ("node", "experiment"), ("sim", "model")]
    {
        assert!(top.get(from).is_some_and(|e| e.contains(to)), "{from} -> {to} not found:\n{}", render(&top));
    }
    if let Some(cycle) = find_cycle(&top) {
        panic!("import cycle between top-level modules: {}\n{}", cycle.join(" -> "), render(&top));
    }
}

#[test]
fn the_files_of_control_import_each_other_without_a_cycle() {
    let (_, control) = graphs();
    for (from, to) in [("cartesian_id", "laws"), ("laws", "linalg"), ("config", "laws"), ("config", "pd_6d")] {
        assert!(control.get(from).is_some_and(|e| e.contains(to)), "{from} -> {to} not found:\n{}", render(&control));
    }
    if let Some(cycle) = find_cycle(&control) {
        panic!("import cycle between the files of src/control: {}\n{}", cycle.join(" -> "), render(&control));
    }
}

#[test]
fn the_reader_finds_grouped_imports_re_exports_and_cycles() {
    let text = code("use crate::{a, b::{C, d}, e::F};\n// use crate::commented;\nlet x = crate::g::h(); y::crate::not_this;\n#[cfg(test)]\nmod tests { use crate::t; }");
    assert_eq!(names_after(&text, "crate::"), ["a", "b", "e", "g"].iter().map(|s| s.to_string()).collect::<BTreeSet<_>>());
    let ex = re_exports("pub use model::{Data, Model};\npub use error::Error;\nuse private::X;\n");
    assert_eq!((ex["Data"].as_str(), ex["Model"].as_str(), ex["Error"].as_str(), ex.get("X")), ("model", "model", "error", None));
    let mut g = Graph::new();
    for (a, b) in [("a", "b"), ("b", "c"), ("c", "d")] {
        g.entry(a.into()).or_default().insert(b.into());
    }
    assert_eq!(find_cycle(&g), None);
    g.entry("d".into()).or_default().insert("b".into());
    assert_eq!(find_cycle(&g), Some(["b", "c", "d", "b"].iter().map(|s| s.to_string()).collect()));
}
