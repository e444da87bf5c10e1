//! Robustness maps (issue #15 items 1–3, docs/model.md §14): the basin of
//! the closed loop and the largest recoverable push, on `pogox` towards
//! the paper's hardware target (1.1 m, 0.5 m/s) with the shipped table.
//! The checks of the issue: the target cell recovers within two hops; a
//! basin's cells replayed with `sim --z0 --vx0` agree with it (judged here
//! from `sim`'s own apexes, by the criterion written out again); the
//! paper's push (10 N for 0.1 s, §V-A, Fig. 4 e) is inside the limit at
//! every phase, and 0.5 N above the limit fails where 0.5 N below recovers;
//! results do not depend on the thread count; an interrupted basin resumes
//! to the same file.

use slipsearch::controller::Target;
use slipsearch::params::Params;
use slipsearch::robust::basin::run_cell;
use slipsearch::robust::push::{limit_at, pushed, steady_hop, RESOLUTION};
use slipsearch::robust::{ClosedLoop, Direction, Limits, PushRequest};
use slipsearch::sim::Push;
use slipsearch::solve::plant::PlantKind;

use crate::fixtures::{shipped_table, shipped_table_path, TARGET};
use crate::util::{read_csv, slipsearch, succeeded_json, Scratch};

/// §14's tolerances, written out again for the replays.
const VEL_TOL: f64 = 0.05;
const HEIGHT_TOL: f64 = 0.02;
/// The paper's push (§V-A, Fig. 4 e): 10 N for 0.1 s.
const PAPER_FORCE: f64 = 10.0;
const PAPER_DURATION: f64 = 0.1;

fn with_loop<T>(lateral: bool, f: impl FnOnce(&ClosedLoop<'_>) -> T) -> T {
    let p = Params::pogox();
    let table = shipped_table();
    let mut config = p.controller();
    config.lateral = lateral;
    let closed_loop = ClosedLoop {
        params: &p,
        plant: PlantKind::Slip,
        config,
        gains: table.gains(),
    };
    f(&closed_loop)
}

#[test]
fn the_target_cell_recovers_within_two_hops() {
    with_loop(false, |cl| {
        let limits = Limits::of(cl.params);
        let cell = run_cell(cl, TARGET, &limits, TARGET.h_d, TARGET.v_x).unwrap();
        assert!(cell.recovery.recovered, "{cell:?}");
        assert!(cell.recovery.hops.unwrap() <= 2, "{cell:?}");
        // Eight seconds of hops of about 1.37 s: the start and five apexes.
        assert!(cell.recovery.apexes >= 6, "{cell:?}");
    });
}

/// `(recovered, hops, fell)` of a `sim --json` run from `(z0, vx0)`, by the
/// criterion of §14 applied to its apexes.
fn judged(json: &serde_json::Value, z0: f64, vx0: f64) -> (bool, Option<usize>, bool) {
    let mut listed = vec![(z0, vx0, 0.0)];
    for a in json["apexes"].as_array().unwrap() {
        let f = |k: &str| a[k].as_f64().unwrap();
        listed.push((f("z"), f("vx"), f("vy")));
    }
    let within = |&(z, vx, vy): &(f64, f64, f64)| {
        (vx - TARGET.v_x).hypot(vy) <= VEL_TOL && (z - TARGET.h_d).abs() <= HEIGHT_TOL
    };
    let first = listed.iter().rposition(|a| !within(a)).map_or(0, |i| i + 1);
    let fell = json["fell"].as_bool().unwrap();
    let stroke_ok = json["stroke_ok"].as_bool().unwrap();
    let hops = (!fell && first < listed.len()).then_some(first);
    let recovered = !fell && stroke_ok && listed.len() >= 3 && first <= 2;
    (recovered, hops, fell)
}

#[test]
fn cells_replayed_with_sim_agree_with_the_basin() {
    let dir = Scratch::new("basin-replay");
    let out = dir.join("basin.csv");
    let table = shipped_table_path();
    let table = table.to_str().unwrap();
    let out_s = out.to_str().unwrap();
    let args = [
        "basin",
        "--height",
        "1.1",
        "--vel",
        "0.5",
        "--table",
        table,
        "--z",
        "0.5,1.1,2.2",
        "--vx",
        "-1.5,0.5,2.75",
        "--out",
        out_s,
        "--threads",
        "2",
    ];
    let run = slipsearch(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(&header[..5], ["z0", "vx0", "recovered", "hops", "reason"]);
    assert_eq!(rows.len(), 9);
    let (mut falls, mut recovered) = (0, 0);
    for row in &rows {
        let (z0, vx0) = (&row[0], &row[1]);
        let sim = slipsearch(&[
            "sim",
            "--height",
            "1.1",
            "--vel",
            "0.5",
            "--table",
            table,
            "--z0",
            z0,
            "--vx0",
            vx0,
            "--duration",
            "8",
            "--json",
        ]);
        let json: serde_json::Value = serde_json::from_slice(&sim.stdout).unwrap();
        let (ok, hops, fell) = judged(&json, z0.parse().unwrap(), vx0.parse().unwrap());
        assert_eq!(row[2], ok.to_string(), "{row:?}");
        assert_eq!(
            row[3],
            hops.map_or(String::new(), |h| h.to_string()),
            "{row:?}"
        );
        assert_eq!(row[4].starts_with("fall:"), fell, "{row:?}");
        assert_eq!(row[4].is_empty(), ok, "{row:?}");
        falls += usize::from(fell);
        recovered += usize::from(ok);
    }
    // The grid reaches past the basin on both sides of it.
    assert!(falls >= 1 && (1..9).contains(&recovered), "{rows:?}");
}

#[test]
fn a_basin_is_the_same_on_one_and_two_threads_and_resumes_to_the_same_file() {
    let dir = Scratch::new("basin-threads");
    let table = shipped_table_path();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "basin".to_owned(),
            "--height=1.1".into(),
            "--vel=0.5".into(),
            format!("--table={}", table.display()),
            "--z=0.8:1.4:0.2".into(),
            "--vx=-0.5,1.5".into(),
            format!("--out={}", out.display()),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        (slipsearch(&args), out)
    };
    let (one, a) = run("one.csv", &["--threads=1"]);
    let (two, b) = run("two.csv", &["--threads=2"]);
    assert!(one.status.success() && two.status.success());
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap());
    // Interrupted after one z0 row, then resumed: the same file.
    let (stopped, c) = run("resumed.csv", &["--threads=1", "--interrupt-after=1"]);
    assert_eq!(stopped.status.code(), Some(1));
    assert!(!c.exists());
    let (other, _) = run("resumed.csv", &["--threads=2", "--resume", "--hops=3"]);
    assert_eq!(other.status.code(), Some(2));
    let why = String::from_utf8_lossy(&other.stderr);
    assert!(why.contains("hops"), "{why}");
    let (resumed, c) = run("resumed.csv", &["--threads=2", "--resume"]);
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{said}");
    assert!(said.contains("1 of 4 height rows kept"), "{said}");
    assert_eq!(std::fs::read(&c).unwrap(), bytes);
    assert!(!dir.join("resumed.csv.journal").exists());
}

