//! The exact S2S Jacobians (docs/model.md §7, issue #13): against central
//! differences over a grid of pogox orbits, against themselves at a tighter
//! tolerance, against the conservative SLIP's energy invariant, and the
//! touchdown's saltation against ballistic flight worked by hand.

use crate::fixtures::{command_line, solve_orbit};
use crate::util::{read_csv, slipsearch, Scratch};
use slipsearch::analysis::canonical::{CanonicalSlip, ScanOptions};
use slipsearch::controller::swing::Swing;
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use slipsearch::solve::fd::FdSteps;
use slipsearch::solve::orbit::{Orbit, OrbitRequest};
use slipsearch::solve::s2s::{self, JacobianMethod, S2s};

/// The issue's agreement of exact and FD gains: central differences at the
/// default step 2e-4 are right to ~1e-6 relative in A and B (the FD step
/// halving test), so 1e-5 holds with margin.
const FD_GAIN_TOL: f64 = 1e-5;

/// `∂z'/∂(z, xd, u)` are ≈ 1e-5 by design of the energy controller; their
/// central differences sit on the map's noise in `z'` (~1e-9 m) over the
/// step 2e-4: about 5e-6 absolute. Twice that, with margin.
const FD_HEIGHT_ROW_TOL: f64 = 2e-5;

/// Default tolerance against `rtol = 1e-12`: the issue's 1e-8 relative, for
/// the entries of order one (A, B, K, ∂xd'/∂z); the `z'` row is of order
/// 1e-5, so there 1e-8 is absolute (its own units).
const TOL_INDEPENDENT: f64 = 1e-8;

fn orbit(map: &mut PoincareMap, h_d: f64, v_d: f64) -> Orbit {
    let o = solve_orbit(map, OrbitRequest { h_d, v_d }).expect("the orbit solves");
    assert!(o.converged, "{h_d} m / {v_d} m/s");
    o
}

fn tight() -> Params {
    Params {
        rtol: 1e-12,
        atol: 1e-14,
        ..Params::pogox()
    }
}

/// The grid of pogox orbits the checks run on (m, m/s).
const GRID: [(f64, f64); 8] = [
    (1.05, -0.5),
    (1.05, 0.3),
    (1.1, 0.0),
    (1.1, 0.5),
    (1.1, 1.0),
    (1.2, -0.8),
    (1.2, 0.5),
    (1.3, 1.2),
];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn exact_agrees_with_central_differences_over_a_grid() {
    let mut map = PoincareMap::new(Params::pogox());
    for (h, v) in GRID {
        let o = orbit(&mut map, h, v);
        let fd = s2s::linearize(&mut map, &o, FdSteps::default()).expect("fd");
        let ex = s2s::linearize_exact(&mut map, &o).expect("exact");
        assert_eq!(
            (fd.method, ex.method),
            (JacobianMethod::Fd, JacobianMethod::Exact)
        );
        for (name, e, f) in [("A", ex.a, fd.a), ("B", ex.b, fd.b), ("K", ex.k, fd.k)] {
            assert!(rel(e, f) < FD_GAIN_TOL, "{h}/{v}: {name} {e} vs {f}");
        }
        // The z column: see the next test.
        for (e, f) in [(ex.j[0][1], fd.j[0][1]), (ex.bz, fd.bz)] {
            assert!(
                (e - f).abs() < FD_HEIGHT_ROW_TOL,
                "{h}/{v}: z' row {e} vs {f}"
            );
        }
        // The exact next apex is the map's own to the tolerance.
        let next = map.next_apex(o.apex(), o.u_star, h).expect("map");
        let sens = map.step_sensitivity(o.apex(), o.u_star, h).expect("exact");
        assert!((sens.next.z - next.z_next).abs() < 1e-8);
        assert!((sens.next.xd - next.v_next).abs() < 1e-8);
    }
}

