//! Answering a request: the design's journal key, the journal or this
//! run's cache, shard ownership, and the records of designs not simulated.

use super::{EvalStatus, Evaluation, Evaluator};
use crate::study::journal::{hash, Journal, Missing, Mode};
use crate::study::space::Point;
use std::collections::BTreeMap;

impl Evaluator<'_> {
    pub(super) fn evaluate_values(
        &self,
        stream: usize,
        seq: usize,
        p: &Point,
        extra: &[String],
    ) -> (Evaluation, bool) {
        let model = match self.model_with(p, extra) {
            Ok(m) => m,
            Err(reason) => {
                let key = hash(&format!("{}invalid {:?}", self.prefix, self.space.sets(p)));
                return (self.unsimulated(key, p, EvalStatus::Invalid, reason), false);
            }
        };
        let key = hash(&format!("{}{}", self.prefix, model.to_toml_string()));
        let mode = self.journal.map_or(Mode::Whole, Journal::mode);
        if !matches!(mode, Mode::Merge(_)) {
            if let Some(e) = self.journal.and_then(|j| j.get(&key)) {
                return (self.as_requested(e, p), true);
            }
        }
        // what ownership is decided on: the evaluator's job, or the stream
        let unit = match mode.divided_by() {
            Some(crate::study::journal::ShardBy::Job) => self.job,
            _ => stream,
        };
        if let Mode::Shard(shard) = mode {
            if !shard.owns(unit, &key) {
                let why = format!("left to another shard than {shard}");
                return (self.unsimulated(key, p, EvalStatus::Skipped, why), false);
            }
        }
        let cache_key = key.clone();
        let (e, computed) = self.memo.once(&cache_key, || {
            match (mode, self.journal) {
                // a merge answers from the shards' journals as a single
                // process would have from its simulations: once per design
                (Mode::Merge(_), Some(j)) => match j.get(&key) {
                    Some(e) => e.clone(),
                    None => {
                        j.note_missing(Missing {
                            unit,
                            stream,
                            seq,
                            key: key.clone(),
                            design: self.space.sets(p),
                        });
                        let why = "in no shard's journal".to_string();
                        self.unsimulated(key, p, EvalStatus::Missing, why)
                    }
                },
                _ => self.compute(key, p, extra, model),
            }
        });
        (self.as_requested(&e, p), !computed)
    }

    /// A request that is not simulated: a design the model rejects
    /// (`invalid`, violation 3), one left to another shard (`skipped`) or
    /// absent from every shard journal of a merge (`missing`), both ranked
    /// as a divergence (violation 2) and neither journaled.
    fn unsimulated(
        &self,
        key: String,
        p: &Point,
        status: EvalStatus,
        reason: String,
    ) -> Evaluation {
        let violation = if status == EvalStatus::Invalid {
            3.0
        } else {
            2.0
        };
        Evaluation {
            key,
            values: p.values.clone(),
            levels: p.levels_for_record(),
            status,
            reason: Some(reason),
            feasible: false,
            objective: None,
            nominal: None,
            robust: None,
            objectives: Vec::new(),
            scores: BTreeMap::new(),
            limit_time: None,
            cost: self.spec.evaluation.penalty + violation,
            simulations: 0,
            wall_time_s: 0.0,
        }
    }

    /// A stored evaluation of the same model, carrying this request's
    /// design (they differ at most in inactive variables).
    fn as_requested(&self, e: &Evaluation, p: &Point) -> Evaluation {
        let mut e = e.clone();
        e.values = p.values.clone();
        e.levels = p.levels_for_record();
        e
    }
}
