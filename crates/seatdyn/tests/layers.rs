//! The layers of the workspace (ARCHITECTURE.md draws them): every crate depends only
//! on crates of lower layers, every module of a layered crate imports only from its
//! own layer and those below, and no modules of any crate import each other, directly
//! or through a circle. Imports are read from the sources (`crate::` and `super::`
//! paths outside comments and test modules), so the check needs no compiler support;
//! a module named here that does not exist, or a module of a layered crate that is not
//! named, fails it, so the table cannot rot.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The workspace's crates, bottom up.
const CRATE_LAYERS: &[&[&str]] = &[
    &["seatdyn-solve", "seatdyn-signal"],
    &["seatdyn-model", "seatdyn-fe", "seatdyn-dynamics", "seatdyn-identify", "seatdyn-cosim"],
    &["seatdyn-fmi"],
    &["seatdyn"],
    &["seatdyn-fit"],
    &["seatdyn-studies"],
    &["seatdyn-cli", "seatdyn-py", "seatdyn-fmu", "seatdyn-bench"],
];

/// The modules of the crates that have layers of their own, bottom up.
fn module_layers() -> BTreeMap<&'static str, Vec<(&'static str, Vec<&'static str>)>> {
    BTreeMap::from([
        (
            "seatdyn-model",
            vec![
                ("inputs", vec!["error", "units", "doc", "mat", "uff", "records"]),
                ("laws", vec!["elements", "ogden", "cushion"]),
                ("descriptions", vec!["road", "model"]),
                ("assembly", vec!["system", "equilibrium", "linear"]),
                ("preparation and runs", vec!["vehicle", "simulate", "sine"]),
            ],
        ),
        (
            "seatdyn",
            vec![
                ("foundation", vec!["failure", "findings", "defaults", "progress", "staging", "output", "inputs"]),
                ("result files", vec!["report", "provenance", "result_set"]),
                ("runs", vec!["linear", "comfort", "run", "stepper"]),
                ("analyses", vec!["rig", "coupling", "fe_rig", "cosim", "fmu"]),
                ("commands", vec!["jobs", "sweep"]),
            ],
        ),
        (
            "seatdyn-fit",
            vec![
                ("records and objectives", vec!["objective", "records"]),
                ("fits", vec!["identifiability_report", "identify", "validate"]),
            ],
        ),
        (
            "seatdyn-studies",
            vec![
                ("study files", vec!["bundle"]),
                (
                    "shared parts",
                    vec![
                        "synthetic",
                        "seat_response",
                        "magnitude_fit",
                        "glued_block",
                        "stiffness_trends",
                        "cushion_calibration",
                    ],
                ),
                (
                    "studies",
                    vec![
                        "suspension_calibration",
                        "suspension_seat",
                        "cushion_stiffness",
                        "bus_seat",
                        "boucwen",
                        "pilot_cushion",
                        "pilot_continuation",
                        "full_seat",
                    ],
                ),
            ],
        ),
    ])
}

fn crates_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// A crate's source directory (`bench` is the workspace's benchmark crate).
fn source_dir(krate: &str) -> PathBuf {
    if krate == "seatdyn-bench" {
        crates_dir().parent().unwrap().join("bench/src")
    } else {
        crates_dir().join(krate).join("src")
    }
}

/// The crate's modules by path (`jobs::dynamics`; the crate root is ``) and their files.
fn modules(src: &Path) -> BTreeMap<String, PathBuf> {
    let mut out = BTreeMap::new();
    let mut dirs = vec![src.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(src).unwrap().with_extension("");
                let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
                if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                    parts.pop();
                }
                out.insert(parts.join("::"), p);
            }
        }
    }
    out
}

/// The code of a source file: before its test module, without comment lines.
fn code(text: &str) -> String {
    let end = text.find("#[cfg(test)]").unwrap_or(text.len());
    text[..end].lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// The paths a file names through `crate::` or `super::` (with the items of a
/// `{...}` group each as a path of their own), as segments from the crate root.
fn named_paths(module: &str, code: &str) -> Vec<Vec<String>> {
    let here: Vec<String> = if module.is_empty() { vec![] } else { module.split("::").map(String::from).collect() };
    let mut out = vec![];
    for (start, word) in [("crate::", "crate"), ("super::", "super")] {
        for (i, _) in code.match_indices(start) {
            if code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let mut base = if word == "crate" { vec![] } else { here[..here.len().saturating_sub(1)].to_vec() };
            let rest = &code[i + start.len()..];
            let mut segs = vec![];
            let mut r = rest;
            loop {
                let n = r.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(r.len());
                if n == 0 {
                    break;
                }
                segs.push(r[..n].to_string());
                r = &r[n..];
                if let Some(next) = r.strip_prefix("::") {
                    r = next;
                } else {
                    break;
                }
            }
            base.extend(segs);
            if r.starts_with('{') {
                let group = &r[1..r.find('}').unwrap_or(r.len())];
                for item in group.split(',') {
                    let item = item.trim().split("::").next().unwrap_or("").split(' ').next().unwrap_or("");
                    if !item.is_empty() && item != "self" {
                        out.push(base.iter().cloned().chain([item.to_string()]).collect());
                    }
                }
            }
            out.push(base);
        }
    }
    out
}

/// Which modules each module imports from (the longest module path each named path
/// starts with; a module's own items and its parents' are not imports).
fn imports(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules(src);
    let mut out = BTreeMap::new();
    for (m, file) in &mods {
        let code = code(&std::fs::read_to_string(file).unwrap());
        let mut to = BTreeSet::new();
        for path in named_paths(m, &code) {
            let target = (0..=path.len()).rev().map(|k| path[..k].join("::")).find(|p| mods.contains_key(p));
            if let Some(t) = target {
                let parent_of_m = m.starts_with(&format!("{t}::")) || t.is_empty();
                if t != *m && !parent_of_m {
                    to.insert(t);
                }
            }
        }
        out.insert(m.clone(), to);
    }
    out
}

/// The circles of a directed graph (strongly connected components of two or more).
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Kosaraju: finish order on the graph, then components on its reverse.
    fn visit(v: &str, g: &BTreeMap<String, BTreeSet<String>>, seen: &mut BTreeSet<String>, order: &mut Vec<String>) {
        if !seen.insert(v.to_string()) {
            return;
        }
        for w in g.get(v).into_iter().flatten() {
            visit(w, g, seen, order);
        }
        order.push(v.to_string());
    }
    let (mut seen, mut order) = (BTreeSet::new(), vec![]);
    for v in graph.keys() {
        visit(v, graph, &mut seen, &mut order);
    }
    let mut reverse: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (v, ws) in graph {
        for w in ws {
            reverse.entry(w.clone()).or_default().insert(v.clone());
        }
    }
    let mut assigned = BTreeSet::new();
    let mut out = vec![];
    for v in order.iter().rev() {
        let mut comp = vec![];
        visit(v, &reverse, &mut assigned, &mut comp);
        if comp.len() > 1 {
            comp.sort();
            out.push(comp);
        }
    }
    out
}

