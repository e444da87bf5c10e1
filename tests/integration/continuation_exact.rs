//! Continuation with exact Jacobians and honest points (issue 13, docs/model.md
//! §13): the canonical events by exact derivatives agree with a 100 times
//! tighter tolerance to 1e-8°, the differences' to their own accuracy; the
//! exact slopes against an independent RK4 value and a difference; the exact
//! branch follows the fixed point to the touchdown height; a k-branch's exact
//! A against differences at a tight tolerance; and every point checked as
//! `slipsearch orbit` checks an orbit, by independent computations.

use crate::util::{read_csv, slipsearch, succeeded_json, Scratch};
use slipsearch::analysis::canonical::{CanonicalBranch, CanonicalSlip};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use slipsearch::solve::continuation::{continue_branch, Continuation, EventKind, Settings, Stop};
use slipsearch::solve::s2s::JacobianMethod;

/// The canonical branch by `method` at the tolerances `rtol`, `atol`.
fn canonical(method: JacobianMethod, tight: bool, to: f64) -> Continuation {
    let mut slip = CanonicalSlip::seyfarth_2003().expect("preset");
    if tight {
        slip = slip
            .with_tolerances(1e-12, 1e-14)
            .expect("valid tolerances");
    }
    let mut b = CanonicalBranch::new(slip).with_jacobian(method);
    let y0 = b.start(68.0).expect("scan").expect("a fixed point");
    continue_branch(&mut b, &[y0], 68.0, to, &Settings::default(), |_| {}).expect("branch")
}

fn one(c: &Continuation, kind: EventKind) -> f64 {
    let found: Vec<f64> = c
        .events
        .iter()
        .filter(|e| e.kind == kind)
        .map(|e| e.param)
        .collect();
    assert_eq!(found.len(), 1, "{kind:?}: {:?}", c.events);
    found[0]
}

/// The fold (66.3055°) and the period doubling (68.8536°) by exact
/// derivatives move by less than 1e-8° when the tolerance goes from the
/// default `rtol = 1e-10` to `1e-12` (measured: 2.7e-10° and 9.2e-10°):
/// exact up to the integration tolerance. By differences the period
/// doubling is off the tight exact value by 1.45e-6° (its Richardson slope
/// is taken 4.6e-4 m from the touchdown height, where the map bends
/// sharply), inside the differences' documented five decimals, 1e-5°.
#[test]
fn exact_canonical_events_hold_to_the_tolerance() {
    for (to, kind) in [(60.0, EventKind::Fold), (72.0, EventKind::PeriodDoubling)] {
        let tight = one(&canonical(JacobianMethod::Exact, true, to), kind);
        let exact = one(&canonical(JacobianMethod::Exact, false, to), kind);
        let fd = one(&canonical(JacobianMethod::Fd, false, to), kind);
        assert!((exact - tight).abs() < 1e-8, "{kind:?}: {exact} vs {tight}");
        assert!((fd - tight).abs() < 1e-5, "{kind:?}: {fd} vs {tight}");
    }
}

/// At 68° the exact slope `dP/dy` is the independent RK4 value of
/// tests/integration/seyfarth.rs (−0.1613076, to 1e-6), and `dP/dα0`
/// a central difference of the map in the angle (step 1e-4 rad:
/// truncation ~1e-8 · |P'''|, rounding 1e-10/1e-4 = 1e-6).
#[test]
fn exact_canonical_slopes_match_independent_values() {
    let mut slip = CanonicalSlip::seyfarth_2003().unwrap();
    let a = 68f64.to_radians();
    let y = slip
        .fixed_points(a, &Default::default())
        .unwrap()
        .stable()
        .unwrap()
        .y;
    let [dy, da] = slip.return_slopes(y, a).unwrap();
    assert!((dy - -0.161_307_6).abs() < 1e-6, "{dy}");
    let h = 1e-4;
    let fd = (slip.return_map(y, a + h).unwrap() - slip.return_map(y, a - h).unwrap()) / (2.0 * h);
    assert!((da - fd).abs() < 1e-5 * fd.abs().max(1.0), "{da} vs {fd}");
}

/// Past the period doubling the exact branch follows the fixed point until
/// its apex reaches the touchdown height `l0 sin α` (the last point within
/// 1e-9 m of it; measured 7e-14 m at 70.84°), every point a fixed point of
/// the map, where the differences' stencil (4.6e-4 m) ends the branch
/// that far above it (at 70.07°).
#[test]
fn the_exact_canonical_branch_reaches_the_touchdown_height() {
    let c = canonical(JacobianMethod::Exact, false, 72.0);
    assert!(matches!(c.stop, Stop::OrbitLost { .. }), "{}", c.stop);
    let mut slip = CanonicalSlip::seyfarth_2003().unwrap();
    for p in &c.points {
        let (y, a) = (p.y[0], p.y[1].to_radians());
        assert!((slip.return_map(y, a).unwrap() - y).abs() < 1e-9);
        assert_eq!(p.info.jacobian, JacobianMethod::Exact);
    }
    let last = &c.points[c.points.len() - 1];
    let clearance = last.y[0] - last.y[1].to_radians().sin();
    assert!((0.0..1e-9).contains(&clearance), "{clearance}");
    assert!(last.y[1] > 70.5, "{}", last.y[1]);
}

