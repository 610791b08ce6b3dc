//! The committed results/ folders against the code: regenerate each folder
//! that takes a few minutes at most (the commands of results/README.md) into a
//! temporary folder and compare its tables, CSVs, JSONs and READMEs with the
//! committed copy. Excluded: figures (PNG, SVG), wall times, dates, the
//! provenance fields (revision, fingerprint, command line, versions) and
//! README lines that report a wall time. Numbers must agree to 1e-9
//! relative (the last bits may differ between CPUs and maths libraries).
//!
//! Ignored by `cargo test` (about nine minutes on 2 cores); `.ci/check-results`
//! runs it, and so does `.ci/run`.

use std::path::{Path, PathBuf};

mod common;
use common::{tmp, vamp};

/// The folders regenerated, each with the arguments that follow `vamp`
/// (the output folder is appended).
const FOLDERS: &[(&str, &[&str])] = &[
    ("paper", &["paper"]),
    (
        "optimise-inertial",
        &["optimise", "studies/optimise-inertial.toml", "--quiet"],
    ),
    (
        "optimise-inertia-free",
        &["optimise", "studies/optimise-inertia-free.toml", "--quiet"],
    ),
    (
        "optimise-controller",
        &["optimise", "studies/optimise-controller.toml", "--quiet"],
    ),
    (
        "geometries",
        &["compare", "studies/geometries.toml", "--quiet"],
    ),
    (
        "front-gear-vs-dyad",
        &["optimise", "studies/front-gear-vs-dyad.toml", "--quiet"],
    ),
    (
        "map-inertial-resistor",
        &[
            "map",
            "studies/map-inertial-resistor.toml",
            "--x",
            "generator.resistance",
            "--y",
            "mechanism.l2",
            "--quiet",
        ],
    ),
    (
        "rlc-inertia-free",
        &["optimise", "studies/rlc-inertia-free.toml", "--quiet"],
    ),
    (
        "frf-inertial-control",
        &["frf", "studies/frf-inertial-control.toml", "--quiet"],
    ),
];

/// JSON fields that may differ between two runs of the same code.
const VOLATILE: &[&str] = &[
    "date",
    // journal keys hash the physics fingerprint: they change with the code by design
    "key",
    "wall_time_s",
    "search_wall_time_s",
    "simulated_wall_time_s",
    "evaluations_per_s",
    "threads",
    "command",
    "revision",
    "fingerprint",
    "schema_version",
    "vamp_version",
    "ran_s",
    "wall_s",
    "per_variant",
    "timing",
];

/// CSV columns that hold wall times.
fn volatile_column(name: &str) -> bool {
    name.starts_with("wall_time") || name.starts_with("wall time")
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) || (a.is_nan() && b.is_nan())
}

/// Every difference of `new` from the committed `old` (keys only in `new`
/// are new fields, not differences).
fn json_diff(path: &str, old: &serde_json::Value, new: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value as V;
    match (old, new) {
        (V::Object(a), V::Object(b)) => {
            for (k, va) in a {
                if VOLATILE.contains(&k.as_str()) {
                    continue;
                }
                match b.get(k) {
                    Some(vb) => json_diff(&format!("{path}.{k}"), va, vb, out),
                    None => out.push(format!("{path}.{k}: gone")),
                }
            }
        }
        (V::Array(a), V::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!("{path}: {} entries, now {}", a.len(), b.len()));
                return;
            }
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                json_diff(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            if !close(x, y) {
                out.push(format!("{path}: {x} now {y}"));
            }
        }
        (V::String(x), V::String(y)) if x != y => out.push(format!("{path}: {x:?} now {y:?}")),
        (x, y) if std::mem::discriminant(x) != std::mem::discriminant(y) => {
            out.push(format!("{path}: {x} now {y}"))
        }
        _ => {}
    }
}

fn csv_diff(name: &str, old: &str, new: &str, out: &mut Vec<String>) {
    let read = |t: &str| {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(t.as_bytes());
        r.records()
            .map(|x| x.map(|x| x.iter().map(String::from).collect::<Vec<_>>()))
            .collect::<Result<Vec<_>, _>>()
    };
    let (Ok(a), Ok(b)) = (read(old), read(new)) else {
        out.push(format!("{name}: not CSV"));
        return;
    };
    if a.len() != b.len() {
        out.push(format!("{name}: {} rows, now {}", a.len(), b.len()));
        return;
    }
    let header = a.first().cloned().unwrap_or_default();
    for (i, (ra, rb)) in a.iter().zip(&b).enumerate() {
        if ra.len() != rb.len() {
            out.push(format!(
                "{name} row {i}: {} fields, now {}",
                ra.len(),
                rb.len()
            ));
            continue;
        }
        for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
            if header.get(j).is_some_and(|h| volatile_column(h)) {
                continue;
            }
            let same = match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(p), Ok(q)) => close(p, q),
                _ => x == y,
            };
            if !same {
                out.push(format!("{name} row {i} column {j}: {x:?} now {y:?}"));
            }
        }
    }
}

