//! The files of one run and their forms for people: timeseries.csv,
//! summary.json and model.toml, and the modal analysis as a table.

use super::files;
use crate::config::Model;
use crate::sim::{ModalReport, Run, TimeSeries};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Write `timeseries.csv`, `summary.json` and the `model.toml` that produced
/// them, each atomically; nothing else in `dir` is touched. `summary.json`
/// carries the provenance and names the time series' units
/// (`"timeseries": {"file": ..., "units": {column: unit}}`).
pub fn write_run(dir: &Path, model: &Model, run: &Run) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let series = staged_series(&dir.join("timeseries.csv"), &run.series)?;
    let mut summary = serde_json::to_value(&run.summary)?;
    let units: serde_json::Map<String, serde_json::Value> = SERIES_UNITS
        .iter()
        .map(|(c, u)| (c.to_string(), serde_json::Value::from(*u)))
        .collect();
    summary["timeseries"] = serde_json::json!({ "file": "timeseries.csv", "units": units });
    let summary = files::staged_json(&dir.join("summary.json"), &summary, None)?;
    let model = files::staged(dir.join("model.toml"), model.to_toml_string())?;
    // the three syncs side by side, then the renames and one folder sync
    files::commit_all(vec![series, summary, model])
}

/// A time series as CSV with the header of `TimeSeries::HEADER`, staged to
/// be committed. The rows are formatted in blocks on the rayon pool and
/// written in order (the shortest round-trip spelling of 10,001 rows costs
/// about two thirds of the simulation behind them on one thread), so the
/// file is the same whatever the thread count.
fn staged_series(path: &Path, s: &TimeSeries) -> Result<files::AtomicFile> {
    use rayon::prelude::*;
    /// Rows per block: about 150 kB of text.
    const BLOCK: usize = 1024;
    let blocks: Vec<Vec<u8>> = (0..s.len().div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| {
            let rows = b * BLOCK..((b + 1) * BLOCK).min(s.len());
            let mut text: Vec<u8> = Vec::with_capacity(rows.len() * 160);
            for k in rows {
                for (i, v) in s.row(k).iter().enumerate() {
                    if i > 0 {
                        text.push(b',');
                    }
                    crate::numfmt::push_exp(&mut text, *v);
                }
                text.push(b'\n');
            }
            text
        })
        .collect();
    let mut w = files::AtomicFile::create(path)?;
    writeln!(w, "{}", TimeSeries::HEADER.join(","))?;
    for text in &blocks {
        w.write_all(text)?;
    }
    Ok(w)
}

/// The unit of each column of `timeseries.csv` (SI), in header order.
pub const SERIES_UNITS: [(&str, &str); 8] = [
    ("t", "s"),
    ("w_attach", "m"),
    ("phi1", "rad"),
    ("phi2", "rad"),
    ("current", "A"),
    ("l2", "m"),
    ("beam_energy", "J"),
    ("reach_margin", "m"),
];

/// What `vamp simulate` says of a run written into `out`: its status, decay
/// rates, settling time and cost, on one line.
pub fn summary_line(out: &Path, run: &Run) -> String {
    let s = &run.summary;
    format!(
        "{}: status {}{}, decay rate {} 1/s (energy), {} 1/s (envelope), settling {} s, {} steps in {:.1} ms",
        out.display(),
        s.status.name(),
        s.limit_time.map(|t| format!(" at t = {t:.4} s")).unwrap_or_default(),
        opt(s.decay_rate_energy),
        opt(s.decay_rate_envelope),
        opt(s.settling_time),
        s.steps,
        s.wall_time_s * 1e3
    )
}

/// A number or "n/a".
pub fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_else(|| "n/a".into())
}

/// The modal analysis as `vamp modes --json` prints it: pretty JSON with
/// the provenance of every JSON output.
pub fn modes_json(r: &ModalReport) -> Result<String> {
    let v = crate::provenance::Provenance::now(None).stamp(serde_json::to_value(r)?);
    Ok(serde_json::to_string_pretty(&v)?)
}

/// The modal analysis as a readable table.
pub fn modes_table(r: &ModalReport) -> String {
    let mut s = String::new();
    let rows = r.bare_beam.len().max(r.undamped.len()).max(r.damped.len());
    let _ = writeln!(
        s,
        "{:>4}  {:>14}  {:>18}  {:>16}  {:>18}  {:>13}",
        "mode",
        "bare beam Hz",
        "coupled undamped Hz",
        "coupled damped Hz",
        "damped freq Hz",
        "damping ratio"
    );
    for k in 0..rows {
        let f = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
        let d = r.damped.get(k);
        let _ = writeln!(
            s,
            "{:>4}  {:>14}  {:>18}  {:>16}  {:>18}  {:>13}",
            k + 1,
            f(r.bare_beam.get(k).map(|m| m.freq_hz)),
            f(r.undamped.get(k).map(|m| m.freq_hz)),
            f(d.map(|m| m.freq_hz)),
            f(d.map(|m| m.damped_freq_hz)),
            d.map(|m| format!("{:.5}", m.damping_ratio))
                .unwrap_or_default(),
        );
    }
    let poles: Vec<String> = r.real_poles.iter().map(|p| format!("{p:.4}")).collect();
    let _ = writeln!(
        s,
        "real poles (1/s): {}",
        if poles.is_empty() {
            "none".into()
        } else {
            poles.join(", ")
        }
    );
    let _ = writeln!(
        s,
        "at rest: d phi1/d w_a = {:.4} rad/m, d phi2/d w_a = {:.4} rad/m, dyad added mass {:.4} kg",
        r.dphi1_dw, r.dphi2_dw, r.added_mass_kg
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Status;

    #[test]
    fn the_simulate_line_names_the_folder_the_status_the_rates_and_the_cost() {
        let mut run = crate::sim::simulate(&Model::default()).unwrap();
        let s = &mut run.summary;
        (s.status, s.limit_time) = (Status::Limit, Some(1.5));
        (s.decay_rate_energy, s.decay_rate_envelope) = (Some(0.123456), None);
        s.settling_time = Some(2.0);
        (s.steps, s.wall_time_s) = (1234, 0.0125);
        assert_eq!(
            summary_line(Path::new("out/x"), &run),
            "out/x: status limit at t = 1.5000 s, decay rate 0.1235 1/s (energy), n/a 1/s (envelope), settling 2.0000 s, 1234 steps in 12.5 ms"
        );
        run.summary.status = Status::Ok;
        run.summary.limit_time = None;
        assert!(summary_line(Path::new("d"), &run).starts_with("d: status ok, decay rate 0.1235"));
    }

    #[test]
    fn the_modes_json_carries_the_provenance_beside_the_analysis() {
        let rep = crate::sim::modal_analysis(&Model::default()).unwrap();
        let v: serde_json::Value = serde_json::from_str(&modes_json(&rep).unwrap()).unwrap();
        assert!(v["schema_version"].is_number() || v["schema_version"].is_string());
        assert!(v["fingerprint"].is_string());
        assert_eq!(v["damped"], serde_json::to_value(&rep).unwrap()["damped"]);
    }
}
