//! `<method>.csv` of `vamp sensitivity`: one row per score and variable,
//! in rank order, with the method's measures.

use crate::report::files;
use crate::report::format::csv_opt;
use crate::study::sensitivity::local::Outcome;
use crate::study::sensitivity::report::{ranked, MethodResult, Report};
use anyhow::Result;
use std::path::Path;

/// `DIR/<method>.csv`: one row per score and variable, in rank order.
pub fn write_indices(path: &Path, rep: &Report) -> Result<()> {
    let mut w = files::csv_writer(path)?;
    let head: &[&str] = match rep.result {
        MethodResult::Oat(_) => &[
            "score_at_base",
            "min",
            "max",
            "variable_at_min",
            "variable_at_max",
            "swing",
            "relative_swing",
            "points",
            "failed",
            "failed_at",
        ],
        MethodResult::Local(_) => &[
            "score_at_base",
            "kind",
            "stencil",
            "elasticity",
            "elasticity_error",
            "df_dp",
            "df_dp_error",
            "df_du",
            "df_du_error",
            "jump",
            "relative_jump",
            "jump_at",
            "bracket_low",
            "bracket_high",
            "failed_points",
            "nearest_failure",
        ],
        MethodResult::Morris(_) => &[
            "mu",
            "mu_star",
            "mu_star_low",
            "mu_star_high",
            "sigma",
            "sigma_low",
            "sigma_high",
            "effects",
            "failed",
        ],
        MethodResult::Sobol(_) => &[
            "s1",
            "s1_low",
            "s1_high",
            "st",
            "st_low",
            "st_high",
            "rows_used",
            "rows_dropped",
            "note",
        ],
    };
    let mut header = vec!["score", "unit", "rank", "variable", "base_value"];
    header.extend_from_slice(head);
    w.write_record(&header)?;
    for (o, s) in rep.scores.iter().enumerate() {
        let mut order = ranked(&rep.result, o);
        for i in 0..rep.variables.len() {
            if !order.contains(&i) {
                order.push(i);
            }
        }
        for (rank, &i) in order.iter().enumerate() {
            let mut row = vec![
                s.name.clone(),
                s.unit.clone(),
                (rank + 1).to_string(),
                rep.variables[i].key.clone(),
                csv_opt(Some(rep.base.values[i])),
            ];
            match &rep.result {
                MethodResult::Oat(r) => {
                    let x = &r.indices[i][o];
                    row.extend([
                        csv_opt(x.base),
                        csv_opt(x.min),
                        csv_opt(x.max),
                        csv_opt(x.at_min),
                        csv_opt(x.at_max),
                        csv_opt(x.swing),
                        csv_opt(x.relative_swing),
                        x.points.to_string(),
                        x.failed.to_string(),
                        x.failed_at
                            .iter()
                            .map(|v| format!("{v:e}"))
                            .collect::<Vec<_>>()
                            .join(" "),
                    ]);
                }
                MethodResult::Local(r) => {
                    let x = &r.indices[i][o];
                    let st = format!("{:?}", r.probes[i].stencil).to_lowercase();
                    let mut cells = vec![String::new(); 16];
                    cells[0] = csv_opt(x.base);
                    cells[2] = st;
                    match &x.outcome {
                        Outcome::Derivative {
                            df_du,
                            df_du_error,
                            df_dp,
                            df_dp_error,
                            elasticity,
                            elasticity_error,
                        } => {
                            cells[1] = "derivative".into();
                            cells[3] = csv_opt(*elasticity);
                            cells[4] = csv_opt(*elasticity_error);
                            cells[5] = csv_opt(Some(*df_dp));
                            cells[6] = csv_opt(Some(*df_dp_error));
                            cells[7] = csv_opt(Some(*df_du));
                            cells[8] = csv_opt(Some(*df_du_error));
                        }
                        Outcome::Jump {
                            jump,
                            relative_jump,
                            at,
                            bracket,
                            rough,
                            ..
                        } => {
                            cells[1] = if *rough { "jump (rough)" } else { "jump" }.into();
                            cells[9] = csv_opt(Some(*jump));
                            cells[10] = csv_opt(*relative_jump);
                            cells[11] = csv_opt(Some(*at));
                            cells[12] = csv_opt(Some(bracket[0]));
                            cells[13] = csv_opt(Some(bracket[1]));
                        }
                        Outcome::Failed {
                            failed_points,
                            nearest,
                        } => {
                            cells[1] = "failed".into();
                            cells[14] = failed_points.to_string();
                            cells[15] = csv_opt(Some(*nearest));
                        }
                    }
                    row.extend(cells);
                }
                MethodResult::Morris(r) => {
                    let x = &r.indices[i][o];
                    row.extend([
                        csv_opt(x.mu),
                        csv_opt(x.mu_star),
                        csv_opt(x.mu_star_ci.map(|c| c[0])),
                        csv_opt(x.mu_star_ci.map(|c| c[1])),
                        csv_opt(x.sigma),
                        csv_opt(x.sigma_ci.map(|c| c[0])),
                        csv_opt(x.sigma_ci.map(|c| c[1])),
                        x.effects.to_string(),
                        x.failed.to_string(),
                    ]);
                }
                MethodResult::Sobol(r) => {
                    let out = &r.outputs[o];
                    let x = out.indices.as_ref().map(|v| &v[i]);
                    row.extend([
                        csv_opt(x.map(|x| x.s1)),
                        csv_opt(x.map(|x| x.s1_ci[0])),
                        csv_opt(x.map(|x| x.s1_ci[1])),
                        csv_opt(x.map(|x| x.st)),
                        csv_opt(x.map(|x| x.st_ci[0])),
                        csv_opt(x.map(|x| x.st_ci[1])),
                        out.rows_used.to_string(),
                        out.rows_dropped.to_string(),
                        out.note.clone().unwrap_or_default(),
                    ]);
                }
            }
            w.write_record(&row)?;
        }
    }
    files::finish_csv(w)?;
    Ok(())
}
