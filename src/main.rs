use clap::Parser;

fn main() {
    let cli = vamp::cli::Cli::parse();
    if let Err(e) = vamp::cli::run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
