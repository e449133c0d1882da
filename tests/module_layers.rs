//! The library's top-level modules form layers: no module reaches, through any chain of
//! `crate::` paths, back to itself, and the pure statistics in `analysis` depend on nothing
//! above the numbers they are given. Read from the sources, so a move that brings a cycle back
//! fails here, in CI, before anyone builds on it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module → the top-level modules its files name through `crate::`.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for entry in std::fs::read_dir(&src).expect("src/") {
        let path = entry.expect("an entry of src/").path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        // The binary (main.rs, cli/) sits above the library and is not one of its layers;
        // `low_level` is a namespace whose modules sit in their own layers' folders (where
        // this scan reads them), so it is no layer either.
        if ["lib", "main", "cli", "low_level"].contains(&name.as_str()) {
            continue;
        }
        let mut deps = BTreeSet::new();
        for file in rust_files(&path) {
            let text = std::fs::read_to_string(&file).expect("a source file");
            deps.extend(
                crate_paths(&text)
                    .into_iter()
                    .filter(|d| *d != name && d != "low_level"),
            );
        }
        graph.insert(name, deps);
    }
    graph
}

fn rust_files(path: &Path) -> Vec<std::path::PathBuf> {
    if path.is_file() {
        return vec![path.to_path_buf()];
    }
    let mut out = vec![];
    for entry in std::fs::read_dir(path).expect("a module folder") {
        out.extend(rust_files(&entry.expect("an entry").path()));
    }
    out.retain(|p| p.extension().is_some_and(|e| e == "rs"));
    out
}

/// The first segment after every `crate::`, including each name of `crate::{a, b::c}`.
fn crate_paths(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (at, _) in text.match_indices("crate::") {
        let rest = &text[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            for item in inner.split(',') {
                out.insert(first_segment(item.trim()));
            }
        } else {
            out.insert(first_segment(rest));
        }
    }
    out.retain(|s| !s.is_empty() && s.chars().next().is_some_and(|c| c.is_ascii_lowercase()));
    out
}

fn first_segment(path: &str) -> String {
    path.chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// A cycle through `start`, if there is one, as the modules in order.
fn cycle_through(graph: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    fn walk(
        graph: &BTreeMap<String, BTreeSet<String>>,
        start: &str,
        at: &str,
        path: &mut Vec<String>,
        seen: &mut BTreeSet<String>,
    ) -> bool {
        for next in graph.get(at).into_iter().flatten() {
            if next == start {
                return true;
            }
            if seen.insert(next.clone()) {
                path.push(next.clone());
                if walk(graph, start, next, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start.to_string()];
    let mut seen = BTreeSet::new();
    walk(graph, start, start, &mut path, &mut seen).then_some(path)
}

#[test]
fn no_top_level_module_reaches_back_to_itself() {
    let graph = module_graph();
    assert!(graph.len() > 10, "the scan found the modules: {graph:?}");
    assert!(
        graph["report"].contains("sweep"),
        "the scan reads crate:: paths (report uses the sweep's types): {graph:?}"
    );
    let cycles: Vec<String> = graph
        .keys()
        .filter_map(|m| cycle_through(&graph, m))
        .map(|c| format!("{} -> {}", c.join(" -> "), c[0]))
        .collect();
    assert!(cycles.is_empty(), "top-level module cycles: {cycles:#?}");
}

#[test]
fn the_statistics_depend_on_nothing_above_them() {
    let graph = module_graph();
    let allowed: BTreeSet<String> = ["error", "observe", "real", "rng"].map(String::from).into();
    let above: Vec<&String> = graph["analysis"].difference(&allowed).collect();
    assert!(above.is_empty(), "analysis imports {above:?}");
}

#[test]
fn the_scan_sees_a_cycle_when_there_is_one() {
    let mut graph = module_graph();
    graph
        .get_mut("analysis")
        .unwrap()
        .insert("report".to_string());
    assert!(cycle_through(&graph, "analysis").is_some());
    assert_eq!(
        crate_paths("use crate::{a::B, c};\nlet x = crate::d::e();"),
        ["a", "c", "d"].map(String::from).into()
    );
}
