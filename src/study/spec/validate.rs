//! The checks of a whole study file, each problem reported with its key;
//! the base model is checked when it is resolved.

use super::objective::{check_amplitude_factors, check_jitter, check_score};
use super::{validate_variables, Method, Optimiser, Over, Robust, StudySpec};
use crate::config::{bad, check_count, ConfigError};

impl StudySpec {
    /// Check the study's own values; the base model is checked when resolved.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_count("study.budget", self.study.budget, 1)?;
        validate_variables(&self.variables, "study")?;
        check_score("objective.score", &self.objective.score)?;
        if let Some(scores) = &self.objective.scores {
            if !(2..=3).contains(&scores.len()) {
                return Err(bad(
                    "objective.scores",
                    format!("{scores:?}"),
                    "a trade-off front takes two or three scores",
                ));
            }
            for (i, s) in scores.iter().enumerate() {
                check_score(&format!("objective.scores[{i}]"), s)?;
                if scores[..i].contains(s) {
                    return Err(bad(&format!("objective.scores[{i}]"), s, "appears twice"));
                }
            }
            match &self.objective.senses {
                None => {
                    return Err(bad(
                        "objective.senses",
                        "missing",
                        format!(
                            "give one sense (\"maximise\" or \"minimise\") per score: {} scores",
                            scores.len()
                        ),
                    ))
                }
                Some(s) if s.len() != scores.len() => {
                    return Err(bad(
                        "objective.senses",
                        format!("{} senses", s.len()),
                        format!(
                            "conflicts with objective.scores: give one sense per score ({})",
                            scores.len()
                        ),
                    ))
                }
                _ => {}
            }
            if let Some(r) = &self.objective.reference {
                if r.len() != scores.len() || r.iter().any(|v| !v.is_finite()) {
                    return Err(bad(
                        "objective.reference",
                        format!("{r:?}"),
                        format!("must give one finite value per score ({})", scores.len()),
                    ));
                }
            }
        } else if self.objective.senses.is_some() || self.objective.reference.is_some() {
            return Err(bad(
                "objective.senses",
                "given",
                "senses and reference belong to a multi-objective study: give objective.scores too",
            ));
        }
        let o = &self.objective;
        if !(o.quantile > 0.0 && o.quantile < 1.0) {
            return Err(bad("objective.quantile", o.quantile, "must be in (0, 1)"));
        }
        check_amplitude_factors("objective.amplitude_factors", &o.amplitude_factors)?;
        check_jitter("objective.jitter", o.jitter)?;
        if self.robust() == Robust::None {
            if let Some((i, v)) = self
                .variables
                .iter()
                .enumerate()
                .find(|(_, v)| v.jitter.is_some())
            {
                return Err(bad(
                    &format!("variable[{i}] ({}).jitter", v.key),
                    v.jitter.unwrap_or_default(),
                    "jitters the robust ensemble, and there is none: set objective.robust = \"mean\" or \"quantile\", or leave it out",
                ));
            }
        }
        if o.worst_corner && self.robust() == Robust::None {
            return Err(bad(
                "objective.worst_corner",
                true,
                "needs a robust objective (objective.robust = \"mean\" or \"quantile\")",
            ));
        }
        if self.robust() != Robust::None {
            check_count("objective.members", self.members(), 1)?;
        }
        for (i, c) in self.constraints.iter().enumerate() {
            check_score(&format!("constraint[{i}].score"), &c.score)?;
            if c.min.is_none() && c.max.is_none() {
                return Err(bad(
                    &format!("constraint[{i}]"),
                    &c.score,
                    "needs min or max",
                ));
            }
            for (end, v) in [("min", c.min), ("max", c.max)] {
                if let Some(v) = v.filter(|v| !v.is_finite()) {
                    return Err(bad(
                        &format!("constraint[{i}].{end}"),
                        v,
                        "must be a finite bound",
                    ));
                }
            }
            if let (Some(lo), Some(hi)) = (c.min, c.max) {
                if lo > hi {
                    return Err(bad(
                        &format!("constraint[{i}].min/max"),
                        format!("[{lo}, {hi}]"),
                        "no score can meet it: min must not exceed max",
                    ));
                }
            }
            if c.over == Over::Ensemble && self.robust() == Robust::None {
                return Err(bad(
                    &format!("constraint[{i}].over"),
                    "ensemble",
                    "needs a robust objective (objective.robust = \"mean\" or \"quantile\"); use \"nominal\" or leave it out",
                ));
            }
        }
        let mixed = self.is_mixed();
        if mixed {
            // each combination's numeric subspace picks its own method (see study::mixed)
            let numeric = self.variables.iter().filter(|v| v.has_range()).count();
            let mut op = self.optimiser.clone();
            if matches!(op.method, Method::Brent | Method::GoldenSection) && numeric > 1 {
                op.method = Method::ParticleSwarm;
            }
            op.validate(numeric.max(1))?;
        } else {
            self.optimiser.validate(self.variables.len())?;
        }
        if mixed && self.objective.scores.is_none() {
            // each combination's streams are `c * STREAMS ..` (study::mixed)
            let streams = crate::study::mixed::STREAMS;
            if self.optimiser.method == Method::NelderMead && self.optimiser.starts > streams {
                return Err(bad(
                    "optimiser.starts",
                    self.optimiser.starts,
                    format!("must be at most {streams} in a space with categorical variables"),
                ));
            }
            let per_swarm = crate::study::optimise::SWARM_STREAMS;
            if self.optimiser.method != Method::NelderMead
                && per_swarm * self.optimiser.swarms > streams
            {
                return Err(bad(
                    "optimiser.swarms",
                    self.optimiser.swarms,
                    format!(
                        "must be at most {} in a space with categorical variables",
                        streams / per_swarm
                    ),
                ));
            }
        }
        // one swarm runs what the budget allows, as it always has; several
        // must each get their first generation
        if self.optimiser.method == Method::ParticleSwarm
            && self.optimiser.swarms > 1
            && self.objective.scores.is_none()
            && !mixed
        {
            let need = self
                .optimiser
                .swarms
                .saturating_mul(self.optimiser.particles);
            if need > self.study.budget {
                return Err(bad(
                    "optimiser.swarms",
                    self.optimiser.swarms,
                    format!(
                        "needs study.budget ({}) of at least {need}: each swarm's first generation takes optimiser.particles ({}) evaluations",
                        self.study.budget, self.optimiser.particles
                    ),
                ));
            }
        }
        if self.optimiser.method == Method::NelderMead {
            // a start's first simplex and one move take dims + 2 evaluations,
            // which each start is given whatever the budget; a mixed space
            // shares the budget between its combinations, each with its own
            let per = if mixed {
                1
            } else {
                Optimiser::least_per_start(self.variables.len())
            };
            let need = self.optimiser.starts.saturating_mul(per);
            if need > self.study.budget {
                return Err(bad(
                    "optimiser.starts",
                    self.optimiser.starts,
                    if per == 1 {
                        format!(
                            "must not exceed study.budget ({}): each start needs evaluations of its own",
                            self.study.budget
                        )
                    } else {
                        format!(
                            "needs study.budget ({}) of at least {need}: each start's first simplex and one move take {per} evaluations",
                            self.study.budget
                        )
                    },
                ));
            }
        }
        if !(self.evaluation.wall_limit_s > 0.0) {
            return Err(bad(
                "evaluation.wall_limit_s",
                self.evaluation.wall_limit_s,
                "must be > 0 s",
            ));
        }
        if !self.designs.is_empty() && (self.objective.scores.is_some() || !self.optimiser.refine) {
            return Err(bad(
                "design",
                format!("{} designs", self.designs.len()),
                "known designs start the refinement: they need a single objective \
                 (objective.score) and optimiser.refine = true",
            ));
        }
        if !(self.evaluation.penalty.is_finite() && self.evaluation.penalty >= 0.0) {
            return Err(bad(
                "evaluation.penalty",
                self.evaluation.penalty,
                "must be finite and >= 0: a negative penalty would reward infeasible designs",
            ));
        }
        Ok(())
    }
}

