//! The evaluation journal: an append-only JSON-lines file of finished
//! evaluations (or of any other [`Entry`]), each line flushed and fsync'd, keyed by a hash of the exact
//! design, model, objective settings and the code's physics fingerprint
//! (`crate::provenance::FINGERPRINT`): a resume after a code change answers
//! nothing from the old code's results.
//!
//! Nothing else is saved: a study resumes by replaying its optimiser from
//! the seed and answering every evaluation already in the journal from it.
//! A torn last line (a kill mid-write) is ignored; journals written by
//! several processes for the same study can be concatenated.
//!
//! **Shards.** A study whose evaluations do not depend on each other's
//! results (a sample, a grid, a band, independent optimiser starts) can be
//! split into `N` shards ([`Shard`]): each process simulates only the
//! evaluations its shard owns, into its own journal, and a merge
//! ([`Mode::Merge`]) answers the whole study from the union of the shard
//! journals, simulating nothing and listing every evaluation none of them
//! holds. Ownership depends only on the design's key (or its optimiser
//! stream), never on timing, so the split is the same on every machine and
//! the merged study is the single-process study to the last bit.

use super::evaluate::Evaluation;
use serde::de::DeserializeOwned;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// How evaluations are divided among shards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardBy {
    /// By the design's key: for a fixed sample, grid or band.
    Key,
    /// By optimiser stream: each independent start runs whole in one shard.
    /// Two starts may ask for the same design (a corner of the box): it is
    /// then in both shards' journals, the same record twice.
    Stream,
    /// By optimiser search, with this many swarms to a combination: each
    /// particle swarm with its polish (streams 2i and 2i + 1 of a
    /// combination), or a combination's other method, runs whole in one
    /// shard; a design two searches ask for is in both shards' journals, as
    /// for [`ShardBy::Stream`].
    Swarm(usize),
    /// By job: each evaluator of a study with several independent searches
    /// (a threshold tuning per mechanism and assumption) runs whole in one
    /// shard. Two jobs may ask for the same design: it is then in both
    /// shards' journals, the same record twice.
    Job,
}

/// Shard `index` of `count` (1-based, as `--shard K/N` writes it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
    pub by: ShardBy,
}

