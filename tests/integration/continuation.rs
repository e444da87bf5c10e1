//! Continuation of periodic orbits (issue 13 part 2, docs/model.md §13):
//! the canonical SLIP's events against the independent band scan, the fold
//! turned onto the unstable branch, events located where their test
//! functions vanish (checked by direct map evaluations), a k-branch point
//! against `slipsearch orbit`, the mirror symmetry of the v_d branches,
//! and bad input.

use crate::util::{slipsearch, succeeded_json};
use slipsearch::analysis::canonical::{
    BandOptions, CanonicalBranch, CanonicalSlip, EdgeKind, ScanOptions,
};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::model::trajectory;
use slipsearch::params::Params;
use slipsearch::solve::continuation::orbit_branch::OrbitBranch;
use slipsearch::solve::continuation::{
    continue_branch, Continuation, ContinuationParam, EventKind, FlightPhase, Settings, Stop,
};
use slipsearch::solve::orbit::{self, Guess, OrbitRequest, SolverSettings};
use slipsearch::solve::s2s;

/// The band scan bisects each edge to a bracket of 1e-4° and reports its
/// midpoint, so an exact edge lies within 0.5e-4° of it; the branch's
/// events are bracketed to 1e-10°, so 1e-4° is the scan's own width.
const BAND_TOL_DEG: f64 = 1e-4;

/// A slope by a central difference of step 1e-4 m: truncation
/// h² |P'''| / 6 ≈ 5e-6 at |P'''| ≈ 3e3 m⁻² (the bend just above the
/// touchdown height), rounding ~1e-10/1e-4 = 1e-6; 1e-4 covers both.
const SLOPE_TOL: f64 = 1e-4;

/// The independent RK4 cross-check of tests/integration/seyfarth.rs at
/// 68°: y* = 0.9402671 m, P' = −0.1613076, each to 1e-6.
const Y_68: f64 = 0.940_267_1;
const SLOPE_68: f64 = -0.161_307_6;
const CROSS_TOL: f64 = 1e-6;

fn canonical(from: f64, to: f64) -> Continuation {
    canonical_scaled(from, to, 1.0)
}

/// The branch with the difference steps scaled by `factor`.
fn canonical_scaled(from: f64, to: f64, factor: f64) -> Continuation {
    let slip = CanonicalSlip::seyfarth_2003().expect("preset");
    let mut b = CanonicalBranch::new(slip).with_steps_scaled(factor);
    let y0 = b.start(from).expect("scan").expect("a fixed point");
    continue_branch(&mut b, &[y0], from, to, &Settings::default(), |_| {}).expect("branch")
}

fn events(c: &Continuation, kind: EventKind) -> Vec<f64> {
    c.events
        .iter()
        .filter(|e| e.kind == kind)
        .map(|e| e.param)
        .collect()
}

/// `P'(y)` at `alpha_deg` by a plain central difference, independent of
/// the branch's Richardson slope.
fn slope(slip: &mut CanonicalSlip, y: f64, alpha_deg: f64) -> f64 {
    let h = 1e-4;
    let a = alpha_deg.to_radians();
    let p = slip.return_map(y + h, a).expect("map");
    let m = slip.return_map(y - h, a).expect("map");
    (p - m) / (2.0 * h)
}

