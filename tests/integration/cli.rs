//! The `slipsearch` command line, run as a separate process: bad input is
//! refused with exit code 2 and a message naming the problem (never a panic),
//! and the numbers the success paths print are checked against each other
//! (orbit JSON against its own text summary, the orbit against one step of
//! the map, the degree parser against the radian value written out).
//!
//! Exact comparisons of printed floats read the literal from the output with
//! Rust's `str::parse::<f64>` (correctly rounded), not through `serde_json`'s
//! best-effort float parser, so that a value passed back to the binary with
//! `{:?}` carries the same bits the binary printed.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde_json::Value;
use slipsearch::params::KEYS;

use crate::fixtures::{command_line, shipped_table, shipped_table_path, PUSH, TARGET};
use crate::util::{slipsearch, Scratch};

/// The conservative model (no damper, no thrust, the leg held), which
/// `orbit` refuses and `map` serves.
const CONSERVATIVE: [&str; 8] = [
    "--set",
    "d=0",
    "--set",
    "f_min=0",
    "--set",
    "f_max=0",
    "--set",
    "swing=hold",
];

/// One finished run of the binary.
struct Run {
    args: Vec<String>,
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

impl Run {
    /// Panics (fails the test) when the process panicked, whatever its exit
    /// code: a panic is never an acceptable way to report anything.
    fn assert_no_panic(&self) {
        for word in ["panicked", "RUST_BACKTRACE"] {
            assert!(
                !self.stderr.contains(word) && !self.stdout.contains(word),
                "`slipsearch {}` panicked:\n{}",
                self.args.join(" "),
                self.stderr
            );
        }
        assert_ne!(self.code, Some(101), "{}", self.describe());
    }

    fn describe(&self) -> String {
        format!(
            "`slipsearch {}` exited with {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
            self.args.join(" "),
            self.code,
            self.stdout,
            self.stderr
        )
    }
}

fn slip<S: AsRef<str>>(args: &[S]) -> Run {
    let args: Vec<String> = args.iter().map(|a| a.as_ref().to_owned()).collect();
    let out = slipsearch(&args);
    Run {
        args,
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).expect("stdout is not UTF-8"),
        stderr: String::from_utf8(out.stderr).expect("stderr is not UTF-8"),
    }
}

/// Runs the binary and expects success: exit 0, no panic.
fn ok<S: AsRef<str>>(args: &[S]) -> Run {
    let run = slip(args);
    run.assert_no_panic();
    assert_eq!(run.code, Some(0), "{}", run.describe());
    run
}

/// Runs the binary and expects bad input: exit 2, nothing on stdout, no
/// panic, and every `needle` in stderr. Returns stderr.
fn bad_input<S: AsRef<str>>(args: &[S], needles: &[&str]) -> String {
    let run = slip(args);
    run.assert_no_panic();
    assert_eq!(run.code, Some(2), "{}", run.describe());
    assert!(
        run.stdout.is_empty(),
        "bad input printed a result: {}",
        run.describe()
    );
    for needle in needles {
        assert!(
            run.stderr.contains(needle),
            "stderr does not mention {needle:?}: {}",
            run.describe()
        );
    }
    run.stderr
}

/// `orbit --height 1.1 --vel 0.5` followed by `extra`.
fn orbit_with(extra: &[&str]) -> Vec<String> {
    command_line("orbit", extra)
}

/// `map --z 1.1 --vel 0.5 --u <u>` followed by `extra`.
fn map_with(u: &str, extra: &[&str]) -> Vec<String> {
    ["map", "--z", "1.1", "--vel", "0.5", "--u", u]
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
}

/// `m, g, k, …, atol`, as the unknown-key message lists them.
fn valid_key_list() -> String {
    KEYS.iter()
        .map(|info| info.key)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A parameter file in a scratch folder of its own (`tag` names both);
/// removed with the folder when dropped.
struct TempFile {
    path: PathBuf,
    _dir: Scratch,
}

impl TempFile {
    fn new(tag: &str, contents: &str) -> TempFile {
        let file = TempFile::path_only(tag);
        std::fs::write(&file.path, contents).expect("cannot write a temporary file");
        file
    }

    /// A path that is not created.
    fn path_only(tag: &str) -> TempFile {
        let dir = Scratch::new(&format!("cli-{tag}"));
        TempFile {
            path: dir.join(format!("{tag}.toml")),
            _dir: dir,
        }
    }

    fn path(&self) -> &Path {
        &self.path
    }

    fn arg(&self) -> String {
        self.path
            .to_str()
            .expect("temporary path is not UTF-8")
            .to_owned()
    }
}

/// The literal text of the number `"key": <number>` in pretty-printed JSON.
fn json_literal<'a>(json: &'a str, key: &str) -> &'a str {
    let tag = format!("\"{key}\": ");
    let start = json
        .find(&tag)
        .unwrap_or_else(|| panic!("no key {key:?} in\n{json}"))
        + tag.len();
    let rest = &json[start..];
    let end = rest.find([',', '\n', '}']).unwrap_or(rest.len());
    rest[..end].trim()
}

