//! The rigid plant's closed-loop map (docs/model.md §12) through the
//! solvers and the command line: `orbit`, `map` and `table` with
//! `--plant rigid`, the plant in sidecars, journals, merges and exports,
//! and `sim` with the gains of either plant.
//!
//! Physical checks: the rigid map is mirror-symmetric (`u*(h, −v) =
//! −u*(h, v)`, the same `A`, `B`, `K`), its orbit is a fixed point of one
//! `map` step, its S2S is smooth enough to difference (halving the steps
//! barely moves it), and its gains predict the rigid plant's steps where
//! the SLIP's do not.

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;
use slipsearch::params::Params;
use slipsearch::solve::fd::FdSteps;
use slipsearch::solve::orbit::{self, Guess, Orbit, OrbitRequest, SolverSettings};
use slipsearch::solve::plant::{PlantKind, PlantMap};
use slipsearch::solve::s2s::{self, S2s};

use crate::fixtures::{command_line, shipped_table_path, REQUEST};
use crate::util::{read_csv, slipsearch, Scratch};

/// The keys of `orbit --json` before plants existed, in order; with
/// plants, `plant` comes first.
const ORBIT_KEYS: [&str; 40] = [
    "h_d",
    "v_d",
    "converged",
    "stop",
    "z_star",
    "u_star",
    "height_error",
    "residual",
    "iterations",
    "A",
    "B",
    "K",
    "Bz",
    "J",
    "eigenvalues",
    "jacobian",
    "z_next",
    "v_next",
    "t_descent",
    "t_stance",
    "t_ascent",
    "theta_td",
    "theta_lo",
    "foot_x",
    "v_td",
    "v_lo",
    "max_compression",
    "stroke_ok",
    "s_lo",
    "peak_thrust",
    "thrust_impulse",
    "thrust_work",
    "damper_work",
    "spring_loss",
    "step_length",
    "rhs_evals",
    "method",
    "solve_rhs_evals",
    "warnings",
    "warning_kinds",
];

/// The pogox parameters with a mass of 0.1 kg (thrust bounds lowered to
/// stay valid): a valid SLIP, but no rigid body, whose foot alone weighs
/// 0.1 kg.
const NO_BODY: [&str; 6] = ["--set", "m=0.1", "--set", "f_min=0", "--set", "f_max=0.5"];

/// Stdout, stderr and exit code of a run.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Run {
    let out: Output = slipsearch(args);
    let run = Run {
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    };
    assert!(
        !run.stderr.contains("panicked") && run.code != Some(101),
        "panicked: {}",
        run.stderr
    );
    run
}

/// A run that must succeed.
fn ok<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Run {
    let r = run(args);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    r
}

/// A run that must be refused as bad input (exit 2, nothing on stdout),
/// its stderr naming every `needle`; returns stderr.
fn refused<S: AsRef<std::ffi::OsStr>>(args: &[S], needles: &[&str]) -> String {
    let r = run(args);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stdout.is_empty(), "{}", r.stdout);
    for n in needles {
        assert!(r.stderr.contains(n), "stderr lacks {n:?}: {}", r.stderr);
    }
    r.stderr
}

