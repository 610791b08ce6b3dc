//! The files of `vamp frf`: frf.csv, frf.json, the figure and the README.

use super::files::{csv_writer, finish_csv, write_atomic, write_json};
use super::format::csv_opt;
use super::optimise::num;
use super::plot::{colours, write_figure, Figure, Line, Panel, Stroke};
use crate::study::frf::{self, FrfStudy};
use crate::study::StudySpec;
use anyhow::Result;
use serde_json::json;
use std::fmt::Write;
use std::path::Path;

/// Every file of a frequency response of `fs` (read from `study`, run as
/// `spec`) into `out`.
#[allow(clippy::too_many_arguments)]
pub fn write(
    out: &Path,
    study: &Path,
    fs: &FrfStudy,
    spec: &StudySpec,
    points: &[frf::FrfPoint],
    wall: f64,
    threads: usize,
) -> Result<()> {
    let score = |p: &frf::FrfPoint, s: &str| p.evaluation.scores.get(s).copied().flatten();
    let mut w = csv_writer(out.join("frf.csv"))?;
    w.write_record([
        "frequency (Hz)",
        "status",
        "steady_amplitude_m (m), simulated",
        "linear_amplitude (m)",
        "linear_current (A)",
        "steady_current_a (A), simulated",
        "peak_current_a (A), whole run",
        "final_l2 (m)",
        "excitation_work_j (J)",
    ])?;
    let f = csv_opt;
    for p in points {
        w.write_record([
            format!("{:e}", p.frequency_hz),
            p.evaluation.status.to_string(),
            f(score(p, "steady_amplitude_m")),
            f(p.linear_amplitude_m),
            f(p.linear_current_a),
            f(score(p, "steady_current_a")),
            f(score(p, "peak_current_a")),
            f(score(p, "final_l2")),
            f(score(p, "excitation_work_j")),
        ])?;
    }
    finish_csv(w)?;
    write_json(
        &out.join("frf.json"),
        &json!({ "study": fs, "points": points, "wall_time_s": wall, "threads": threads }),
        Some(spec.study.seed),
    )?;
    let ok: Vec<&frf::FrfPoint> = points
        .iter()
        .filter(|p| p.evaluation.status.is_ok())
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
                        "simulated steady amplitude",
                        ok.iter()
                            .filter_map(|p| Some((p.frequency_hz, score(p, "steady_current_a")?)))
                            .collect(),
                        colours::RED,
                        true,
                    ),
                    line(
                        "simulated peak over the run",
                        ok.iter()
                            .filter_map(|p| Some((p.frequency_hz, score(p, "peak_current_a")?)))
                            .collect(),
                        colours::ORANGE,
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
        threads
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
    Ok(())
}