impl StudySpec {
    /// The checks that need the base model: every variable a key of it, and
    /// the searches (Nelder-Mead's starts, several swarms) against the
    /// budget shares of its combinations.
    pub fn check_against(&self, base: &crate::config::Model) -> Result<(), ConfigError> {
        let space = crate::study::space::Space::new(&self.variables, base)?;
        for (i, d) in self.designs.iter().enumerate() {
            d.point(i, &space, base)?;
        }
        self.check_searches_fit(&space)
    }

    /// Several searches against a mixed space's budget shares: each
    /// combination searched on its own gets a share (see
    /// [`crate::study::mixed::shares`]), which must hold the least that each
    /// of its searches takes: a Nelder-Mead start, the combination's numeric
    /// count plus two evaluations whatever the share (so a smaller share
    /// would overrun the budget); one of several swarms, its first
    /// generation. One swarm runs what its share allows, as it always has.
    fn check_searches_fit(&self, space: &crate::study::space::Space) -> Result<(), ConfigError> {
        let op = &self.optimiser;
        if self.objective.scores.is_some() || !self.is_mixed() {
            return Ok(());
        }
        // the setting that counts the searches, its value, what each search
        // of `d` numeric variables takes at least, and all of them in words
        type Least<'a> = &'a dyn Fn(usize) -> usize;
        type Takes<'a> = &'a dyn Fn(usize, usize) -> String;
        let (key, count, least, takes): (&str, usize, Least, Takes) = match op.method {
            Method::NelderMead => (
                "starts",
                op.starts,
                &Optimiser::least_per_start,
                &|need, per| format!("its starts take at least {need} ({per} each)"),
            ),
            Method::ParticleSwarm if op.swarms > 1 => {
                ("swarms", op.swarms, &|_| op.particles, &|need, per| {
                    format!("its swarms' first generations take {need} (optimiser.particles = {per} each)")
                })
            }
            _ => return Ok(()),
        };
        let combos = space.combinations();
        if combos.len() > op.max_combinations {
            return Ok(()); // one relaxed search over them all
        }
        let dims: Vec<usize> = combos.iter().map(|c| space.numeric_dims(c).len()).collect();
        let shares = crate::study::mixed::shares(&dims, self.study.budget);
        for ((combo, d), share) in combos.iter().zip(&dims).zip(&shares) {
            let per = least(*d);
            let need = count.saturating_mul(per);
            if *d > 0 && need > *share {
                return Err(bad(
                    &format!("optimiser.{key}"),
                    count,
                    format!(
                        "needs a larger study.budget ({}): the combination {} gets {share} evaluations of it, and {}",
                        self.study.budget,
                        space.describe_combination(combo),
                        takes(need, per),
                    ),
                ));
            }
        }
        Ok(())
    }
}