/// Mirror symmetry: towards 0 m/s the cells `(z0, v)` and `(z0, −v)` are
/// mirrored runs (θn = 0): the same verdict, the last velocity negated.
#[test]
fn the_basin_is_mirror_symmetric_about_zero_velocity() {
    let target = Target { v_x: 0.0, ..TARGET };
    with_loop(false, |cl| {
        let limits = Limits::of(cl.params);
        for z0 in [0.8, 1.6] {
            let a = run_cell(cl, target, &limits, z0, 0.6).unwrap();
            let b = run_cell(cl, target, &limits, z0, -0.6).unwrap();
            assert_eq!(a.recovery.recovered, b.recovery.recovered);
            assert_eq!(a.recovery.hops, b.recovery.hops);
            assert_eq!(a.recovery.reason, b.recovery.reason);
            let (va, vb) = (a.recovery.last.vx, b.recovery.last.vx);
            assert!((va + vb).abs() < 1e-6, "{va} {vb}");
        }
    });
}

#[test]
fn the_papers_push_is_inside_the_limit_at_every_phase() {
    with_loop(false, |cl| {
        let steady = steady_hop(cl, TARGET).unwrap();
        for direction in [Direction::Forward, Direction::Backward] {
            let request = PushRequest {
                duration: PAPER_DURATION,
                phases: (0..10).map(|i| i as f64 / 10.0).collect(),
                direction,
            };
            for &phase in &request.phases {
                let p = limit_at(cl, TARGET, steady, &request, phase).unwrap();
                let f = p.max_force.unwrap();
                assert!(f >= PAPER_FORCE, "{direction:?} at {phase}: {p:?}");
                let fail = p.min_failing.unwrap();
                assert!(fail - f <= RESOLUTION && fail > f, "{p:?}");
            }
        }
    });
}

#[test]
fn half_a_newton_above_the_limit_fails_and_below_recovers() {
    with_loop(false, |cl| {
        let steady = steady_hop(cl, TARGET).unwrap();
        let request = PushRequest {
            duration: PAPER_DURATION,
            phases: vec![0.3, 0.5],
            direction: Direction::Forward,
        };
        for &phase in &request.phases {
            let p = limit_at(cl, TARGET, steady, &request, phase).unwrap();
            let f = p.max_force.unwrap();
            let at = |force: f64| Push {
                force: [force, 0.0],
                start: p.t,
                duration: PAPER_DURATION,
            };
            let above = pushed(cl, TARGET, at(f + 0.5)).unwrap();
            let below = pushed(cl, TARGET, at(f - 0.5)).unwrap();
            assert!(!above.recovered, "{phase}: {p:?} {above:?}");
            assert!(below.recovered, "{phase}: {p:?} {below:?}");
            assert!((p.t - (steady.t_apex + phase * steady.period)).abs() < 1e-12);
        }
    });
}