/// The number `key` of pretty-printed JSON, with the bits the binary printed.
fn json_f64(json: &str, key: &str) -> f64 {
    let text = json_literal(json, key);
    text.parse()
        .unwrap_or_else(|e| panic!("{key} = {text:?} is not a number: {e}"))
}

fn parse_json(run: &Run) -> Value {
    serde_json::from_str(&run.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", run.describe()))
}

/// `orbit --height 1.1 --vel 0.5 --json`, run once for the whole suite.
fn orbit_json() -> &'static (Run, Value) {
    static ORBIT_JSON: OnceLock<(Run, Value)> = OnceLock::new();
    ORBIT_JSON.get_or_init(|| {
        let run = ok(&orbit_with(&["--json"]));
        let value = parse_json(&run);
        (run, value)
    })
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number: {}", v[key]))
}

fn rel_diff(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

// ---------------------------------------------------------------------------
// Bad input: exit code 2, a message naming the problem, no panic.
// ---------------------------------------------------------------------------

#[test]
fn every_parameter_rule_is_refused_with_the_key_named() {
    // (override, key, words of the rule the message must state)
    let cases: &[(&str, &str, &str)] = &[
        ("m=0", "m", "must be > 0"),
        ("m=-1", "m", "must be > 0"),
        ("g=0", "g", "must be > 0"),
        ("k=0", "k", "must be > 0"),
        ("d=-1", "d", "must be ≥ 0"),
        ("l0=0", "l0", "must be > 0"),
        ("s_max=0", "s_max", "(0, l0]"),
        ("f_min=-1", "f_min", "must be ≥ 0"),
        ("f_max=10", "f_max", "f_min = 15.25"),
        ("f_min=30", "f_min", "m g = 24.525"),
        ("gamma=0", "gamma", "must be > 0"),
        ("p=-1", "p", "must be ≥ 0"),
        ("theta_n=2", "theta_n", "π/2"),
        ("c_up=0", "c_up", "(0, 1]"),
        ("c_up=1.5", "c_up", "(0, 1]"),
        ("c_down=0", "c_down", "(0, 1]"),
        (
            "bezier=[0.1,0,1,1]",
            "bezier",
            "first coefficient must be 0",
        ),
        ("bezier=[0,0,1,0.9]", "bezier", "last coefficient must be 1"),
        ("rtol=0", "rtol", "[1e-14, 1e-6]"),
        ("atol=0", "atol", "[1e-20, 1e-6]"),
        ("rtol=1", "rtol", "[1e-14, 1e-6]"),
        ("rtol=0.1", "rtol", "energy balance"),
        ("rtol=1e-4", "rtol", "energy balance"),
        ("atol=1e-300", "atol", "overflows the error weights"),
        ("atol=1e-3", "atol", "energy balance"),
    ];
    for &(set, key, rule) in cases {
        let quoted = format!("`{key}`");
        let stderr = bad_input(&orbit_with(&["--set", set]), &[&quoted, rule]);
        assert!(
            stderr.contains("invalid parameter"),
            "--set {set}: {stderr}"
        );
        // Only the broken key is blamed.
        for other in KEYS.iter().filter(|info| info.key != key) {
            assert!(
                !stderr.contains(&format!("`{}`", other.key)),
                "--set {set} blames `{}` too: {stderr}",
                other.key
            );
        }
    }
}

#[test]
fn non_finite_parameters_are_refused() {
    for (set, key) in [("k=nan", "`k`"), ("m=inf", "`m`"), ("d=-inf", "`d`")] {
        bad_input(&orbit_with(&["--set", set]), &[key, "must be finite"]);
    }
}

#[test]
fn non_finite_orbit_request_is_refused() {
    let cases: &[(&[&str], &str)] = &[
        (&["orbit", "--height", "nan", "--vel", "0.5"], "--height"),
        (&["orbit", "--height", "1.1", "--vel", "inf"], "--vel"),
        (&["orbit", "--height", "-inf", "--vel", "0.5"], "--height"),
    ];
    for &(args, name) in cases {
        bad_input(args, &[name, "finite"]);
    }
}

#[test]
fn non_finite_map_input_is_refused() {
    let cases: &[(&[&str], &str)] = &[
        (&["map", "--z", "nan", "--vel", "0.5", "--u", "0.03"], "--z"),
        (
            &["map", "--z", "1.1", "--vel", "-inf", "--u", "0.03"],
            "--vel",
        ),
        (
            &[
                "map", "--z", "1.1", "--vel", "0.5", "--u", "0.03", "--height", "inf",
            ],
            "--height",
        ),
    ];
    for &(args, name) in cases {
        bad_input(args, &[name, "finite"]);
    }
    // A non-finite angle is "not an angle".
    bad_input(&map_with("nan", &[]), &["--u", "not an angle"]);
}

#[test]
fn orbit_apex_below_touchdown_height_is_refused() {
    let stderr = bad_input(
        &["orbit", "--height", "0.3", "--vel", "0"],
        &["--height", "touchdown height", "l0 = 0.35"],
    );
    assert!(stderr.contains("0.3 m"), "{stderr}");
}

#[test]
fn map_apex_below_touchdown_height_is_refused() {
    let stderr = bad_input(
        &["map", "--z", "0.3", "--vel", "0.5", "--u", "0.03"],
        &["touchdown height", "foot would start in the ground"],
    );
    // The touchdown height it states is l0 cos u = 0.35 cos 0.03 (the leg
    // is vertical at the apex, so the touchdown command is the binding one),
    // printed in full beside the apex it is compared with.
    let z_td = 0.35 * 0.03f64.cos();
    let stated: f64 = stderr
        .split("touchdown height ")
        .nth(1)
        .and_then(|t| t.split(" m").next())
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or_else(|| panic!("no touchdown height in {stderr}"));
    assert!(
        (stated - z_td).abs() < 1e-12,
        "{stated} vs {z_td}: {stderr}"
    );
}

#[test]
fn missing_params_file_names_the_path() {
    let missing = TempFile::path_only("missing");
    assert!(!missing.path().exists());
    let path = missing.arg();
    bad_input(
        &orbit_with(&["--params", &path]),
        &[&path, "cannot read parameter file"],
    );
}

#[test]
fn malformed_params_file_names_the_file_and_toml() {
    let file = TempFile::new("malformed", "k = = 3\n");
    let path = file.arg();
    bad_input(
        &orbit_with(&["--params", &path]),
        &[&path, "TOML", "line 1"],
    );
}

#[test]
fn params_file_with_unknown_key_lists_valid_keys() {
    let file = TempFile::new("unknown-key", "k = 6000.0\nstiffness = 3\n");
    bad_input(
        &orbit_with(&["--params", &file.arg()]),
        &["`stiffness`", "valid keys are", &valid_key_list()],
    );
}

#[test]
fn malformed_set_is_refused() {
    for arg in ["k6000", "=5"] {
        let quoted = format!("`{arg}`");
        bad_input(
            &orbit_with(&["--set", arg]),
            &["malformed --set", &quoted, "key=value"],
        );
    }
}

#[test]
fn unknown_set_key_lists_valid_keys() {
    bad_input(
        &orbit_with(&["--set", "kk=1"]),
        &["unknown parameter `kk`", &valid_key_list()],
    );
}

#[test]
fn wrong_type_set_value_is_refused() {
    bad_input(
        &orbit_with(&["--set", "swing=fast"]),
        &["`swing`", "fast", "\"bezier\" or \"hold\""],
    );
    bad_input(
        &orbit_with(&["--set", "k=stiff"]),
        &["`k`", "expected a number"],
    );
}

#[test]
fn map_u_that_is_not_an_angle_is_refused() {
    bad_input(
        &map_with("abc", &[]),
        &["--u `abc`", "not an angle", "2deg"],
    );
}

#[test]
fn map_u_beyond_90_degrees_is_refused() {
    for u in ["100deg", "-90deg"] {
        bad_input(&map_with(u, &[]), &["touchdown angle", "(−π/2, π/2)"]);
    }
}

#[test]
fn missing_required_argument_is_a_usage_error() {
    bad_input(
        &["map", "--z", "1.1", "--vel", "0.5"],
        &["required", "--u <U>", "Usage:"],
    );
    bad_input(
        &["orbit", "--height", "1.1"],
        &["required", "--vel", "Usage:"],
    );
    bad_input(
        &["orbit", "--height", "1.1x", "--vel", "0.5"],
        &["invalid value '1.1x'", "--height"],
    );
}

#[test]
fn conservative_model_orbit_is_refused_and_points_to_map() {
    bad_input(
        &orbit_with(&CONSERVATIVE),
        &["conservative", "singular", "slipsearch map"],
    );
}

// ---------------------------------------------------------------------------
// Success paths with checked numbers.
// ---------------------------------------------------------------------------

#[test]
fn orbit_json_is_complete_and_consistent() {
    let (run, v) = orbit_json();
    let keys = [
        "h_d",
        "v_d",
        "converged",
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
        "t_descent",
        "t_stance",
        "t_ascent",
        "theta_lo",
        "max_compression",
        "stroke_ok",
        "peak_thrust",
        "thrust_impulse",
        "step_length",
        "rhs_evals",
        "method",
    ];
    let object = v.as_object().expect("orbit JSON is not an object");
    for key in keys {
        assert!(
            object.contains_key(key),
            "orbit JSON lacks {key:?}:\n{}",
            run.stdout
        );
    }
    assert_eq!(num(v, "h_d"), 1.1);
    assert_eq!(num(v, "v_d"), 0.5);
    assert_eq!(v["converged"], Value::Bool(true), "{}", run.stdout);
    assert_eq!(v["stroke_ok"], Value::Bool(true), "{}", run.stdout);
    assert!(v["iterations"].as_u64().is_some_and(|n| n >= 1));
    assert!(v["rhs_evals"].as_u64().is_some_and(|n| n > 0));

    let residual = num(v, "residual");
    assert!((0.0..=1e-9).contains(&residual), "residual {residual}");

    let z_star = num(v, "z_star");
    assert!((z_star - 1.1).abs() < 0.01, "z* = {z_star}");
    assert!(
        (num(v, "height_error") - (z_star - 1.1)).abs() < 1e-15,
        "height_error ≠ z* − h_d"
    );
    // Foot ahead at touchdown when moving forward (docs/model.md §1 sign), and
    // the leg angle reached is the command.
    let u_star = num(v, "u_star");
    assert!(u_star > 0.0 && u_star < 0.2, "u* = {u_star}");

    // Deadbeat gain K = −A/B, and open-loop unstable A > 1 (docs/model.md §7).
    let (a, b, k) = (num(v, "A"), num(v, "B"), num(v, "K"));
    assert!(rel_diff(k, -a / b) <= 1e-12, "K = {k}, −A/B = {}", -a / b);
    assert!(
        a > 1.0,
        "A = {a}: the S2S velocity dynamics should be open-loop unstable"
    );

    // J is 2×2; its velocity row's ∂xd'/∂xd is A; the energy controller
    // makes the height eigenvalue ≈ 0 and the velocity one ≈ A > 1.
    let j: Vec<Vec<f64>> = v["J"]
        .as_array()
        .expect("J is not an array")
        .iter()
        .map(|row| {
            row.as_array()
                .expect("a row of J is not an array")
                .iter()
                .map(|x| x.as_f64().expect("an entry of J is not a number"))
                .collect()
        })
        .collect();
    assert_eq!(j.len(), 2, "J = {:?}", j);
    assert!(j.iter().all(|row| row.len() == 2), "J = {j:?}");
    assert!(
        rel_diff(j[1][1], a) <= 1e-12,
        "J[1][1] = {} vs A = {a}",
        j[1][1]
    );
    let eig = v["eigenvalues"]
        .as_array()
        .expect("eigenvalues not an array");
    assert_eq!(eig.len(), 2);
    let modulus = |e: &Value| num(e, "re").hypot(num(e, "im"));
    assert!(modulus(&eig[0]) > 1.0, "eigenvalues {eig:?}");
    assert!(modulus(&eig[1]) < 0.01, "eigenvalues {eig:?}");
    // Trace and determinant of J are the eigenvalues' sum and product.
    let (l0, l1) = (num(&eig[0], "re"), num(&eig[1], "re"));
    assert!((l0 + l1 - (j[0][0] + j[1][1])).abs() < 1e-9);
    assert!((l0 * l1 - (j[0][0] * j[1][1] - j[0][1] * j[1][0])).abs() < 1e-9);

    for key in ["t_descent", "t_stance", "t_ascent", "step_length"] {
        assert!(num(v, key) > 0.0, "{key} = {}", v[key]);
    }
    assert!(num(v, "max_compression") > 0.0 && num(v, "max_compression") <= 0.10);
    // The thrust stays within [f_min, f_max] = [15.25, 22] N.
    let peak = num(v, "peak_thrust");
    assert!((15.25..=22.0).contains(&peak), "peak thrust {peak}");
}

#[test]
fn orbit_mirror_symmetry() {
    let (_, forward) = orbit_json();
    let back = ok(&["orbit", "--height", "1.1", "--vel", "-0.5", "--json"]);
    let back = parse_json(&back);
    assert_eq!(back["converged"], Value::Bool(true));
    assert!((num(&back, "u_star") + num(forward, "u_star")).abs() < 1e-9);
    assert!((num(&back, "z_star") - num(forward, "z_star")).abs() < 1e-9);
}

#[test]
fn map_json_keys_and_degree_parser() {
    let run = ok(&map_with("0.036", &["--json"]));
    let v = parse_json(&run);
    let keys = [
        "z",
        "v",
        "u",
        "h_d",
        "z_next",
        "v_next",
        "t_descent",
        "t_stance",
        "t_ascent",
        "theta_td",
        "theta_lo",
        "foot_x",
        "max_compression",
        "stroke_ok",
        "peak_thrust",
        "thrust_impulse",
        "step_length",
        "rhs_evals",
        "method",
    ];
    for key in keys {
        assert!(
            v.get(key).is_some(),
            "map JSON lacks {key:?}:\n{}",
            run.stdout
        );
    }
    assert_eq!(num(&v, "u"), 0.036);
    assert_eq!(num(&v, "h_d"), 1.1, "h_d defaults to --z");
    assert_eq!(num(&v, "theta_td"), 0.036, "the leg reaches the command");
    let z_next = num(&v, "z_next");
    assert!((z_next - 1.1).abs() < 0.01, "z' = {z_next}");
    assert!(num(&v, "v_next") > 0.0);

    // `2deg` against the radian value written out in full.
    let radians = 2f64.to_radians();
    let written = format!("{radians:.17e}");
    assert_eq!(written.parse::<f64>().unwrap(), radians);
    let map = |u: &str| ok(&map_with(u, &["--json"]));
    let deg = map("2deg");
    let rad = map(&written);
    assert_eq!(json_f64(&deg.stdout, "u"), radians);
    assert_eq!(
        json_literal(&deg.stdout, "z_next"),
        json_literal(&rad.stdout, "z_next")
    );
    assert_eq!(
        json_f64(&deg.stdout, "z_next"),
        json_f64(&rad.stdout, "z_next")
    );
    // Same input bits, same everything.
    assert_eq!(deg.stdout, rad.stdout);
    // And a spaced, signed spelling of the same angle is its mirror command.
    let neg = map("-2 deg");
    assert_eq!(json_f64(&neg.stdout, "u"), -radians);
}

#[test]
fn map_at_the_orbit_is_periodic() {
    let (orbit, _) = orbit_json();
    let z_star = json_f64(&orbit.stdout, "z_star");
    let u_star = json_f64(&orbit.stdout, "u_star");
    let v_d = json_f64(&orbit.stdout, "v_d");
    let h_d = json_f64(&orbit.stdout, "h_d");
    let run = ok(&[
        "map".to_owned(),
        "--z".to_owned(),
        format!("{z_star:?}"),
        "--vel".to_owned(),
        format!("{v_d:?}"),
        "--u".to_owned(),
        format!("{u_star:?}"),
        "--height".to_owned(),
        format!("{h_d:?}"),
        "--json".to_owned(),
    ]);
    let z_next = json_f64(&run.stdout, "z_next");
    let v_next = json_f64(&run.stdout, "v_next");
    assert!(
        (z_next - z_star).abs() <= 1e-8,
        "z' = {z_next}, z* = {z_star}"
    );
    assert!((v_next - v_d).abs() <= 1e-8, "xd' = {v_next}, v_d = {v_d}");
    // The same step: the orbit's reported phases are this step's.
    for key in ["t_descent", "t_stance", "t_ascent", "step_length"] {
        let (a, b) = (json_f64(&orbit.stdout, key), json_f64(&run.stdout, key));
        assert!((a - b).abs() <= 1e-9, "{key}: orbit {a}, map {b}");
    }
}

#[test]
fn conservative_model_map_conserves_energy() {
    // The one-step map serves the canonical SLIP that `orbit` refuses.
    let run = ok(&map_with("0.1", &[&CONSERVATIVE[..], &["--json"]].concat()));
    let v = parse_json(&run);
    let energy = |z: f64, xd: f64| 0.5 * xd * xd + 9.81 * z;
    let before = energy(1.1, 0.5);
    let after = energy(num(&v, "z_next"), num(&v, "v_next"));
    assert!((after - before).abs() < 1e-7, "E/m {before} → {after}");
    assert_eq!(num(&v, "peak_thrust"), 0.0);
}

#[test]
fn params_round_trip_through_a_file() {
    for sets in [
        &[][..],
        &[
            "--set",
            "k=6000.123456789012",
            "--set",
            "swing=hold",
            "--set",
            "bezier=[0,0.3,0.7,1]",
            "--set",
            "theta_n=0.1",
        ][..],
    ] {
        let args: Vec<&str> = ["params"].iter().chain(sets).copied().collect();
        let first = ok(&args);
        assert!(first.stdout.contains("\nk = "), "{}", first.stdout);
        let file = TempFile::new("roundtrip", &first.stdout);
        let second = ok(&["params", "--params", &file.arg()]);
        assert_eq!(first.stdout, second.stdout, "params do not round-trip");
        // The file drives the model exactly as the --set flags did.
        let via_file = ok(&map_with("0.05", &["--json", "--params", &file.arg()]));
        let direct = ok(&map_with("0.05", &[&["--json"][..], sets].concat()));
        assert_eq!(via_file.stdout, direct.stdout);
    }
}

#[test]
fn params_set_shows_the_override() {
    let run = ok(&["params", "--set", "k=6000"]);
    assert!(
        run.stdout.lines().any(|l| l.starts_with("k = 6000.0 ")),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("k = 6000.0"));
    let preset = ok(&["params"]);
    assert!(preset.stdout.lines().any(|l| l.starts_with("k = 4848.5 ")));
    // Everything but that line is unchanged.
    let differ = run
        .stdout
        .lines()
        .zip(preset.stdout.lines())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differ, 1);
}

