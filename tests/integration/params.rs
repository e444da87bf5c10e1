//! Parameters (docs/model.md §2): validation rules, `--set` overrides, TOML files.

use std::path::{Path, PathBuf};

use slipsearch::controller::swing::{Bezier, Swing};
use slipsearch::integrate::Method;
use slipsearch::params::{parse_angle, ParamError, Params, StanceAttitude, KEYS};

use crate::util::Scratch;

/// The keys of docs/model.md §2, in the order of its table: the SLIP's,
/// then the rigid plant's.
const MODEL_KEYS: [&str; 31] = [
    "m",
    "g",
    "k",
    "d",
    "l0",
    "s_max",
    "f_min",
    "f_max",
    "gamma",
    "p",
    "theta_n",
    "c_up",
    "c_down",
    "bezier",
    "swing",
    // The integrator's pair (issue #14): beside the tolerances it sets.
    "method",
    "rtol",
    "atol",
    "foot_mass",
    "inertia_xx",
    "inertia_yy",
    "inertia_zz",
    "rotor_arm",
    "rotor_min",
    "rotor_max",
    "rotor_c_tau",
    "attitude_rate",
    "attitude_kp",
    "attitude_kd",
    "attitude_ki",
    "stance_attitude",
];

/// Degrees are converted by one multiplication by π/180 (`f64::to_radians`),
/// so the result may differ from `x π / 180` evaluated another way by a few
/// units in the last place.
const DEG_TOL: f64 = 4.0 * f64::EPSILON;

fn set(args: &[&str]) -> Result<Params, ParamError> {
    let sets: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    Params::resolve(None, &sets)
}

/// A struct in which every field differs from `pogox`, with floats that need
/// all 17 significant digits, to prove the TOML file round-trips exactly.
fn modified() -> Params {
    Params {
        m: 2.9876543210987654,
        g: 9.80665,
        k: 4848.123456789012,
        d: 0.0,
        l0: 0.4123456789012345,
        s_max: 0.30000000000000004,
        f_min: 12.345678901234567,
        f_max: 30.000000000000004,
        gamma: 77.77777777777777,
        p: 3.3e-7,
        theta_n: -0.1,
        c_up: 1.0 / 3.0,
        c_down: 1.0,
        bezier: Bezier::new(&[0.0, 0.1, 0.9, 1.0]).unwrap(),
        swing: Swing::Hold,
        method: Method::Vern65,
        rtol: 3e-11,
        atol: 1.2345678901234566e-13,
        foot_mass: 0.012345678901234567,
        inertia_xx: 0.011111111111111112,
        inertia_yy: 0.022222222222222223,
        inertia_zz: 0.030000000000000002,
        rotor_arm: 0.21000000000000002,
        rotor_min: 0.1,
        rotor_max: 12.345678901234567,
        rotor_c_tau: 0.0123456789,
        attitude_rate: 333.3333333333333,
        attitude_kp: 1234.5678901234567,
        attitude_kd: 0.0,
        attitude_ki: 1.0 / 7.0,
        stance_attitude: StanceAttitude::Track,
    }
}

#[test]
fn keys_follow_the_model_table() {
    let keys: Vec<&str> = KEYS.iter().map(|info| info.key).collect();
    assert_eq!(keys, MODEL_KEYS);
    assert!(KEYS
        .iter()
        .all(|info| !info.unit.is_empty() && !info.description.is_empty()));
}

#[test]
fn preset_is_valid() {
    assert!(Params::pogox().validate().is_ok());
    assert_eq!(set(&[]).unwrap(), Params::pogox());
}

#[test]
fn to_toml_round_trips_the_preset() {
    let text = Params::pogox().to_toml();
    let back = Params::from_toml_str(&text, Path::new("pogox.toml")).unwrap();
    assert_eq!(back, Params::pogox());
}

