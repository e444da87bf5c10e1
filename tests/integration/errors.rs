//! Whose fault an error is ([`ErrorClass`]): each library error says
//! whether it is bad input, and the command line's exit code follows it
//! (2 for input, 1 for a failed model, solve or write), with the library's
//! message as the body of its own.

use slipsearch::analysis::identify;
use slipsearch::controller::GainsError;
use slipsearch::io::{AtomicFile, Files, WriteError, WriteStage};
use slipsearch::model::map::{Apex, MapError, PoincareMap};
use slipsearch::params::Params;
use slipsearch::plot::Format;
use slipsearch::rigid::airframe::{self, Airframe, Moment};
use slipsearch::sim::{self, Ground, GroundStep, Noise, Push, Retarget, Scenario, ScenarioError};
use slipsearch::solve::orbit::{OrbitError, OrbitRequest};
use slipsearch::solve::plant::PlantKind;
use slipsearch::solve::s2s::JacobianMethod;
use slipsearch::table::batch::{Job, Progress, TableWriteError};
use slipsearch::table::grid::Shard;
use slipsearch::table::grid::{Axis, Grid, GridError};
use slipsearch::table::spot::SpotTable;
use slipsearch::ErrorClass;
use std::path::Path;

use crate::fixtures::{shipped_table, solve_orbit, unpowered, APEX, H_D, TARGET};
use crate::util::{slipsearch, Scratch};

/// Rotors of 1 N at most and a roll moment of 1 N·m they cannot realise
/// (`thrust-bounds --rotor-max 1 --roll 1`).
fn beyond_the_rotors() -> (Airframe, Moment) {
    let weak = Airframe {
        rotor_max: 1.0,
        ..Airframe::pogox()
    };
    let roll = Moment {
        roll: 1.0,
        ..Moment::default()
    };
    (weak, roll)
}

/// The exit code the command line gives an error of this class.
fn exit_code(e: &dyn ErrorClass) -> i32 {
    if e.is_input() {
        2
    } else {
        1
    }
}

#[test]
fn every_grid_error_is_input() {
    let bad = [
        "", "abc", "1:2", "0:inf:1", "1:2:0", "2:1:0.1", "0.5,0.2", "1,1",
    ];
    for text in bad {
        let e = Axis::parse("heights", text).unwrap_err();
        assert!(e.is_input(), "{text}: {e}");
    }
    let wide = Axis::parse("vels", "0:1:0.0001").unwrap();
    let tall = Axis::parse("heights", "1:2:0.01").unwrap();
    let e = Grid::new(tall, wide, false).unwrap_err();
    assert!(
        matches!(e, GridError::TooLarge { .. }) && e.is_input(),
        "{e}"
    );
}

#[test]
fn every_scenario_error_is_input() {
    let p = Params::pogox();
    let table = shipped_table();
    let at = |f: fn(&mut Scenario)| {
        let mut sc = Scenario::new(2.0, TARGET);
        f(&mut sc);
        sc
    };
    let scenarios = [
        at(|sc| sc.duration = 0.0),
        at(|sc| sc.target.v_x = f64::NAN),
        at(|sc| sc.start_height = f64::INFINITY),
        at(|sc| {
            sc.pushes.push(Push {
                force: [1.0, 0.0],
                start: -1.0,
                duration: 0.1,
            })
        }),
        at(|sc| {
            sc.retargets.push(Retarget {
                t: -1.0,
                v_x: 0.5,
                v_y: 0.0,
            })
        }),
        at(|sc| sc.lag = -0.1),
        at(|sc| {
            sc.noise = Noise {
                position: -1.0,
                ..Noise::default()
            }
        }),
        // Lateral motion in a planar run.
        at(|sc| sc.target.v_y = 0.2),
        // More ticks than a kept trajectory may have.
        at(|sc| {
            sc.duration = 2e4;
            sc.record = true;
        }),
        // The start apex below the touchdown height.
        at(|sc| sc.start_height = 0.3),
    ];
    for sc in &scenarios {
        let e = sim::run(&p, p.controller(), table.gains(), sc).unwrap_err();
        assert!(e.is_input(), "{e}");
        assert!(e.field().is_some(), "{e}");
    }
    let step = GroundStep { x: 1.0, rise: 0.1 };
    let e = Ground::new(vec![step, step]).unwrap_err();
    assert!(e.is_input(), "{e}");
    let mut config = p.controller();
    config.rate_hz = 0.0;
    let e = ScenarioError::from(config.validate().unwrap_err());
    assert!(e.is_input() && e.field().is_none(), "{e}");
}

