//! Run the paper's six cases and print the verdict on each claim: the paper
//! study through the library, without writing any file.
//!
//! `cargo run --release --example paper_claims`

#[macro_use]
mod common;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let paper = vamp::study::paper::run(&())?;
    for c in &paper.claims {
        say!(
            "{:<28} {:<14} {}",
            c.id,
            if c.holds { "holds" } else { "does not hold" },
            c.statement
        );
    }
    Ok(())
}