fn json(r: &Run) -> Value {
    serde_json::from_str(&r.stdout).unwrap()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// The rigid orbit and its S2S at `(h_d, v_d)`, solved as `orbit` does.
fn rigid(h_d: f64, v_d: f64) -> (Orbit, S2s) {
    let mut map = PlantMap::new(PlantKind::Rigid, &Params::pogox()).unwrap();
    let settings = SolverSettings::default();
    let o = orbit::solve(
        &mut map,
        OrbitRequest { h_d, v_d },
        Guess::NeutralPoint,
        &settings,
    )
    .unwrap();
    assert!(o.converged && o.warnings.is_empty(), "{o:?}");
    let s = s2s::linearize(&mut map, &o, settings.fd).unwrap();
    (o, s)
}

/// `orbit --plant rigid --json` has the SLIP's keys and `plant`; its orbit
/// is another (the rigid plant touches down 0.005 rad steeper, u* ≈ 0.0307
/// rad against the SLIP's 0.0360) and a fixed point of one step of
/// `map --plant rigid`; the text names the plant.
#[test]
fn the_rigid_orbit_has_the_slip_keys_and_is_a_fixed_point_of_its_map() {
    let orbit = |plant: &str| ok(&command_line("orbit", &["--plant", plant, "--json"]));
    let (s, r) = (json(&orbit("slip")), json(&orbit("rigid")));
    for (j, plant) in [(&s, "slip"), (&r, "rigid")] {
        let keys: Vec<&str> = j.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys[0], "plant");
        assert_eq!(keys[1..], ORBIT_KEYS);
        assert_eq!(j["plant"], plant);
        assert_eq!(j["converged"], true);
    }
    // The SLIP's orbit is docs/model.md §1's; the rigid one is its own.
    let (us, ur) = (num(&s, "u_star"), num(&r, "u_star"));
    assert!((us - 0.0360).abs() < 5e-5, "{us}");
    assert!((ur - 0.03074).abs() < 5e-5, "{ur}");
    assert!(num(&r, "A") > 1.0, "open-loop unstable: {}", num(&r, "A"));
    assert!((num(&r, "A") + num(&r, "B") * num(&r, "K")).abs() < 1e-12);
    // One step of the rigid map from the orbit's apex returns to it.
    let (z, u) = (num(&r, "z_star"), num(&r, "u_star"));
    let step = json(&ok(&[
        "map",
        "--plant",
        "rigid",
        "--z",
        &format!("{z:?}"),
        "--vel",
        "0.5",
        "--u",
        &format!("{u:?}"),
        "--height",
        "1.1",
        "--json",
    ]));
    assert_eq!(step["plant"], "rigid");
    assert!((num(&step, "z_next") - z).abs() < 1e-9, "{step}");
    assert!((num(&step, "v_next") - 0.5).abs() < 1e-9, "{step}");
    // The same step on the SLIP's map does not return: another map.
    let slip_step = json(&ok(&[
        "map",
        "--z",
        &format!("{z:?}"),
        "--vel",
        "0.5",
        "--u",
        &format!("{u:?}"),
        "--height",
        "1.1",
        "--json",
    ]));
    assert_eq!(slip_step["plant"], "slip");
    assert!(
        (num(&slip_step, "v_next") - 0.5).abs() > 0.05,
        "{slip_step}"
    );
    let text = ok(&command_line("orbit", &["--plant", "rigid"])).stdout;
    assert!(
        text.starts_with("periodic orbit of the rigid-body plant for h_d = 1.1 m"),
        "{text}"
    );
    assert!(text.contains(&format!("u*  = {ur:.9} rad")), "{text}");
    let text = ok(&command_line("orbit", &[])).stdout;
    assert!(text.starts_with("periodic orbit of the SLIP for"), "{text}");
}

/// Mirror symmetry of the rigid map (docs/model.md §1): the orbit at −v is
/// the mirror image of the one at +v, `u*(h, −v) = −u*(h, v)` with the same
/// apex and the same `A`, `B`, `K`; in place, `u* = 0`.
#[test]
fn the_rigid_map_is_mirror_symmetric() {
    const TOL: f64 = 1e-9;
    // At the nominal request (the table test checks ±0.3 m/s at 1.0 and
    // 1.1 m too).
    let (h, v) = (REQUEST.h_d, REQUEST.v_d);
    let (p, sp) = rigid(h, v);
    let (m, sm) = rigid(h, -v);
    assert!((p.u_star + m.u_star).abs() < TOL, "{p:?} {m:?}");
    assert!(p.u_star > 0.0);
    assert!((p.z_star - m.z_star).abs() < TOL);
    for (name, a, b) in [("A", sp.a, sm.a), ("B", sp.b, sm.b), ("K", sp.k, sm.k)] {
        assert!((a - b).abs() < TOL * a.abs(), "{name} at ±{v}: {a} vs {b}");
    }
    let (o, _) = rigid(1.1, 0.0);
    assert!(o.u_star.abs() < TOL, "{}", o.u_star);
}

/// Halving the finite-difference steps moves the rigid map's `A`, `B` and
/// `K` by less than 1e-4 relative (the smoothness check: the map
/// resolves every switch in continuous time, so it has no tick kinks).
/// Measured: 1.7e-8 (A), 1.2e-7 (B), 1.4e-7 (K).
#[test]
fn halving_the_fd_steps_barely_moves_the_rigid_s2s() {
    let (o, s) = rigid(REQUEST.h_d, REQUEST.v_d);
    let mut map = PlantMap::new(PlantKind::Rigid, &Params::pogox()).unwrap();
    let half = s2s::linearize(&mut map, &o, FdSteps::default().scaled(0.5)).unwrap();
    let mut worst: f64 = 0.0;
    for (name, a, b) in [("A", s.a, half.a), ("B", s.b, half.b), ("K", s.k, half.k)] {
        let rel = (a - b).abs() / a.abs();
        eprintln!("rigid S2S, FD steps halved: {name} {a} vs {b}, relative change {rel:.1e}");
        assert!(rel < 1e-4, "{name}: {a} vs {b} ({rel:e})");
        worst = worst.max(rel);
    }
    // Not trivially equal: the two linearisations evaluate other points.
    assert!(worst > 0.0);
}

