//! The evaluation journal: an append-only JSON-lines file of finished
//! evaluations, each line flushed and fsync'd, keyed by a hash of the exact
//! design, model, objective settings and the code's physics fingerprint
//! (`crate::provenance::FINGERPRINT`): a resume after a code change answers
//! nothing from the old code's results.
//!
//! Nothing else is saved: a study resumes by replaying its optimiser from
//! the seed and answering every evaluation already in the journal from it.
//! A torn last line (a kill mid-write) is ignored; journals written by
//! several processes for the same study can be concatenated.

use super::evaluate::Evaluation;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An open journal and the evaluations it already holds.
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
    known: HashMap<String, Evaluation>,
}

impl Journal {
    /// Open (creating) a journal; with `resume`, read what it holds.
    pub fn open(path: &Path, resume: bool) -> anyhow::Result<Journal> {
        let mut known = HashMap::new();
        if resume && path.exists() {
            let reader = BufReader::new(File::open(path)?);
            for line in reader.lines() {
                let Ok(line) = line else { break };
                // a torn or foreign line is skipped, never fatal
                if let Ok(e) = serde_json::from_str::<Evaluation>(&line) {
                    known.insert(e.key.clone(), e);
                }
            }
        } else if path.exists() {
            std::fs::remove_file(path)?;
        }
        let mut file = OpenOptions::new().create(true).append(true).open(path)?;
        // end a torn last line, so that the next record starts on its own line
        if last_byte(path)?.is_some_and(|b| b != b'\n') {
            file.write_all(b"\n")?;
            file.sync_data()?;
        }
        Ok(Journal {
            path: path.to_path_buf(),
            file: Mutex::new(file),
            known,
        })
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
    pub fn get(&self, key: &str) -> Option<&Evaluation> {
        self.known.get(key)
    }

    /// Append one finished evaluation durably.
    pub fn append(&self, e: &Evaluation) -> anyhow::Result<()> {
        let mut line = serde_json::to_string(e)?;
        line.push('\n');
        let mut f = self.file.lock().expect("journal lock");
        f.write_all(line.as_bytes())?;
        f.flush()?;
        f.sync_data()?;
        Ok(())
    }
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