/// The module graph at the level of a crate's top modules (`jobs`, `studies`).
fn top_level(graph: &BTreeMap<String, BTreeSet<String>>) -> BTreeMap<String, BTreeSet<String>> {
    let top = |m: &str| m.split("::").next().unwrap_or("").to_string();
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, to) in graph {
        let entry = out.entry(top(m)).or_default();
        entry.extend(to.iter().map(|t| top(t)).filter(|t| *t != top(m) && !t.is_empty()));
    }
    out
}

fn workspace_crates() -> Vec<String> {
    CRATE_LAYERS.iter().flat_map(|l| l.iter().map(|c| c.to_string())).collect()
}

#[test]
fn every_crate_is_in_a_layer() {
    let mut on_disk: BTreeSet<String> = std::fs::read_dir(crates_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| crates_dir().join(n).join("Cargo.toml").is_file())
        .collect();
    on_disk.insert("seatdyn-bench".into());
    let named: BTreeSet<String> = workspace_crates().into_iter().collect();
    assert_eq!(on_disk, named, "crates on disk vs. CRATE_LAYERS");
}

#[test]
fn crates_depend_only_on_lower_layers() {
    let layer_of: BTreeMap<String, usize> =
        CRATE_LAYERS.iter().enumerate().flat_map(|(i, l)| l.iter().map(move |c| (c.to_string(), i))).collect();
    let mut wrong = vec![];
    for (krate, &layer) in &layer_of {
        let manifest = source_dir(krate).parent().unwrap().join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest).unwrap();
        // Normal dependencies only (a test may use any crate).
        let deps = text.split("\n[").find(|s| s.starts_with("dependencies]")).unwrap_or("");
        for line in deps.lines().skip(1) {
            let name = line.split(['=', '.', ' ']).next().unwrap_or("").trim();
            if let Some(&other) = layer_of.get(name) {
                if other >= layer {
                    wrong.push(format!("{krate} (layer {layer}) depends on {name} (layer {other})"));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn modules_import_only_from_their_layer_or_below() {
    let mut wrong = vec![];
    for (krate, layers) in module_layers() {
        let graph = imports(&source_dir(krate));
        let layer_of: BTreeMap<&str, usize> =
            layers.iter().enumerate().flat_map(|(i, (_, ms))| ms.iter().map(move |m| (*m, i))).collect();
        let tops: BTreeSet<String> = graph.keys().map(|m| m.split("::").next().unwrap().to_string()).collect();
        for t in tops.iter().filter(|t| !t.is_empty()) {
            assert!(layer_of.contains_key(t.as_str()), "{krate}: module `{t}` is in no layer");
        }
        for m in layer_of.keys() {
            assert!(tops.contains(*m), "{krate}: the layer table names `{m}`, which is not a module");
        }
        for (m, to) in &graph {
            let Some(&from) = layer_of.get(m.split("::").next().unwrap()) else { continue };
            for t in to {
                let Some(&into) = layer_of.get(t.split("::").next().unwrap()) else { continue };
                if into > from {
                    wrong.push(format!("{krate}: {m} ({}) imports {t} ({}, above)", layers[from].0, layers[into].0));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn no_modules_import_each_other() {
    let mut found = vec![];
    for krate in workspace_crates() {
        let graph = imports(&source_dir(&krate));
        for c in circles(&graph).into_iter().chain(circles(&top_level(&graph))) {
            found.push(format!("{krate}: {}", c.join(" <-> ")));
        }
    }
    assert!(found.is_empty(), "modules in circles:\n{}", found.join("\n"));
}

#[test]
fn the_reader_finds_imports_and_circles() {
    let paths = named_paths("jobs::simulate", "use super::{apply_set, bad};\nlet x = crate::run::simulate(m);");
    assert!(paths.contains(&vec!["jobs".to_string(), "apply_set".to_string()]), "{paths:?}");
    assert!(paths.contains(&vec!["run".to_string(), "simulate".to_string()]), "{paths:?}");
    assert!(named_paths("a", "mycrate::x").is_empty());
    let g = |edges: &[(&str, &str)]| {
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    assert_eq!(circles(&g(&[("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")])), vec![vec!["a", "b", "c"]]);
    assert!(circles(&g(&[("a", "b"), ("b", "c"), ("a", "c")])).is_empty());
    assert_eq!(code("x\n// crate::y\n#[cfg(test)]\ncrate::z"), "x");
}