#[test]
fn to_toml_round_trips_every_field_exactly() {
    let p = modified();
    let q = Params::pogox();
    // Every field differs from the preset, so a key left out of the file
    // (which would keep its preset value) breaks the round trip.
    let differs = [
        p.m != q.m,
        p.g != q.g,
        p.k != q.k,
        p.d != q.d,
        p.l0 != q.l0,
        p.s_max != q.s_max,
        p.f_min != q.f_min,
        p.f_max != q.f_max,
        p.gamma != q.gamma,
        p.p != q.p,
        p.theta_n != q.theta_n,
        p.c_up != q.c_up,
        p.c_down != q.c_down,
        p.bezier != q.bezier,
        p.swing != q.swing,
        p.rtol != q.rtol,
        p.atol != q.atol,
        p.foot_mass != q.foot_mass,
        p.inertia_xx != q.inertia_xx,
        p.inertia_yy != q.inertia_yy,
        p.inertia_zz != q.inertia_zz,
        p.rotor_arm != q.rotor_arm,
        p.rotor_min != q.rotor_min,
        p.rotor_max != q.rotor_max,
        p.rotor_c_tau != q.rotor_c_tau,
        p.attitude_rate != q.attitude_rate,
        p.attitude_kp != q.attitude_kp,
        p.attitude_kd != q.attitude_kd,
        p.attitude_ki != q.attitude_ki,
        p.stance_attitude != q.stance_attitude,
    ];
    assert!(differs.iter().all(|&d| d), "{differs:?}");
    p.validate().unwrap();
    let back = Params::from_toml_str(&p.to_toml(), Path::new("modified.toml")).unwrap();
    assert_eq!(back, p);
}

#[test]
fn floats_round_trip_bit_for_bit() {
    // Extremes of the f64 range and values whose shortest form is long or
    // exponential; all are valid stiffnesses (> 0, finite).
    let values = [
        5e-324,
        2.2250738585072014e-308,
        1e-10,
        0.1 + 0.2,
        1.0,
        15.0,
        4848.5,
        1e15,
        1e16,
        123456789012345680.0,
        f64::MAX,
    ];
    for k in values {
        let p = Params {
            k,
            ..Params::pogox()
        };
        let back = Params::from_toml_str(&p.to_toml(), Path::new("k.toml")).unwrap();
        assert_eq!(back.k.to_bits(), k.to_bits(), "k = {k:?}");
    }
}

#[test]
fn to_toml_writes_one_commented_line_per_key() {
    let text = Params::pogox().to_toml();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with('#'), "{}", lines[0]);
    assert_eq!(lines.len(), 1 + KEYS.len());
    for (line, key) in lines[1..].iter().zip(MODEL_KEYS) {
        assert!(line.starts_with(&format!("{key} = ")), "{line}");
        assert!(line.contains("  # "), "{line}");
    }
    assert!(text.contains("d = 15.0 "), "{text}");
    assert!(text.contains("rtol = 1e-10 "), "{text}");
    assert!(text.contains("bezier = [0.0, 0.0, 1.0, 1.0] "), "{text}");
    assert!(text.contains("swing = \"bezier\" "), "{text}");
    assert!(text.contains("# N/m, leg stiffness"), "{text}");
    assert!(text.contains("inertia_yy = 0.013 "), "{text}");
    assert!(text.contains("stance_attitude = \"free\" "), "{text}");
    assert!(
        text.contains("# kg·m², rigid plant: body inertia about its pitch axis"),
        "{text}"
    );
}