/// Towards 0 m/s, a push forward and one backward are mirror images: the
/// same limit, to the bisection's resolution.
#[test]
fn forward_and_backward_limits_agree_towards_zero_velocity() {
    let target = Target { v_x: 0.0, ..TARGET };
    with_loop(false, |cl| {
        let steady = steady_hop(cl, target).unwrap();
        let limit = |direction| {
            let request = PushRequest {
                duration: PAPER_DURATION,
                phases: vec![0.25],
                direction,
            };
            limit_at(cl, target, steady, &request, 0.25).unwrap()
        };
        let (f, b) = (limit(Direction::Forward), limit(Direction::Backward));
        let (f, b) = (f.max_force.unwrap(), b.max_force.unwrap());
        assert!((f - b).abs() <= RESOLUTION, "{f} {b}");
    });
}

#[test]
fn push_limit_prints_its_points_the_same_on_one_and_two_threads() {
    let table = shipped_table_path();
    let args = |threads: &'static str| {
        vec![
            "push-limit".to_owned(),
            "--height=1.1".into(),
            "--vel=0.5".into(),
            format!("--table={}", table.display()),
            "--phases=0:0.6:0.3".into(),
            "--push-duration=0.1".into(),
            "--json".into(),
            threads.into(),
        ]
    };
    let one = args("--threads=1");
    let one = succeeded_json(&one.iter().map(String::as_str).collect::<Vec<_>>());
    let two = args("--threads=2");
    let two = succeeded_json(&two.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(one, two);
    let points = one["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    for p in points {
        assert!(p["max_force"].as_f64().unwrap() >= PAPER_FORCE, "{p}");
        assert!(p["reason"].is_string(), "{p}");
        assert!(
            p["t"].as_f64().is_some() && p["phase"].as_f64().is_some(),
            "{p}"
        );
    }
}

