//! Build-time provenance.
//!
//! - `VAMP_FINGERPRINT`: a SHA-256 over the contents of every file that can
//!   change a result (everything under `src/`, the paper cases that
//!   `src/cases.rs` includes from `studies/paper/`, `Cargo.toml` and
//!   `Cargo.lock`), each with its path relative to the package root. It
//!   keys the study journals, so a resume after any code change simulates
//!   again instead of answering from the old code's results. Nothing
//!   machine-specific enters it (no absolute paths, no timestamps, line
//!   endings normalised), so the same code built anywhere gives the same
//!   fingerprint and journals written on several machines stay valid
//!   together.
//! - `VAMP_GIT_REVISION`: `git rev-parse HEAD` when built from a git
//!   checkout; unset (never a build failure) when git or `.git` is missing.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The inputs of the fingerprint: folders (recursively) and single files.
const INPUTS: &[&str] = &["src", "studies/paper", "Cargo.toml", "Cargo.lock"];

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let mut files = Vec::new();
    for input in INPUTS {
        println!("cargo:rerun-if-changed={input}");
        collect(&root, &root.join(input), &mut files);
    }
    files.sort();
    let mut h = Sha256::new();
    for rel in &files {
        let bytes = normalise(&std::fs::read(root.join(rel)).unwrap_or_default());
        h.update(rel.as_bytes());
        h.update([0u8]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    let digest: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=VAMP_FINGERPRINT={digest}");

    if let Some(rev) = git(&root, &["rev-parse", "HEAD"]) {
        println!("cargo:rustc-env=VAMP_GIT_REVISION={rev}");
        // rebuild when HEAD moves (a commit, a checkout)
        for dir in [
            git(&root, &["rev-parse", "--absolute-git-dir"]),
            git(
                &root,
                &["rev-parse", "--path-format=absolute", "--git-common-dir"],
            ),
        ]
        .into_iter()
        .flatten()
        {
            let dir = PathBuf::from(dir);
            let head = dir.join("HEAD");
            if head.exists() {
                println!("cargo:rerun-if-changed={}", head.display());
            }
            if let Ok(text) = std::fs::read_to_string(&head) {
                if let Some(r) = text.trim().strip_prefix("ref: ") {
                    let f = dir.join(r);
                    if f.exists() {
                        println!("cargo:rerun-if-changed={}", f.display());
                    }
                }
            }
            let packed = dir.join("packed-refs");
            if packed.exists() {
                println!("cargo:rerun-if-changed={}", packed.display());
            }
        }
    }
}

/// Every file under `path` (or `path` itself), relative to `root` with `/`.
fn collect(root: &Path, path: &Path, out: &mut Vec<String>) {
    if path.is_dir() {
        let Ok(entries) = std::fs::read_dir(path) else {
            return;
        };
        for e in entries.flatten() {
            // editor swap files and other hidden files are not code
            if e.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            collect(root, &e.path(), out);
        }
    } else if path.is_file() {
        if let Ok(rel) = path.strip_prefix(root) {
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
}

/// The bytes with CRLF line endings turned into LF (a checkout's line
/// endings must not change the fingerprint).
fn normalise(bytes: &[u8]) -> Vec<u8> {
    let mut v = Vec::with_capacity(bytes.len());
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\r' && bytes.get(i + 1) == Some(&b'\n') {
            continue;
        }
        v.push(b);
    }
    v
}

/// The trimmed output of a git command run in `root`, if it succeeds.
fn git(root: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(root)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}
