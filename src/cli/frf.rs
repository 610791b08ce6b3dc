//! `vamp frf`: the frequency response of a design, simulated from rest
//! under a harmonic force over a band, beside the linear response.

use super::common::{open_journal, pool, progress};
use anyhow::{Context, Result};
use serde_json::json;
use std::fmt::Write;
use std::path::Path;
use std::time::Instant;
use vamp::report::files::{csv_writer, finish_csv, write_atomic, write_json};
use vamp::report::optimise::num;
use vamp::report::plot::{colours, write_figure, Figure, Line, Panel, Stroke};
use vamp::study::evaluate::{Evaluator, Record};
use vamp::study::frf::{self, FrfStudy};

/// Run `vamp frf`.
pub fn frf(
    study: &Path,
    out: &Path,
    threads: Option<usize>,
    resume: bool,
    quiet: bool,
) -> Result<()> {
    let text = std::fs::read_to_string(study)
        .with_context(|| format!("cannot read study file {}", study.display()))?;
    let fs: FrfStudy = vamp::config::from_toml_str(&text)
        .with_context(|| format!("in study file {}", study.display()))?;
    fs.validate()
        .with_context(|| format!("in study file {}", study.display()))?;
    let spec = fs.as_spec();
    let dir = study.parent().unwrap_or(Path::new("."));
    let base = spec
        .base_model(dir)
        .with_context(|| format!("in study file {}", study.display()))?;
    let freqs = fs.frequencies();
    let journal = open_journal(out, resume)?;
    let pool = pool(threads)?;
    let start = Instant::now();
    let pb = progress(freqs.len(), quiet);
    let ev = Evaluator::new(&spec, base.clone(), Some(&journal)).with_observer(|_: &Record| {
        pb.inc(1);
    });
    let points = pool.install(|| frf::run(&ev, &freqs));
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let score = |p: &frf::FrfPoint, s: &str| p.evaluation.scores.get(s).copied().flatten();
    let mut w = csv_writer(out.join("frf.csv"))?;
    w.write_record([
        "frequency (Hz)",
        "status",
        "steady_amplitude_m (m), simulated",
        "linear_amplitude (m)",
        "linear_current (A)",
        "peak_current_a (A), whole run",
        "final_l2 (m)",
        "excitation_work_j (J)",
    ])?;
    let f = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    for p in &points {
        w.write_record([
            format!("{:e}", p.frequency_hz),
            p.evaluation.status.clone(),
            f(score(p, "steady_amplitude_m")),
            f(p.linear_amplitude_m),
            f(p.linear_current_a),
            f(score(p, "peak_current_a")),
            f(score(p, "final_l2")),
            f(score(p, "excitation_work_j")),
        ])?;
    }
    finish_csv(w)?;
    write_json(
        &out.join("frf.json"),
        &json!({ "study": fs, "points": points, "wall_time_s": wall, "threads": pool.current_num_threads() }),
        Some(spec.study.seed),
    )?;
    let ok: Vec<&frf::FrfPoint> = points
        .iter()
        .filter(|p| p.evaluation.status == "ok")
        .collect();
    let line = |label: &str, ys: Vec<(f64, f64)>, c, markers: bool| {
        let (x, y): (Vec<f64>, Vec<f64>) = ys.into_iter().unzip();
        let l = Line::new(Some(label), x, y, c);
        if markers {
            l.styled(Stroke::Markers, 4)
        } else {
            l
        }
    };
    let fig = Figure::column(
        &format!("{}: frequency response", spec.study.name),
        vec![
            Panel::new(
                "steady amplitude of the attachment node",
                "frequency (Hz)",
                "amplitude of w_attach (m)",
                vec![
                    line(
                        "linear, modal analysis",
                        points
                            .iter()
                            .filter_map(|p| Some((p.frequency_hz, p.linear_amplitude_m?)))
                            .collect(),
                        colours::GREY,
                        false,
                    ),
                    line(
                        "simulated from rest",
                        ok.iter()
                            .filter_map(|p| Some((p.frequency_hz, score(p, "steady_amplitude_m")?)))
                            .collect(),
                        colours::BLUE,
                        true,
                    ),
                ],
            ),
            Panel::new(
                "current",
                "frequency (Hz)",
                "current (A)",
                vec![
                    line(
                        "linear steady amplitude",
                        points
                            .iter()
                            .filter_map(|p| Some((p.frequency_hz, p.linear_current_a?)))
                            .collect(),
                        colours::GREY,
                        false,
                    ),
                    line(
                        "simulated peak over the run",
                        ok.iter()
                            .filter_map(|p| Some((p.frequency_hz, score(p, "peak_current_a")?)))
                            .collect(),
                        colours::RED,
                        true,
                    ),
                ],
            ),
            Panel::new(
                "arm-2 length at the end",
                "frequency (Hz)",
                "l2 (m)",
                vec![line(
                    "simulated",
                    ok.iter()
                        .filter_map(|p| Some((p.frequency_hz, score(p, "final_l2")?)))
                        .collect(),
                    colours::GREEN,
                    true,
                )],
            ),
        ],
    );
    write_figure(out, "frf", &fig)?;
    let peak = ok
        .iter()
        .filter_map(|p| Some((p.frequency_hz, score(p, "steady_amplitude_m")?)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let mut s = String::new();
    let _ = writeln!(s, "# {}: frequency response\n", spec.study.name);
    let _ = writeln!(
        s,
        "Generated by `vamp frf {} --out {}` (wall time {wall:.1} s on {} threads).\n",
        study.display(),
        out.display(),
        pool.current_num_threads()
    );
    let fr = &fs.frf;
    let _ = writeln!(
        s,
        "{} frequencies from {} to {} Hz ({} spacing), force {} N, each run from rest for {} s, the steady amplitude measured over the last {} s. {} of {} runs ended ok.\n",
        fr.points,
        fr.f_min,
        fr.f_max,
        if fr.log { "log" } else { "linear" },
        fr.amplitude,
        fr.settle_s + fr.window_s,
        fr.window_s,
        ok.len(),
        points.len()
    );
    if let Some((f0, a)) = peak {
        let _ = writeln!(
            s,
            "Largest simulated steady amplitude: {} m at {} Hz.\n",
            num(Some(a)),
            num(Some(f0))
        );
    }
    let _ = writeln!(
        s,
        "![frequency response](frf.png)\n\nThe linear curve is the modal analysis's steady response about rest, \
         `|(i W - A)^-1 b F|`; the simulated points follow it where the amplitude is small and the dyad stays near \
         its rest pose. A range-threshold controller runs under the force too: it watches the joint-1 swing at \
         every extremum, and where the forced swing stays below its threshold it shortens the arm ramp by ramp \
         until `l2_min` or the margin rule stops it (the arm-length panel shows where).\n\n\
         Files: `frf.csv` (per frequency: status, simulated and linear amplitudes, currents, final arm length, \
         the force's work), `frf.json`.\n"
    );
    write_atomic(out.join("README.md"), s)?;
    crate::outln!(
        "{}: {} frequencies in {wall:.1} s on {} threads",
        spec.study.name,
        points.len(),
        pool.current_num_threads()
    );
    crate::outln!("results in {}", out.display());
    Ok(())
}
