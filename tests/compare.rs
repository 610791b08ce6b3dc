//! Comparisons of design variants: a two-variant comparison ranked as the
//! linear modal analysis predicts, a failing variant reported without
//! stopping the comparison, re-optimisation with resume, and bad files.

use serde_json::Value;
use std::path::{Path, PathBuf};
use vamp::sim::modal_analysis;

mod common;
use common::{tmp, vamp};

fn write(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("comparison.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn json(p: PathBuf) -> Value {
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

fn compare(file: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "compare",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    vamp(&args)
}

const BASE: &str = "inertial-resistor";
const DURATION: &str = "simulation.duration=3";

/// Two pivot heights, no control, no re-optimisation; the better one is
/// listed second, so the ranking is not the file order by accident.
const TWO: [(&str, &str); 2] = [
    ("pivot-lower", "mechanism.pivot_height=0.38"),
    ("pivot-paper", "mechanism.pivot_height=0.40"),
];

fn two_variants() -> String {
    let mut s = format!(
        "[comparison]\nname = \"two\"\n\n[base]\ncase = \"{BASE}\"\nset = [\"{DURATION}\"]\n"
    );
    for (name, set) in TWO {
        s.push_str(&format!(
            "\n[[variant]]\nname = \"{name}\"\nset = [\"{set}\"]\n"
        ));
    }
    s
}

#[test]
fn a_two_variant_comparison_ranks_as_the_modal_analysis_predicts() {
    let dir = tmp("two");
    let file = write(&dir, &two_variants());
    let out = dir.join("out");
    let (code, stdout, err) = compare(&file, &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("2 variants"), "{stdout}");
    // the prediction: the first damped mode's decay rate zeta * omega
    let mut predicted: Vec<(f64, &str)> = TWO
        .iter()
        .map(|(name, set)| {
            let model = vamp::cases::case(BASE)
                .unwrap()
                .with_overrides(&[DURATION, set])
                .unwrap();
            let m = modal_analysis(&model).unwrap().damped[0];
            (
                m.damping_ratio * 2.0 * std::f64::consts::PI * m.freq_hz,
                *name,
            )
        })
        .collect();
    predicted.sort_by(|a, b| b.0.total_cmp(&a.0));
    assert!(
        predicted[0].0 > 1.05 * predicted[1].0,
        "the two variants must differ clearly: {predicted:?}"
    );
    let report = json(out.join("comparison.json"));
    let ranking: Vec<&str> = report["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let expected: Vec<&str> = predicted.iter().map(|p| p.1).collect();
    assert_eq!(ranking, expected, "simulated ranking against the modal one");
    // and the simulated decay rates, in ranking order, are the modal ones closely
    let variants = report["variants"].as_array().unwrap();
    for (rate, name) in &predicted {
        let v = variants.iter().find(|v| v["name"] == *name).unwrap();
        assert_eq!(v["status"], "ok");
        let sim = v["summary"]["decay_rate_energy"].as_f64().unwrap();
        assert!(
            (sim - rate).abs() < 0.05 * rate,
            "{name}: simulated {sim} against modal {rate}"
        );
        let zw = v["first_mode"]["damping_ratio"].as_f64().unwrap()
            * 2.0
            * std::f64::consts::PI
            * v["first_mode"]["freq_hz"].as_f64().unwrap();
        assert!((zw - rate).abs() < 1e-12 * rate);
        for f in ["model.toml", "summary.json", "modes.json"] {
            assert!(out.join(name).join(f).exists(), "missing {name}/{f}");
        }
    }
    for f in [
        "README.md",
        "table.csv",
        "figures/time_history.png",
        "figures/time_history.svg",
        "figures/bars.png",
        "figures/bars.svg",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    let best = &variants.iter().find(|v| v["name"] == expected[0]).unwrap()["summary"]
        ["decay_rate_energy"];
    assert!(readme.contains(&format!(
        "1. **{}**: decay_rate_energy {:.4} 1/s",
        expected[0],
        best.as_f64().unwrap()
    )));
    assert!(readme.contains("Wall time: "), "{readme}");
    assert!(readme.contains("## Why the best is best"));
    let table = std::fs::read_to_string(out.join("table.csv")).unwrap();
    assert_eq!(table.lines().count(), 3);
    assert!(table
        .lines()
        .nth(1)
        .unwrap()
        .starts_with(&format!("1,{}", expected[0])));
}

#[test]
fn a_variant_that_cannot_start_is_reported_and_a_reoptimised_comparison_resumes() {
    let dir = tmp("reopt");
    let text = format!(
        r#"
[comparison]
name = "reopt"

[base]
case = "{BASE}"
set = ["simulation.duration=1"]

[[variant]]
name = "paper"

[[variant]]
name = "out-of-reach"
about = "the pivot too high for the arms"
set = ["mechanism.pivot_height=0.41"]

[[variant]]
name = "elbow"
set = ["generator.joint=2"]

[reoptimise]
budget = 5

[[reoptimise.variable]]
key = "generator.resistance"
min = 2.0
max = 50.0
log = true

[[reoptimise.constraint]]
score = "peak_current_a"
max = 0.3

[reoptimise.optimiser]
method = "golden-section"
"#
    );
    let file = write(&dir, &text);
    let out = dir.join("out");
    let (code, stdout, err) = compare(&file, &out, &["--threads", "2"]);
    assert_eq!(code, 0, "{err}");
    let first = json(out.join("comparison.json"));
    let ranking: Vec<&str> = first["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    // ranked variants first, the failure last
    assert_eq!(ranking.last(), Some(&"out-of-reach"), "{stdout}");
    let failed = first["variants"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["name"] == "out-of-reach")
        .unwrap();
    assert_eq!(failed["status"], "invalid");
    assert!(
        failed["reason"].as_str().unwrap().contains("cannot reach"),
        "{failed}"
    );
    assert_eq!(failed["reoptimised"]["feasible"], false);
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        readme.contains("- **out-of-reach**: not ranked, status `invalid`"),
        "{readme}"
    );
    for v in ["paper", "elbow"] {
        let r = &first["variants"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == v)
            .unwrap()["reoptimised"];
        assert_eq!(r["feasible"], true, "{v}: {r}");
        // the budget, plus the variant's own settings
        assert_eq!(r["evaluations"], 6, "{v}: {r}");
        assert!(out.join(v).join("journal.jsonl").exists());
        assert!(out.join(v).join("evaluations.csv").exists());
        let peak = first["variants"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == v)
            .unwrap()["summary"]["peak_current_a"]
            .as_f64()
            .unwrap();
        assert!(peak <= 0.3, "{v}: peak current {peak}");
    }
    // a second run into the same folder is refused without --resume ...
    let (code, _, err) = compare(&file, &out, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("--resume"), "{err}");
    // ... and with it every evaluation comes from the journals
    let (code, _, err) = compare(&file, &out, &["--resume", "--threads", "1"]);
    assert_eq!(code, 0, "{err}");
    let again = json(out.join("comparison.json"));
    assert_eq!(again["ranking"], first["ranking"]);
    assert_eq!(again["run"]["simulations_run"], 3, "only the final runs");
    for (a, b) in again["variants"]
        .as_array()
        .unwrap()
        .iter()
        .zip(first["variants"].as_array().unwrap())
    {
        assert_eq!(a["reoptimised"]["values"], b["reoptimised"]["values"]);
        assert_eq!(
            a["summary"]["decay_rate_energy"],
            b["summary"]["decay_rate_energy"]
        );
        assert_eq!(a["reoptimised"]["reused"], a["reoptimised"]["evaluations"]);
    }
}

#[test]
fn bad_comparison_files_are_refused_with_the_key_named() {
    let dir = tmp("bad");
    let good = two_variants();
    let cases: Vec<(String, &[&str])> = vec![
        (
            good.replace("name = \"pivot-lower\"", "name = \"pivot-lower\"\nsett = []"),
            &["variant[0]", "sett"],
        ),
        (
            good.replace("pivot-paper", "pivot-lower"),
            &["variant[1].name", "appears twice"],
        ),
        (
            good.replace("pivot-paper", "no/slash"),
            &["variant[1].name", "folder name"],
        ),
        (
            good.replace(
                "mechanism.pivot_height=0.38",
                "mechanism.pivot_hieght=0.38",
            ),
            &["pivot-lower", "pivot_hieght"],
        ),
        (
            good.replace(
                "mechanism.pivot_height=0.38",
                "mechanism.attach_node=1",
            ),
            &["pivot-lower", "mechanism.attach_node"],
        ),
        (
            format!(
                "{good}\n[reoptimise]\n[[reoptimise.variable]]\nkey = \"generator.resistance\"\nmin = 5.0\nmax = 1.0\n"
            ),
            &["reoptimise.variable[0]", "min < max"],
        ),
        (
            format!(
                "{good}\n[reoptimise]\nbudget = 3\n[[reoptimise.variable]]\nkey = \"generator.resistence\"\nmin = 1.0\nmax = 5.0\n"
            ),
            &["generator.resistence"],
        ),
        (
            format!("{good}\n[reoptimise]\nbudget = 3\n"),
            &["reoptimise", "variable"],
        ),
        (
            "[comparison]\nname = \"one\"\n[[variant]]\nname = \"a\"\n".to_string(),
            &["variant", "at least two"],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.join(format!("out{i}"));
        let (code, _, err) = compare(&file, &out, &[]);
        assert_eq!(code, 2, "case {i} should fail:\n{text}");
        for n in *needles {
            assert!(err.contains(n), "case {i}: `{n}` not in: {err}");
        }
        assert!(err.contains(&format!("bad{i}.toml")), "case {i}: {err}");
        assert!(!out.join("README.md").exists());
    }
}
