//! Where a result came from: the code that produced it and the run that
//! asked for it. Every JSON file vamp writes carries [`Provenance`].
//!
//! The code is named three ways: the package version, the git revision it
//! was built from (when built from a git checkout) and the physics
//! fingerprint, a hash of every source file that can change a result (see
//! `build.rs`). The fingerprint is what keys the study journals.

use serde::Serialize;

/// The layout version of vamp's JSON outputs; raised when a field changes
/// meaning or is removed.
pub const SCHEMA_VERSION: u32 = 1;

/// The package version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// A SHA-256 over the contents of every file that can change a result.
pub const FINGERPRINT: &str = env!("VAMP_FINGERPRINT");

/// The git revision the binary was built from, if it was built from a checkout.
pub const REVISION: Option<&str> = option_env!("VAMP_GIT_REVISION");

/// The provenance fields of one output file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    pub schema_version: u32,
    pub vamp_version: &'static str,
    pub fingerprint: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub revision: Option<&'static str>,
    /// The command line, arguments joined by spaces.
    pub command: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// When the file was written, UTC, RFC 3339.
    pub date: String,
}

impl Provenance {
    /// The provenance of a file written now by this process.
    pub fn now(seed: Option<u64>) -> Provenance {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs() as i64)
            .unwrap_or(0);
        Provenance {
            schema_version: SCHEMA_VERSION,
            vamp_version: VERSION,
            fingerprint: FINGERPRINT,
            revision: REVISION,
            command: std::env::args().collect::<Vec<_>>().join(" "),
            seed,
            date: rfc3339(secs),
        }
    }

    /// `value` (a JSON object) with these fields added to its own.
    pub fn stamp(&self, value: serde_json::Value) -> serde_json::Value {
        let serde_json::Value::Object(own) = value else {
            return value;
        };
        let mut out = match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => serde_json::Map::new(),
        };
        for (k, v) in own {
            out.insert(k, v);
        }
        serde_json::Value::Object(out)
    }
}

/// Seconds since the Unix epoch as an RFC 3339 UTC date, `2026-01-31T12:00:00Z`.
pub fn rfc3339(secs: i64) -> String {
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The proleptic Gregorian date of a day count from 1970-01-01
/// (H. Hinnant's civil_from_days).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_match_known_calendar_days() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year) 12:34:56
        assert_eq!(rfc3339(951_827_696), "2000-02-29T12:34:56Z");
        // 2100 is not a leap year: the day after 2100-02-28 is 2100-03-01
        assert_eq!(rfc3339(4_107_456_000), "2100-02-28T00:00:00Z");
        assert_eq!(rfc3339(4_107_542_400), "2100-03-01T00:00:00Z");
        assert_eq!(rfc3339(-1), "1969-12-31T23:59:59Z");
    }

    #[test]
    fn stamp_adds_provenance_to_the_fields() {
        let p = Provenance::now(Some(7));
        let v = p.stamp(serde_json::json!({"status": "ok"}));
        assert_eq!(v["schema_version"], SCHEMA_VERSION);
        assert_eq!(v["vamp_version"], VERSION);
        assert_eq!(v["seed"], 7);
        assert_eq!(v["status"], "ok");
        assert_eq!(v["fingerprint"].as_str().unwrap().len(), 64);
    }
}
