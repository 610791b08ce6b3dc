//! Helpers shared by the command-line tests.

use std::path::PathBuf;
use std::process::Command;

/// Run the `vamp` binary: exit code, stdout, stderr.
pub fn vamp(args: &[&str]) -> (i32, String, String) {
    vamp_in(std::path::Path::new("."), args)
}

/// Run the `vamp` binary in the folder `cwd`: exit code, stdout, stderr.
pub fn vamp_in(cwd: &std::path::Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vamp"))
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh, empty folder for one test, unique to this test binary, under
/// cargo's scratch folder for tests (`target/tmp`): a rerun replaces it, and
/// a failed test's files stay there to be looked at.
pub fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vamp-{}-{name}", env!("CARGO_CRATE_NAME")));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The fields of vamp's JSON outputs that may differ between two identical
/// runs: dates and wall times.
#[allow(dead_code)]
pub const VOLATILE: &[&str] = &["date", "wall_time_s", "evaluations_per_s"];

/// A JSON file with the `VOLATILE` fields and the named `also` fields
/// removed at every depth.
#[allow(dead_code)]
pub fn stable_json(path: &std::path::Path, also: &[&str]) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value, drop: &[&str]) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !drop.contains(&k.as_str()));
                m.values_mut().for_each(|x| strip(x, drop));
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| strip(x, drop)),
            _ => {}
        }
    }
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let drop: Vec<&str> = VOLATILE.iter().chain(also).copied().collect();
    strip(&mut v, &drop);
    v
}
