//! The bus's own structure: it names no application, and its layers (the top-level
//! folders of `src/`) import only the layers below them, in the order of `LAYERS` (the
//! order `lib.rs` lists them and a step flows), so each layer can be read, and tested, on
//! what is below it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("bus/src").flatten() {
        let p = e.path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Top-level module -> the top-level modules its code (not its comments or tests) uses.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    sources(&src(), &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src()).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap();
        let deps = graph.entry(top.clone()).or_default();
        for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for part in line.split("crate::").skip(1) {
                let name: String = part
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
                    .collect();
                if !name.is_empty() && name != top {
                    deps.insert(name);
                }
            }
        }
    }
    graph
}

fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        path.push(n.to_string());
        for d in g
            .get(n)
            .into_iter()
            .flatten()
            .filter(|d| g.contains_key(*d))
        {
            match state.get(d).copied().unwrap_or(0) {
                1 => {
                    let at = path.iter().position(|p| p == d).unwrap();
                    let mut c = path[at..].to_vec();
                    c.push(d.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(d, g, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// The layers, bottom-up (as in `lib.rs`'s table).
const LAYERS: [&str; 18] = [
    "platform",
    "base",
    "transport",
    "wait",
    "record",
    "step",
    "fmu",
    "app",
    "scenario",
    "dataflow",
    "assembly",
    "testing",
    "serve",
    "scheduler",
    "launcher",
    "cli",
    "ffi",
    "prelude",
];

/// The (layer, layer it imports) pairs that point up or sideways in [`LAYERS`].
fn upward_imports(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<(String, String)> {
    let rank = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut up = Vec::new();
    for (module, deps) in graph {
        for d in deps {
            if let (Some(a), Some(b)) = (rank(module), rank(d)) {
                if b >= a {
                    up.push((module.clone(), d.clone()));
                }
            }
        }
    }
    up
}

#[test]
fn every_top_level_module_is_a_layer_and_every_layer_imports_only_layers_below() {
    let graph = module_graph();
    let modules: BTreeSet<&str> = graph.keys().map(String::as_str).collect();
    let layers: BTreeSet<&str> = LAYERS.into_iter().collect();
    assert_eq!(modules, layers, "src/ holds exactly the layers");
    assert!(graph["scheduler"].contains("dataflow"), "{graph:?}");
    assert_eq!(upward_imports(&graph), Vec::<(String, String)>::new());
    assert_eq!(find_cycle(&graph), None);
}

#[test]
fn an_upward_import_is_found() {
    let mut graph = module_graph();
    graph.get_mut("base").unwrap().insert("scheduler".into());
    assert_eq!(
        upward_imports(&graph),
        vec![("base".to_string(), "scheduler".to_string())]
    );
}

#[test]
fn the_cycle_finder_finds_a_planted_cycle() {
    let mut graph = module_graph();
    graph.get_mut("base").unwrap().insert("scheduler".into());
    let cycle = find_cycle(&graph).expect("base -> scheduler -> ... -> base");
    assert_eq!(cycle.first(), cycle.last());
    assert!(cycle.contains(&"base".to_string()), "{cycle:?}");
}

#[test]
fn no_source_file_names_an_application() {
    let mut files = Vec::new();
    sources(&src(), &mut files);
    let named: Vec<_> = files
        .iter()
        .filter(|f| {
            std::fs::read_to_string(f)
                .unwrap()
                .to_lowercase()
                .contains("refuel")
        })
        .collect();
    assert!(named.is_empty(), "{named:?}");
}
