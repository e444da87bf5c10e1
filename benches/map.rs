//! Benchmarks: one map evaluation, one orbit with its S2S Jacobians (by
//! central differences and exact), the linearisation alone by each method, the
//! 21 × 31 gain table, a chain of flight right-hand sides (the floor of
//! a map's time), one controller tick and ten seconds of closed loop,
//! at the default (`pogox`) parameters and tolerances; and on the rigid
//! plant's closed-loop map (docs/model.md §12) one map evaluation, one orbit
//! with its S2S and the 11 × 13 table of issue #11; and the robustness maps
//! of issue #15: a 12 × 9 basin at 8 s per cell on 2 threads, and the push
//! limit at one phase.
//!
//! Run with `cargo bench --bench map`; `METHOD=dop853` (or `vern65`) runs
//! the same benchmarks with that pair at its default tolerances. Each
//! figure is the median (with the 10th and 90th percentiles) of repeated
//! timed batches after a warm-up.

use slipsearch::controller::Controller;
use slipsearch::integrate::Method;
use slipsearch::integrate::{State, System};
use slipsearch::model::map::ApexMap;
use slipsearch::model::map::PoincareMap;
use slipsearch::model::phases::{Flight, LegSwing, Phase};
use slipsearch::params::Params;
use slipsearch::robust::{basin, push};
use slipsearch::robust::{BasinGrid, BasinJob, ClosedLoop, Direction, Limits, PushRequest};
use slipsearch::sim::{self, Scenario};
use slipsearch::solve::orbit::{self, Guess, SolverSettings};
use slipsearch::solve::plant::{PlantKind, PlantMap};
use slipsearch::solve::s2s::{self, JacobianMethod};
use slipsearch::table::batch::{self, Job, Progress};
use slipsearch::table::grid::Shard;
use slipsearch::table::grid::{Axis, Grid};
use slipsearch::table::sidecar::sidecar_path;
use std::hint::black_box;
use std::time::{Duration, Instant};

// The integration tests' set-ups (the nominal request, the shipped table).
#[allow(dead_code, reason = "the benchmarks use only some of the fixtures")]
#[path = "../tests/integration/fixtures.rs"]
mod fixtures;

use fixtures::{recorded_measurements, shipped_table, APEX, H_D, REQUEST, TARGET};

