//! Run one paper case and print its scores: the smallest use of the library.
//!
//! `cargo run --release --example paper_case -- inertial-control [REPEATS] [KEY=VALUE ...]`
//!
//! Any `KEY=VALUE` after the repeat count overrides a model key, as
//! `vamp simulate --set` does (for example `solver.reduction="modal"`).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args
        .first()
        .cloned()
        .unwrap_or_else(|| "inertial-control".into());
    let repeats: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let sets: Vec<&str> = args.iter().skip(2).map(String::as_str).collect();
    let model = vamp::cases::case(&name)?.with_overrides(&sets)?;
    let mut run = vamp::simulate(&model)?;
    for _ in 1..repeats {
        run = vamp::simulate(&model)?;
    }
    let s = &run.summary;
    println!(
        "{name}: status {:?}, decay_rate_energy {:?} 1/s, settling_time {:?} s, min_reach_margin {:.5} m, {} steps, energy audit {:.2e} of E(0), {:.2} ms",
        s.status,
        s.decay_rate_energy,
        s.settling_time,
        s.min_reach_margin,
        s.steps,
        s.energy_audit_residual,
        s.wall_time_s * 1e3
    );
    Ok(())
}
