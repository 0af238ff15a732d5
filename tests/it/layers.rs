//! The folders of src/ are layers: each module may name only modules of its
//! own layer or of layers beneath it, and no two modules name each other
//! through a chain (no import cycles). Read from the source text: every
//! `crate::a::b` path outside a comment is a dependency of its file.

use crate::common::root;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Layer ranks, lowest first. A file may depend on a layer of lower rank or
/// on its own layer; layers of equal rank may not depend on each other.
/// `prelude` is the library's front door: it re-exports from the layers and
/// nothing inside the crate may use it.
const RANKS: [(&str, u32); 12] = [
    ("error", 0),
    ("solvers", 1),
    ("model", 2),
    ("geometry", 3),
    ("synth", 3),
    ("analysis", 4),
    ("io", 5),
    ("plot", 6),
    ("request", 7),
    ("studies", 8),
    ("cli", 9),
    ("prelude", 10),
];

fn rank(layer: &str) -> Option<u32> {
    RANKS.iter().find(|(l, _)| *l == layer).map(|&(_, r)| r)
}

/// Source files under src/, as (module path, text): `src/model/skeleton.rs`
/// is `model::skeleton`, a `mod.rs` is its folder.
fn sources() -> Vec<(Vec<String>, String)> {
    fn walk(dir: &Path, prefix: &[String], out: &mut Vec<(Vec<String>, String)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("src/ readable")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for p in entries {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                let mut sub = prefix.to_vec();
                sub.push(p.file_name().unwrap().to_string_lossy().into_owned());
                walk(&p, &sub, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let mut m = prefix.to_vec();
                if name != "mod" {
                    m.push(name);
                }
                out.push((m, std::fs::read_to_string(&p).expect("utf-8 source")));
            }
        }
    }
    let mut out = Vec::new();
    walk(&root().join("src"), &[], &mut out);
    out.retain(|(m, _)| !m.is_empty() && m[0] != "lib" && m[0] != "main");
    out
}

/// The `crate::` (or, in the binary's cli/, `raygait::`) paths a file's
/// code names, as module paths of at most `depth` parts.
fn dependencies(text: &str) -> BTreeSet<Vec<String>> {
    let mut deps = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for prefix in ["crate::", "raygait::"] {
            for (i, _) in code.match_indices(prefix) {
                let before = code[..i].chars().next_back();
                if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
                    continue;
                }
                let mut path = Vec::new();
                for part in code[i + prefix.len()..].split("::") {
                    let ident: String = part
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    let module_like = ident.chars().all(|c| !c.is_ascii_uppercase());
                    if ident.is_empty() || !module_like {
                        break;
                    }
                    let whole = ident.len() == part.len();
                    path.push(ident);
                    if !whole {
                        break;
                    }
                }
                if !path.is_empty() {
                    deps.insert(path);
                }
            }
        }
    }
    deps
}

/// Every module path (file) the crate has, so a dependency path can be cut
/// to the module it names.
fn module_of(path: &[String], modules: &BTreeSet<Vec<String>>) -> Vec<String> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| modules.contains(p))
        .unwrap_or_else(|| path[..1].to_vec())
}