#[test]
fn orbit_text_summary_agrees_with_json() {
    let text = ok(&orbit_with(&[]));
    assert!(text.stdout.contains("converged in"), "{}", text.stdout);
    assert!(!text.stdout.contains("NOT CONVERGED"), "{}", text.stdout);
    let (json, _) = orbit_json();
    let k = json_f64(&json.stdout, "K");
    let line = text
        .stdout
        .lines()
        .find(|l| l.contains("K   ="))
        .unwrap_or_else(|| panic!("no K line in\n{}", text.stdout));
    let printed = line
        .split('=')
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("no K value in {line:?}"));
    let decimals = printed.split('.').nth(1).map_or(0, str::len);
    assert!(decimals >= 4, "K printed with too few digits: {printed}");
    assert_eq!(printed, format!("{k:.decimals$}"), "text K vs JSON K = {k}");
    // And z* likewise.
    let z_star = json_f64(&json.stdout, "z_star");
    assert!(
        text.stdout.contains(&format!("z*  = {z_star:.8} m")),
        "text z* vs JSON z* = {z_star}:\n{}",
        text.stdout
    );
}

// ---------------------------------------------------------------------------
// sim

fn gains_csv() -> String {
    shipped_table_path().display().to_string()
}

/// The JSON summary has the fields and the very numbers the
/// library's run gives for the same scenario.
#[test]
fn sim_json_matches_the_library_run() {
    use slipsearch::sim::{self, Scenario};
    let table = gains_csv();
    let run = ok(&command_line(
        "sim",
        &[
            "--table",
            &table,
            "--duration",
            "6",
            "--push",
            "10N@3s+0.1s",
            "--json",
        ],
    ));
    let json = parse_json(&run);
    assert_eq!(json["fell"], Value::Bool(false));
    for key in [
        "max_compression",
        "thrust_min",
        "thrust_max",
        "impulse",
        "t_end",
    ] {
        assert!(json[key].is_number(), "{key} missing:\n{}", run.stdout);
    }
    let p = slipsearch::params::Params::pogox();
    let mut sc = Scenario::new(6.0, TARGET);
    sc.pushes.push(PUSH);
    let t = shipped_table();
    let lib = sim::run(&p, p.controller(), t.gains(), &sc).unwrap();
    let apexes = json["apexes"].as_array().unwrap();
    assert_eq!(apexes.len(), lib.apexes.len());
    for (a, b) in apexes.iter().zip(&lib.apexes) {
        for (key, want) in [
            ("t", b.t),
            ("x", b.x),
            ("y", b.y),
            ("z", b.z),
            ("vx", b.vx),
            ("vy", b.vy),
        ] {
            assert_eq!(a[key].as_f64().unwrap(), want, "{key}");
        }
    }
    assert_eq!(json["thrust_min"].as_f64().unwrap(), lib.thrust_range[0]);
    assert_eq!(json["thrust_max"].as_f64().unwrap(), lib.thrust_range[1]);
    assert_eq!(
        json["max_compression"].as_f64().unwrap(),
        lib.max_compression
    );
    assert_eq!(json["steps"].as_array().unwrap().len(), lib.decisions.len());
}

