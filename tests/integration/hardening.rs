//! Issue #12, the classes of panics, unbounded resources and answers that
//! look right: standard error that cannot be written (item 6), the bound on
//! `--threads` (7), the bound on every input file (8), fits that overflow
//! (10) and runs that complete no hop (11).

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::fixtures::shipped_table_path;
use crate::util::{slipsearch, Rng, Scratch};

/// One finished run: exit code, stdout, stderr.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn run(args: &[&str]) -> Run {
    let out = slipsearch(args);
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `args` run with exit code `code` and every needle in stderr, nothing
/// on stdout.
fn refused(args: &[&str], code: i32, needles: &[&str]) -> String {
    let r = run(args);
    assert_eq!(r.code, Some(code), "{args:?}: {}", r.stderr);
    assert!(r.stdout.is_empty(), "{args:?}: {}", r.stdout);
    for n in needles {
        assert!(r.stderr.contains(n), "{args:?}: no {n:?} in\n{}", r.stderr);
    }
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    r.stderr
}

/// `/dev/full`, opened for writing: every write fails with "no space".
fn full() -> Option<File> {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .ok()
}

/// Runs `args` in `dir` with standard error (and, if `stdout_full`,
/// standard output) going to `/dev/full`; its exit code and its stderr
/// when stderr could be read.
fn run_full(dir: &Path, args: &[&str], stdout_full: bool) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_slipsearch"));
    cmd.args(args).current_dir(dir).stdin(Stdio::null());
    if stdout_full {
        cmd.stdout(full().unwrap()).stderr(Stdio::piped());
    } else {
        cmd.stdout(Stdio::null()).stderr(full().unwrap());
    }
    let out = cmd.output().expect("start slipsearch");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

// ---- item 6: standard error that cannot be written --------------------

#[test]
fn a_full_stderr_keeps_every_exit_code_and_never_panics() {
    if full().is_none() {
        return; // no /dev/full on this system
    }
    let dir = Scratch::new("hardening-full-stderr");
    let table = shipped_table_path();
    let table = table.to_str().unwrap();
    let cases: &[(&[&str], i32)] = &[
        // Bad input of several kinds, in several commands.
        (&["orbit", "--height", "nan", "--vel", "0.5"], 2),
        (
            &["map", "--height", "1.1", "--vel", "0.5", "--u", "wide"],
            2,
        ),
        (
            &[
                "table",
                "--heights",
                "1.1",
                "--vels",
                "0.5",
                "--out",
                "t.csv",
                "--threads",
                "0",
            ],
            2,
        ),
        (&["sim", "--height", "0.3"], 2),
        (&["export", "no-such.csv", "--json", "x.json"], 2),
        (&["merge", "no-such.csv", "--out", "m.csv"], 2),
        (&["plot", "no-such.csv", "--out", "x.svg"], 2),
        (&["identify", "--log", "no-such.csv"], 2),
        (
            &[
                "orbit",
                "--height",
                "1.1",
                "--vel",
                "0.5",
                "--params",
                "no-such.toml",
            ],
            2,
        ),
        (&["thrust-bounds", "--arm", "nan"], 2),
        (&["design", "--height", "0.1"], 2),
        (
            &[
                "continue", "--param", "k", "--from", "nan", "--to", "1", "--height", "1.1",
                "--vel", "0.5",
            ],
            2,
        ),
        (
            &[
                "continue",
                "--model",
                "seyfarth2003",
                "--param",
                "attack_deg",
                "--from",
                "68",
                "--to",
                "60",
                "--out",
                "b.csv",
            ],
            0,
        ),
        // A usage error clap reports itself.
        (&["orbit", "--no-such-flag"], 2),
        (&["no-such-command"], 2),
        // Runs that end with 1 and say why on stderr.
        (
            &[
                "table",
                "--heights",
                "1.1:1.5:0.1",
                "--vels",
                "0.5",
                "--out",
                "i.csv",
                "--interrupt-after",
                "1",
                "--threads",
                "1",
            ],
            1,
        ),
        (
            &["sim", "--height", "1e6", "--duration", "0.3", "--json"],
            1,
        ),
        // Successes whose notes ("wrote …", the table's summary, the
        // sweep's time) are lost.
        (&["cot", "--twr", "1.5"], 0),
        (&["export", table, "--json", "x.json"], 0),
        (
            &[
                "table",
                "--heights",
                "1.1",
                "--vels",
                "0.5",
                "--out",
                "t.csv",
            ],
            0,
        ),
        (
            &[
                "sim",
                "--height",
                "1.1",
                "--vel",
                "0.5",
                "--duration",
                "1",
                "--out",
                "s.csv",
            ],
            0,
        ),
    ];
    for (args, code) in cases {
        let (got, _) = run_full(&dir, args, false);
        assert_eq!(got, Some(*code), "slipsearch {}", args.join(" "));
    }
}

