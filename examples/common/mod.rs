//! What the examples share: printing that a closed standard output ends
//! quietly, and the folder an example writes into when none is given.

// each example uses a part of this module
#![allow(dead_code, unused_macros)]

use std::path::PathBuf;

/// Print one line; a failed write comes back as an error through `?`
/// (`println!` would panic on a closed stdout, the lines piped into `head`).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}

/// [`say!`] without the line break.
macro_rules! say_part {
    ($($arg:tt)*) => {{
        use std::io::Write;
        write!(std::io::stdout(), $($arg)*)?
    }};
}

/// An example's result, with a closed standard output counted as success
/// (the reader had seen all they wanted), wherever in the error's chain
/// of causes the broken pipe sits.
pub fn finish<E: AsRef<dyn std::error::Error>>(result: Result<(), E>) -> Result<(), E> {
    match result {
        Err(e) if closed_stdout(e.as_ref()) => Ok(()),
        other => other,
    }
}

/// Whether an error, or any of its causes, is a broken pipe.
fn closed_stdout(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cause = Some(e);
    while let Some(c) = cause {
        if c.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
        {
            return true;
        }
        cause = c.source();
    }
    false
}

/// The folder the first argument names, or `name` under the system's
/// temporary folder.
pub fn out_dir(name: &str) -> PathBuf {
    std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join(name))
}

pub mod probe;