#[test]
fn every_rule_refuses_its_bad_values() {
    // (override, key named in the error). Defaults: m = 2.5, g = 9.81,
    // l0 = 0.35, f_min = 15.25, so m g = 24.525 N.
    let cases = [
        ("m=0", "m"),
        ("m=-1", "m"),
        ("m=nan", "m"),
        ("m=inf", "m"),
        ("m=-inf", "m"),
        ("g=0", "g"),
        ("g=-9.81", "g"),
        ("g=nan", "g"),
        ("k=-1", "k"),
        ("k=0", "k"),
        ("k=inf", "k"),
        ("d=-0.1", "d"),
        ("d=nan", "d"),
        ("d=inf", "d"),
        ("l0=0", "l0"),
        ("l0=-0.35", "l0"),
        ("l0=-inf", "l0"),
        ("s_max=0", "s_max"),
        ("s_max=0.36", "s_max"),
        ("s_max=-inf", "s_max"),
        ("f_min=-1", "f_min"),
        ("f_min=30", "f_min"),
        ("f_min=24.53", "f_min"),
        ("f_min=nan", "f_min"),
        ("f_max=15", "f_max"),
        ("f_max=nan", "f_max"),
        ("f_max=inf", "f_max"),
        ("gamma=0", "gamma"),
        ("gamma=-50", "gamma"),
        ("gamma=inf", "gamma"),
        ("p=-1e-4", "p"),
        ("p=inf", "p"),
        ("p=nan", "p"),
        ("theta_n=1.5707963267948966", "theta_n"),
        ("theta_n=-2", "theta_n"),
        ("theta_n=90deg", "theta_n"),
        ("theta_n=nan", "theta_n"),
        ("theta_n=-inf", "theta_n"),
        ("c_up=0", "c_up"),
        ("c_up=1.0000001", "c_up"),
        ("c_up=nan", "c_up"),
        ("c_down=0", "c_down"),
        ("c_down=-0.5", "c_down"),
        ("c_down=inf", "c_down"),
        ("bezier=[0.1, 1]", "bezier"),
        ("bezier=[0, 0.9]", "bezier"),
        ("bezier=[0, nan, 1]", "bezier"),
        ("bezier=[0, inf, 1]", "bezier"),
        ("bezier=[nan, 1]", "bezier"),
        ("rtol=0", "rtol"),
        ("rtol=1", "rtol"),
        ("rtol=1e-300", "rtol"),
        ("rtol=-1e-10", "rtol"),
        ("rtol=2e-6", "rtol"),
        ("rtol=0.5", "rtol"),
        ("atol=1e-21", "atol"),
        ("atol=1e-5", "atol"),
        ("rtol=nan", "rtol"),
        ("atol=0", "atol"),
        ("atol=-1e-12", "atol"),
        ("atol=inf", "atol"),
        // The rigid plant's keys (m = 2.5 kg, inertia (0.013, 0.013, 0.010)).
        ("foot_mass=0", "foot_mass"),
        ("foot_mass=-0.1", "foot_mass"),
        ("foot_mass=nan", "foot_mass"),
        ("inertia_xx=0", "inertia_xx"),
        ("inertia_yy=-0.01", "inertia_yy"),
        ("inertia_zz=inf", "inertia_zz"),
        ("inertia_zz=0.027", "inertia_zz"),
        ("inertia_xx=0.0231", "inertia_xx"),
        ("inertia_yy=1", "inertia_yy"),
        ("rotor_arm=0", "rotor_arm"),
        ("rotor_arm=nan", "rotor_arm"),
        ("rotor_min=-1", "rotor_min"),
        ("rotor_min=10", "rotor_max"),
        ("rotor_max=0", "rotor_max"),
        ("rotor_max=inf", "rotor_max"),
        ("rotor_c_tau=0", "rotor_c_tau"),
        ("rotor_c_tau=-0.016", "rotor_c_tau"),
        ("attitude_rate=0", "attitude_rate"),
        ("attitude_rate=-1000", "attitude_rate"),
        ("attitude_rate=inf", "attitude_rate"),
        ("attitude_kp=-1", "attitude_kp"),
        ("attitude_kd=-75", "attitude_kd"),
        ("attitude_ki=nan", "attitude_ki"),
    ];
    for (arg, want) in cases {
        let mut p = Params::pogox();
        p.apply_set(arg)
            .unwrap_or_else(|e| panic!("{arg}: the override itself failed: {e}"));
        let err = p.validate().expect_err(arg);
        match &err {
            ParamError::Invalid { key, .. } => assert_eq!(*key, want, "{arg}: {err}"),
            other => panic!("{arg}: expected Invalid, got {other:?}"),
        }
        let message = err.to_string();
        assert!(message.contains(&format!("`{want}`")), "{arg}: {message}");
        // The same value through `resolve` gives the same refusal.
        assert!(matches!(set(&[arg]), Err(ParamError::Invalid { key, .. }) if key == want));
    }
}

#[test]
fn boundary_values_are_accepted() {
    let cases = [
        "d=0",
        "p=0",
        "f_min=0",
        "f_max=15.25",
        "s_max=0.35",
        "c_up=1",
        "c_down=1",
        "theta_n=1.5707963267948963",
        "theta_n=-89.9deg",
        "bezier=[0, 1]",
        "bezier=[0, -3, 0.5, 2, 1, 1, 1, 1]",
        "atol=1e-20",
        "atol=1e-6",
        "rtol=1e-6",
        "foot_mass=2.4999",
        "inertia_zz=0.026",
        "rotor_min=9.99",
        "attitude_kp=0",
        "attitude_kd=0",
        "attitude_ki=0",
    ];
    for arg in cases {
        assert!(set(&[arg]).is_ok(), "{arg}: {:?}", set(&[arg]));
    }
}

