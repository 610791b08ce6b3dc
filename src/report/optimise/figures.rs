//! The figures of an optimisation: the best objective against evaluations,
//! and the best design's run beside the base design's.

use crate::report::plot::{colours as palette, Colour, Figure, Line, Panel, Stroke};
use crate::study::evaluate::Record;
use crate::study::mixed::STREAMS;
use crate::study::optimise::refine::{REFINE_STREAM, START_STREAMS};
use crate::study::optimise::SWARM_STREAMS;
use crate::study::score::unit;
use crate::study::spec::{Method, Sense, StudySpec};
use crate::Run;

/// Best feasible objective against evaluations. Where the study runs
/// several searches (`searches`: each combination of a mixed space searched
/// on its own, or a plain space's several swarms, as labels and first
/// streams), each is a panel, and with several swarms each swarm's best so
/// far is drawn against its own evaluations, so that the searches are seen
/// side by side, not one after another; a refinement's starts get a panel
/// of their own.
pub fn convergence(
    spec: &StudySpec,
    records: &[Record],
    searches: Option<&[(Option<&str>, usize)]>,
) -> Figure {
    let unit = unit(&spec.objective.score);
    let label = format!("{} ({unit})", spec.objective.score);
    let title = format!("{}: convergence", spec.study.name);
    let sense = spec.objective.sense;
    let Some(searches) = searches else {
        let lines = search_lines(
            sense,
            vec![("best so far".into(), records.iter().collect())],
        );
        return Figure::column(
            &title,
            vec![Panel::new(
                "best feasible objective so far",
                "evaluation",
                &label,
                lines,
            )],
        );
    };
    let o = &spec.optimiser;
    let swarms = if o.method == Method::ParticleSwarm && o.swarms > 1 {
        o.swarms
    } else {
        0
    };
    let within = |streams: std::ops::Range<usize>| {
        records
            .iter()
            .filter(|r| streams.contains(&r.stream))
            .collect::<Vec<_>>()
    };
    let panels = searches
        .iter()
        .map(|(search, first)| {
            if swarms == 0 {
                // one search: every stream of its combination
                let lines = search_lines(
                    sense,
                    vec![("best so far".into(), within(*first..first + STREAMS))],
                );
                return Panel::new(
                    &format!(
                        "{}: best feasible objective so far",
                        search.unwrap_or("the search")
                    ),
                    "evaluations of the search",
                    &label,
                    lines,
                );
            }
            let groups = (0..swarms)
                .map(|i| {
                    let from = first + SWARM_STREAMS * i;
                    (
                        format!("swarm {}: best so far", i + 1),
                        within(from..from + SWARM_STREAMS),
                    )
                })
                .collect();
            let heading = match search {
                Some(label) => format!("{label}: each swarm's best feasible objective so far"),
                None => "each swarm's best feasible objective so far".into(),
            };
            Panel::new(
                &heading,
                "evaluations of the swarm (with its polish)",
                &label,
                search_lines(sense, groups),
            )
        })
        .collect::<Vec<_>>();
    let mut panels = panels;
    // the refinement's starts (after the search, outside its budget), in
    // the order of the README's table
    let refined = within(REFINE_STREAM..usize::MAX);
    if !refined.is_empty() {
        let mut groups: Vec<(String, Vec<&Record>)> = Vec::new();
        for r in refined {
            let k = (r.stream - REFINE_STREAM) / START_STREAMS;
            let name = format!("start {}: best so far", k + 1);
            match groups.iter_mut().find(|(n, _)| *n == name) {
                Some((_, own)) => own.push(r),
                None => groups.push((name, vec![r])),
            }
        }
        panels.push(Panel::new(
            "refinement: each start's best feasible objective so far",
            "evaluations of the start",
            &label,
            search_lines(sense, groups),
        ));
    }
    Figure::column(&title, panels)
}

/// A panel's lines for searches drawn side by side, each against its own
/// evaluations: every feasible evaluation as a marker, then each search's
/// best so far under its label.
fn search_lines(sense: Sense, groups: Vec<(String, Vec<&Record>)>) -> Vec<Line> {
    const COLOURS: [Colour; 5] = [
        palette::BLUE,
        palette::RED,
        palette::GREEN,
        palette::ORANGE,
        palette::BLACK,
    ];
    let (mut all_x, mut all_y) = (Vec::new(), Vec::new());
    let mut lines = Vec::new();
    for (k, (name, own)) in groups.into_iter().enumerate() {
        let (px, py, x, y) = best_so_far(sense, own.into_iter());
        all_x.extend(px);
        all_y.extend(py);
        lines.push(Line::new(Some(&name), x, y, COLOURS[k % COLOURS.len()]));
    }
    lines.insert(
        0,
        Line::new(Some("feasible evaluations"), all_x, all_y, palette::GREY)
            .styled(Stroke::Markers, 2),
    );
    lines
}

/// The feasible evaluations' objectives (x: 1-based position among
/// `records`) and the best so far at each position.
fn best_so_far<'a>(
    sense: Sense,
    records: impl Iterator<Item = &'a Record>,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut x, mut y, mut px, mut py) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut best: Option<f64> = None;
    for (i, r) in records.enumerate() {
        if let Some(v) = r.eval.objective {
            px.push((i + 1) as f64);
            py.push(v);
            best = Some(match (best, sense) {
                (None, _) => v,
                (Some(b), Sense::Maximise) => b.max(v),
                (Some(b), Sense::Minimise) => b.min(v),
            });
        }
        if let Some(b) = best {
            x.push((i + 1) as f64);
            y.push(b);
        }
    }
    (px, py, x, y)
}

/// The best design's response beside the base design's.
pub fn comparison(base: &Run, best: &Run) -> Figure {
    use crate::report::plot::colours as palette;
    let two = |f: fn(&crate::sim::TimeSeries) -> &Vec<f64>| {
        vec![
            Line::new(
                Some("base design"),
                base.series.t.clone(),
                f(&base.series).clone(),
                palette::GREY,
            ),
            Line::new(
                Some("best design"),
                best.series.t.clone(),
                f(&best.series).clone(),
                palette::BLUE,
            ),
        ]
    };
    Figure::column(
        "best design against the base design",
        vec![
            Panel::new(
                "attachment-node displacement",
                "time t (s)",
                "w_attach (m)",
                two(|s| &s.w_attach),
            ),
            Panel::new(
                "joint-1 angle",
                "time t (s)",
                "phi1 (rad)",
                two(|s| &s.phi1),
            ),
            Panel::new("arm-2 length", "time t (s)", "l2 (m)", two(|s| &s.l2)),
        ],
    )
}