/// On the upper k-branch every point's step is exact (no fallback), and
/// `A` there agrees with central differences of the map at
/// `rtol = 1e-12` (`slipsearch orbit --jacobian fd`) to 1e-6, the
/// differences' own accuracy (tests/integration/jacobian.rs).
#[test]
fn exact_k_branch_points_agree_with_tight_differences() {
    let branch = succeeded_json(&[
        "continue",
        "--param",
        "k",
        "--from",
        "4848.5",
        "--to",
        "3000",
        "--height",
        "1.1",
        "--vel",
        "0.5",
        "--jacobian",
        "exact",
        "--json",
    ]);
    assert_eq!(branch["jacobian"], "exact");
    assert_eq!(branch["fd_fallback_points"], 0);
    let points = branch["points"].as_array().unwrap();
    assert!(points.iter().all(|p| p["jacobian"] == "exact"));
    let p = &points[points.len() / 2];
    let k = p["param"].as_f64().unwrap();
    let o = succeeded_json(&[
        "orbit",
        "--set",
        &format!("k={k:?}"),
        "--set",
        "rtol=1e-12",
        "--set",
        "atol=1e-14",
        "--height",
        "1.1",
        "--vel",
        "0.5",
        "--jacobian",
        "fd",
        "--json",
    ]);
    for key in ["A", "B", "K"] {
        let (a, b) = (p[key].as_f64().unwrap(), o[key].as_f64().unwrap());
        assert!((a - b).abs() < 1e-6 * b.abs().max(1.0), "{key}: {a} vs {b}");
    }
}