#[test]
fn messages_name_the_rule_and_its_numbers() {
    let message = set(&["k=-1"]).unwrap_err().to_string();
    assert_eq!(
        message,
        "invalid parameter `k` = -1.0: must be > 0 (leg stiffness, N/m)"
    );
    let message = set(&["f_min=30"]).unwrap_err().to_string();
    assert!(message.contains("must be < m g = 24.525 N"), "{message}");
    let message = set(&["f_max=15"]).unwrap_err().to_string();
    assert!(message.contains("must be ≥ f_min = 15.25 N"), "{message}");
    let message = set(&["s_max=0.4"]).unwrap_err().to_string();
    assert!(message.contains("(0, 0.35] m"), "{message}");
    let message = set(&["atol=nan"]).unwrap_err().to_string();
    assert!(message.contains("= NaN: must be finite"), "{message}");
    let message = set(&["foot_mass=-1"]).unwrap_err().to_string();
    assert!(message.contains("must be > 0"), "{message}");
    assert!(message.contains("(rigid plant: foot mass"), "{message}");
    // A foot heavier than the robot is the rigid model's to refuse (its
    // body mass), not the SLIP's, whose mass may be anything.
    let heavy = set(&["foot_mass=3"]).unwrap();
    let why = slipsearch::rigid::RigidParams::from_slip(&heavy)
        .validate()
        .unwrap_err()
        .to_string();
    assert!(
        why.contains("body_mass") && why.contains("lower foot_mass or raise m"),
        "{why}"
    );
    let message = set(&["rotor_max=0.5", "rotor_min=1"])
        .unwrap_err()
        .to_string();
    assert!(message.contains("must be > rotor_min = 1.0 N"), "{message}");
    // The triangle inequality names the moments it compares.
    assert_eq!(
        set(&["inertia_zz=0.03"]).unwrap_err().to_string(),
        "invalid parameter `inertia_zz` = 0.03: must be ≤ inertia_xx + inertia_yy = 0.013 + \
         0.013 = 0.026 kg·m²: principal moments of inertia obey the triangle inequality \
         (rigid plant: body inertia about its yaw axis, kg·m²)"
    );
    let message = set(&["inertia_yy=0.5", "inertia_xx=0.02"])
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("invalid parameter `inertia_yy` = 0.5"),
        "{message}"
    );
    assert!(
        message.contains("inertia_xx + inertia_zz = 0.02 + 0.01 = 0.03"),
        "{message}"
    );
}

/// Principal moments obey `I_a ≤ I_b + I_c`, equal for a flat plate; a
/// plate whose moments are written as decimals whose sum rounds below the
/// third (0.3 + 0.6 = 0.8999999999999999) is still a plate.
#[test]
fn a_flat_plate_meets_the_triangle_inequality() {
    let (a, b) = (0.3, 0.6);
    assert!(a + b < 0.9, "the sum rounds below: {}", a + b);
    let p = set(&["inertia_xx=0.3", "inertia_yy=0.6", "inertia_zz=0.9"]).unwrap();
    assert_eq!(p.inertia(), [0.3, 0.6, 0.9]);
    for order in [
        ["inertia_xx=0.9", "inertia_yy=0.3", "inertia_zz=0.6"],
        ["inertia_xx=0.6", "inertia_yy=0.9", "inertia_zz=0.3"],
    ] {
        assert!(set(&order).is_ok(), "{order:?}");
    }
    // A little more than a plate is no body.
    assert!(matches!(
        set(&["inertia_xx=0.3", "inertia_yy=0.6", "inertia_zz=0.9000001"]),
        Err(ParamError::Invalid {
            key: "inertia_zz",
            ..
        })
    ));
    // A moment already refused on its own is reported at its own key, not
    // as another's triangle.
    assert!(matches!(
        set(&["inertia_yy=-1"]),
        Err(ParamError::Invalid {
            key: "inertia_yy",
            ..
        })
    ));
}

