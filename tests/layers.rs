//! The library's layers import only downwards: configuration, then the
//! physics (model, control, sim), then the studies, then the reports; the
//! command line (in the binary) sits on top. A use of a higher layer from a
//! lower one, and so any circle between layers, fails here with the file
//! and line.

use std::path::{Path, PathBuf};

/// Each top-level module of `src/` and its layer, lowest first.
const LAYERS: &[(&str, usize)] = &[
    ("config", 0),
    ("numfmt", 0),
    ("provenance", 0),
    ("cases", 1),
    ("model", 1),
    ("control", 2),
    ("sim", 3),
    ("study", 4),
    ("report", 5),
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a line, without a trailing `//` comment (doc links are not imports).
fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

#[test]
fn every_layer_imports_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut wrong = Vec::new();
    let mut checked = 0;
    for path in &all {
        let rel = path.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let top = top.trim_end_matches(".rs");
        // the command line lives in the binary, on top of every layer
        if top == "cli" {
            continue;
        }
        let Some(own) = layer(top) else {
            continue;
        };
        checked += 1;
        let text = std::fs::read_to_string(path).unwrap();
        for (n, line) in text.lines().enumerate() {
            let l = code(line);
            for (i, _) in l.match_indices("crate::") {
                let name: String = l[i + 7..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                match layer(&name) {
                    Some(theirs) if theirs > own => wrong.push(format!(
                        "{}:{}: {top} (layer {own}) uses {name} (layer {theirs})",
                        rel.display(),
                        n + 1
                    )),
                    _ => {}
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} library files found under {}",
        src.display()
    );
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
}

/// The library does not export the command line.
#[test]
fn the_library_does_not_export_the_command_line() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    assert!(
        !lib.lines().any(|l| code(l).contains("mod cli")),
        "src/lib.rs declares the cli module"
    );
}