/// Without a table the orbits are solved on the spot: the same run as with
/// the table up to the orbit solver's tolerance.
#[test]
fn sim_without_a_table_solves_its_orbits() {
    let args = ["--duration", "5", "--json"];
    let spot = parse_json(&ok(&command_line("sim", &args)));
    let table = gains_csv();
    let mut with: Vec<&str> = args.to_vec();
    with.extend(["--table", &table]);
    let tabled = parse_json(&ok(&command_line("sim", &with)));
    let (a, b) = (
        spot["apexes"].as_array().unwrap(),
        tabled["apexes"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        let d = (x["vx"].as_f64().unwrap() - y["vx"].as_f64().unwrap()).abs();
        assert!(d < 1e-6, "{x} vs {y}");
    }
}

#[test]
fn sim_writes_the_trajectory_and_the_plot() {
    let dir = Scratch::new("cli-sim-out");
    let csv = dir.join("traj.csv");
    let svg = dir.join("traj.svg");
    let png = dir.join("traj.png");
    let args = |plot: &Path| {
        command_line(
            "sim",
            &[
                "--duration",
                "2",
                "--step",
                "0.05m@0.8m",
                "--push",
                "5N@1s+0.1s",
                "--out",
                &csv.display().to_string(),
                "--plot",
                &plot.display().to_string(),
            ],
        )
    };
    ok(&args(&svg));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(header, slipsearch::report::sim::COLUMNS.join(","));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // One row per 5 ms tick from 0 to 2 s, and the final state.
    assert_eq!(rows.len(), 401);
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let last = rows.last().unwrap();
    assert_eq!(last[col("t")].parse::<f64>().unwrap(), 2.0);
    let p = slipsearch::params::Params::pogox();
    let mut phases = std::collections::BTreeSet::new();
    for r in &rows {
        assert_eq!(r.len(), header.split(',').count());
        let f: f64 = r[col("thrust")].parse().unwrap();
        assert!(f >= p.f_min && f <= p.f_max);
        phases.insert(r[col("phase")].to_string());
        let t: f64 = r[col("t")].parse().unwrap();
        let push: f64 = r[col("push_x")].parse().unwrap();
        assert_eq!(
            push,
            if (1.0..1.1 - 1e-9).contains(&t) {
                5.0
            } else {
                0.0
            },
            "t = {t}"
        );
    }
    assert_eq!(phases.len(), 3, "{phases:?}");
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("step +0.05 m"));
    ok(&args(&png));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn sim_bad_input_is_refused() {
    let with = |extra: &[&str]| command_line("sim", &[&["--duration", "1"][..], extra].concat());
    bad_input(
        &with(&["--push", "10N@3s"]),
        &["--push", "FORCE@START+DURATION"],
    );
    bad_input(&with(&["--push-y", "10N@3s+0.1s"]), &["--dim 3"]);
    bad_input(&with(&["--vel-y", "0.3"]), &["--dim 3"]);
    bad_input(&with(&["--retarget", "0.3,0.2@1"]), &["--dim 3"]);
    bad_input(&with(&["--retarget", "fast@1"]), &["--retarget"]);
    bad_input(&with(&["--step", "0.1m"]), &["--step", "RISE@POSITION"]);
    bad_input(
        &with(&["--step", "0.1m@1m", "--step", "0.1m@1m"]),
        &["two steps at x = 1.0"],
    );
    bad_input(
        &with(&["--step", "0.9m@1m"]),
        &["--height", "highest ground"],
    );
    bad_input(&with(&["--lag", "-1"]), &["--lag"]);
    bad_input(&with(&["--lag-model", "-0.02"]), &["--lag-model"]);
    bad_input(&with(&["--noise", "-0.1"]), &["--noise"]);
    bad_input(&with(&["--rate", "0"]), &["rate_hz"]);
    bad_input(&with(&["--u-max", "2"]), &["u_max"]);
    bad_input(&with(&["--u-max", "wide"]), &["--u-max"]);
    bad_input(&with(&["--duration", "0"]), &["--duration"]);
    bad_input(&with(&["--dim", "4"]), &["--dim"]);
    bad_input(&with(&["--plot", "x.bmp"]), &["unsupported format"]);
    bad_input(
        &with(&["--table", "no-such-table.csv"]),
        &["no-such-table.csv"],
    );
    bad_input(&["sim", "--height", "0.3"], &["--height", "l0"]);
    bad_input(&["sim", "--height", "nan"], &["--height"]);
}

/// A fall prints its summary and exits 1.
#[test]
fn sim_fall_exits_one_with_the_reason() {
    let run = slip(&command_line("sim", &["--push", "100N@3s+0.3s", "--json"]));
    run.assert_no_panic();
    assert_eq!(run.code, Some(1), "{}", run.describe());
    let json = parse_json(&run);
    assert_eq!(json["fell"], Value::Bool(true));
    assert!(json["failure"]
        .as_str()
        .unwrap()
        .contains("below the touchdown height"));
    assert!(run.stderr.contains("the robot fell"));
}

/// The rigid plant's keys reach it through `--set`: tracking the attitude
/// in stance loses forward speed (the last step's error grows from about
/// −0.063 to −0.089 m/s), a 1 g foot hops on.
#[test]
fn sim_rigid_reads_the_rigid_plant_keys() {
    let table = gains_csv();
    let last_delta = |set: &str| {
        let run = ok(&command_line(
            "sim",
            &[
                "--table",
                &table,
                "--duration",
                "8",
                "--plant",
                "rigid",
                // The figures below are the direct measurement's (the arc
                // estimator moves the tracking stance's δ to −0.111).
                "--estimator",
                "none",
                "--json",
                "--set",
                set,
            ],
        ));
        let v = parse_json(&run);
        assert_eq!(v["fell"], false, "{set}");
        let steps = v["prediction_errors"]["steps"].as_array().unwrap().clone();
        steps.last().unwrap()["delta"][0].as_f64().unwrap()
    };
    let free = last_delta("stance_attitude=free");
    let track = last_delta("stance_attitude=track");
    assert!((-0.07..-0.055).contains(&free), "{free}");
    assert!((-0.1..-0.08).contains(&track), "{track}");
    let light = last_delta("foot_mass=0.001");
    assert!((-0.04..-0.02).contains(&light), "{light}");
}

#[test]
fn sim_runs_the_rigid_plant_and_reports_the_prediction_error() {
    let table = gains_csv();
    let args = |plant: &str| {
        ok(&command_line(
            "sim",
            &[
                "--table",
                &table,
                "--duration",
                "8",
                "--plant",
                plant,
                "--json",
            ],
        ))
    };
    let slip = parse_json(&args("slip"));
    let rigid = parse_json(&args("rigid"));
    assert_eq!(rigid["fell"], false);
    let bound = |j: &Value| j["prediction_errors"]["max_abs"].as_f64().unwrap();
    // The SLIP plant is the table's model; the rigid one is not.
    assert!(bound(&slip) < 0.01, "{}", bound(&slip));
    assert!(
        bound(&rigid) > 0.05 && bound(&rigid) < 0.08,
        "{}",
        bound(&rigid)
    );
    let steps = rigid["prediction_errors"]["steps"].as_array().unwrap();
    assert!(steps.len() >= 4);
    let last = steps.last().unwrap()["delta"][0].as_f64().unwrap();
    assert!((-0.07..-0.055).contains(&last), "{last}");
}

/// Issue 12 item 13: numbers a user gives at absurd magnitudes print in
/// exponent form, not as hundreds of digits (`number::Num`), in
/// thrust-bounds, cot and identify.
#[test]
fn huge_and_tiny_numbers_print_in_exponent_form() {
    let text = |args: &[&str]| String::from_utf8(slipsearch(args).stdout).unwrap();
    let tb = text(&["thrust-bounds", "--arm", "1e300"]);
    assert!(tb.contains("arm 1e300 m"), "{tb}");
    let cot = text(&["cot", "--twr", "1e-300"]);
    assert!(cot.contains("1e-300"), "{cot}");
    // identify: a log of xd' = 2 xd − 14 u + 0.01 (plus a wobble), with a
    // gain and a velocity at absurd magnitudes.
    let dir = Scratch::new("huge-numbers");
    let log = dir.join("steps.csv");
    let mut csv = String::from("xd_k,u_k,xd_next\n");
    for i in 0..12 {
        let (xd, u) = (0.5 + 0.05 * (i % 5) as f64, 0.03 + 0.004 * (i % 3) as f64);
        let wobble = 1e-3 * ((i * 7 % 5) as f64 - 2.0);
        csv += &format!("{xd},{u},{}\n", 2.0 * xd - 14.0 * u + 0.01 + wobble);
    }
    std::fs::write(&log, csv).unwrap();
    let log = log.to_str().unwrap();
    let id = text(&[
        "identify", "--log", log, "--gain", "1e300", "--vel", "1e300",
    ]);
    assert!(id.contains("gain K = 1e300 rad/(m/s)"), "{id}");
    assert!(id.contains("u* holding 1e300 m/s"), "{id}");
    let tiny = text(&["identify", "--log", log, "--gain", "1e-300"]);
    assert!(tiny.contains("gain K = 1e-300 rad/(m/s)"), "{tiny}");
    for out in [&tb, &cot, &id, &tiny] {
        let longest = out
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest < 20, "a {longest}-character number in:\n{out}");
    }
}

/// Issue 12 items 13 and 14: a derived number prints to its meaningful
/// digits (`number::Sig`), and an orbit Newton did not converge is not
/// blamed on the tolerance.
#[test]
fn derived_numbers_are_short_and_failures_blame_the_right_thing() {
    // A 1e-9 kg hopper first lifts off at F_hi = m g = 9.81e-9 N (computed
    // as 9.809999999999997e-9 before rounding).
    let out = slipsearch(&["design", "thrust", "--height", "1.3", "--mass", "1e-9"]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("F_hi ≈ 9.81e-9 N"), "{err}");
    // 5 m/s at 1.1 m: Newton stalls (residual ~1e-2). The step of the best
    // iterate is not periodic, so its energy does not balance; that is the
    // residual's doing, and only the non-convergence is reported.
    let out = slipsearch(&["orbit", "--height", "1.1", "--vel", "5"]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("did not converge"), "{err}");
    assert!(!err.contains("energy balance"), "{err}");
}