#[test]
fn first_bad_key_in_table_order_is_reported() {
    // atol, k and m are all bad; m comes first in the table.
    let err = set(&["atol=0", "k=-1", "m=-1"]).unwrap_err();
    assert!(
        matches!(err, ParamError::Invalid { key: "m", .. }),
        "{err:?}"
    );
}

#[test]
fn each_key_sets_its_own_field() {
    let p = set(&[
        "m=3",
        "g=9.80665",
        "k=6000",
        "d=1.5",
        "l0=0.4",
        "s_max=0.2",
        "f_min=1",
        "f_max=2",
        "gamma=10",
        "p=0.5",
        "theta_n=0.05",
        "c_up=0.5",
        "c_down=0.25",
        "bezier=[0, 0.2, 0.8, 1]",
        "swing=hold",
        "rtol=1e-8",
        "atol=1e-9",
        "foot_mass=0.2",
        "inertia_xx=0.01",
        "inertia_yy=0.02",
        "inertia_zz=0.025",
        "rotor_arm=0.2",
        "rotor_min=0.5",
        "rotor_max=8",
        "rotor_c_tau=0.02",
        "attitude_rate=500",
        "attitude_kp=100",
        "attitude_kd=20",
        "attitude_ki=300",
        "stance_attitude=track",
    ])
    .unwrap();
    assert_eq!(
        (p.m, p.g, p.k, p.d, p.l0, p.s_max, p.f_min, p.f_max),
        (3.0, 9.80665, 6000.0, 1.5, 0.4, 0.2, 1.0, 2.0)
    );
    assert_eq!(
        (p.gamma, p.p, p.theta_n, p.c_up, p.c_down, p.rtol, p.atol),
        (10.0, 0.5, 0.05, 0.5, 0.25, 1e-8, 1e-9)
    );
    assert_eq!(p.bezier.coeffs(), [0.0, 0.2, 0.8, 1.0]);
    assert_eq!(p.swing, Swing::Hold);
    assert_eq!(
        (p.foot_mass, p.inertia_xx, p.inertia_yy, p.inertia_zz),
        (0.2, 0.01, 0.02, 0.025)
    );
    assert_eq!(
        (p.rotor_arm, p.rotor_min, p.rotor_max, p.rotor_c_tau),
        (0.2, 0.5, 8.0, 0.02)
    );
    assert_eq!(
        (p.attitude_rate, p.attitude_kp, p.attitude_kd, p.attitude_ki),
        (500.0, 100.0, 20.0, 300.0)
    );
    assert_eq!(p.stance_attitude, StanceAttitude::Track);
}

#[test]
fn later_overrides_win_and_spaces_are_trimmed() {
    let p = set(&["k=6000", " k = 7000 ", "swing = hold", "swing=\"bezier\""]).unwrap();
    assert_eq!(p.k, 7000.0);
    assert_eq!(p.swing, Swing::Bezier);
}

#[test]
fn integer_values_are_accepted_for_float_keys() {
    let p = set(&["k=6000"]).unwrap();
    assert_eq!(p.k, 6000.0);
    let p = Params::from_toml_str("k = 6000\nd = 0\n", Path::new("int.toml")).unwrap();
    assert_eq!((p.k, p.d), (6000.0, 0.0));
}

#[test]
fn theta_n_accepts_degrees() {
    let p = set(&["theta_n=10deg"]).unwrap();
    let want = 10.0 * std::f64::consts::PI / 180.0;
    assert!((p.theta_n - want).abs() <= DEG_TOL * want, "{}", p.theta_n);
    let p = Params::from_toml_str("theta_n = \"-5.5deg\"\n", Path::new("deg.toml")).unwrap();
    let want = -5.5 * std::f64::consts::PI / 180.0;
    assert!(
        (p.theta_n - want).abs() <= DEG_TOL * want.abs(),
        "{}",
        p.theta_n
    );
}

#[test]
fn unknown_key_lists_every_valid_key() {
    let err = Params::pogox().apply_set("kk=1").unwrap_err();
    assert!(
        matches!(&err, ParamError::UnknownKey { key } if key == "kk"),
        "{err:?}"
    );
    let message = err.to_string();
    assert_eq!(
        message,
        format!(
            "unknown parameter `kk`; valid keys are: {}",
            MODEL_KEYS.join(", ")
        )
    );
    let err = Params::from_toml_str("mass = 2.5\n", Path::new("u.toml")).unwrap_err();
    assert!(
        matches!(&err, ParamError::UnknownKey { key } if key == "mass"),
        "{err:?}"
    );
}