#[test]
fn no_module_imports_from_a_layer_above_its_own() {
    let mut upward = Vec::new();
    for (module, text) in sources() {
        let own = rank(&module[0]).unwrap_or_else(|| panic!("src/{} is no layer", module[0]));
        for dep in dependencies(&text) {
            let Some(theirs) = rank(&dep[0]) else {
                continue;
            };
            if dep[0] != module[0] && theirs >= own {
                upward.push(format!("{} -> {}", module.join("::"), dep.join("::")));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports that point up or sideways:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_two_modules_depend_on_each_other() {
    let files = sources();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut graph: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, text) in &files {
        let edges = graph.entry(module.clone()).or_default();
        for dep in dependencies(text) {
            if rank(&dep[0]).is_none() {
                continue;
            }
            let target = module_of(&dep, &modules);
            // A module may use its own children and its parent's items.
            let related = target.starts_with(module) || module.starts_with(&target);
            if !related {
                edges.insert(target);
            }
        }
    }
    // Depth-first search for a back edge.
    fn visit(
        n: &Vec<String>,
        g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<String>> {
        match state.get(n) {
            Some(1) => {
                let from = stack.iter().position(|m| m == n).unwrap();
                let mut cycle: Vec<String> = stack[from..].iter().map(|m| m.join("::")).collect();
                cycle.push(n.join("::"));
                return Some(cycle);
            }
            Some(2) => return None,
            _ => {}
        }
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for m in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, g, state, stack) {
                return Some(c);
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        let mut stack = Vec::new();
        if let Some(cycle) = visit(n, &graph, &mut state, &mut stack) {
            panic!("import cycle: {}", cycle.join(" -> "));
        }
    }
}

#[test]
fn the_layer_check_sees_an_upward_import() {
    let deps = dependencies(
        "use crate::plot::save; // crate::cli::x\nlet a = raygait::studies::problem::run();",
    );
    assert!(deps.contains(&vec!["plot".to_string(), "save".to_string()]));
    assert!(deps.contains(&vec![
        "studies".to_string(),
        "problem".to_string(),
        "run".to_string()
    ]));
    assert!(!deps.iter().any(|d| d[0] == "cli"), "comments are not code");
}

/// Every Rust file under `dir`, with its line count.
fn line_counts(dir: &Path, out: &mut Vec<(String, usize)>) {
    for e in std::fs::read_dir(dir).expect("folder readable") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            line_counts(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&p).expect("utf-8 source");
            out.push((p.display().to_string(), text.lines().count()));
        }
    }
}

#[test]
fn no_library_or_binding_file_is_over_800_lines() {
    let mut files = Vec::new();
    line_counts(&root().join("src"), &mut files);
    line_counts(&root().join("python/src"), &mut files);
    assert!(
        files.iter().any(|(p, _)| p.ends_with("src/lib.rs"))
            && files.iter().any(|(p, _)| p.ends_with("python/src/lib.rs")),
        "the walk missed the crates: {files:?}"
    );
    let long: Vec<_> = files.iter().filter(|(_, n)| *n > 800).collect();
    assert!(
        long.is_empty(),
        "files over 800 lines (split them by what they do): {long:?}"
    );
}

/// The documented surface of the library: `error`, `model`, `prelude` and
/// `request` are public; every other layer is `#[doc(hidden)]`, reachable
/// only for this repository's binary, bindings, benchmarks and tests.
#[test]
fn only_the_user_layers_are_documented() {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).expect("src/lib.rs");
    let lines: Vec<&str> = lib.lines().map(str::trim).collect();
    let mut shown = BTreeSet::new();
    let mut hidden = BTreeSet::new();
    for (i, line) in lines.iter().enumerate() {
        if let Some(name) = line
            .strip_prefix("pub mod ")
            .and_then(|r| r.strip_suffix(';'))
        {
            if i > 0 && lines[i - 1] == "#[doc(hidden)]" {
                hidden.insert(name);
            } else {
                shown.insert(name);
            }
        }
    }
    let user: BTreeSet<&str> = ["error", "model", "prelude", "request"].into();
    assert_eq!(shown, user, "documented modules");
    let layers: BTreeSet<&str> = RANKS
        .iter()
        .map(|&(l, _)| l)
        .filter(|l| !user.contains(l) && *l != "cli")
        .collect();
    assert_eq!(
        hidden, layers,
        "hidden modules are the implementation layers"
    );
}

/// Every request's answer is a type a user can name: declared in the
/// public `request` or `model` layers, or re-exported by the prelude.
#[test]
fn every_answer_type_is_public() {
    let prelude = std::fs::read_to_string(root().join("src/prelude.rs")).expect("prelude");
    let srcs = sources();
    let declared_public = |name: &str| {
        srcs.iter().any(|(m, text)| {
            (m[0] == "request" || m[0] == "model")
                && (text.contains(&format!("pub struct {name}"))
                    || text.contains(&format!("pub enum {name}")))
        })
    };
    let mut answers = BTreeSet::new();
    for (m, text) in &srcs {
        if m[0] != "request" {
            continue;
        }
        for line in text.lines() {
            if let Some(rest) = line.trim().strip_prefix("type Answer = ") {
                let name: String = rest.chars().take_while(|c| c.is_alphanumeric()).collect();
                answers.insert(name);
            }
        }
    }
    assert!(answers.len() >= 10, "answers found: {answers:?}");
    for name in &answers {
        let exported = prelude
            .split(|c: char| !c.is_alphanumeric() && c != '_')
            .any(|w| w == name);
        assert!(
            declared_public(name) || exported,
            "the answer type {name} is neither a public request/model type nor in the prelude"
        );
    }
}
