//! Writing results for people and for other tools: the time-series CSV, the
//! summary JSON and the modal table.

use crate::config::Model;
use crate::sim::{ModalReport, Run, TimeSeries};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Write `timeseries.csv`, `summary.json` and the `model.toml` that produced them.
pub fn write_run(dir: &Path, model: &Model, run: &Run) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_series(&dir.join("timeseries.csv"), &run.series)?;
    let json = serde_json::to_string_pretty(&run.summary)?;
    std::fs::write(dir.join("summary.json"), json + "\n")?;
    std::fs::write(dir.join("model.toml"), model.to_toml_string())?;
    Ok(())
}

/// Write a time series as CSV with the header of `TimeSeries::HEADER`.
pub fn write_series(path: &Path, s: &TimeSeries) -> Result<()> {
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{}", TimeSeries::HEADER.join(","))?;
    let mut line = String::with_capacity(160);
    for k in 0..s.len() {
        line.clear();
        for (i, v) in s.row(k).iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            crate::numfmt::push_exp(&mut line, *v);
        }
        writeln!(w, "{line}")?;
    }
    w.flush()?;
    Ok(())
}

/// A number or "n/a".
pub fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_else(|| "n/a".into())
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
