//! Standard output of the command line: lines for people, and a clear
//! error when the reader has gone or the device is full.

use std::io::Write as _;

/// Standard output could not be written (a closed pipe, a full device).
#[derive(Debug, thiserror::Error)]
#[error("cannot write to standard output: {0}")]
pub struct StdoutError(pub std::io::Error);

impl StdoutError {
    /// Whether the reader went away (`vamp cases | head -1`): not an error
    /// for a Unix tool, which then stops quietly.
    pub fn is_broken_pipe(&self) -> bool {
        self.0.kind() == std::io::ErrorKind::BrokenPipe
    }
}

/// Write `text` to standard output and flush it, never panicking (unlike
/// `println!`): a failure comes back as a [`StdoutError`].
pub fn say(text: &str) -> Result<(), StdoutError> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|()| o.flush())
        .map_err(StdoutError)
}

/// `println!` through [`say`]: `?` passes a failed write on.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::output::say(&format!("{}\n", format_args!($($arg)*)))?
    };
}
