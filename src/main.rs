//! `vamp`: the command line over the library (see `vamp --help`).

mod cli;

use clap::Parser;
use std::io::Write;

fn main() {
    let cli = cli::Cli::parse();
    let result = cli::run(cli);
    cli::common::warn_of_journal_failures();
    if let Err(e) = result {
        let code = match e.downcast_ref::<cli::output::StdoutError>() {
            // the reader of our output went away: stop quietly, as Unix tools do
            Some(s) if s.is_broken_pipe() => std::process::exit(0),
            // a full or unwritable device behind standard output
            Some(_) => 1,
            None => 2,
        };
        // never panic, even when standard error is gone too
        let _ = writeln!(std::io::stderr(), "error: {e:#}");
        std::process::exit(code);
    }
}