impl Shard {
    /// Parse `K/N` (1 <= K <= N), dividing by `by`.
    pub fn parse(text: &str, by: ShardBy) -> Result<Shard, String> {
        let bad = || {
            format!("--shard = {text:?}: give K/N with 1 <= K <= N, e.g. --shard 2/8 for the second of eight shards")
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count, by })
    }

    /// The shard (1-based) of `count` that owns an evaluation.
    pub fn owner(by: ShardBy, count: usize, stream: usize, key: &str) -> usize {
        let unit = match by {
            ShardBy::Stream | ShardBy::Job => stream as u64,
            // swarm i of combination c: the searches numbered in turn
            ShardBy::Swarm(swarms) => {
                use crate::study::optimise::SWARM_STREAMS;
                let per = crate::study::mixed::STREAMS;
                ((stream / per) * swarms.max(1) + (stream % per) / SWARM_STREAMS) as u64
            }
            // the key is a hex SHA-256: its first 16 digits are uniform
            ShardBy::Key => u64::from_str_radix(key.get(..16).unwrap_or("0"), 16).unwrap_or(0),
        };
        (unit % count as u64) as usize + 1
    }

    /// Whether this shard simulates the evaluation (`stream`, `key`); for
    /// [`ShardBy::Job`], `stream` is the evaluator's job.
    pub fn owns(&self, stream: usize, key: &str) -> bool {
        Shard::owner(self.by, self.count, stream, key) == self.index
    }

    /// The file name of this shard's journal, e.g. `shard-2-of-8.jsonl`.
    pub fn file_name(&self) -> String {
        format!("shard-{}-of-{}.jsonl", self.index, self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a study process does with the evaluations it is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Simulate every evaluation the journal does not hold.
    Whole,
    /// Simulate only the shard's own; skip the others (never journaled).
    Shard(Shard),
    /// Answer everything from the journal; note what it lacks (with the
    /// unit the shards were divided by), simulate nothing.
    Merge(ShardBy),
}

impl Mode {
    /// How the shards of this process's study are divided, if it has shards.
    pub fn divided_by(self) -> Option<ShardBy> {
        match self {
            Mode::Whole => None,
            Mode::Shard(s) => Some(s.by),
            Mode::Merge(by) => Some(by),
        }
    }
}

/// An evaluation a merge asked for and no shard journal held.
#[derive(Debug, Clone, PartialEq)]
pub struct Missing {
    /// What ownership was decided on: the stream, or the evaluator's job.
    pub unit: usize,
    pub stream: usize,
    pub seq: usize,
    pub key: String,
    /// The design, as `KEY=VALUE` settings.
    pub design: Vec<String>,
}

/// What a journal can hold: a finished result that serialises to one JSON
/// line and carries the key it answers.
pub trait Entry: Serialize + DeserializeOwned {
    /// The journal key (a hash of everything that determines the result).
    fn key(&self) -> &str;
}

impl Entry for Evaluation {
    fn key(&self) -> &str {
        &self.key
    }
}

/// An open journal and the records it already holds: a study's
/// evaluations by default, or any other [`Entry`] (the calibration's
/// whole outer points).
pub struct Journal<R = Evaluation> {
    path: PathBuf,
    file: Mutex<File>,
    known: HashMap<String, R>,
    /// Requests answered from `known` (to tell a stale journal from a short one).
    answered: std::sync::atomic::AtomicUsize,
    mode: Mutex<Mode>,
    missing: Mutex<Vec<Missing>>,
    /// Appends that failed (a full disk, say): the evaluations were kept in
    /// memory and used, but a resume would run them again.
    failures: std::sync::Arc<Mutex<Vec<String>>>,
    /// Lines of the resumed file that were neither a record nor a torn one.
    corrupt: usize,
}

impl<R: Entry> Journal<R> {
    /// Open (creating) a journal; with `resume`, read what it holds.
    pub fn open(path: &Path, resume: bool) -> anyhow::Result<Journal<R>> {
        use anyhow::Context;
        refuse_non_file(path)?;
        let mut known = HashMap::new();
        let mut corrupt = 0;
        if resume && path.exists() {
            let (records, skipped) = Journal::<R>::read_counting(path)?;
            corrupt = skipped;
            for e in records {
                known.insert(e.key().to_string(), e);
            }
        } else if path.exists() {
            std::fs::remove_file(path)
                .with_context(|| format!("cannot replace the journal {}", path.display()))?;
        }
        let cannot_write = || format!("cannot write the journal {}", path.display());
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(cannot_write)?;
        // end a torn last line, so that the next record starts on its own line
        if last_byte(path)
            .with_context(cannot_write)?
            .is_some_and(|b| b != b'\n')
        {
            file.write_all(b"\n").with_context(cannot_write)?;
            file.sync_data().with_context(cannot_write)?;
        }
        Ok(Journal {
            path: path.to_path_buf(),
            file: Mutex::new(file),
            known,
            answered: std::sync::atomic::AtomicUsize::new(0),
            mode: Mutex::new(Mode::Whole),
            missing: Mutex::new(Vec::new()),
            failures: std::sync::Arc::new(Mutex::new(Vec::new())),
            corrupt,
        })
    }

    /// Lines of the resumed file that were skipped as neither a record of
    /// this kind nor a line torn by an interruption (a hand edit, a disk
    /// fault): their evaluations, if any, are run again.
    pub fn corrupt_lines(&self) -> usize {
        self.corrupt
    }

    /// Read every record of a journal file (a torn or foreign line is skipped).
    pub fn read(path: &Path) -> anyhow::Result<Vec<R>> {
        Self::read_counting(path).map(|(records, _)| records)
    }

    /// Read every record of a journal file, with the number of lines that
    /// were neither a record nor torn (cut short by an interruption, which
    /// a resume expects and ends).
    pub fn read_counting(path: &Path) -> anyhow::Result<(Vec<R>, usize)> {
        use anyhow::Context;
        refuse_non_file(path)?;
        let reader = BufReader::new(
            File::open(path)
                .with_context(|| format!("cannot read the journal {}", path.display()))?,
        );
        let mut out = Vec::new();
        let mut corrupt = 0;
        for line in reader.lines() {
            let Ok(line) = line else { break };
            // a torn or foreign line is skipped, never fatal
            match serde_json::from_str::<R>(&line) {
                Ok(e) => out.push(e),
                Err(e) if e.is_eof() || line.trim().is_empty() => {}
                Err(_) => corrupt += 1,
            }
        }
        Ok((out, corrupt))
    }

    /// What this process does with a request (see [`Mode`]).
    pub fn mode(&self) -> Mode {
        *self.mode.lock().expect("mode lock")
    }

    /// Change the mode: a merge answers the sharded evaluations from the
    /// journal, then simulates its own follow-up work as a whole run.
    pub fn set_mode(&self, mode: Mode) {
        *self.mode.lock().expect("mode lock") = mode;
    }

    /// Record an append that failed.
    pub fn note_write_failure(&self, why: String) {
        self.failures.lock().expect("failures lock").push(why);
    }

    /// The appends that failed so far, shared: it outlives the journal, so
    /// that the command can report them when the study is done.
    pub fn write_failures(&self) -> std::sync::Arc<Mutex<Vec<String>>> {
        self.failures.clone()
    }

    /// Note an evaluation a merge needed and the journal lacks.
    pub fn note_missing(&self, m: Missing) {
        self.missing.lock().expect("missing lock").push(m);
    }

    /// The evaluations a merge needed and the journal lacked, by (stream, seq).
    pub fn missing(&self) -> Vec<Missing> {
        let mut v = self.missing.lock().expect("missing lock").clone();
        v.sort_by_key(|m| (m.stream, m.seq));
        v
    }

    /// The journal's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of evaluations read at opening.
    pub fn len(&self) -> usize {
        self.known.len()
    }

    /// Whether nothing was read at opening.
    pub fn is_empty(&self) -> bool {
        self.known.is_empty()
    }

    /// A finished evaluation with this key, if the journal has one.
    pub fn get(&self, key: &str) -> Option<&R> {
        let e = self.known.get(key);
        if e.is_some() {
            self.answered
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        e
    }

    /// How many requests the journal answered so far.
    pub fn answered(&self) -> usize {
        self.answered.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Append one finished evaluation durably.
    pub fn append(&self, e: &R) -> anyhow::Result<()> {
        let line = line(e)?;
        let mut f = self.file.lock().expect("journal lock");
        f.write_all(line.as_bytes())?;
        f.flush()?;
        f.sync_data()?;
        Ok(())
    }
}

/// A record as the journal file holds it: one line of JSON.
pub fn line<R: Serialize>(e: &R) -> anyhow::Result<String> {
    let mut line = serde_json::to_string(e)?;
    line.push('\n');
    Ok(line)
}

/// The last byte of a file, if it has one.
fn last_byte(path: &Path) -> std::io::Result<Option<u8>> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = File::open(path)?;
    if f.metadata()?.len() == 0 {
        return Ok(None);
    }
    f.seek(SeekFrom::End(-1))?;
    let mut b = [0u8; 1];
    f.read_exact(&mut b)?;
    Ok(Some(b[0]))
}

/// The hex SHA-256 of a text.
pub fn hash(text: &str) -> String {
    let d = Sha256::digest(text.as_bytes());
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Refuse a journal path that exists and is not a file (a folder, say),
/// which would otherwise fail with a bare "Is a directory".
fn refuse_non_file(path: &Path) -> anyhow::Result<()> {
    if path.exists() && !path.is_file() {
        anyhow::bail!(
            "{} is not a file, so it cannot hold the study's journal: remove it or choose another --out",
            path.display()
        );
    }
    Ok(())
}
