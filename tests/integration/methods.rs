//! The three integration pairs on the model (issue #14): the same orbits
//! and slopes to their tolerances, the invariants with each, tables that
//! agree cell by cell, and `--method` on the command line and in files.

use slipsearch::integrate::Method;
use slipsearch::model::map::PoincareMap;
use slipsearch::params::Params;
use slipsearch::solve::orbit::{self, Guess, Orbit, OrbitRequest, SolverSettings};
use slipsearch::solve::s2s;

use crate::fixtures::REQUEST;
use crate::util::{read_csv, slipsearch, succeeded_json, Scratch};

fn orbit_with(params: Params, request: OrbitRequest) -> Orbit {
    let mut map = PoincareMap::new(params);
    orbit::solve(
        &mut map,
        request,
        Guess::NeutralPoint,
        &SolverSettings::default(),
    )
    .unwrap()
}

/// The nominal orbit by each pair at its default tolerances lies within
/// the default accuracy (README "Speed": 1e-8 at the reference orbits) of
/// the orbit of DP5 at `rtol = 1e-13`; energy balances (no warning), and
/// the mirror request (−v) gives the same height and the opposite angle.
#[test]
fn orbits_agree_with_a_tight_reference_and_keep_the_invariants() {
    let tight = Params {
        rtol: 1e-13,
        atol: 1e-15,
        ..Params::pogox()
    };
    let reference = orbit_with(tight, REQUEST);
    for method in Method::ALL {
        let p = Params::pogox().with_method(method);
        let o = orbit_with(p, REQUEST);
        assert!(o.converged, "{method}");
        assert!(o.warnings.is_empty(), "{method}: {:?}", o.warnings);
        let (dz, du) = (o.z_star - reference.z_star, o.u_star - reference.u_star);
        println!("{method}: z* {dz:+e}, u* {du:+e}");
        assert!(
            dz.abs() < 1e-8 && du.abs() < 1e-8,
            "{method}: {dz:e} {du:e}"
        );
        assert_eq!(o.step.method, method);
        let mirror = orbit_with(
            p,
            OrbitRequest {
                v_d: -REQUEST.v_d,
                ..REQUEST
            },
        );
        assert!((mirror.z_star - o.z_star).abs() < 1e-9, "{method}");
        assert!((mirror.u_star + o.u_star).abs() < 1e-9, "{method}");
    }
}

/// The exact S2S slopes (variational equations through each pair) agree
/// across pairs, and with DP5's central differences.
#[test]
fn exact_slopes_agree_across_pairs() {
    let mut fd_map = PoincareMap::new(Params::pogox());
    let o = orbit_with(Params::pogox(), REQUEST);
    let fd = s2s::linearize(&mut fd_map, &o, SolverSettings::default().fd).unwrap();
    for method in Method::ALL {
        let mut map = PoincareMap::new(Params::pogox().with_method(method));
        let o = orbit_with(*map.params(), REQUEST);
        let exact = s2s::linearize_exact(&mut map, &o).unwrap();
        println!("{method}: A {} B {} K {}", exact.a, exact.b, exact.k);
        for (name, x, y) in [
            ("A", exact.a, fd.a),
            ("B", exact.b, fd.b),
            ("K", exact.k, fd.k),
        ] {
            assert!(
                (x - y).abs() <= 1e-5 * y.abs().max(1.0),
                "{method}: {name} {x} vs FD {y}"
            );
        }
    }
}

/// A 3 × 3 table by each pair agrees cell by cell with DP5's to the
/// default accuracy (z*, u*: 1e-8; the FD slopes: 1e-5 relative), and its
/// sidecar records the pair.
#[test]
fn tables_agree_cell_by_cell() {
    let dir = Scratch::new("methods-table");
    let grid = ["--heights", "0.9:1.3:0.2", "--vels", "-0.5:0.5:0.5"];
    let mut tables = Vec::new();
    for method in Method::ALL {
        let out = dir.join(format!("{method}.csv"));
        let mut args = vec![
            "table",
            "--out",
            out.to_str().unwrap(),
            "--method",
            method.name(),
        ];
        args.extend_from_slice(&grid);
        let o = slipsearch(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let sidecar: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
                .unwrap();
        assert_eq!(sidecar["tolerances"]["method"], method.name());
        assert!(sidecar["params_toml"]
            .as_str()
            .unwrap()
            .contains(&format!("method = \"{method}\"")));
        tables.push(read_csv(&out));
    }
    let (header, base) = &tables[0];
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (method, (_, rows)) in Method::ALL.iter().zip(&tables).skip(1) {
        assert_eq!(rows.len(), base.len());
        for (a, b) in rows.iter().zip(base) {
            for (name, tol) in [("z_star", 1e-8), ("u_star", 1e-8), ("K", 1e-5), ("A", 1e-5)] {
                let (x, y): (f64, f64) =
                    (a[col(name)].parse().unwrap(), b[col(name)].parse().unwrap());
                let scale = if tol < 1e-6 { 1.0 } else { y.abs().max(1.0) };
                assert!(
                    (x - y).abs() <= tol * scale,
                    "{method} {name}: {x} vs dp5 {y} at {:?}",
                    &a[..2]
                );
            }
        }
    }
}

/// `--method` and the `method` key: the JSON of `orbit` and `continue`
/// says which pair ran; each
/// pair brings its default tolerances unless `rtol` is set, before or
/// after it; a misspelt pair is refused with the names to use.
#[test]
fn method_on_the_command_line_and_in_files() {
    let v = succeeded_json(&[
        "orbit", "--height", "1.1", "--vel", "0.5", "--method", "dop853", "--json",
    ]);
    assert_eq!(v["method"], "dop853");
    let v = succeeded_json(&[
        "continue",
        "--model",
        "seyfarth2003",
        "--param",
        "attack_deg",
        "--from",
        "68",
        "--to",
        "68.2",
        "--method",
        "vern65",
        "--json",
    ]);
    assert_eq!(v["method"], "vern65");
    let rtol = |args: &[&str]| -> f64 {
        let sets: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        Params::resolve(None, &sets).unwrap().rtol
    };
    assert_eq!(
        rtol(&["method=dop853"]),
        Method::Dop853.default_tolerances().0
    );
    assert_eq!(
        rtol(&["method=vern65"]),
        Method::Vern65.default_tolerances().0
    );
    assert_eq!(rtol(&["rtol=1e-11", "method=dop853"]), 1e-11);
    assert_eq!(rtol(&["method=dop853", "rtol=1e-11"]), 1e-11);
    assert_eq!(rtol(&["method=dop853", "method=dp5"]), 1e-10);

    let dir = Scratch::new("methods-file");
    let file = dir.join("p.toml");
    std::fs::write(&file, "method = \"vern65\"\n").unwrap();
    let p = Params::resolve(Some(&file), &[]).unwrap();
    assert_eq!(
        (p.method, p.rtol),
        (Method::Vern65, Method::Vern65.default_tolerances().0)
    );
    // A file written by `params` reads back with its pair and tolerances.
    let back = Params::from_toml_str(&p.to_toml(), &file).unwrap();
    assert_eq!(back, p);

    for args in [
        vec![
            "orbit",
            "--height",
            "1.1",
            "--vel",
            "0.5",
            "--set",
            "method=rk4",
        ],
        vec![
            "orbit", "--height", "1.1", "--vel", "0.5", "--method", "rk4",
        ],
    ] {
        let o = slipsearch(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("rk4") && err.contains("dop853"),
            "{args:?}: {err}"
        );
    }
}
