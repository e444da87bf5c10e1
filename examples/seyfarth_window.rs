//! The self-stable window of the canonical SLIP of Seyfarth, Geyer & Herr
//! (J Exp Biol 206:2547, 2003, Fig. 6): m = 80 kg, l0 = 1 m, k = 20 kN/m,
//! energy of 5 m/s at 1 m apex height.
//!
//! Prints the fixed points of the apex-height return map over a range of
//! angles of attack, then the band in which a stable fixed point exists;
//! the last line is `stable_band_deg LO HI` (degrees from the ground).
//!
//! ```text
//! cargo run --release --example seyfarth_window
//! ```

use std::process::ExitCode;
use std::time::Instant;

use slipsearch::analysis::canonical::{BandOptions, CanonicalError, CanonicalSlip, ScanOptions};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), CanonicalError> {
    let start = Instant::now();
    let mut slip = CanonicalSlip::seyfarth_2003()?;
    let c = *slip.constants();
    println!(
        "canonical SLIP: m = {} kg, l0 = {} m, k = {} N/m, g = {} m/s², E = {:.3} J (5 m/s at 1 m)",
        c.m,
        c.l0,
        c.k,
        c.g,
        slip.energy()
    );
    println!(
        "feasible apex heights: l0 sin α0 < y ≤ E/(m g) = {:.4} m",
        slip.max_height()
    );
    println!();
    println!(
        "{:>7} {:>8} {:>4} {:>10} {:>9}   all fixed points y* (slope)",
        "α0 deg", "y_td m", "n", "stable y*", "slope"
    );
    let scan = ScanOptions::default();
    for i in 0..=24 {
        let alpha_deg = 65.0 + 0.25 * i as f64;
        let alpha0 = alpha_deg.to_radians();
        let result = slip.fixed_points(alpha0, &scan)?;
        let (y, slope) = match result.stable() {
            Some(p) => (format!("{:.6}", p.y), format!("{:+.4}", p.slope)),
            None => ("-".to_owned(), "-".to_owned()),
        };
        let all: Vec<String> = result
            .points
            .iter()
            .map(|p| format!("{:.4} ({:+.3})", p.y, p.slope))
            .collect();
        println!(
            "{alpha_deg:7.2} {:8.5} {:4} {y:>10} {slope:>9}   {}",
            slip.touchdown_height(alpha0),
            result.points.len(),
            all.join(", ")
        );
    }
    println!();

    let options = BandOptions::default();
    let band = slip.stable_band(&options)?;
    for (name, edge) in [("lower", band.lo), ("upper", band.hi)] {
        println!(
            "{name} edge {:.4}° ({}): bracket [{:.5}°, {:.5}°], stable y* = {:.6} m, slope {:+.5}",
            edge.deg,
            edge.kind.name(),
            edge.inside_deg.min(edge.outside_deg),
            edge.inside_deg.max(edge.outside_deg),
            edge.point.y,
            edge.point.slope
        );
    }
    println!(
        "{} angles scanned (coarse {}°, edges to {}°) in {:.2} s",
        band.scans,
        options.coarse_step_deg,
        options.tol_deg,
        start.elapsed().as_secs_f64()
    );
    let (lo, hi) = band.degrees();
    println!("stable_band_deg {lo:.3} {hi:.3}");
    Ok(())
}
