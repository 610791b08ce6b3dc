//! Result files that a crash cannot tear, and one writer per output folder.
//!
//! - Every result file is written to a temporary file in the same folder,
//!   synced, then renamed over the old one ([`write_atomic`], [`AtomicFile`]):
//!   a kill leaves the old file or the new one, never half of one (the
//!   journal is the exception: it is append-only, one fsync'd line at a
//!   time, and a torn last line is ignored on resume).
//! - Every command that writes into `--out` first takes an advisory lock on
//!   `DIR/.vamp.lock` ([`OutLock`]), holding the writer's pid; a second vamp
//!   writing into the same folder refuses at once and names that pid. The
//!   lock is released when the process ends, however it ends.

use anyhow::{bail, Context, Result};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The name of the lock file in an output folder.
pub const LOCK_FILE: &str = ".vamp.lock";

/// An exclusive, advisory lock on an output folder, held until dropped.
#[derive(Debug)]
pub struct OutLock {
    _file: File,
    path: PathBuf,
}

impl OutLock {
    /// Create `dir` if needed and lock it, or refuse with the holder's pid.
    pub fn acquire(dir: &Path) -> Result<OutLock> {
        OutLock::acquire_named(dir, LOCK_FILE)
    }

    /// As [`OutLock::acquire`], with the lock file `name` in `dir` (a shard
    /// of a study locks only its own part of the folder).
    pub fn acquire_named(dir: &Path, name: &str) -> Result<OutLock> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let path = dir.join(name);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("cannot open the lock file {}", path.display()))?;
        match fs4::FileExt::try_lock(&file) {
            Ok(()) => {}
            Err(fs4::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                bail!(
                    "{} is in use by another vamp (pid {}): wait for it to finish, or choose another --out",
                    dir.display(),
                    if holder.is_empty() { "unknown" } else { holder }
                );
            }
            Err(fs4::TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", path.display()));
            }
        }
        file.set_len(0)?;
        file.seek(SeekFrom::Start(0))?;
        writeln!(file, "{}", std::process::id())?;
        file.flush()?;
        Ok(OutLock { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for OutLock {
    /// Release the lock itself, not only this handle: a child process forked
    /// at that moment (by another thread) shares the open file until it
    /// execs, and closing the handle alone would leave the folder locked
    /// until then.
    fn drop(&mut self) {
        let _ = fs4::FileExt::unlock(&self._file);
    }
}

/// A file written under a temporary name beside its final path and renamed
/// into place by [`AtomicFile::commit`]; dropped uncommitted, it is removed.
pub struct AtomicFile {
    tmp: PathBuf,
    path: PathBuf,
    file: Option<std::io::BufWriter<File>>,
}

/// A temporary name in the folder of `path`, unique to this process and call,
/// ending in the same extension (so that writers that go by it still can).
pub fn temp_path(path: &Path) -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}-{n}.tmp{ext}", std::process::id()))
}

impl AtomicFile {
    /// Start writing `path`.
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let tmp = temp_path(path);
        let file =
            File::create(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(AtomicFile {
            tmp,
            path: path.to_path_buf(),
            file: Some(std::io::BufWriter::new(file)),
        })
    }

    /// Flush, sync and rename the file into place.
    pub fn commit(self) -> Result<()> {
        commit_all(vec![self])
    }

    /// Flush the buffer and hand over the open temporary file.
    fn into_file(mut self) -> Result<(File, PathBuf, PathBuf)> {
        let w = self.file.take().expect("not yet committed");
        let file = w
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        Ok((
            file,
            std::mem::take(&mut self.tmp),
            std::mem::take(&mut self.path),
        ))
    }
}