#[test]
fn malformed_set_is_refused() {
    for arg in ["k6000", "=5", " = 5", "", "swing"] {
        let err = Params::pogox().apply_set(arg).unwrap_err();
        assert!(
            matches!(&err, ParamError::MalformedSet { arg: a } if a == arg),
            "{arg:?}: {err:?}"
        );
        assert!(err.to_string().contains("expected key=value"), "{err}");
    }
}

#[test]
fn wrong_types_are_refused() {
    let cases = [
        ("k=\"abc\"", "k"),
        ("k=abc", "k"),
        ("k=", "k"),
        ("k=true", "k"),
        ("k=[1]", "k"),
        ("k=1 # comment", "k"),
        ("swing=fast", "swing"),
        ("swing=1", "swing"),
        ("swing=Hold", "swing"),
        ("bezier=[1]", "bezier"),
        ("bezier=[]", "bezier"),
        ("bezier=[0,1,2,3,4,5,6,7,1]", "bezier"),
        ("bezier=[0, \"a\", 1]", "bezier"),
        ("bezier=1", "bezier"),
        ("theta_n=abc", "theta_n"),
        ("theta_n=10rad", "theta_n"),
        ("theta_n=nandeg", "theta_n"),
        ("theta_n=[0.1]", "theta_n"),
        ("stance_attitude=fixed", "stance_attitude"),
        ("stance_attitude=Free", "stance_attitude"),
        ("stance_attitude=0", "stance_attitude"),
        ("foot_mass=heavy", "foot_mass"),
    ];
    for (arg, want) in cases {
        let err = Params::pogox().apply_set(arg).unwrap_err();
        match &err {
            ParamError::BadValue { key, .. } => assert_eq!(*key, want, "{arg}: {err}"),
            other => panic!("{arg}: expected BadValue, got {other:?}"),
        }
        assert!(err.to_string().contains(&format!("`{want}`")), "{err}");
    }
    let message = Params::pogox()
        .apply_set("swing=fast")
        .unwrap_err()
        .to_string();
    assert!(message.contains("\"fast\""), "{message}");
    assert!(message.contains("\"bezier\" or \"hold\""), "{message}");
    let message = Params::pogox()
        .apply_set("stance_attitude=fixed")
        .unwrap_err()
        .to_string();
    assert!(message.contains("\"free\" or \"track\""), "{message}");
}

#[test]
fn nested_tables_in_a_file_are_refused() {
    let err = Params::from_toml_str("[k]\nvalue = 1\n", Path::new("t.toml")).unwrap_err();
    assert!(
        matches!(err, ParamError::BadValue { key: "k", .. }),
        "{err:?}"
    );
    let err = Params::from_toml_str("bezier = { a = 1 }\n", Path::new("t.toml")).unwrap_err();
    assert!(
        matches!(err, ParamError::BadValue { key: "bezier", .. }),
        "{err:?}"
    );
}

#[test]
fn file_keys_left_out_keep_preset_values() {
    let p = Params::from_toml_str("k = 6000.0\nswing = \"hold\"\n", Path::new("p.toml")).unwrap();
    assert_eq!(
        p,
        Params {
            k: 6000.0,
            swing: Swing::Hold,
            ..Params::pogox()
        }
    );
    assert_eq!(
        Params::from_toml_str("", Path::new("empty.toml")).unwrap(),
        Params::pogox()
    );
}

/// A file written before the rigid plant's keys existed (the parameters of
/// the shipped table's sidecar as that version wrote them, kept in
/// `tests/integration/data/`) loads with their preset values, and a table
/// solved then still counts as solved with today's preset.
#[test]
fn files_without_the_rigid_keys_keep_their_preset_values() {
    let old = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/integration/data/params_before_rigid_keys.toml"),
    )
    .unwrap();
    let old = old.as_str();
    assert!(!old.contains("foot_mass") && !old.contains("stance_attitude"));
    let p = Params::from_toml_str(old, Path::new("gains_pogox.json")).unwrap();
    assert_eq!(p, Params::pogox());
    assert!(Params::pogox().matches_toml(old));
    // Only a SLIP key changed: the rigid keys keep their values.
    let p = Params::from_toml_str("m = 3.0\n", Path::new("old.toml")).unwrap();
    assert_eq!(
        (p.foot_mass, p.inertia(), p.stance_attitude),
        (0.1, [0.013, 0.013, 0.010], StanceAttitude::Free)
    );
    // A rigid key changed: it is part of the parameter set.
    let mut light = Params::pogox();
    light.foot_mass = 0.001;
    assert!(!light.matches_toml(old));
}