/// `∂xd'/∂z` has a kink where the apex energy meets `E_d` (`z = h_d`: the
/// QP thrust leaves `F_min` at once above it, stays there below it), and
/// the orbits sit a fraction of a millimetre from it; the default FD step
/// straddles it (13 % off at 1.05 m / −0.3 m/s). One-sided differences on
/// the side away from `h_d` at `rtol = 1e-13`, steps 1e-5 and 5e-6
/// Richardson-extrapolated (the plain one-sided truncation `½ h f''` with
/// `|f''| ≈ 340` is 2e-3), agree with the exact derivative to 1e-5 in
/// `∂xd'/∂z` and 1e-6 in `∂z'/∂z` (the `O(h²)` remainder and the rounding
/// ~1e-12/5e-6 both below).
#[test]
fn exact_matches_one_sided_differences_at_the_energy_kink() {
    let mut map = PoincareMap::new(Params::pogox());
    let mut fine = PoincareMap::new(Params {
        rtol: 1e-13,
        atol: 1e-15,
        ..Params::pogox()
    });
    for (h, v) in [(1.05, -0.3), (1.1, 0.5), (1.2, 1.0)] {
        let o = orbit(&mut map, h, v);
        let ex = s2s::linearize_exact(&mut map, &o).expect("exact");
        let step = 1e-5 * (o.z_star - h).signum();
        let mut next = |z: f64| {
            let r = fine.next_apex(Apex { z, xd: v }, o.u_star, h).expect("map");
            [r.z_next, r.v_next]
        };
        let (a, m, b) = (
            next(o.z_star + step),
            next(o.z_star + 0.5 * step),
            next(o.z_star),
        );
        for (row, tol) in [(0, 1e-6), (1, 1e-5)] {
            // Richardson: 2 D(h/2) − D(h) cancels the O(h) term.
            let one_sided = 2.0 * (m[row] - b[row]) / (0.5 * step) - (a[row] - b[row]) / step;
            assert!(
                (ex.j[row][0] - one_sided).abs() < tol,
                "{h}/{v} row {row}: {} vs {one_sided}",
                ex.j[row][0]
            );
        }
    }
}

#[test]
fn exact_is_independent_of_the_tolerance() {
    let mut map = PoincareMap::new(Params::pogox());
    let mut tight = PoincareMap::new(tight());
    for (h, v) in GRID {
        let o = orbit(&mut map, h, v);
        let a = s2s::linearize_exact(&mut map, &o).expect("exact");
        let b = s2s::linearize_exact(&mut tight, &o).expect("exact, tight");
        let flat = |s: &S2s| [s.a, s.b, s.k, s.j[1][0], s.j[0][0], s.j[0][1], s.bz];
        for (i, (x, y)) in flat(&a).into_iter().zip(flat(&b)).enumerate() {
            let scale = if i < 4 { y.abs() } else { 1.0 };
            assert!(
                (x - y).abs() <= TOL_INDEPENDENT * scale,
                "{h}/{v} entry {i}: {x} vs {y}"
            );
        }
    }
}

/// The canonical conservative SLIP (Seyfarth et al. 2003, α0 = 68°) at its
/// stable fixed point: energy `E = m g z + ½ m xd²` is conserved from apex
/// to apex, so `∇E J = ∇E` (eigenvalue 1, left eigenvector ∇E), and the
/// other eigenvalue is the slope of the 1-D return map at fixed energy:
/// `det J = λ₂`, `tr J = 1 + λ₂`.
#[test]
fn conservative_monodromy_has_a_unit_multiplier() {
    let mut slip = CanonicalSlip::seyfarth_2003().expect("preset");
    let alpha = 68f64.to_radians();
    let scan = slip
        .fixed_points(alpha, &ScanOptions::default())
        .expect("scan");
    let fp = *scan.stable().expect("a stable fixed point");
    let p = *slip.params();
    let mut map = PoincareMap::new(p);
    let apex = Apex {
        z: fp.y,
        xd: fp.speed,
    };
    let sens = map
        .step_sensitivity(apex, core::f64::consts::FRAC_PI_2 - alpha, fp.y)
        .expect("exact");
    let j = [[sens.dz[0], sens.dz[1]], [sens.dxd[0], sens.dxd[1]]];
    let grad = [p.m * p.g, p.m * fp.speed];
    for c in 0..2 {
        let left = grad[0] * j[0][c] + grad[1] * j[1][c];
        assert!(
            rel(left, grad[c]) < 1e-8,
            "column {c}: {left} vs {}",
            grad[c]
        );
    }
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let tr = j[0][0] + j[1][1];
    assert!((tr - 1.0 - det).abs() < 1e-8, "tr {tr}, det {det}");
    // The scan's slope is a Richardson-extrapolated central difference
    // (and matches an independent RK4 integration to 1e-6,
    // tests/integration/seyfarth.rs).
    assert!(
        (det - fp.slope).abs() < 1e-6,
        "det {det} vs slope {}",
        fp.slope
    );
}