#[test]
fn a_write_error_is_input_only_when_the_file_cannot_be_created() {
    let e = AtomicFile::create(Path::new("/nonexistent-dir/x.csv"))
        .err()
        .unwrap();
    assert_eq!(e.stage, WriteStage::Create);
    assert!(e.is_input(), "{e}");
    // The rename onto a folder that is not empty fails at commit: the run
    // is lost, not the user's input wrong.
    let dir = Scratch::new("errors-commit");
    let taken = dir.join("taken");
    std::fs::create_dir(&taken).unwrap();
    std::fs::write(taken.join("inside"), "x").unwrap();
    let mut file = AtomicFile::create(&taken).unwrap();
    file.line("a,b").unwrap();
    let e = file.commit().unwrap_err();
    assert_eq!(e.stage, WriteStage::Commit);
    assert!(!e.is_input(), "{e}");
    let later = WriteError {
        stage: WriteStage::Write,
        ..e
    };
    assert!(!later.is_input());
    // A table's files: creating them is input, a later write is not.
    let table = TableWriteError::from(later);
    assert!(!table.is_input(), "{table}");
}

#[test]
fn a_table_that_cannot_be_opened_or_resumed_is_input() {
    let p = Params::pogox();
    let grid = Grid::new(
        Axis::parse("heights", "1.1").unwrap(),
        Axis::parse("vels", "0").unwrap(),
        false,
    )
    .unwrap();
    let job = Job {
        params: &p,
        plant: PlantKind::Slip,
        grid: &grid,
        shard: Shard::WHOLE,
        threads: 1,
        jacobian: JacobianMethod::Fd,
    };
    let unwritable = Path::new("/nonexistent-dir/g.csv");
    let e = Progress::start(&job, unwritable).err().unwrap();
    assert!(matches!(e, TableWriteError::Io(_)) && e.is_input(), "{e}");
    let dir = Scratch::new("errors-resume");
    // A journal that cannot be read (here a folder) is not nothing to
    // resume: it is refused, and the lock taken meanwhile is gone.
    std::fs::create_dir(dir.join("never.csv.journal")).unwrap();
    let e = Progress::resume(&job, &dir.join("never.csv"))
        .err()
        .unwrap();
    assert!(
        matches!(e, TableWriteError::Resume { .. }) && e.is_input(),
        "{e}"
    );
    assert_eq!(dir.names(), ["never.csv.journal"]);
    std::fs::remove_dir(dir.join("never.csv.journal")).unwrap();
    let e = TableWriteError::Threads {
        threads: 1,
        message: "no threads".into(),
    };
    assert!(!e.is_input());
    // A rigid body that cannot be built (all of 0.1 kg in the foot) is
    // input, refused before any file exists.
    let no_body = Params {
        m: 0.1,
        f_min: 0.0,
        f_max: 0.5,
        ..p
    };
    no_body.validate().unwrap();
    let rigid = Job {
        params: &no_body,
        plant: PlantKind::Rigid,
        ..job
    };
    let out = dir.join("rigid.csv");
    let e = Progress::start(&rigid, &out).err().unwrap();
    assert!(
        matches!(e, TableWriteError::Plant(_)) && e.is_input(),
        "{e}"
    );
    assert!(e.to_string().contains("body_mass"), "{e}");
    assert!(dir.names().is_empty(), "{:?}", dir.names());
    let e = SpotTable::solve(&no_body, PlantKind::Rigid, &[1.1], &[0.0]).unwrap_err();
    assert!(e.is_input() && e.field == "body_mass", "{e}");
    // The SLIP of the same parameters is a model.
    assert!(SpotTable::solve(&no_body, PlantKind::Slip, &[1.1], &[0.0]).is_ok());
}

#[test]
fn map_errors_are_input_for_bad_values_only() {
    let mut map = PoincareMap::new(Params::pogox());
    let bad_values = [
        (APEX, f64::NAN),
        (APEX, 1.6),
        (Apex { z: 0.2, xd: 0.5 }, 0.0),
    ];
    for (apex, u) in bad_values {
        let e = map.step(apex, u, H_D).unwrap_err();
        assert!(e.is_input(), "{e}");
    }
    // Valid values the model fails on: the mass reaches the ground, or the
    // robot lifts off going down.
    for (apex, u) in [(APEX, 1.2), (Apex { z: 1.1, xd: 3.0 }, -0.5)] {
        let e = map.step(apex, u, H_D).unwrap_err();
        assert!(
            matches!(
                e,
                MapError::MassHitGround { .. } | MapError::NoAscent { .. }
            ) && !e.is_input(),
            "{e}"
        );
    }
}

