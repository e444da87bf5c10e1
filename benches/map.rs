//! Benchmarks: one map evaluation, one orbit with its S2S Jacobians, the
//! 21 × 31 gain table, one controller tick and ten seconds of closed loop,
//! at the default (`pogox`) parameters and tolerances.
//!
//! Run with `cargo bench --bench map`. Each figure is the median (with the
//! 10th and 90th percentiles) of repeated timed batches after a warm-up.

use slipsearch::controller::{Controller, Measurement, Phase, Target};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use slipsearch::sim::{self, Scenario};
use slipsearch::solve::orbit::{self, Guess, OrbitRequest, SolverSettings};
use slipsearch::solve::s2s;
use slipsearch::table::batch::{self, Job, Progress, Shard};
use slipsearch::table::grid::{Axis, Grid};
use slipsearch::table::load::GainTable;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Times `f` in batches of `batch` calls for about `budget`, after a
/// warm-up, and prints the median, p10 and p90 time per call.
fn bench(name: &str, batch: usize, budget: Duration, mut f: impl FnMut()) {
    let warm = Instant::now();
    while warm.elapsed() < budget / 5 {
        f();
    }
    let mut samples = Vec::new();
    let start = Instant::now();
    while start.elapsed() < budget || samples.len() < 11 {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        samples.push(t.elapsed().as_secs_f64() / batch as f64);
    }
    samples.sort_by(f64::total_cmp);
    let q = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize];
    println!(
        "{name:<32} median {:>9.2} µs   p10 {:>9.2} µs   p90 {:>9.2} µs   ({} batches of {batch})",
        q(0.5) * 1e6,
        q(0.1) * 1e6,
        q(0.9) * 1e6,
        samples.len()
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument selects benchmarks.
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let run = |name: &str| filter.as_deref().is_none_or(|f| name.contains(f));
    let budget = Duration::from_secs(3);
    let apex = Apex { z: 1.1, xd: 0.5 };
    let u = 0.036;

    if run("map_step") {
        let mut map = PoincareMap::new(Params::pogox());
        bench("map_step (full report)", 200, budget, || {
            black_box(map.step(black_box(apex), u, 1.1).unwrap());
        });
    }
    if run("map_next_apex") {
        let mut map = PoincareMap::new(Params::pogox());
        bench("map_next_apex", 200, budget, || {
            black_box(map.next_apex(black_box(apex), u, 1.1).unwrap());
        });
    }
    if run("orbit_s2s") {
        let mut map = PoincareMap::new(Params::pogox());
        let settings = SolverSettings::default();
        let request = OrbitRequest { h_d: 1.1, v_d: 0.5 };
        bench("orbit_s2s (orbit + A, B, K, J)", 10, budget, || {
            let o =
                orbit::solve(&mut map, black_box(request), Guess::NeutralPoint, &settings).unwrap();
            black_box(s2s::linearize(&mut map, &o, settings.fd).unwrap());
        });
    }
    if run("tick") {
        // One tick of the embedded controller, over the measurements of a
        // recorded 10 s run (all phases, every transition, apex look-ups).
        let params = Params::pogox();
        let gains = GainTable::from_csv_path(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/gains_pogox.csv"
        )))
        .unwrap();
        let target = Target {
            h_d: 1.1,
            v_x: 0.5,
            v_y: 0.0,
        };
        let mut sc = Scenario::new(10.0, target);
        sc.record = true;
        let rec = sim::run(&params, params.controller(), gains.gains(), &sc).unwrap();
        let ms: Vec<Measurement> = rec
            .samples
            .iter()
            .map(|s| Measurement {
                position: s.plant.position,
                velocity: s.plant.velocity,
                contact: s.plant.phase == Phase::Stance,
                target,
            })
            .collect();
        let mut ctl = Controller::new(params.controller(), gains.gains(), 0.0).unwrap();
        let mut k = 0;
        bench("controller_tick", 2000, budget, || {
            black_box(ctl.tick(black_box(&ms[k])));
            k = (k + 1) % ms.len();
        });
        bench("sim_10s (planar, 200 Hz)", 1, budget, || {
            let sc = Scenario::new(10.0, target);
            black_box(sim::run(&params, params.controller(), gains.gains(), &sc).unwrap());
        });
    }
    if run("table") {
        // The 21 × 31 grid of issue #3, written to a scratch file.
        let grid = Grid::new(
            Axis::parse("heights", "0.5:1.5:0.05").unwrap(),
            Axis::parse("vels", "-1.5:1.5:0.1").unwrap(),
            false,
        )
        .unwrap();
        let out = std::env::temp_dir().join(format!("slipsearch-bench-{}.csv", std::process::id()));
        for threads in [1, 2] {
            let name = format!(
                "table_651_cells ({threads} thread{})",
                if threads > 1 { "s" } else { "" }
            );
            bench(&name, 1, Duration::from_secs(8), || {
                let params = Params::pogox();
                let job = Job {
                    params: &params,
                    grid: &grid,
                    shard: Shard::WHOLE,
                    threads,
                };
                let mut progress = Progress::start(&job, &out).unwrap();
                assert!(batch::run(&job, &mut progress, None, |_| {}).unwrap());
                black_box(progress.finish(&job, &out).unwrap());
            });
        }
        let _ = std::fs::remove_file(&out);
        let _ = std::fs::remove_file(batch::sidecar_path(&out));
    }
}
