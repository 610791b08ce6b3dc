//! Run one paper case and print its scores: the smallest use of the library.
//!
//! `cargo run --release --example paper_case -- inertial-control`

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "inertial-control".into());
    let repeats: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let model = vamp::cases::case(&name)?;
    let mut run = vamp::simulate(&model)?;
    for _ in 1..repeats {
        run = vamp::simulate(&model)?;
    }
    let s = &run.summary;
    println!(
        "{name}: status {:?}, decay_rate_energy {:?} 1/s, settling_time {:?} s, min_reach_margin {:.5} m, {} steps, {:.2} ms",
        s.status,
        s.decay_rate_energy,
        s.settling_time,
        s.min_reach_margin,
        s.steps,
        s.wall_time_s * 1e3
    );
    Ok(())
}