#[test]
fn orbit_bounds_and_gains_errors_are_classified() {
    let e = solve_orbit(&mut PoincareMap::new(unpowered()), crate::fixtures::REQUEST).unwrap_err();
    assert!(matches!(e, OrbitError::Conservative) && e.is_input());
    let below = OrbitRequest { h_d: 0.2, v_d: 0.5 };
    let e = solve_orbit(&mut PoincareMap::new(Params::pogox()), below).unwrap_err();
    assert!(matches!(e, OrbitError::InvalidRequest { .. }) && e.is_input());
    let stopped = OrbitError::ContinuationStopped { v: 0.3 };
    assert!(!stopped.is_input());
    // A bad airframe value is input; a moment the rotors cannot realise
    // is a result.
    let frame = Airframe {
        arm: -1.0,
        ..Airframe::pogox()
    };
    let e = airframe::thrust_bounds(&frame, &Moment::default(), None).unwrap_err();
    assert!(e.is_input(), "{e}");
    let (weak, roll) = beyond_the_rotors();
    let e = airframe::thrust_bounds(&weak, &roll, None).unwrap_err();
    assert!(!e.is_input(), "{e}");
    // A spot table without a height above l0: the crate's own arrays.
    let p = Params::pogox();
    let e = SpotTable::solve(&p, PlantKind::Slip, &[p.l0 - 0.05], &[0.5])
        .unwrap()
        .gains()
        .unwrap_err();
    assert_eq!(e, GainsError::EmptyAxis { axis: "h_d" });
    assert!(!e.is_input());
    // Parameters, plot formats and step logs are the caller's.
    let e = Params::resolve(None, &["k=-1".to_owned()]).unwrap_err();
    assert!(e.is_input(), "{e}");
    assert!(Format::from_path(Path::new("x.bmp"))
        .unwrap_err()
        .is_input());
    let e = identify::fit(&[]).unwrap_err();
    assert!(e.is_input(), "{e}");
}

/// The command line exits as the library error says, with the library's
/// message as the body of its own (the option in front, advice behind).
#[test]
fn the_exit_code_is_the_errors_class() {
    let dir = Scratch::new("errors-cli");
    let out = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let p = Params::pogox();
    let mut map = PoincareMap::new(p);
    let grid = Axis::parse("--heights", "1:2:0").unwrap_err();
    let angle = map.step(APEX, 1.6, H_D).unwrap_err();
    let ground = map.step(APEX, 1.2, H_D).unwrap_err();
    let (weak, roll) = beyond_the_rotors();
    let moment = airframe::thrust_bounds(&weak, &roll, Some(airframe::twr_cap(&p))).unwrap_err();
    // Every output is checked before any work, by one check.
    let create = Files::new()
        .output("--rust", Path::new("/nonexistent-dir/t.rs"))
        .check()
        .unwrap_err();
    let cases: Vec<(Vec<String>, &dyn ErrorClass, String)> = vec![
        (
            args(&[
                "table",
                "--heights",
                "1:2:0",
                "--vels",
                "0",
                "--out",
                &out("g.csv"),
            ]),
            &grid,
            grid.to_string(),
        ),
        (
            args(&["map", "--z", "1.1", "--vel", "0.5", "--u", "1.6"]),
            &angle,
            angle.to_string(),
        ),
        (
            args(&["map", "--z", "1.1", "--vel", "0.5", "--u", "1.2"]),
            &ground,
            ground.to_string(),
        ),
        (
            args(&["thrust-bounds", "--rotor-max", "1", "--roll", "1"]),
            &moment,
            moment.to_string(),
        ),
        (
            args(&[
                "export",
                &crate::fixtures::shipped_table_path().to_string_lossy(),
                "--rust",
                "/nonexistent-dir/t.rs",
            ]),
            &create,
            create.to_string(),
        ),
    ];
    for (argv, e, body) in cases {
        let o = slipsearch(&argv);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(exit_code(e)), "{argv:?}: {stderr}");
        assert_eq!(stderr, format!("error: {body}\n"), "{argv:?}");
    }
    // The library names the quantity; the command line its option.
    let sc = Scenario::new(0.0, TARGET);
    let e = sc.validate().unwrap_err();
    assert_eq!(e.to_string(), format!("duration: {}", e.detail()));
    let o = slipsearch(&args(&["sim", "--height", "1.1", "--duration", "0"]));
    assert_eq!(o.status.code(), Some(exit_code(&e)));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!("error: --duration: {}\n", e.detail())
    );
}

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}