fn text_lines(t: &str) -> Vec<&str> {
    t.lines()
        .filter(|l| !l.to_lowercase().contains("wall time"))
        .collect()
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
#[ignore = "regenerates the results/ folders (about nine minutes): run by .ci/check-results"]
fn committed_results_match_the_code() {
    let root = tmp("results");
    let mut report = Vec::new();
    for (name, args) in FOLDERS {
        let committed = Path::new("results").join(name);
        let fresh = root.join(name);
        let mut full: Vec<&str> = args.to_vec();
        full.extend(["--out", fresh.to_str().unwrap()]);
        let (code, _, err) = vamp(&full);
        assert_eq!(code, 0, "vamp {full:?}: {err}");
        let mut list = Vec::new();
        files(&committed, &mut list);
        list.sort();
        let fresh_s = fresh.to_str().unwrap();
        let committed_s = committed.to_str().unwrap();
        for old_path in list {
            let rel = old_path.strip_prefix(&committed).unwrap();
            let shown = format!("results/{name}/{}", rel.display());
            let ext = old_path.extension().and_then(|e| e.to_str()).unwrap_or("");
            let file_name = rel.file_name().and_then(|f| f.to_str()).unwrap_or("");
            // figures, and what git ignores there (journals, the folder lock)
            if matches!(ext, "png" | "svg")
                || file_name == "journal.jsonl"
                || file_name.starts_with('.')
            {
                continue;
            }
            let new_path = fresh.join(rel);
            let Ok(new) = std::fs::read_to_string(&new_path) else {
                report.push(format!("{shown}: not written by the code"));
                continue;
            };
            // the regenerated folder names itself where the committed one does
            let new = new.replace(fresh_s, committed_s);
            let old = std::fs::read_to_string(&old_path).unwrap();
            let mut diffs = Vec::new();
            match ext {
                "json" => {
                    let parse = |t: &str| serde_json::from_str::<serde_json::Value>(t);
                    match (parse(&old), parse(&new)) {
                        (Ok(a), Ok(b)) => json_diff("", &a, &b, &mut diffs),
                        _ => diffs.push("not JSON".into()),
                    }
                }
                "csv" => csv_diff("", &old, &new, &mut diffs),
                _ => {
                    let (a, b) = (text_lines(&old), text_lines(&new));
                    if a != b {
                        let first = a
                            .iter()
                            .zip(&b)
                            .position(|(x, y)| x != y)
                            .unwrap_or(a.len().min(b.len()));
                        diffs.push(format!(
                            ": line {}: {:?} now {:?}",
                            first + 1,
                            a.get(first).unwrap_or(&""),
                            b.get(first).unwrap_or(&"")
                        ));
                    }
                }
            }
            for d in diffs.into_iter().take(5) {
                report.push(format!("{shown}{d}"));
            }
        }
    }
    assert!(
        report.is_empty(),
        "the committed results differ from what the code produces (regenerate them \
         with the commands of results/README.md):\n{}",
        report.join("\n")
    );
}

#[test]
fn the_comparison_sees_a_changed_result_and_ignores_wall_times_and_dates() {
    let old = serde_json::json!({"best": {"objective": 0.5, "status": "ok"},
        "date": "2026-01-01T00:00:00Z", "wall_time_s": 1.0, "rows": [1, 2]});
    let mut diffs = Vec::new();
    let same = serde_json::json!({"best": {"objective": 0.5, "status": "ok"},
        "date": "2027-01-01T00:00:00Z", "wall_time_s": 9.0, "rows": [1, 2], "new_field": 3});
    json_diff("", &old, &same, &mut diffs);
    assert!(diffs.is_empty(), "{diffs:?}");
    for changed in [
        serde_json::json!({"best": {"objective": 0.5000001, "status": "ok"}, "rows": [1, 2]}),
        serde_json::json!({"best": {"objective": 0.5, "status": "limit"}, "rows": [1, 2]}),
        serde_json::json!({"best": {"objective": 0.5, "status": "ok"}, "rows": [1]}),
        serde_json::json!({"best": {"status": "ok"}, "rows": [1, 2]}),
    ] {
        let mut diffs = Vec::new();
        json_diff("", &old, &changed, &mut diffs);
        assert_eq!(diffs.len(), 1, "{changed}: {diffs:?}");
    }
    let csv = "a,wall_time (s),b\n1.5,0.1,ok\n";
    let mut diffs = Vec::new();
    csv_diff("t", csv, "a,wall_time (s),b\n1.5,0.7,ok\n", &mut diffs);
    assert!(diffs.is_empty(), "{diffs:?}");
    csv_diff("t", csv, "a,wall_time (s),b\n1.6,0.1,ok\n", &mut diffs);
    csv_diff("t", csv, "a,wall_time (s),b\n1.5,0.1,limit\n", &mut diffs);
    assert_eq!(diffs.len(), 2, "{diffs:?}");
    assert_eq!(
        text_lines("x\nWall time: 1.7 s\ny"),
        text_lines("x\nWall time: 2.9 s\ny")
    );
}
