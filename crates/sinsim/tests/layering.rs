//! The library's structure, read from its sources: the top-level modules of `src/` form a DAG (no module
//! imports, directly or through others, a module that imports it back), and no source file outgrows
//! 800 lines. Data flows one way, so a new stage can only depend on the stages below it.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file below `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file belongs to (`src/nav/strapdown.rs` → `nav`), `None` for `lib.rs`.
fn module_of(file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.trim_end_matches(".rs").to_string();
    (name != "lib").then_some(name)
}

/// The top-level modules a source text names through `crate::X` (in `use` lines and paths alike),
/// leaving out comments.
fn crate_references(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
            rest = after;
        }
        // `use crate::{a, b::c}` groups.
        if let Some(i) = code.find("crate::{") {
            let group = &code[i + "crate::{".len()..];
            for part in group.split(',') {
                let name: String = part
                    .trim()
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    out
}

/// module → the modules it imports.
fn import_graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| module_of(f)).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = modules
        .iter()
        .map(|m| (m.clone(), BTreeSet::new()))
        .collect();
    for f in &files {
        let Some(m) = module_of(f) else { continue };
        let text = fs::read_to_string(f).unwrap();
        for r in crate_references(&text) {
            if r != m && modules.contains(&r) {
                graph.get_mut(&m).unwrap().insert(r);
            }
        }
    }
    graph
}

/// A cycle through `graph`, if there is one (depth-first search with colours).
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in &graph[n] {
            match state.get(m).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|s| s == m).unwrap();
                    let mut cycle = stack[from..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(m, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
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

#[test]
fn the_checker_sees_references_and_cycles() {
    // The parser finds paths, use lines and groups, and skips comments.
    let refs = crate_references(
        "use crate::{records::Sample, earth};\nlet x = crate::frames::Nav;\n// crate::report is a comment",
    );
    assert_eq!(
        refs.into_iter().collect::<Vec<_>>(),
        ["earth", "frames", "records"]
    );
    // The search finds a cycle of three and none in a chain.
    let g = |edges: &[(&str, &str)]| {
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    assert!(find_cycle(&g(&[("a", "b"), ("b", "c"), ("c", "a")])).is_some());
    assert!(find_cycle(&g(&[("a", "b"), ("b", "c"), ("a", "c")])).is_none());
}

#[test]
fn top_level_modules_form_a_dag() {
    let graph = import_graph();
    assert!(graph.len() >= 10, "{graph:?}");
    if let Some(cycle) = find_cycle(&graph) {
        panic!(
            "the modules import each other in a cycle: {}",
            cycle.join(" → ")
        );
    }
    // The records sit at the bottom: they use only the mathematics below them.
    let allowed: BTreeSet<String> = ["attitude", "earth", "frames"].map(String::from).into();
    assert!(
        graph["records"].is_subset(&allowed),
        "records imports {:?}",
        graph["records"]
    );
    // The core stages do not know the file formats, the reports or the analyses above them.
    for core in ["motion", "trajectory", "imu", "nav", "sim", "records"] {
        for above in ["report", "analysis", "validation", "io"] {
            assert!(
                !graph[core].contains(above),
                "{core} imports {above}: data flows one way"
            );
        }
    }
}

#[test]
fn no_library_file_exceeds_800_lines() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    for f in files {
        let n = fs::read_to_string(&f).unwrap().lines().count();
        assert!(n <= 800, "{}: {n} lines (at most 800)", f.display());
    }
}