#[test]
fn help_or_version_that_cannot_be_written_is_an_error() {
    if full().is_none() {
        return;
    }
    let dir = Scratch::new("hardening-full-help");
    for (args, what) in [
        (&["--help"][..], "help text"),
        (&["orbit", "--help"], "help text"),
        (&["help", "sim"], "help text"),
        (&["--version"], "version"),
    ] {
        let (code, stderr) = run_full(&dir, args, true);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.starts_with(&format!(
                "error: cannot write the {what} to standard output: "
            )),
            "{args:?}: {stderr}"
        );
    }
    // A result that cannot be written is an error too; help that can be,
    // a success.
    let (code, stderr) = run_full(&dir, &["orbit", "--height", "1.1", "--vel", "0.5"], true);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot write to standard output"),
        "{stderr}"
    );
    let r = run(&["--help"]);
    assert_eq!(r.code, Some(0));
    assert!(r.stdout.contains("Usage: slipsearch"), "{}", r.stdout);
}

/// The printing macros that panic when their stream cannot be written.
const PANICKING: [&str; 3] = ["print!", "println!", "dbg!"];

/// The lines of `text` that print with a panicking macro (comments left
/// out; `print!` also finds `eprint!`, `println!` also `eprintln!`).
fn panicking_lines(text: &str) -> Vec<String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .filter(|(_, l)| PANICKING.iter().any(|m| l.contains(m)))
        .map(|(i, l)| format!("{}: {}", i + 1, l.trim()))
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_code_a_command_reaches_prints_with_a_panicking_macro() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 50, "{files:?}");
    let mut found = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        // The binary whole; the library up to its unit tests, which no
        // command runs.
        let reached = if path.starts_with(src.join("bin")) {
            &text[..]
        } else {
            text.split("#[cfg(test)]").next().unwrap()
        };
        for line in panicking_lines(reached) {
            found.push(format!("{}:{line}", path.display()));
        }
    }
    assert!(
        found.is_empty(),
        "print with say! or crate::stderr::text (src/bin/slipsearch/stderr.rs), or \
         crate::stdout::emit, instead:\n{}",
        found.join("\n")
    );
    // The check finds what it looks for.
    assert_eq!(
        panicking_lines("// eprintln!(\"x\")\n    eprintln!(\"y\");\nprint!(\"z\")"),
        ["2: eprintln!(\"y\");", "3: print!(\"z\")"]
    );
}

// ---- item 7: --threads ---------------------------------------------------

#[test]
fn threads_beyond_the_limit_are_refused_at_once_with_nothing_written() {
    let dir = Scratch::new("hardening-threads");
    let out = dir.join("t.csv");
    let out = out.to_str().unwrap();
    for n in ["100000", "1025", "0", &usize::MAX.to_string()] {
        let started = Instant::now();
        refused(
            &[
                "table",
                "--heights",
                "1.1",
                "--vels",
                "0.5",
                "--out",
                out,
                "--threads",
                n,
            ],
            2,
            &[&format!(
                "error: --threads must be from 1 to 1024, got {n}\n"
            )],
        );
        assert!(started.elapsed() < Duration::from_secs(2));
        assert!(dir.names().is_empty(), "{:?}", dir.names());
    }
    // Within it, the count asked for is used (the limit itself, 1024
    // threads, takes seconds to start and stop: not run here).
    let r = run(&[
        "table",
        "--heights",
        "1.1",
        "--vels",
        "0.5",
        "--out",
        out,
        "--threads",
        "64",
    ]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stderr.contains("on 64 threads"), "{}", r.stderr);
}

// ---- item 8: bounded inputs -----------------------------------------------