/// Ballistic flight with the leg held at `u` and no thrust
/// (`F_min = F_max = 0`), damper on, worked by hand:
///
/// ```text
/// t_td = sqrt(2 (z0 − l0 cos u)/g),  x = xd0 t,  z = z0 − ½ g t²,  zd = −g t
/// ∂t_td/∂(z0, xd0, u) = (1, 0, l0 sin u)/(g t_td)
/// d(x, z, xd, zd)_td/dp = [[xd0/(g t), t, xd0 l0 sin u/(g t)], [0, 0, −l0 sin u],
///                          [0, 1, 0], [−1/t, 0, −l0 sin u/t]]
/// x_f = x_td + l0 sin u,   Φ⁺ = d y_td/dp − f⁺ τ_p
/// f⁺ = (xd0, −g t, −d ld e_x/m, −d ld e_z/m − g),  e = (−sin u, cos u),  ld = e · v
/// ```
#[test]
fn touchdown_saltation_matches_ballistic_flight_by_hand() {
    let p = Params {
        swing: Swing::Hold,
        f_min: 0.0,
        f_max: 0.0,
        ..Params::pogox()
    };
    let (z0, xd0, u) = (1.1, 0.7, 0.12);
    let mut map = PoincareMap::new(p);
    let td = map
        .touchdown_sensitivity(Apex { z: z0, xd: xd0 }, u, 1.1)
        .expect("descent");
    let (g, l0) = (p.g, p.l0);
    let (su, cu) = u.sin_cos();
    let t = (2.0 * (z0 - l0 * cu) / g).sqrt();
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() < 1e-9 * b.abs().max(1.0),
            "{what}: {a} vs {b}"
        );
    };
    close(td.t, t, "t_td");
    let tau = [1.0 / (g * t), 0.0, l0 * su / (g * t)];
    let dy = [
        [xd0 / (g * t), t, xd0 * l0 * su / (g * t)],
        [0.0, 0.0, -l0 * su],
        [0.0, 1.0, 0.0],
        [-1.0 / t, 0.0, -l0 * su / t],
    ];
    let e = [-su, cu];
    let ld = e[0] * xd0 + e[1] * (-g * t);
    let f_plus = [
        xd0,
        -g * t,
        -p.d * ld * e[0] / p.m,
        -p.d * ld * e[1] / p.m - g,
    ];
    for j in 0..3 {
        close(td.dt[j], tau[j], "τ");
        for i in 0..4 {
            close(td.dy[i][j], dy[i][j], "dy_td/dp");
            close(td.phi_after[i][j], dy[i][j] - f_plus[i] * tau[j], "Φ⁺");
        }
        let foot_p = dy[0][j] + if j == 2 { l0 * cu } else { 0.0 };
        close(td.foot_p[j], foot_p, "∂x_f/∂p");
    }
    close(td.foot, xd0 * t + l0 * su, "x_f");
}

/// `orbit --jacobian exact`: the JSON names the method and its gains agree
/// with the default FD run's to the issue's 1e-5; the text names it on the
/// S2S line (the FD text does not change); the rigid plant is refused.
#[test]
fn orbit_command_line() {
    let run = |extra: &[&str]| slipsearch(&command_line("orbit", extra));
    let json = |o: &std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).expect("JSON")
    };
    let fd = json(&run(&["--json"]));
    let ex = json(&run(&["--json", "--jacobian", "exact"]));
    assert_eq!(
        (fd["jacobian"].as_str(), ex["jacobian"].as_str()),
        (Some("fd"), Some("exact"))
    );
    for key in ["A", "B", "K"] {
        let (e, f) = (ex[key].as_f64().unwrap(), fd[key].as_f64().unwrap());
        assert!(rel(e, f) < FD_GAIN_TOL, "{key}: {e} vs {f}");
    }
    let text = |o: std::process::Output| String::from_utf8(o.stdout).unwrap();
    assert!(text(run(&["--jacobian", "exact"])).contains("\n  S2S exact        A   = 1.99404\n"));
    assert!(text(run(&[])).contains("\n  S2S              A   = 1.99404\n"));
    let o = run(&["--plant", "rigid", "--jacobian", "exact"]);
    assert_eq!(o.status.code(), Some(2));
    let why = String::from_utf8_lossy(&o.stderr);
    assert!(
        why.contains("no exact Jacobian: use --jacobian fd"),
        "{why}"
    );
    assert!(o.stdout.is_empty());
}