#[test]
fn file_values_are_validated() {
    let err = Params::from_toml_str("k = -1\n", Path::new("bad.toml")).unwrap_err();
    assert!(
        matches!(err, ParamError::Invalid { key: "k", .. }),
        "{err:?}"
    );
    let err = Params::from_toml_str("m = nan\n", Path::new("nan.toml")).unwrap_err();
    assert!(
        matches!(err, ParamError::Invalid { key: "m", .. }),
        "{err:?}"
    );
}

#[test]
fn missing_file_is_a_read_error_naming_the_path() {
    let path = Path::new("/nonexistent/slipsearch/params.toml");
    let err = Params::from_file(path).unwrap_err();
    assert!(
        matches!(&err, ParamError::Read { path: p, .. } if p == path),
        "{err:?}"
    );
    let message = err.to_string();
    assert!(
        message.contains("/nonexistent/slipsearch/params.toml"),
        "{message}"
    );
    let err = Params::resolve(Some(path), &[]).unwrap_err();
    assert!(matches!(err, ParamError::Read { .. }), "{err:?}");
}

#[test]
fn malformed_toml_is_an_error_with_line_and_column() {
    let text = "m = 2.5\nk = = 3\n";
    let err = Params::from_toml_str(text, Path::new("bad.toml")).unwrap_err();
    match &err {
        ParamError::Toml { path, message } => {
            assert_eq!(path, &PathBuf::from("bad.toml"));
            assert!(message.contains("line 2, column 5"), "{message}");
        }
        other => panic!("expected Toml, got {other:?}"),
    }
    assert!(err.to_string().contains("`bad.toml`"), "{err}");
    // A duplicated key is a TOML error too.
    let err = Params::from_toml_str("k = 1\nk = 2\n", Path::new("dup.toml")).unwrap_err();
    assert!(matches!(err, ParamError::Toml { .. }), "{err:?}");
}

#[test]
fn resolve_applies_file_then_overrides_then_validates() {
    let dir = Scratch::new("params-resolve");
    let path = dir.join("p.toml");
    // The file alone is invalid (k < 0); the override repairs it, because only
    // the final set is validated.
    std::fs::write(&path, "k = -1\nd = 3\n").unwrap();
    let p = Params::resolve(Some(&path), &["k=6000".to_string()]).unwrap();
    assert_eq!((p.k, p.d), (6000.0, 3.0));
    assert!(matches!(
        Params::from_file(&path),
        Err(ParamError::Invalid { key: "k", .. })
    ));
    std::fs::write(&path, Params::pogox().to_toml()).unwrap();
    assert_eq!(Params::from_file(&path).unwrap(), Params::pogox());
}

#[test]
fn parse_angle_reads_radians_and_degrees() {
    assert_eq!(parse_angle("0.1"), Some(0.1));
    assert_eq!(parse_angle(" -0.25 "), Some(-0.25));
    assert_eq!(parse_angle("0"), Some(0.0));
    let ten = parse_angle("10deg").unwrap();
    let want = 10.0 * std::f64::consts::PI / 180.0;
    assert!((ten - want).abs() <= DEG_TOL * want, "{ten}");
    let neg = parse_angle("-5.5 deg").unwrap();
    let want = -5.5 * std::f64::consts::PI / 180.0;
    assert!((neg - want).abs() <= DEG_TOL * want.abs(), "{neg}");
    assert_eq!(parse_angle("180deg"), Some(std::f64::consts::PI));
    for bad in ["abc", "deg", "", "10degg", "10 rad", "1,5"] {
        assert_eq!(parse_angle(bad), None, "{bad:?}");
    }
    // Non-finite angles are refused here, so callers only see finite ones.
    for non_finite in ["nan", "NaN", "inf", "-inf", "nandeg", "infdeg", "1e309"] {
        assert_eq!(parse_angle(non_finite), None, "{non_finite:?}");
    }
}