/// A sparse file of `len` bytes (zeros, no disk used).
fn sparse(path: &Path, len: u64) -> String {
    File::create(path).unwrap().set_len(len).unwrap();
    path.to_str().unwrap().to_owned()
}

/// Runs `args` with standard input fed from `byte` repeated without end
/// (a pipe that never closes while the command reads it).
fn with_endless_stdin(args: &[&str], byte: u8) -> Run {
    let mut child = Command::new(env!("CARGO_BIN_EXE_slipsearch"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let chunk = vec![byte; 1 << 16];
        // Ends when the command closes its end (exits).
        while stdin.write_all(&chunk).is_ok() {}
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

#[test]
fn a_gain_table_over_its_limit_or_not_a_file_is_refused_quickly() {
    let dir = Scratch::new("hardening-table-limit");
    let big = sparse(&dir.join("big.csv"), 2 << 30);
    let zeros = sparse(&dir.join("zeros.csv"), 200 << 20);
    let json = dir.join("x.json");
    let json = json.to_str().unwrap();
    let svg = dir.join("x.svg");
    let svg = svg.to_str().unwrap();
    let over = "it holds more than 1 GiB, the most a gain table may hold";
    let long = "line 1 is longer than 1 MiB, the longest a line of a gain table may be";
    let device = "it is a character device, not a file: give the path of a gain table";
    let folder = dir.join("folder.csv");
    std::fs::create_dir(&folder).unwrap();
    let folder = folder.to_str().unwrap();
    for (table, why) in [
        (&big[..], over),
        (&zeros, long),
        ("/dev/zero", device),
        (folder, "it is a directory, not a file"),
    ] {
        let named = format!("error: cannot read gain table {table}: {why}");
        for args in [
            &["export", table, "--json", json][..],
            &["plot", table, "--out", svg],
            &["sim", "--table", table, "--height", "1.1"],
        ] {
            let started = Instant::now();
            refused(args, 2, &[&named]);
            assert!(started.elapsed() < Duration::from_secs(2), "{args:?}");
        }
    }
    // The piped table that never ends stops at its first line's limit.
    let r = with_endless_stdin(&["export", "/dev/stdin", "--json", json], b'0');
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stderr.contains(long), "{}", r.stderr);
    assert_eq!(dir.names(), ["big.csv", "folder.csv", "zeros.csv"]);
}

#[test]
fn a_parameter_file_over_its_limit_or_endless_is_refused() {
    let dir = Scratch::new("hardening-params-limit");
    let big = sparse(&dir.join("big.toml"), 2 << 20);
    let over = "it holds more than 1 MiB, the most a parameter file may hold";
    for command in [
        &["orbit", "--height", "1.1", "--vel", "0.5"][..],
        &["params"],
        &["sim", "--height", "1.1"],
    ] {
        let mut args = command.to_vec();
        args.extend(["--params", &big]);
        refused(
            &args,
            2,
            &[&format!(
                "error: cannot read parameter file `{big}`: {over}"
            )],
        );
        args.pop();
        args.push("/dev/zero");
        refused(
            &args,
            2,
            &["`/dev/zero`: it is a character device, not a file"],
        );
    }
    // A parameter file that never ends (comment lines without end).
    let started = Instant::now();
    let r = with_endless_stdin(&["params", "--params", "/dev/stdin"], b'#');
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stderr.contains(over), "{}", r.stderr);
    assert!(started.elapsed() < Duration::from_secs(2));
}

#[test]
fn a_step_log_over_its_limit_or_endless_is_refused() {
    let dir = Scratch::new("hardening-log-limit");
    let big = sparse(&dir.join("big.csv"), 300 << 20);
    refused(
        &["identify", "--log", &big],
        2,
        &[&format!(
            "error: cannot read step log {big}: it holds more than 256 MiB, the most a step log \
             may hold"
        )],
    );
    let zeros = sparse(&dir.join("zeros.csv"), 100 << 20);
    refused(
        &["identify", "--log", &zeros],
        2,
        &["line 1 is longer than 1 MiB, the longest a line of a step log may be"],
    );
    refused(
        &["identify", "--log", "/dev/zero"],
        2,
        &["cannot read step log /dev/zero: it is a character device"],
    );
    // A piped log that never ends stops at its first line's limit (the
    // total's on a pipe is the parameter file's test).
    let r = with_endless_stdin(&["identify", "--log", "/dev/stdin"], b'7');
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "cannot read step log /dev/stdin: line 1 is longer than 1 MiB, the longest a line \
             of a step log may be"
        ),
        "{}",
        r.stderr
    );
}

