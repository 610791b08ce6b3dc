//! What every study engine shares, whatever it evaluates: an answer
//! computed once per key in a run (parallel requests for one key wait for
//! the first), the log of every request, and an observer told of each.
//!
//! The engines differ only in what they compute and how their journal
//! spells it: the [`super::evaluate::Evaluator`] simulates designs, the
//! calibrator (`super::calibrate`) tunes whole sets of assumptions.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// One answer as the study saw it: its place in the request order and
/// whether it came without computing (from the journal, or an identical
/// request earlier in the run).
#[derive(Debug, Clone)]
pub struct Tagged<T> {
    /// Which stream asked (an optimiser start, a sweep; 0 otherwise).
    pub stream: usize,
    /// Request number within the stream.
    pub seq: usize,
    pub eval: T,
    pub reused: bool,
}

/// An answer that says how many simulations it took.
pub trait Simulated {
    fn simulations(&self) -> usize;
}

/// How a set of requests was answered: those answered without computing
/// (from the journal or an identical request) and the simulations the
/// others ran.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    pub reused: usize,
    pub simulations: usize,
}

impl Tally {
    /// The tally of `records`.
    pub fn of<'r, T: Simulated + 'r>(records: impl IntoIterator<Item = &'r Tagged<T>>) -> Tally {
        records.into_iter().fold(Tally::default(), |t, r| {
            if r.reused {
                Tally {
                    reused: t.reused + 1,
                    ..t
                }
            } else {
                Tally {
                    simulations: t.simulations + r.eval.simulations(),
                    ..t
                }
            }
        })
    }
}

/// Called after every request (progress display, live output).
type Observer<'a, T> = Box<dyn Fn(&Tagged<T>) + Send + Sync + 'a>;

/// The answers of one run by key, and the log of its requests.
pub struct Memo<'a, T> {
    done: Mutex<HashMap<String, Arc<OnceLock<T>>>>,
    log: Mutex<Vec<Tagged<T>>>,
    observer: Option<Observer<'a, T>>,
}

impl<T> Default for Memo<'_, T> {
    fn default() -> Self {
        Memo {
            done: Mutex::new(HashMap::new()),
            log: Mutex::new(Vec::new()),
            observer: None,
        }
    }
}

impl<'a, T: Clone> Memo<'a, T> {
    /// Call `f` after every request.
    pub fn observe(&mut self, f: impl Fn(&Tagged<T>) + Send + Sync + 'a) {
        self.observer = Some(Box::new(f));
    }

    /// The answer for `key`: computed by `compute` the first time this run
    /// asks, else the first request's; and whether this request computed it.
    pub fn once(&self, key: &str, compute: impl FnOnce() -> T) -> (T, bool) {
        let cell = self
            .done
            .lock()
            .expect("cache lock")
            .entry(key.to_string())
            .or_default()
            .clone();
        let mut computed = false;
        let e = cell.get_or_init(|| {
            computed = true;
            compute()
        });
        (e.clone(), computed)
    }

    /// Log the answer to request `seq` of `stream`, and tell the observer.
    pub fn record(&self, stream: usize, seq: usize, eval: T, reused: bool) {
        let rec = Tagged {
            stream,
            seq,
            eval,
            reused,
        };
        if let Some(f) = &self.observer {
            f(&rec);
        }
        self.log.lock().expect("log lock").push(rec);
    }

    /// Every request so far, in request order (by stream, then number),
    /// whatever order the threads answered them in.
    pub fn records(&self) -> Vec<Tagged<T>> {
        let mut v = self.log.lock().expect("log lock").clone();
        v.sort_by_key(|r| (r.stream, r.seq));
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn a_key_is_computed_once_and_the_log_is_in_request_order() {
        let memo: Memo<'_, usize> = Memo::default();
        let calls = AtomicUsize::new(0);
        (0..64usize).into_par_iter().for_each(|seq| {
            let (v, computed) = memo.once(&format!("k{}", seq % 4), || {
                calls.fetch_add(1, Ordering::SeqCst);
                seq % 4
            });
            memo.record(seq % 2, seq, v, !computed);
        });
        assert_eq!(calls.load(Ordering::SeqCst), 4);
        let log = memo.records();
        assert_eq!(log.len(), 64);
        assert_eq!(log.iter().filter(|r| !r.reused).count(), 4);
        assert!(log
            .windows(2)
            .all(|w| (w[0].stream, w[0].seq) < (w[1].stream, w[1].seq)));
        assert!(log.iter().all(|r| r.eval == r.seq % 4));
    }
}