/// Every point of the PogoX k-branch (4848.5 → 500 N/m and back round the
/// fold) carries the orbit's checks, each decided again here: a height
/// warning exactly where `|z* − h_d| > 1 cm`, *spurious* wherever the apex
/// is then within 1 cm of `l0 cos u*`, the stroke exceeded exactly where an
/// independent map step compresses the leg past `s_max`. The flagged
/// points stay on the branch (it still turns back to the start), the
/// summary names where each kind first appears, and the CSV and text mark
/// them. Every point's step is exact, the lower branch's too (until the
/// held thrust branches were integrated as constants, 105 of 196 points
/// fell back to differences there), and its `A` agrees with central
/// differences of the map at `rtol = 1e-12`.
#[test]
fn k_branch_points_carry_the_orbit_checks() {
    let dir = Scratch::new("continue-flags");
    let csv = dir.join("k.csv");
    let csv_arg = csv.to_string_lossy().into_owned();
    let args = [
        "continue", "--param", "k", "--from", "4848.5", "--to", "500", "--height", "1.1", "--vel",
        "0.5",
    ];
    let mut with_json = args.to_vec();
    with_json.extend(["--json", "--out", &csv_arg]);
    let v = succeeded_json(&with_json);
    assert_eq!(v["stop"]["reason"], "turned_back");
    assert_eq!(v["fd_fallback_points"], 0);
    let p0 = Params::pogox();
    let points = v["points"].as_array().unwrap();
    let f = |p: &serde_json::Value, k: &str| p[k].as_f64().unwrap();
    let lower: Vec<_> = points.iter().filter(|p| f(p, "z_star") < 1.05).collect();
    assert!(lower.len() > 50, "{}", lower.len());
    for p in lower.iter().step_by(20) {
        let (k, z, u) = (f(p, "param"), f(p, "z_star"), f(p, "u_star"));
        let tight = Params {
            k,
            rtol: 1e-12,
            atol: 1e-14,
            ..p0
        };
        let mut map = PoincareMap::new(tight);
        let h = 1e-5;
        let mut v_next = |xd: f64| map.next_apex(Apex { z, xd }, u, 1.1).unwrap().v_next;
        let a = (v_next(0.5 + h) - v_next(0.5 - h)) / (2.0 * h);
        assert!(
            (f(p, "A") - a).abs() < 1e-5 * a.abs(),
            "k = {k}: A {} vs {a}",
            f(p, "A")
        );
    }
    let mut first: Vec<(String, f64)> = Vec::new();
    for p in points {
        let (k, z, u) = (f(p, "param"), f(p, "z_star"), f(p, "u_star"));
        let kinds: Vec<String> = p["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["kind"].as_str().unwrap().to_owned())
            .collect();
        let height = kinds.iter().any(|k| k == "spurious" || k == "unreachable");
        assert_eq!(height, (z - 1.1).abs() > 0.01, "k = {k}: {kinds:?}");
        if height && z - p0.l0 * u.cos() <= 0.01 {
            assert!(kinds.contains(&"spurious".to_owned()), "k = {k}");
        }
        let mut map = PoincareMap::new(Params { k, ..p0 });
        let step = map.step(Apex { z, xd: 0.5 }, u, 1.1).unwrap();
        let stroke = kinds.iter().any(|k| k == "stroke_exceeded");
        assert_eq!(stroke, step.max_compression > p0.s_max, "k = {k}");
        for kind in kinds {
            if !first.iter().any(|(f, _)| *f == kind) {
                first.push((kind, k));
            }
        }
    }
    // The fold's lower branch ends on the spurious orbits skimming the
    // touchdown height.
    assert!(first.iter().any(|(k, _)| k == "spurious"), "{first:?}");
    let flagged = v["flagged"].as_array().unwrap();
    assert_eq!(flagged.len(), first.len());
    for (fl, (kind, k)) in flagged.iter().zip(&first) {
        assert_eq!(fl["kind"].as_str().unwrap(), kind);
        assert_eq!(f(fl, "param"), *k);
    }
    let (header, rows) = read_csv(&csv);
    let col = header.iter().position(|h| h == "warnings").unwrap();
    let marked = rows.iter().filter(|r| !r[col].is_empty()).count();
    let flagged_points = points
        .iter()
        .filter(|p| !p["warnings"].as_array().unwrap().is_empty())
        .count();
    assert_eq!(marked, flagged_points);
    let out = slipsearch(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("flags: the branch enters flagged territory"),
        "{text}"
    );
}

/// `det(J − I)` by central differences of step `h` in `z` and `xd`.
fn det_fine(k: f64, z: f64, u: f64, h: f64) -> f64 {
    let mut m = PoincareMap::new(Params {
        k,
        ..Params::pogox()
    });
    let mut next = |z: f64, xd: f64| {
        let r = m.next_apex(Apex { z, xd }, u, 1.1).unwrap();
        [r.z_next, r.v_next]
    };
    let (a, b) = (next(z + h, 0.5), next(z - h, 0.5));
    let (c, d) = (next(z, 0.5 + h), next(z, 0.5 - h));
    let j = |p: [f64; 2], m: [f64; 2], i: usize| (p[i] - m[i]) / (2.0 * h);
    (j(a, b, 0) - 1.0) * (j(c, d, 1) - 1.0) - j(c, d, 0) * j(a, b, 1)
}

/// Near the fold at 567 N/m the map bends sharply (the ascent thrust about
/// to saturate): the default difference steps (2e-4) bias `J` by 7e-4 and
/// put the saddle-node 1.2e-4 N/m off. Where the exact branch puts it,
/// differences of a 20 times finer step (1e-5: truncation 2.5e-3 × 1/400,
/// rounding ~1e-6) give `det(J − I)` within 2e-5 of zero; where the
/// default differences put it, ten times further from zero.
#[test]
fn the_exact_saddle_node_is_where_fine_differences_put_it() {
    let p = Params::pogox();
    let req = slipsearch::solve::orbit::OrbitRequest { h_d: 1.1, v_d: 0.5 };
    let mut map = PoincareMap::new(p);
    let start = slipsearch::solve::orbit::solve(
        &mut map,
        req,
        slipsearch::solve::orbit::Guess::NeutralPoint,
        &Default::default(),
    )
    .unwrap();
    let sn = |method| {
        let mut b = slipsearch::solve::continuation::orbit_branch::OrbitBranch::new(
            p,
            slipsearch::solve::continuation::ContinuationParam::Key("k"),
            req,
        )
        .with_jacobian(method);
        let c = continue_branch(
            &mut b,
            &[start.z_star, start.u_star],
            p.k,
            500.0,
            // The whole branch, round the fold and back: by FD the
            // saddle-node's sign change can fall on either side of the
            // fold (it is 1e-3 N/m from it).
            &Settings::default(),
            |_| {},
        )
        .unwrap();
        let e = c
            .events
            .iter()
            .find(|e| e.kind == EventKind::SaddleNode)
            .expect("a saddle-node")
            .clone();
        assert_eq!(e.point.jacobian, method);
        det_fine(e.param, e.point.z_star, e.point.u_star, 1e-5)
    };
    let exact = sn(JacobianMethod::Exact);
    let fd = sn(JacobianMethod::Fd);
    assert!(exact.abs() < 2e-5, "{exact}");
    assert!(fd.abs() > 10.0 * exact.abs(), "{fd} vs {exact}");
}

/// The canonical model takes the integration tolerances and no other key
/// (exit 2 naming what is allowed); a tolerance outside its rule is
/// refused by name; a tightened run reports the same fold to 1e-8°.
#[test]
fn the_canonical_model_takes_only_the_tolerances() {
    let base = [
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
    ];
    let run = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        slipsearch(&a)
    };
    let out = run(&["--set", "k=1000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("rtol, atol and the method"));
    let out = run(&["--set", "rtol=2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("rtol"));
    let fold = |extra: &[&str]| {
        let mut a = extra.to_vec();
        a.push("--json");
        let out = run(&a);
        assert!(out.status.success());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["jacobian"], "exact");
        v["stop"]["param"].as_f64().unwrap()
    };
    let (loose, tight) = (
        fold(&[]),
        fold(&["--set", "rtol=1e-12", "--set", "atol=1e-14"]),
    );
    assert!((loose - tight).abs() < 1e-8, "{loose} vs {tight}");
}