#[test]
fn a_sidecar_over_its_limit_is_named_and_not_read() {
    let dir = Scratch::new("hardening-sidecar-limit");
    let csv = dir.join("g.csv");
    std::fs::copy(shipped_table_path(), &csv).unwrap();
    let sidecar = sparse(&dir.join("g.json"), 2 << 30);
    let csv = csv.to_str().unwrap();
    let over = format!(
        "cannot read the sidecar {sidecar}: it holds more than 1 GiB, the most a sidecar may hold"
    );
    // merge refuses it...
    let out = dir.join("m.csv");
    refused(&["merge", csv, "--out", out.to_str().unwrap()], 2, &[&over]);
    // ...export and sim use the table without it, and say so.
    let rust = dir.join("g.rs");
    let r = run(&["export", csv, "--rust", rust.to_str().unwrap()]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stderr
            .contains(&format!("warning: {over}: the exports name no plant")),
        "{}",
        r.stderr
    );
    let r = run(&["sim", "--table", csv, "--height", "1.1", "--duration", "1"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stderr
            .starts_with(&format!("warning: {over}: its gains are used")),
        "{}",
        r.stderr
    );
}

#[test]
fn every_input_is_read_through_the_bounded_reader() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let unbounded = ["fs::read(", "fs::read_to_string(", "File::open("];
    let mut found = Vec::new();
    for path in files.iter().filter(|p| !p.ends_with("io/input.rs")) {
        let text = std::fs::read_to_string(path).unwrap();
        let reached = text.split("#[cfg(test)]").next().unwrap();
        for (i, line) in reached.lines().enumerate() {
            let code = !line.trim_start().starts_with("//");
            if code && unbounded.iter().any(|u| line.contains(u)) {
                found.push(format!("{}:{}: {}", path.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "read inputs with slipsearch::io::input::{{open, read, read_to_string}} and their \
         InputKind instead:\n{}",
        found.join("\n")
    );
}

// ---- item 10: fits that overflow ------------------------------------------

/// A step log of `xd_next = 2 xd − 14 u + 0.001` plus noise, `n` steps.
fn log_lines(n: usize) -> Vec<[f64; 3]> {
    let mut rng = Rng(12);
    (0..n)
        .map(|_| {
            let xd = rng.uniform(0.0, 1.0);
            let u = rng.uniform(-0.1, 0.1);
            [
                xd,
                u,
                2.0 * xd - 14.0 * u + 0.001 + rng.uniform(-1e-3, 1e-3),
            ]
        })
        .collect()
}

fn write_log(path: &Path, rows: &[[String; 3]]) -> String {
    let mut text = String::from("xd_k,u_k,xd_next\n");
    for r in rows {
        text += &format!("{},{},{}\n", r[0], r[1], r[2]);
    }
    std::fs::write(path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn a_fit_that_overflows_is_refused_naming_the_step() {
    let dir = Scratch::new("hardening-identify");
    let clean: Vec<[String; 3]> = log_lines(12)
        .iter()
        .map(|r| r.map(|v| format!("{v:?}")))
        .collect();
    let log = write_log(&dir.join("clean.csv"), &clean);
    let r = run(&["identify", "--log", &log]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    // (step index 0-based, column index, value, column, quantity)
    let cases = [
        (4, 0, "1e308", "xd_k", "standard deviation of xd_k is inf"),
        (0, 0, "-1e200", "xd_k", "standard deviation of xd_k is inf"),
        (7, 1, "1e300", "u_k", "standard deviation of u_k is inf"),
        (11, 2, "1e308", "xd_next", "is inf"),
        (3, 2, "-1.7e308", "xd_next", "is"),
    ];
    for (step, column, value, name, quantity) in cases {
        let mut rows = clean.clone();
        rows[step][column] = value.to_owned();
        let path = write_log(&dir.join("huge.csv"), &rows);
        let shown = format!("{:e}", value.parse::<f64>().unwrap());
        for json in [false, true] {
            let mut args = vec!["identify", "--log", &path];
            if json {
                args.push("--json");
            }
            let stderr = refused(
                &args,
                2,
                &[
                    &format!(
                        "error: step {} (CSV line {}): {name} = {shown} is too large to fit: \
                         with it the fit's ",
                        step + 1,
                        step + 2
                    ),
                    quantity,
                    "not a finite number; remove the step or fix its value\n",
                ],
            );
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
        }
    }
    // A non-finite value is named by its step as before.
    let mut rows = clean.clone();
    rows[5][1] = "inf".into();
    let path = write_log(&dir.join("inf.csv"), &rows);
    refused(
        &["identify", "--log", &path],
        2,
        &["step 6 (CSV line 7): u_k = inf is not finite"],
    );
    // A header without the columns is quoted, but not at any length.
    let wide = dir.join("wide.csv");
    std::fs::write(&wide, format!("{}\n1,2,3\n", "x".repeat(100_000))).unwrap();
    let stderr = refused(
        &["identify", "--log", wide.to_str().unwrap()],
        2,
        &["no column `xd_k` (found: xxx"],
    );
    assert!(stderr.len() < 400, "{stderr}");
    assert!(
        stderr.contains(&format!("{}…)", "x".repeat(80))),
        "{stderr}"
    );
    // A gain whose closed loop overflows on a good fit.
    refused(
        &["identify", "--log", &log, "--gain", "1e308"],
        2,
        &["--gain 1e308: the closed loop A + B K = -inf on this fit is not a finite number"],
    );
}

// ---- item 11: runs that complete no hop -----------------------------------

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

#[test]
fn a_run_that_completes_no_hop_says_so() {
    // Never touches down: exit 1, said in the text and the JSON.
    for (height, duration) in [("1e6", "10"), ("1.1", "0.3"), ("50", "2")] {
        let args = [
            "sim",
            "--height",
            height,
            "--vel",
            "0.5",
            "--duration",
            duration,
        ];
        let r = run(&args);
        assert_eq!(r.code, Some(1), "{args:?}: {}", r.stderr);
        let first = r.stdout.lines().next().unwrap();
        let t = format!("{:.3}", duration.parse::<f64>().unwrap());
        assert_eq!(
            first,
            format!(
                "NO HOP completed in {t} s: the robot never touched down: it was still in \
                 flight after {t} s (lengthen the run, or lower the apex height)"
            ),
            "{}",
            r.stdout
        );
        assert!(r.stdout.contains("\n0 touchdowns"), "{}", r.stdout);
        let mut with_json = args.to_vec();
        with_json.push("--json");
        let r = run(&with_json);
        assert_eq!(r.code, Some(1));
        let j = json(&r.stdout);
        assert_eq!(j["hops"], 0);
        assert_eq!(j["touchdowns"], 0);
        assert_eq!(j["fell"], false);
        assert!(
            j["no_hop"]
                .as_str()
                .unwrap()
                .starts_with("the robot never touched down"),
            "{}",
            j["no_hop"]
        );
        assert!(
            r.stderr
                .lines()
                .last()
                .unwrap()
                .starts_with("error: no hop completed: the robot never touched down"),
            "{}",
            r.stderr
        );
    }
    // Lands, but the run ends before the next apex: said, exit 0.
    let r = run(&["sim", "--height", "1.1", "--vel", "0.5", "--duration", "1"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stdout.starts_with(
            "NO HOP completed in 1.000 s: the robot touched down once but reached no apex again"
        ),
        "{}",
        r.stdout
    );
    // A run that hops counts its hops, in the text and the JSON.
    let r = run(&["sim", "--height", "1.1", "--vel", "0.5", "--duration", "3"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let j = json(
        &run(&[
            "sim",
            "--height",
            "1.1",
            "--vel",
            "0.5",
            "--duration",
            "3",
            "--json",
        ])
        .stdout,
    );
    let hops = j["apexes"].as_array().unwrap().len();
    assert!(hops >= 2, "{hops}");
    assert_eq!(j["hops"], hops);
    assert_eq!(j["no_hop"], serde_json::Value::Null);
    assert!(
        r.stdout
            .starts_with(&format!("hopped 3.000 s without falling ({hops} hops)\n")),
        "{}",
        r.stdout
    );
}