/// `table --jacobian exact`: the sidecar records the method, the gains
/// agree with an FD table's to 1e-5, and an interrupted exact run cannot
/// be resumed as an FD one.
#[test]
fn table_command_line() {
    let dir = Scratch::new("jacobian-table");
    let grid = [
        "--heights",
        "1.0:1.2:0.1",
        "--vels",
        "0:0.6:0.3",
        "--threads",
        "1",
    ];
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut all = vec!["table", "--out", out.to_str().unwrap()];
        all.extend_from_slice(&grid);
        all.extend_from_slice(extra);
        slipsearch(&all)
    };
    let (fd, ex) = (dir.join("fd.csv"), dir.join("exact.csv"));
    assert!(run(&fd, &[]).status.success());
    assert!(run(&ex, &["--jacobian", "exact"]).status.success());
    let method = |csv: &std::path::Path| -> serde_json::Value {
        let text = std::fs::read_to_string(csv.with_extension("json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["jacobian"].clone()
    };
    assert_eq!((method(&fd), method(&ex)), ("fd".into(), "exact".into()));
    let (head, rows_fd) = read_csv(&fd);
    let (_, rows_ex) = read_csv(&ex);
    assert_eq!(rows_fd.len(), 9);
    for name in ["A", "B", "K"] {
        let c = head.iter().position(|h| h == name).unwrap();
        for (a, b) in rows_ex.iter().zip(&rows_fd) {
            let (e, f): (f64, f64) = (a[c].parse().unwrap(), b[c].parse().unwrap());
            assert!(rel(e, f) < FD_GAIN_TOL, "{name}: {e} vs {f}");
        }
    }
    let out = dir.join("t.csv");
    assert_eq!(
        run(&out, &["--jacobian", "exact", "--interrupt-after", "1"])
            .status
            .code(),
        Some(1)
    );
    let o = run(&out, &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    let why = String::from_utf8_lossy(&o.stderr);
    assert!(
        why.contains("differs from this one in its Jacobian method; start anew"),
        "{why}"
    );
    assert!(run(&out, &["--resume", "--jacobian", "exact"])
        .status
        .success());
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&ex).unwrap());
    // Shares by two methods do not merge.
    let (s1, s2) = (dir.join("s1.csv"), dir.join("s2.csv"));
    assert!(run(&s1, &["--shard", "1/2"]).status.success());
    assert!(run(&s2, &["--shard", "2/2", "--jacobian", "exact"])
        .status
        .success());
    let merged = dir.join("m.csv");
    let o = slipsearch(&[
        "merge",
        s1.to_str().unwrap(),
        s2.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let why = String::from_utf8_lossy(&o.stderr);
    assert!(why.contains("has gains by the \"exact\" Jacobian"), "{why}");
    assert!(!merged.exists());
}

/// The other swings: the leg held in flight (with thrust and damper, not
/// conservative), and a linear Bézier swing `[0, 1]`, whose slope does not
/// vanish at its ends (so the swing's start time and duration carry
/// sensitivity into `θ̇` right up to the swing's end): exact and FD agree as
/// on the default swing.
#[test]
fn other_swings_agree_with_central_differences() {
    let linear = Params::resolve(None, &["bezier=[0.0, 1.0]".to_owned()]).expect("linear swing");
    let held = Params {
        swing: Swing::Hold,
        ..Params::pogox()
    };
    for p in [held, linear] {
        let mut map = PoincareMap::new(p);
        for (h, v) in [(1.1, 0.5), (1.2, -0.4)] {
            let o = orbit(&mut map, h, v);
            let fd = s2s::linearize(&mut map, &o, FdSteps::default()).expect("fd");
            let ex = s2s::linearize_exact(&mut map, &o).expect("exact");
            for (name, e, f) in [("A", ex.a, fd.a), ("B", ex.b, fd.b), ("K", ex.k, fd.k)] {
                assert!(
                    rel(e, f) < FD_GAIN_TOL,
                    "{:?} {h}/{v}: {name} {e} vs {f}",
                    p.swing
                );
            }
            for (e, f) in [(ex.j[0][1], fd.j[0][1]), (ex.bz, fd.bz)] {
                assert!(
                    (e - f).abs() < FD_HEIGHT_ROW_TOL,
                    "{h}/{v}: z' row {e} vs {f}"
                );
            }
        }
    }
}

/// At the low, fast corner of the 21 × 31 table of `README` (0.55 m /
/// −1.3 m/s) FD at the default tolerance used to be the one off: 1.2e-5
/// from the exact `A` while the held thrust branches integrated the clamp
/// (a kinked step in every flight). With each step on one smooth branch
/// FD agrees with FD at `rtol = 1e-12` to 1e-9 there, and the exact
/// gains to 1e-6 (measured: `A` 4.6e-9, `K` 7.1e-7 exact; 3.7e-10,
/// 6.4e-10 FD: the exact `K` is off by as much as before the change).
#[test]
fn at_the_fast_corner_exact_and_fd_match_tight_fd() {
    let mut map = PoincareMap::new(Params::pogox());
    let o = orbit(&mut map, 0.55, -1.3);
    let ex = s2s::linearize_exact(&mut map, &o).expect("exact");
    let fd = s2s::linearize(&mut map, &o, FdSteps::default()).expect("fd");
    let mut tight_map = PoincareMap::new(tight());
    let tight_fd = s2s::linearize(&mut tight_map, &o, FdSteps::default()).expect("fd, tight");
    for (name, e, t, f) in [("A", ex.a, tight_fd.a, fd.a), ("K", ex.k, tight_fd.k, fd.k)] {
        println!("{name}: exact {:.1e}, FD {:.1e}", rel(e, t), rel(f, t));
        assert!(rel(e, t) < 1e-6, "{name}: exact {e} vs tight FD {t}");
        assert!(rel(f, t) < 1e-8, "{name}: FD {f} vs tight FD {t}");
    }
}