fn sidecar(csv: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(csv.with_extension("json")).unwrap()).unwrap()
}

/// `table --plant <plant> --out <dir>/<name> <args>`, run to the end.
fn table(dir: &Path, name: &str, plant: &str, args: &[&str]) -> (PathBuf, Run) {
    let out = dir.join(name);
    let mut all = vec!["table", "--plant", plant, "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    let r = ok(&all);
    (out, r)
}

/// A small rigid table (2 heights × 3 velocities, 2 threads): every cell
/// is the single `orbit --plant rigid` solve to the digits it prints
/// (z* 8 decimals, u* 9, A, B, K 6 significant), mirrored cells are mirror
/// images, and the sidecar says `rigid`; its export names the plant.
#[test]
fn a_rigid_table_holds_the_rigid_orbits() {
    let dir = Scratch::new("plant-table");
    let (out, r) = table(
        &dir,
        "rigid.csv",
        "rigid",
        &[
            "--heights",
            "1.0,1.1",
            "--vels",
            "-0.3:0.3:0.3",
            "--threads",
            "2",
        ],
    );
    assert!(
        r.stderr.contains("6 cells of the rigid plant"),
        "{}",
        r.stderr
    );
    let meta = sidecar(&out);
    assert_eq!(meta["plant"], "rigid");
    assert_eq!(meta["summary"]["failed"], Value::Array(vec![]));
    let (header, rows) = read_csv(&out);
    assert_eq!(rows.len(), 6);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let cell = |r: &[String], name: &str| -> f64 { r[col(name)].parse().unwrap() };
    for row in &rows {
        assert_eq!(row[col("converged")], "true");
        let (h, v) = (&row[col("h_d")], &row[col("v_d")]);
        if v.starts_with('-') {
            continue; // the mirror image of +v, checked below
        }
        let o = json(&ok(&[
            "orbit", "--plant", "rigid", "--height", h, "--vel", v, "--json",
        ]));
        // Half a unit of the last digit `orbit` prints.
        for (name, tol, relative) in [
            ("z_star", 5e-9, false),
            ("u_star", 5e-10, false),
            ("A", 5e-7, true),
            ("B", 5e-7, true),
            ("K", 5e-7, true),
        ] {
            let (t, s) = (cell(row, name), num(&o, name));
            let err = if relative {
                (t - s).abs() / s.abs()
            } else {
                (t - s).abs()
            };
            assert!(err < tol, "{name} at ({h}, {v}): table {t} vs orbit {s}");
        }
    }
    // Rows by height, then velocity: cells 0 and 2 (and 3 and 5) mirror.
    for (a, b) in [(0, 2), (3, 5)] {
        assert!((cell(&rows[a], "u_star") + cell(&rows[b], "u_star")).abs() < 1e-9);
        assert!((cell(&rows[a], "K") - cell(&rows[b], "K")).abs() < 1e-9);
    }
    // The exports name the rigid plant.
    let (rs, js) = (dir.join("gains.rs"), dir.join("gains_export.json"));
    ok(&[
        "export",
        out.to_str().unwrap(),
        "--rust",
        rs.to_str().unwrap(),
        "--json",
        js.to_str().unwrap(),
    ]);
    let rust = std::fs::read_to_string(&rs).unwrap();
    assert!(
        rust.starts_with("// Gain table of the rigid-body PogoX (closed-loop map), generated"),
        "{rust}"
    );
    let exported: Value = serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    assert_eq!(exported["plant"], "rigid");
    // A bad rigid body is refused before any file is written.
    let bad = dir.join("bad.csv");
    let mut args = vec![
        "table",
        "--plant",
        "rigid",
        "--heights",
        "1.1",
        "--vels",
        "0",
        "--out",
        bad.to_str().unwrap(),
    ];
    args.extend_from_slice(&NO_BODY);
    refused(&args, &["body_mass", "--set"]);
    assert!(dir.names().iter().all(|n| !n.starts_with("bad")));
}

/// A journal or a share of one plant is not taken for the other's: resume
/// and merge refuse, naming both plants; a rigid run resumed by its own
/// plant is the run on two threads, byte for byte. Files written before
/// plants (no `plant` in the journal's manifest or the sidecar) are the
/// SLIP's.
#[test]
fn resume_and_merge_refuse_another_plant() {
    let dir = Scratch::new("plant-refuse");
    // Three heights: one thread solves them in chunks of two rows.
    let grid = ["--heights", "0.9,1.0,1.1", "--vels", "0", "--threads", "1"];
    let out = dir.join("t.csv");
    let table_run = |plant: &str, extra: &[&str]| {
        let mut all = vec!["table", "--plant", plant, "--out", out.to_str().unwrap()];
        all.extend_from_slice(&grid);
        all.extend_from_slice(extra);
        run(&all)
    };
    // A rigid run stopped after its first chunk (two of three rows).
    let r = table_run("rigid", &["--interrupt-after", "1"]);
    assert_eq!(r.code, Some(1), "{}", r.stderr);
    let e = refused(
        &{
            let mut a = vec!["table", "--out", out.to_str().unwrap(), "--resume"];
            a.extend_from_slice(&grid);
            a
        },
        &[
            "the rigid plant",
            "the slip plant",
            "start anew",
            "without --resume",
        ],
    );
    assert!(e.contains("t.csv"), "{e}");
    // Its own plant resumes it, to the bytes of an uninterrupted run on
    // two threads.
    let r = table_run("rigid", &["--resume"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(sidecar(&out)["plant"], "rigid");
    let mut two = grid.to_vec();
    two[5] = "2";
    let (whole, _) = table(&dir, "whole.csv", "rigid", &two);
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&out).unwrap());
    assert_eq!(
        std::fs::read(whole.with_extension("json")).unwrap(),
        std::fs::read(out.with_extension("json")).unwrap()
    );

    // A slip journal without a plant (as written before plants) is resumed
    // as the SLIP's.
    let old = dir.join("old.csv");
    let old_run = |plant: &str, extra: &[&str]| {
        let mut all = vec!["table", "--plant", plant, "--out", old.to_str().unwrap()];
        all.extend_from_slice(&grid);
        all.extend_from_slice(extra);
        run(&all)
    };
    assert_eq!(old_run("slip", &["--interrupt-after", "1"]).code, Some(1));
    let journal = dir.join("old.csv.journal");
    let text = std::fs::read_to_string(&journal).unwrap();
    let (first, rest) = text.split_once('\n').unwrap();
    let mut manifest: Value = serde_json::from_str(first).unwrap();
    assert_eq!(manifest["plant"], "slip");
    manifest.as_object_mut().unwrap().remove("plant");
    std::fs::write(&journal, format!("{manifest}\n{rest}")).unwrap();
    refused(
        &{
            let mut a = vec!["table", "--plant", "rigid", "--out", old.to_str().unwrap()];
            a.extend_from_slice(&grid);
            a.push("--resume");
            a
        },
        &["the slip plant", "the rigid plant"],
    );
    assert_eq!(old_run("slip", &["--resume"]).code, Some(0));

    // Shares of two plants do not merge.
    let share = |name: &str, plant: &str, i: &str| {
        let mut a = grid.to_vec();
        a.extend_from_slice(&["--shard", i]);
        table(&dir, name, plant, &a).0
    };
    let slip1 = share("slip1.csv", "slip", "1/2");
    let slip2 = share("slip2.csv", "slip", "2/2");
    let rigid2 = share("rigid2.csv", "rigid", "2/2");
    let merged = dir.join("merged.csv");
    let merge = |a: &Path, b: &Path| {
        vec![
            "merge".to_string(),
            a.display().to_string(),
            b.display().to_string(),
            "--out".into(),
            merged.display().to_string(),
        ]
    };
    let e = refused(&merge(&slip1, &rigid2), &["rigid plant", "slip plant"]);
    assert!(e.contains("rigid2.csv") && e.contains("slip1.csv"), "{e}");
    assert!(!merged.exists());
    // A share whose sidecar has no plant is the SLIP's: it merges with a
    // slip share, not with a rigid one.
    let path = slip1.with_extension("json");
    let mut meta = sidecar(&slip1);
    meta.as_object_mut().unwrap().remove("plant");
    std::fs::write(&path, serde_json::to_string_pretty(&meta).unwrap()).unwrap();
    refused(&merge(&slip1, &rigid2), &["rigid plant", "slip plant"]);
    ok(&merge(&slip1, &slip2));
    assert!(merged.exists());
}

/// `sim` states the gains it used, solves them on the run's own plant by
/// default, and warns when a table of one plant drives the other. At a
/// 1 kHz controller (close to the map's continuous-time laws) the rigid
/// plant's own gains predict its steps to under 0.01 m/s; the SLIP's are
/// off by about 0.065 m/s per step.
#[test]
fn sim_uses_the_gains_of_its_plant_and_warns_on_another_table() {
    let sim = |extra: &[&str]| {
        let mut a = vec!["--duration", "4", "--rate", "1000", "--json"];
        a.extend_from_slice(extra);
        command_line("sim", &a)
    };
    let own = ok(&sim(&["--plant", "rigid"]));
    assert!(own.stderr.is_empty(), "{}", own.stderr);
    let own = json(&own);
    assert_eq!(
        (&own["plant"], &own["gains"], &own["gains_plant"]),
        (&"rigid".into(), &"rigid".into(), &"rigid".into())
    );
    let paper = json(&ok(&sim(&["--plant", "rigid", "--gains", "slip"])));
    assert_eq!(
        (&paper["gains"], &paper["gains_plant"]),
        (&"slip".into(), &"slip".into())
    );
    let bound = |j: &Value| num(&j["prediction_errors"], "max_abs");
    assert!(bound(&own) < 0.01, "{}", bound(&own));
    assert!(bound(&paper) > 0.05, "{}", bound(&paper));
    let vx = |j: &Value| num(j["apexes"].as_array().unwrap().last().unwrap(), "vx");
    assert!((vx(&own) - 0.5).abs() < 0.01, "{}", vx(&own));
    assert!((vx(&paper) - 0.5).abs() > 0.05, "{}", vx(&paper));
    // The text says it too.
    let text = ok(&command_line(
        "sim",
        &["--plant", "rigid", "--gains", "slip", "--duration", "1"],
    ))
    .stdout;
    assert!(
        text.contains("rigid plant, gains solved on the spot on the slip plant's map"),
        "{text}"
    );

    // The shipped table (its sidecar predates plants: the SLIP's) on the
    // rigid plant: a warning naming both plants and the file.
    let shipped = shipped_table_path();
    let shipped = shipped.to_str().unwrap();
    let short = |extra: &[&str]| {
        let mut a = vec!["--duration", "1", "--json"];
        a.extend_from_slice(extra);
        command_line("sim", &a)
    };
    let r = ok(&short(&["--plant", "rigid", "--table", shipped]));
    assert!(
        r.stderr
            .contains(&format!("warning: {shipped} holds gains of the slip plant"))
            && r.stderr.contains("this run drives the rigid plant"),
        "{}",
        r.stderr
    );
    let j = json(&r);
    assert_eq!(
        (&j["gains"], &j["gains_plant"]),
        (&shipped.into(), &"slip".into())
    );
    // On its own plant, no word.
    let r = ok(&short(&["--table", shipped]));
    assert!(r.stderr.is_empty(), "{}", r.stderr);
    // A rigid table on the SLIP plant: the other way round.
    let dir = Scratch::new("plant-sim");
    let (rigid_table, _) = table(
        &dir,
        "rigid.csv",
        "rigid",
        &["--heights", "1.1", "--vels", "0.5"],
    );
    let rigid_table = rigid_table.to_str().unwrap();
    let r = ok(&short(&["--table", rigid_table]));
    assert!(
        r.stderr.contains(&format!(
            "warning: {rigid_table} holds gains of the rigid plant"
        )) && r.stderr.contains("this run drives the slip plant"),
        "{}",
        r.stderr
    );

    // --gains chooses the gains solved on the spot: with a table, refused.
    refused(
        &command_line("sim", &["--table", shipped, "--gains", "slip"]),
        &["--gains", "--table", shipped],
    );
    refused(
        &command_line("sim", &["--plant", "rigid", "--gains", "rigid"]),
        &["--gains"],
    );
}

/// A rigid body that cannot be built (all of the 0.1 kg mass in the foot)
/// is bad input wherever the rigid plant is asked for, and named.
#[test]
fn a_rigid_body_that_cannot_be_built_is_refused() {
    for command in ["orbit", "sim"] {
        let mut extra = vec!["--plant", "rigid"];
        extra.extend_from_slice(&NO_BODY);
        refused(
            &command_line(command, &extra),
            &["body_mass", "must be > 0"],
        );
    }
    let mut args = vec![
        "map", "--plant", "rigid", "--z", "1.1", "--vel", "0", "--u", "0",
    ];
    args.extend_from_slice(&NO_BODY);
    refused(&args, &["body_mass"]);
    // The SLIP of the same parameters is fine.
    let mut args = vec!["map", "--z", "1.1", "--vel", "0", "--u", "0"];
    args.extend_from_slice(&NO_BODY);
    ok(&args);
    refused(
        &command_line("orbit", &["--plant", "rigid", "--plot", "orbit.svg"]),
        &["--plot", "rigid"],
    );
    refused(&command_line("orbit", &["--plant", "pogo"]), &["--plant"]);
}