/// Commit several files at once, each synced before it is renamed into
/// place and each folder synced once after its renames: the same guarantee
/// as [`AtomicFile::commit`] file by file, with the syncs side by side
/// (one run's three files wait on the disk once instead of six times).
pub fn commit_all(files: Vec<AtomicFile>) -> Result<()> {
    let mut open = Vec::with_capacity(files.len());
    let remove_all = |open: &[(File, PathBuf, PathBuf)]| {
        for (_, tmp, _) in open {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for f in files {
        // a file left in `files` removes its own temporary file when dropped
        match f.into_file() {
            Ok(o) => open.push(o),
            Err(e) => {
                remove_all(&open);
                return Err(e);
            }
        }
    }
    let sync = |(file, _, path): &(File, PathBuf, PathBuf)| {
        file.sync_all()
            .with_context(|| format!("cannot write {}", path.display()))
    };
    let synced: Result<()> = std::thread::scope(|scope| {
        let others: Vec<_> = open
            .iter()
            .skip(1)
            .map(|f| scope.spawn(move || sync(f)))
            .collect();
        let first = open.first().map_or(Ok(()), sync);
        others.into_iter().fold(first, |acc, h| {
            let r = h
                .join()
                .unwrap_or_else(|_| Err(anyhow::anyhow!("a file sync panicked")));
            acc.and(r)
        })
    });
    if let Err(e) = synced {
        remove_all(&open);
        return Err(e);
    }
    let mut folders: Vec<PathBuf> = Vec::new();
    for (k, (_, tmp, path)) in open.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            remove_all(&open[k..]);
            return Err(e).with_context(|| format!("cannot write {}", path.display()));
        }
        let folder = folder_of(path);
        if !folders.contains(&folder) {
            folders.push(folder);
        }
    }
    drop(open);
    for folder in folders {
        sync_folder(&folder);
    }
    Ok(())
}

/// The folder a path lies in (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Sync a folder so that the renames in it survive a crash (best effort:
/// not every file system lets a folder be opened for it).
fn sync_folder(folder: &Path) {
    if let Ok(d) = File::open(folder) {
        let _ = d.sync_all();
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("not yet committed").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("not yet committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Write `bytes` to `path` atomically (a temporary file, then a rename).
pub fn write_atomic(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> Result<()> {
    staged(path, bytes)?.commit()
}

/// `bytes` written to the temporary file of `path`, to be committed (alone
/// or with others by [`commit_all`]).
pub fn staged(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> Result<AtomicFile> {
    let mut f = AtomicFile::create(path.as_ref())?;
    f.write_all(bytes.as_ref())
        .with_context(|| format!("cannot write {}", path.as_ref().display()))?;
    Ok(f)
}

/// Write `value` as pretty JSON, with the provenance of this run (schema
/// version, vamp version, fingerprint, revision, command line, `seed`, date).
pub fn write_json(path: &Path, value: &impl serde::Serialize, seed: Option<u64>) -> Result<()> {
    staged_json(path, value, seed)?.commit()
}

/// [`write_json`] staged, to be committed.
pub fn staged_json(
    path: &Path,
    value: &impl serde::Serialize,
    seed: Option<u64>,
) -> Result<AtomicFile> {
    let v = crate::provenance::Provenance::now(seed).stamp(serde_json::to_value(value)?);
    staged(path, serde_json::to_string_pretty(&v)? + "\n")
}

/// A CSV writer onto an [`AtomicFile`]; finish it with [`finish_csv`].
pub fn csv_writer(path: impl AsRef<Path>) -> Result<csv::Writer<AtomicFile>> {
    Ok(csv::Writer::from_writer(AtomicFile::create(path.as_ref())?))
}

/// Flush a CSV writer of [`csv_writer`] and rename its file into place.
pub fn finish_csv(w: csv::Writer<AtomicFile>) -> Result<()> {
    w.into_inner()
        .map_err(|e| anyhow::anyhow!("{}", e.error()))?
        .commit()
}

/// Add this invocation to `timing.json` in `out`, the running cost of a
/// study over every invocation on its folder (a fresh run starts it anew).
pub fn update_timing(
    out: &Path,
    resume: bool,
    wall: f64,
    simulations: usize,
) -> Result<crate::study::thresholds::Timing> {
    use crate::study::thresholds::Timing;
    let path = out.join("timing.json");
    let before = if resume {
        std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str::<Timing>(&t).ok())
            .unwrap_or_default()
    } else {
        Timing::default()
    };
    let now = before.add(wall, simulations);
    write_json(&path, &now, None).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(now)
}