/// The `pogox` preset with the pair `METHOD` names (dp5 by default).
fn pogox() -> Params {
    let method: Method = std::env::var("METHOD").ok().map_or(Method::Dp5, |m| {
        m.parse().expect("METHOD: dp5, dop853 or vern65")
    });
    Params::pogox().with_method(method)
}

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
    let name = format!("{name} [{}]", pogox().method);
    println!(
        "{name:<40} median {:>9.2} µs   p10 {:>9.2} µs   p90 {:>9.2} µs   ({} batches of {batch})",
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
    let u = 0.036;

    if run("map_step") {
        let mut map = PoincareMap::new(pogox());
        bench("map_step (full report)", 200, budget, || {
            black_box(map.step(black_box(APEX), u, H_D).unwrap());
        });
    }
    if run("map_next_apex") {
        let mut map = PoincareMap::new(pogox());
        bench("map_next_apex", 200, budget, || {
            black_box(map.next_apex(black_box(APEX), u, H_D).unwrap());
        });
    }
    if run("orbit_s2s") {
        let mut map = PoincareMap::new(pogox());
        let settings = SolverSettings::default();
        bench("orbit_s2s (orbit + FD S2S)", 10, budget, || {
            let o =
                orbit::solve(&mut map, black_box(REQUEST), Guess::NeutralPoint, &settings).unwrap();
            black_box(s2s::linearize(&mut map, &o, settings.fd).unwrap());
        });
    }
    if run("s2s_only") {
        // The linearisation alone at the nominal orbit, by each method.
        let mut map = PoincareMap::new(pogox());
        let settings = SolverSettings::default();
        let o = orbit::solve(&mut map, REQUEST, Guess::NeutralPoint, &settings).unwrap();
        map.reset_work();
        s2s::linearize(&mut map, &o, settings.fd).unwrap();
        let fd_evals = map.work();
        map.reset_work();
        s2s::linearize_exact(&mut map, &o).unwrap();
        let exact_evals = map.work();
        bench(&format!("s2s_fd ({fd_evals} rhs)"), 50, budget, || {
            black_box(s2s::linearize(&mut map, black_box(&o), settings.fd).unwrap());
        });
        bench(
            &format!("s2s_exact ({exact_evals} rhs)"),
            50,
            budget,
            || {
                black_box(s2s::linearize_exact(&mut map, black_box(&o)).unwrap());
            },
        );
    }
    if run("orbit_exact_s2s") {
        let mut map = PoincareMap::new(pogox());
        let settings = SolverSettings::default();
        bench("orbit_exact_s2s (orbit + exact S2S)", 10, budget, || {
            let o =
                orbit::solve(&mut map, black_box(REQUEST), Guess::NeutralPoint, &settings).unwrap();
            black_box(s2s::linearize_exact(&mut map, &o).unwrap());
        });
    }
    if run("rigid_map_step") {
        let mut map = PlantMap::new(PlantKind::Rigid, &pogox()).unwrap();
        let u = 0.0279;
        map.reset_work();
        map.step(APEX, u, H_D).unwrap();
        let evals = map.work();
        bench(&format!("rigid_map_step ({evals} rhs)"), 20, budget, || {
            black_box(map.step(black_box(APEX), u, H_D).unwrap());
        });
    }
    if run("rigid_orbit_s2s") {
        let mut map = PlantMap::new(PlantKind::Rigid, &pogox()).unwrap();
        let settings = SolverSettings::default();
        bench("rigid_orbit_s2s (orbit + A, B, K, J)", 1, budget, || {
            let o =
                orbit::solve(&mut map, black_box(REQUEST), Guess::NeutralPoint, &settings).unwrap();
            black_box(s2s::linearize(&mut map, &o, settings.fd).unwrap());
        });
    }
    if run("rhs_chain") {
        // The floor under a map's time: 1000 flight right-hand sides in a
        // dependent chain (each one's state from the last one's slope, as
        // an explicit stage's is), on the descent's free branch of the
        // nominal map; the median in µs per call is ns per evaluation.
        let p = pogox();
        let leg = LegSwing::descent(&p, APEX.z, 0.0, u, 0.0);
        let mut y0 = State::<4>::zeros();
        y0[1] = APEX.z;
        y0[2] = APEX.xd;
        let flight = Flight::new(&p, Phase::Descent, leg, H_D, 0.0).on_branch_at(0.0, &y0);
        bench(
            "rhs_chain (1000 evaluations; µs = ns each)",
            1,
            budget,
            || {
                let (mut t, mut y) = (0.0, y0);
                let mut dy = State::<4>::zeros();
                for _ in 0..1000 {
                    flight.rhs(t, black_box(&y), &mut dy);
                    y += dy * 1e-4;
                    t += 1e-4;
                }
                black_box(y);
            },
        );
    }
    if run("tick") {
        // One tick of the embedded controller, over the measurements of a
        // recorded 10 s run (all phases, every transition, apex look-ups).
        let params = pogox();
        let gains = shipped_table();
        let ms = recorded_measurements(TARGET);
        let mut ctl = Controller::new(params.controller(), gains.gains(), 0.0).unwrap();
        let mut k = 0;
        bench("controller_tick", 2000, budget, || {
            black_box(ctl.tick(black_box(&ms[k])));
            k = (k + 1) % ms.len();
        });
        bench("sim_10s (planar, 200 Hz)", 1, budget, || {
            let sc = Scenario::new(10.0, TARGET);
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
                let params = pogox();
                let job = Job {
                    params: &params,
                    plant: PlantKind::Slip,
                    grid: &grid,
                    shard: Shard::WHOLE,
                    threads,
                    jacobian: JacobianMethod::Fd,
                };
                let mut progress = Progress::start(&job, &out).unwrap();
                assert!(batch::run(&job, &mut progress, None, |_| {}).unwrap());
                black_box(progress.finish(&job, &out).unwrap());
            });
        }
        let _ = std::fs::remove_file(&out);
        let _ = std::fs::remove_file(sidecar_path(&out));
    }
    if run("basin") {
        // Issue #15: a 12 × 9 basin (z0 0.9 … 1.45 m, vx0 −0.5 … 1.5 m/s),
        // 8 s per cell, on 2 threads, towards the nominal target.
        let params = Params::pogox();
        let gains = shipped_table();
        let grid = BasinGrid::new(
            Axis::parse("z0", "0.9:1.45:0.05").unwrap(),
            Axis::parse("vx0", "-0.5:1.5:0.25").unwrap(),
        )
        .unwrap();
        let closed_loop = ClosedLoop {
            params: &params,
            plant: PlantKind::Slip,
            config: params.controller(),
            gains: gains.gains(),
        };
        let job = BasinJob {
            closed_loop,
            target: TARGET,
            grid: &grid,
            threads: 2,
            limits: Limits::of(&params),
        };
        bench("basin_12x9 (8 s a cell, 2 threads)", 1, budget, || {
            black_box(basin::solve(&job).unwrap());
        });
        let steady = push::steady_hop(&closed_loop, TARGET).unwrap();
        let request = PushRequest {
            duration: 0.1,
            phases: vec![0.3],
            direction: Direction::Forward,
        };
        bench("push_limit (one phase)", 1, budget, || {
            black_box(push::limit_at(&closed_loop, TARGET, steady, &request, 0.3).unwrap());
        });
    }
    if run("rigid_table") {
        // The 11 × 13 grid of issue #11 on the rigid plant: the heights the
        // robot hops at (0.9 … 1.4 m) and ±0.6 m/s, on 2 threads.
        let grid = Grid::new(
            Axis::parse("heights", "0.9:1.4:0.05").unwrap(),
            Axis::parse("vels", "-0.6:0.6:0.1").unwrap(),
            false,
        )
        .unwrap();
        let out =
            std::env::temp_dir().join(format!("slipsearch-bench-rigid-{}.csv", std::process::id()));
        bench(
            "table_rigid_143_cells (2 threads)",
            1,
            Duration::from_secs(30),
            || {
                let params = pogox();
                let job = Job {
                    params: &params,
                    plant: PlantKind::Rigid,
                    grid: &grid,
                    shard: Shard::WHOLE,
                    threads: 2,
                    jacobian: JacobianMethod::Fd,
                };
                let mut progress = Progress::start(&job, &out).unwrap();
                assert!(batch::run(&job, &mut progress, None, |_| {}).unwrap());
                let summary = progress.finish(&job, &out).unwrap();
                assert!(summary.failed.is_empty());
                black_box(summary);
            },
        );
        let _ = std::fs::remove_file(&out);
        let _ = std::fs::remove_file(sidecar_path(&out));
    }
}