#[test]
fn bad_requests_are_refused_with_the_option_named() {
    let cases: [(&[&str], &str); 6] = [
        (
            &[
                "basin",
                "--height",
                "1.1",
                "--z",
                "0.3:1.1:0.1",
                "--vx",
                "0",
                "--out",
                "x.csv",
            ],
            "--z",
        ),
        (
            &[
                "basin",
                "--height",
                "1.1",
                "--z",
                "1.2:1.1:0.1",
                "--vx",
                "0",
                "--out",
                "x.csv",
            ],
            "--z",
        ),
        (
            &["push-limit", "--height", "1.1", "--phases", "0:1:0.5"],
            "--phases",
        ),
        (
            &[
                "push-limit",
                "--height",
                "1.1",
                "--phases",
                "0",
                "--push-duration",
                "0",
            ],
            "--push-duration",
        ),
        (&["sim", "--height", "1.1", "--z0", "0.2"], "--z0"),
        (
            &[
                "viability",
                "--height",
                "1.1",
                "--z",
                "1",
                "--vx",
                "0",
                "--angles",
                "0.5",
            ],
            "--angles",
        ),
    ];
    for (args, named) in cases {
        let out = slipsearch(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let why = String::from_utf8_lossy(&out.stderr);
        assert!(why.contains(named), "{args:?}: {why}");
    }
}

/// The open-loop kernel (item 4) on a small grid towards 1.1 m.
fn small_kernel(angles: Vec<f64>, vx: &str, threads: usize) -> (Vec<bool>, usize) {
    use slipsearch::robust::basin::BasinGrid;
    use slipsearch::robust::viability::{kernel, ViabilityRequest};
    use slipsearch::table::grid::Axis;
    let grid = BasinGrid::new(
        Axis::parse("z", "0.3:1.5:0.1").unwrap(),
        Axis::parse("vx", vx).unwrap(),
    )
    .unwrap();
    let nv = grid.vx0.len();
    let request = ViabilityRequest {
        grid,
        angles,
        h_d: TARGET.h_d,
    };
    (
        kernel(&Params::pogox(), &request, threads).unwrap().viable,
        nv,
    )
}

#[test]
fn the_open_loop_kernel_is_empty_below_the_leg_and_grows_with_the_angles() {
    let u_max = Params::pogox().controller().u_max;
    let all: Vec<f64> = (0..=10).map(|i| u_max * (i as f64 / 5.0 - 1.0)).collect();
    let some: Vec<f64> = all.iter().copied().step_by(2).collect();
    let (big, nv) = small_kernel(all.clone(), "-1:1:0.25", 2);
    let (small, _) = small_kernel(some, "-1:1:0.25", 2);
    // The same kernel on one thread.
    assert_eq!(small_kernel(all, "-1:1:0.25", 1).0, big);
    // Apexes at or below l0 = 0.35 m (rows 0.3) start with the foot in the
    // ground whatever the angle.
    assert!(big[..nv].iter().all(|v| !v));
    // More angles, more ways to stay viable: the kernel can only grow.
    assert!(small.iter().zip(&big).all(|(s, b)| !s || *b));
    let (n_big, n_states) = (big.iter().filter(|&&v| v).count(), big.len());
    assert!(n_big > 0 && n_big < n_states, "{n_big} of {n_states}");
    // Mirror symmetry about xd = 0 (θn = 0, symmetric velocities and angles).
    for row in big.chunks(nv) {
        let mirrored: Vec<bool> = row.iter().rev().copied().collect();
        assert_eq!(row, &mirrored[..]);
    }
}

/// The reasons say what a replay shows: from a low start the thrust sits at
/// `F_max` while every apex up to the last out of tolerance is still low
/// (the energy comes in as fast as the bound allows); from a fast start the
/// touchdown commands saturate at `u_max` after the start's.
#[test]
fn reasons_are_what_the_replays_show() {
    use slipsearch::robust::Reason;
    use slipsearch::sim::{self, Scenario};
    with_loop(false, |cl| {
        let limits = Limits::of(cl.params);
        let replay = |z0: f64, vx0: f64| {
            let mut sc = Scenario::new(8.0, TARGET);
            sc.start_height = z0;
            sc.start_velocity = [vx0, 0.0];
            sim::run(cl.params, cl.config, cl.gains, &sc).unwrap()
        };
        let low = run_cell(cl, TARGET, &limits, 0.4, 0.5).unwrap();
        assert_eq!(
            low.recovery.reason,
            Some(Reason::ThrustSaturated),
            "{low:?}"
        );
        let r = replay(0.4, 0.5);
        assert_eq!(r.thrust_range[1], cl.params.f_max);
        let last_bad = r
            .apexes
            .iter()
            .rposition(|a| (a.z - TARGET.h_d).abs() > HEIGHT_TOL)
            .unwrap();
        assert!(last_bad >= 1, "{:?}", r.apexes);
        for a in &r.apexes[..=last_bad] {
            assert!(a.z < TARGET.h_d - HEIGHT_TOL, "{a:?}");
        }
        let fast = run_cell(cl, TARGET, &limits, 1.4, 2.5).unwrap();
        assert_eq!(
            fast.recovery.reason,
            Some(Reason::LegAngleLimit),
            "{fast:?}"
        );
        let r = replay(1.4, 2.5);
        assert!(
            r.decisions[1..].iter().any(|d| d.saturated),
            "{:?}",
            r.decisions
        );
        assert!(r.decisions.iter().all(|d| d.u[0].abs() <= cl.config.u_max));
    });
}

/// Every start the closed loop recovers from is in the open-loop kernel
/// (issue #15's check: what the deadbeat controller saves, some sequence of
/// touchdown angles within `±u_max` saves too), on a grid about the target
/// that holds both recovered and failed starts.
#[test]
fn the_basin_lies_inside_the_viability_kernel() {
    use slipsearch::robust::basin::BasinGrid;
    use slipsearch::robust::viability::{kernel, ViabilityRequest};
    use slipsearch::table::grid::Axis;
    let (z, vx) = ("0.9:1.4:0.1", "-0.5:1.5:0.5");
    let u_max = Params::pogox().controller().u_max;
    let request = ViabilityRequest {
        grid: BasinGrid::new(Axis::parse("z", z).unwrap(), Axis::parse("vx", vx).unwrap()).unwrap(),
        angles: (0..=10).map(|i| u_max * (i as f64 / 5.0 - 1.0)).collect(),
        h_d: TARGET.h_d,
    };
    let viable = kernel(&Params::pogox(), &request, 2).unwrap().viable;
    let mut recovered = 0;
    let mut failed = 0;
    with_loop(false, |cl| {
        let limits = Limits::of(cl.params);
        let g = &request.grid;
        for (i, &z0) in g.z0.values.iter().enumerate() {
            for (j, &vx0) in g.vx0.values.iter().enumerate() {
                let cell = run_cell(cl, TARGET, &limits, z0, vx0).unwrap();
                if cell.recovery.recovered {
                    recovered += 1;
                    assert!(
                        viable[i * g.vx0.len() + j],
                        "({z0}, {vx0}) recovers but is not viable"
                    );
                } else {
                    failed += 1;
                }
            }
        }
    });
    assert!(
        recovered > 0 && failed > 0,
        "{recovered} recovered, {failed} not"
    );
}
