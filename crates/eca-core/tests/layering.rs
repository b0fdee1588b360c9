//! The core's modules form layers that only point down, with no import
//! cycle: each top-level module may use modules of its own layer or below.
//! This test reads the sources (outside `#[cfg(test)]` blocks and comments)
//! for `crate::MODULE` paths and checks every edge against the table below,
//! so a new upward import fails here, naming the two modules.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Layer of each top-level module (ARCHITECTURE.md, "Layering").
const LAYERS: &[(&str, u32)] = &[
    // 0: arithmetic
    ("float", 0),
    ("numeric", 0),
    ("arctan", 0),
    // 1: geometry
    ("homogeneous", 1),
    ("optics", 1),
    // 2: descriptions and their options and keys
    ("keys", 2),
    ("options", 2),
    ("spec", 2),
    ("prescription", 2),
    // 3: model results shared by the engines
    ("properties", 3),
    ("elements", 3),
    ("existence", 3),
    ("family", 3),
    // 4: the engines
    ("eca", 4),
    ("design", 4),
    ("lattice_eca", 4),
    // 5: what is built on the engines
    ("field", 5),
    ("phase_space", 5),
    ("grid", 5),
    ("raytrace", 5),
    ("validity", 5),
    ("model", 5),
];

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src dir") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a source file belongs to.
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).expect("under src");
    let first = rel.components().next().expect("a component");
    first
        .as_os_str()
        .to_string_lossy()
        .trim_end_matches(".rs")
        .to_owned()
}

/// The `crate::MODULE` paths used by `text`, outside comments and outside
/// the first `#[cfg(test)]` item onwards (unit tests may reach anywhere).
fn uses(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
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
    }
    out
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rs_files(&src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let m = module_of(&src, f);
        if m == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(f).expect("source");
        let deps = g.entry(m.clone()).or_default();
        for d in uses(&text) {
            if d != m {
                deps.insert(d);
            }
        }
    }
    g
}

#[test]
fn every_module_has_a_layer() {
    let g = graph();
    let layers: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    for m in g.keys() {
        assert!(
            layers.contains_key(m.as_str()),
            "module `{m}` has no layer: add it to LAYERS"
        );
    }
    assert!(g.len() >= 15, "only {} modules found", g.len());
}

#[test]
fn imports_point_down_only() {
    let g = graph();
    let layers: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    let mut edges = 0;
    for (m, deps) in &g {
        let lm = layers[m.as_str()];
        for d in deps {
            let Some(&ld) = layers.get(d.as_str()) else {
                continue; // `crate::SomeType` re-exported at the root
            };
            edges += 1;
            assert!(
                ld <= lm,
                "`{m}` (layer {lm}) uses `{d}` (layer {ld}): imports must point down"
            );
        }
    }
    assert!(edges >= 30, "only {edges} edges checked");
}

#[test]
fn no_import_cycle() {
    let g = graph();
    for start in g.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<&String> = g[start].iter().collect();
        while let Some(m) = stack.pop() {
            assert!(m != start, "import cycle through `{start}`");
            if seen.insert(m.clone())
                && let Some(next) = g.get(m)
            {
                stack.extend(next.iter());
            }
        }
    }
}