/// Started at 68°, the branch finds the saddle-node below (where the
/// fixed points are born: a fold of the branch with P' = +1) and the
/// period doubling above (P' = −1), at the edges the band scan of
/// `examples/seyfarth_window.rs` locates by bisection (66.306°, 68.854°).
#[test]
fn canonical_events_agree_with_the_band_scan() {
    let down = canonical(68.0, 60.0);
    let up = canonical(68.0, 72.0);
    // The first point is the independently computed fixed point at 68°.
    let first = &down.points[0].info;
    assert!((first.z_star - Y_68).abs() < CROSS_TOL, "{}", first.z_star);
    assert!((first.eigenvalues[0].re - SLOPE_68).abs() < CROSS_TOL);
    let band = CanonicalSlip::seyfarth_2003()
        .unwrap()
        .stable_band(&BandOptions::default())
        .expect("band");
    assert_eq!(band.lo.kind, EdgeKind::SaddleNode);
    assert_eq!(band.hi.kind, EdgeKind::PeriodDoubling);
    let fold = events(&down, EventKind::Fold);
    let sn = events(&down, EventKind::SaddleNode);
    let pd = events(&up, EventKind::PeriodDoubling);
    assert_eq!(
        (fold.len(), sn.len(), pd.len()),
        (1, 1, 1),
        "{:?}",
        down.events
    );
    assert!(
        (fold[0] - band.lo.deg).abs() < BAND_TOL_DEG,
        "{} vs {}",
        fold[0],
        band.lo.deg
    );
    assert!(
        (pd[0] - band.hi.deg).abs() < BAND_TOL_DEG,
        "{} vs {}",
        pd[0],
        band.hi.deg
    );
    // In one dimension the fold is the saddle-node (∂F/∂y = P' − 1).
    assert!((fold[0] - sn[0]).abs() < 1e-8);
    // Going up, the fixed point is lost where it reaches the touchdown
    // height; going down, the branch returns to 68° on the other side.
    assert!(matches!(up.stop, Stop::OrbitLost { .. }), "{}", up.stop);
    assert!(matches!(down.stop, Stop::TurnedBack { param, .. } if param == 68.0));
    // Asked to, the branch ends at the fold, with the same location.
    let out = slipsearch(&[
        "continue",
        "--model",
        "seyfarth2003",
        "--param",
        "attack_deg",
        "--from",
        "68",
        "--to",
        "60",
        "--stop-at-fold",
        "--jacobian",
        "fd",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stop"]["reason"], "fold");
    assert!((v["stop"]["param"].as_f64().unwrap() - fold[0]).abs() < 1e-12);
}

/// Halving the difference steps moves the canonical events by less than
/// 1e-5° (measured: 1.4e-6° for the period doubling, whose slope is
/// taken just above the touchdown height, where the map bends sharply;
/// the rounding part of the Richardson slope, ~3 rtol y / h, doubles):
/// the events are good to five decimals of a degree, far inside the
/// band scan's 1e-4°.
#[test]
fn halving_the_difference_steps_leaves_the_canonical_events() {
    for (from, to, kind) in [
        (68.0, 60.0, EventKind::Fold),
        (68.0, 60.0, EventKind::SaddleNode),
        (68.0, 72.0, EventKind::PeriodDoubling),
    ] {
        let a = events(&canonical_scaled(from, to, 1.0), kind);
        let b = events(&canonical_scaled(from, to, 0.5), kind);
        assert_eq!(a.len(), 1);
        assert_eq!(b.len(), 1);
        assert!((a[0] - b[0]).abs() < 1e-5, "{kind:?}: {} vs {}", a[0], b[0]);
    }
}

/// After the fold the branch is the unstable fixed point (P' > 1), each
/// point a fixed point of the map, and at 68° it is one of the fixed
/// points the independent grid scan finds there, with the same slope.
#[test]
fn canonical_fold_turns_onto_the_unstable_branch() {
    let c = canonical(68.0, 60.0);
    let mut slip = CanonicalSlip::seyfarth_2003().unwrap();
    let n = c.points.len();
    let turn = c
        .points
        .iter()
        .position(|p| p.tangent[1] > 0.0)
        .expect("the branch turns");
    assert!(turn > 2 && turn < n - 2);
    for p in &c.points[turn + 1..] {
        let (y, a) = (p.y[0], p.y[1]);
        let next = slip.return_map(y, a.to_radians()).expect("map");
        assert!((next - y).abs() < 1e-9, "not a fixed point at {a}");
        let s = slope(&mut slip, y, a);
        assert!(s > 1.0, "slope {s} at {a}° after the fold");
        assert!((s - p.info.eigenvalues[0].re).abs() < SLOPE_TOL);
        assert!(!p.info.stable);
    }
    let last = &c.points[n - 1];
    assert_eq!(last.y[1], 68.0);
    let scan = slip
        .fixed_points(68f64.to_radians(), &ScanOptions::default())
        .unwrap();
    let upper = scan
        .points
        .iter()
        .find(|f| (f.y - last.y[0]).abs() < 1e-8)
        .expect("the scan finds the unstable fixed point");
    assert!((upper.slope - last.info.eigenvalues[0].re).abs() < SLOPE_TOL);
}

/// Each located event is bracketed to 1e-10 (relative above 1) in the
/// parameter, and its test function vanishes there by a direct
/// computation: the canonical slope is ±1; on the PogoX k-branch the peak
/// compression of a full map step is s_max, the ascent at F_max for 99 %
/// of its duration (counted on a 10 µs sample grid), and |A + B K₀| = 1 by
/// an independent orbit solve and linearisation at that k.
#[test]
fn events_are_located_where_their_tests_vanish() {
    let mut slip = CanonicalSlip::seyfarth_2003().unwrap();
    for c in [canonical(68.0, 60.0), canonical(68.0, 72.0)] {
        for e in c.events.iter().filter(|e| e.kind != EventKind::End) {
            assert!(e.located && e.bracket <= 1e-10 * e.param.abs(), "{e:?}");
            let s = slope(&mut slip, e.point.z_star, e.param);
            let target = if e.kind == EventKind::PeriodDoubling {
                -1.0
            } else {
                1.0
            };
            assert!((s - target).abs() < SLOPE_TOL, "{:?}: slope {s}", e.kind);
        }
    }
    // PogoX at 1.1 m, 0.5 m/s, k from the preset down to 500 N/m.
    let p = Params::pogox();
    let req = OrbitRequest { h_d: 1.1, v_d: 0.5 };
    let mut map = PoincareMap::new(p);
    let start = orbit::solve(
        &mut map,
        req,
        Guess::NeutralPoint,
        &SolverSettings::default(),
    )
    .unwrap();
    let lin0 = s2s::linearize(&mut map, &start, SolverSettings::default().fd).unwrap();
    let mut b = OrbitBranch::new(p, ContinuationParam::Key("k"), req);
    let c = continue_branch(
        &mut b,
        &[start.z_star, start.u_star],
        p.k,
        500.0,
        &Settings::default(),
        |_| {},
    )
    .unwrap();
    let mut seen = Vec::new();
    let mut frozen_checked = 0;
    for e in c.events.iter().filter(|e| e.kind != EventKind::End) {
        assert!(e.bracket <= 1e-10 * e.param.abs().max(1.0), "{e:?}");
        let q = Params { k: e.param, ..p };
        let mut m = PoincareMap::new(q);
        let apex = Apex {
            z: e.point.z_star,
            xd: req.v_d,
        };
        let (step, samples) =
            trajectory::sample_step(&mut m, apex, e.point.u_star, req.h_d, 1e-5).unwrap();
        assert!((step.z_next - apex.z).abs() < 1e-9 && (step.v_next - req.v_d).abs() < 1e-9);
        match e.kind {
            EventKind::StrokeLimit => {
                assert!(
                    (step.max_compression - p.s_max).abs() < 1e-9,
                    "{}",
                    step.max_compression
                )
            }
            EventKind::Saturation {
                phase: FlightPhase::Ascent,
            } => {
                let ascent: Vec<_> = samples
                    .iter()
                    .filter(|s| s.t > step.t_descent + step.t_stance)
                    .collect();
                let at_max = ascent.iter().filter(|s| s.thrust >= q.f_max).count();
                let frac = at_max as f64 / ascent.len() as f64;
                // One sample in 10 µs of a ~1.2 s ascent: 1e-5 resolution.
                assert!((frac - 0.99).abs() < 1e-4, "{frac} {e:?} {}", ascent.len());
            }
            EventKind::FrozenGain => {
                let o = orbit::solve(
                    &mut m,
                    req,
                    Guess::At {
                        z: apex.z,
                        u: e.point.u_star,
                    },
                    &SolverSettings::default(),
                )
                .unwrap();
                let lin = s2s::linearize(&mut m, &o, SolverSettings::default().fd).unwrap();
                assert!((o.z_star - e.point.z_star).abs() < 1e-8, "the same orbit");
                let mu = lin.a + lin.b * lin0.k;
                assert!((mu.abs() - 1.0).abs() < 1e-6, "{mu}");
                frozen_checked += 1;
            }
            _ => {}
        }
        seen.push(e.kind);
    }
    for kind in [
        EventKind::StrokeLimit,
        EventKind::Saturation {
            phase: FlightPhase::Ascent,
        },
        EventKind::FrozenGain,
        EventKind::Fold,
    ] {
        assert!(seen.contains(&kind), "no {kind:?} in {seen:?}");
    }
    assert!(frozen_checked >= 1);
}

/// A point of a k-branch is the orbit `slipsearch orbit --set k=…` finds
/// at the same k, to 1e-8 in u*.
#[test]
fn a_k_branch_point_is_the_orbit_at_that_k() {
    let branch = succeeded_json(&[
        "continue", "--param", "k", "--from", "4848.5", "--to", "3000", "--height", "1.1", "--vel",
        "0.5", "--json",
    ]);
    let points = branch["points"].as_array().unwrap();
    assert!(points.len() > 5);
    assert_eq!(branch["stop"]["reason"], "reached_end");
    for p in [&points[points.len() / 2], &points[points.len() - 1]] {
        let k = p["param"].as_f64().unwrap();
        let o = succeeded_json(&[
            "orbit",
            "--set",
            &format!("k={k:?}"),
            "--height",
            "1.1",
            "--vel",
            "0.5",
            "--json",
        ]);
        let (u, uo) = (p["u_star"].as_f64().unwrap(), o["u_star"].as_f64().unwrap());
        let (z, zo) = (p["z_star"].as_f64().unwrap(), o["z_star"].as_f64().unwrap());
        assert!((u - uo).abs() < 1e-8, "k = {k}: {u} vs {uo}");
        assert!((z - zo).abs() < 1e-8, "k = {k}: {z} vs {zo}");
        let (a, ao) = (p["A"].as_f64().unwrap(), o["A"].as_f64().unwrap());
        assert!((a - ao).abs() < 1e-6, "A {a} vs {ao}");
    }
}

/// The map is mirror-symmetric (x → −x): the branch in v_d from 0 to
/// −0.8 m/s is the branch to +0.8 m/s with u* and v_d negated and z*, A,
/// B, K unchanged.
#[test]
fn v_d_branches_are_mirror_images() {
    let run = |to: &str| {
        succeeded_json(&[
            "continue", "--param", "v_d", "--from", "0", "--to", to, "--height", "1.1", "--json",
        ])
    };
    let (plus, minus) = (run("0.8"), run("-0.8"));
    let (pp, pm) = (
        plus["points"].as_array().unwrap(),
        minus["points"].as_array().unwrap(),
    );
    assert_eq!(pp.len(), pm.len());
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    for (a, b) in pp.iter().zip(pm) {
        assert!((f(a, "param") + f(b, "param")).abs() < 1e-9);
        assert!((f(a, "u_star") + f(b, "u_star")).abs() < 1e-9);
        assert!((f(a, "z_star") - f(b, "z_star")).abs() < 1e-9);
        for k in ["A", "B", "K"] {
            assert!(
                (f(a, k) - f(b, k)).abs() < 1e-6 * f(a, k).abs().max(1.0),
                "{k}"
            );
        }
    }
    // At v_d = 0 the orbit is the in-place hop.
    assert!(f(&pp[0], "u_star").abs() < 1e-9);
    assert_eq!(f(&pp[pp.len() - 1], "param"), 0.8);
}

/// Bad input exits 2 with a message that says what is wrong.
#[test]
fn bad_input_is_refused_with_exit_2() {
    let base = ["continue", "--height", "1.1", "--vel", "0.5"];
    let cases: [(&[&str], &str); 6] = [
        (
            &["--param", "kk", "--from", "1", "--to", "2"],
            "unknown parameter `kk`",
        ),
        (
            &["--param", "swing", "--from", "1", "--to", "2"],
            "not a real number",
        ),
        (
            &["--param", "k", "--from", "4000", "--to", "4000"],
            "--from and --to are both",
        ),
        (
            &["--param", "attack_deg", "--from", "60", "--to", "70"],
            "--model seyfarth2003",
        ),
        (&["--param", "k", "--from", "4000", "--to", "-1"], "--to"),
        (
            &["--param", "foot_mass", "--from", "1", "--to", "2"],
            "rigid plant",
        ),
    ];
    for (args, message) in cases {
        let mut all: Vec<&str> = base.to_vec();
        all.extend_from_slice(args);
        let out = slipsearch(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{all:?}: {err}");
        assert!(err.contains(message), "{all:?}: {err}");
    }
    let out = slipsearch(&[
        "continue", "--param", "kk", "--from", "1", "--to", "2", "--height", "1.1", "--vel", "0.5",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("f_max"));
    let out = slipsearch(&[
        "continue",
        "--model",
        "seyfarth2003",
        "--param",
        "k",
        "--from",
        "1",
        "--to",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(2));
}
