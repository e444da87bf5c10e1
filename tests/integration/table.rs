//! `slipsearch table` end to end: agreement with single orbits, mirror
//! symmetry, thread-count independence, failed cells kept, bad input.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::fixtures::command_line;
use crate::util::{read_csv, slipsearch, Scratch};

/// A fresh folder for one test of this file.
fn scratch(name: &str) -> Scratch {
    Scratch::new(&format!("table-{name}"))
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// `table --out <out> <args> <extra>`, run to the end or not.
fn run_table(out: &Path, args: &[&str], extra: &[&str]) -> Output {
    let mut all = vec!["table", "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    all.extend_from_slice(extra);
    slipsearch(&all)
}

fn table(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let o = run_table(&out, args, &[]);
    assert!(
        o.status.success(),
        "{:?}: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn json_field(json: &str, key: &str) -> f64 {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    v[key].as_f64().unwrap()
}

#[test]
fn columns_order_and_agreement_with_single_orbits() {
    let dir = scratch("agree");
    let out = table(
        &dir,
        "gains.csv",
        &[
            "--heights",
            "0.8,1.1",
            "--vels",
            "-0.5:0.5:0.25",
            "--threads",
            "2",
        ],
    );
    let (header, rows) = read_csv(&out);
    let want =
        "h_d,v_d,converged,z_star,u_star,A,B,K,Bz,height_error,residual,max_compression,stroke_ok";
    assert_eq!(header[..13].join(","), want);
    assert_eq!(rows.len(), 10);
    // Ordered by height, then velocity.
    let (h, v) = (col(&header, "h_d"), col(&header, "v_d"));
    let keys: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r[h].parse().unwrap(), r[v].parse().unwrap()))
        .collect();
    let mut sorted = keys.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(keys, sorted);
    for r in &rows {
        assert_eq!(r[col(&header, "converged")], "true");
        let o = slipsearch(&["orbit", "--height", &r[h], "--vel", &r[v], "--json"]);
        assert!(o.status.success());
        let json = String::from_utf8(o.stdout).unwrap();
        for (name, tol, relative) in [
            ("z_star", 1e-8, false),
            ("u_star", 1e-8, false),
            ("A", 1e-5, true),
            ("B", 1e-5, true),
            ("K", 1e-5, true),
        ] {
            let t: f64 = r[col(&header, name)].parse().unwrap();
            let s = json_field(&json, name);
            let err = if relative {
                (t - s).abs() / s.abs()
            } else {
                (t - s).abs()
            };
            assert!(err < tol, "{name} at ({}, {}): {t} vs {s}", r[h], r[v]);
        }
    }
    // Nothing half-written is left behind.
    assert!(!dir.join("gains.csv.partial").exists());
    assert!(dir.join("gains.json").exists());
}

#[test]
fn mirror_symmetry_across_zero() {
    let dir = scratch("mirror");
    let out = table(&dir, "m.csv", &["--heights", "1.1", "--vels", "-1:1:0.5"]);
    let (header, rows) = read_csv(&out);
    let get = |r: &Vec<String>, c: &str| -> f64 { r[col(&header, c)].parse().unwrap() };
    let n = rows.len();
    assert_eq!(n, 5);
    assert_eq!(get(&rows[2], "u_star"), 0.0);
    for i in 0..n / 2 {
        let (a, b) = (&rows[i], &rows[n - 1 - i]);
        assert_eq!(get(a, "v_d"), -get(b, "v_d"));
        assert!((get(a, "u_star") + get(b, "u_star")).abs() < 1e-10);
        assert!((get(a, "z_star") - get(b, "z_star")).abs() < 1e-10);
        for c in ["A", "B", "K"] {
            assert!(
                (get(a, c) - get(b, c)).abs() < 1e-6 * get(a, c).abs(),
                "{c}"
            );
        }
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let args = ["--heights", "0.6:1.2:0.2", "--vels", "-0.6:0.6:0.3"];
    let with = |t: &str, name: &str| {
        let mut a = args.to_vec();
        a.extend_from_slice(&["--threads", t]);
        table(&dir, name, &a)
    };
    let one = with("1", "one.csv");
    let two = with("2", "two.csv");
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    assert_eq!(
        std::fs::read(one.with_extension("json")).unwrap(),
        std::fs::read(two.with_extension("json")).unwrap()
    );
}

#[test]
fn failed_cells_are_rows_and_the_batch_goes_on() {
    let dir = scratch("failed");
    // A soft leg cannot carry 6 m/s: the mass reaches the ground.
    let out = table(
        &dir,
        "f.csv",
        &["--heights", "0.7", "--vels", "0,1,6", "--set", "k=2000"],
    );
    let (header, rows) = read_csv(&out);
    let conv = col(&header, "converged");
    assert_eq!(rows[0][conv], "true");
    assert_eq!(rows[1][conv], "true");
    assert_eq!(rows[2][conv], "false");
    // Empty numeric fields, same number of columns.
    assert_eq!(rows[2].len(), header.len());
    assert!(rows[2][conv + 1..].iter().all(|f| f.is_empty()));
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
            .unwrap();
    let failed = side["summary"]["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["v_d"].as_f64(), Some(6.0));
    assert!(!failed[0]["reason"].as_str().unwrap().is_empty());
    // The sidecar records what is needed to reproduce the table.
    assert_eq!(side["params"]["k"].as_f64(), Some(2000.0));
    assert_eq!(side["version"].as_str(), Some(env!("CARGO_PKG_VERSION")));
    assert_eq!(side["tolerances"]["rtol"].as_f64(), Some(1e-10));
    assert_eq!(side["grid"]["vels"]["values"][2].as_f64(), Some(6.0));
}

#[test]
fn bad_grids_and_paths_write_nothing() {
    let dir = scratch("bad");
    let out = dir.join("g.csv");
    let cases: [(&[&str], &str); 8] = [
        (&["--heights", "1.5:0.5:0.1", "--vels", "0"], "inverted"),
        (&["--heights", "", "--vels", "0"], "empty"),
        (
            &["--heights", "0.5:1.5:0", "--vels", "0"],
            "step must be > 0",
        ),
        (&["--heights", "nan:1.5:0.1", "--vels", "0"], "finite"),
        (&["--heights", "1.1", "--vels", "0:1:inf"], "finite"),
        (
            &["--heights", "0.5:1.499:0.001", "--vels", "-1:1:0.001"],
            "--force",
        ),
        (&["--heights", "0.3,1.1", "--vels", "0"], "touchdown height"),
        (
            &["--heights", "1.1", "--vels", "0", "--threads", "0"],
            "--threads",
        ),
    ];
    for (args, words) in cases {
        let r = run_table(&out, args, &[]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
    }
    // An unwritable place.
    let r = slipsearch(&[
        "table",
        "--out",
        "/nonexistent-dir/g.csv",
        "--heights",
        "1.1",
        "--vels",
        "0",
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("/nonexistent-dir/g.csv"));
    // Nothing was written for any of them.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// What `table` writes, the robot's loader reads: the node values come back
/// exactly, and `export` turns it into firmware sources.
#[test]
fn tables_load_and_export() {
    use slipsearch::table::load::GainTable;
    let dir = scratch("load");
    let out = table(
        &dir,
        "t.csv",
        &["--heights", "0.9:1.1:0.1", "--vels", "-0.4:0.4:0.2"],
    );
    let (header, rows) = read_csv(&out);
    let gains = GainTable::from_csv_path(&out).unwrap();
    for r in &rows {
        let get = |c: &str| -> f64 { r[col(&header, c)].parse().unwrap() };
        let l = gains.lookup(get("h_d"), get("v_d")).unwrap();
        assert!(!l.clamped);
        assert_eq!(
            (l.u_star, l.k, l.a, l.b),
            (get("u_star"), get("K"), get("A"), get("B"))
        );
    }
    let (rs, h, js) = (dir.join("g.rs"), dir.join("g.h"), dir.join("g.json"));
    let o = slipsearch(&[
        "export",
        out.to_str().unwrap(),
        "--rust",
        rs.to_str().unwrap(),
        "--c",
        h.to_str().unwrap(),
        "--json",
        js.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let header_text = std::fs::read_to_string(&h).unwrap();
    assert!(
        header_text.contains("#define SLIPSEARCH_NH 3"),
        "{header_text}"
    );
    assert!(std::fs::read_to_string(&rs)
        .unwrap()
        .contains("pub const NV: usize = 5;"));
    assert!(js.exists());
    // Nothing to export is bad input.
    let o = slipsearch(&["export", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn shards_merged_equal_the_whole_table() {
    let dir = scratch("shards");
    let grid = ["--heights", "0.6:1.4:0.2", "--vels", "-0.4:0.4:0.4"];
    let whole = table(&dir, "whole.csv", &grid);
    let mut parts = Vec::new();
    for i in 1..=3 {
        let mut a = grid.to_vec();
        let shard = format!("{i}/3");
        a.extend_from_slice(&["--shard", &shard]);
        parts.push(table(&dir, &format!("part{i}.csv"), &a));
    }
    let merged = dir.join("merged.csv");
    // Given in any order.
    let o = slipsearch(&[
        "merge",
        parts[2].to_str().unwrap(),
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&merged).unwrap()
    );
    assert_eq!(
        std::fs::read_to_string(whole.with_extension("json")).unwrap(),
        std::fs::read_to_string(merged.with_extension("json")).unwrap()
    );
    // Shares that do not make one table are refused, with nothing written.
    let bad = dir.join("bad.csv");
    let refuse = |args: &[&str], words: &str| {
        let mut all = vec!["merge"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", bad.to_str().unwrap()]);
        let o = slipsearch(&all);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: {err}");
        assert!(!bad.exists());
    };
    let p: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    refuse(&[p[0], p[1]], "2 shares were given");
    refuse(&[p[0], p[1], p[1]], "share 3 is missing or given twice");
    refuse(&[p[0], whole.to_str().unwrap()], "not a share");
    // A cluster array of one: the share 1/1 is the whole table.
    let mut a = grid.to_vec();
    a.extend_from_slice(&["--shard", "1/1"]);
    let single = table(&dir, "single.csv", &a);
    let joined = dir.join("joined.csv");
    let o = slipsearch(&[
        "merge",
        single.to_str().unwrap(),
        "--out",
        joined.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&joined).unwrap()
    );
    let mut a = grid.to_vec();
    a.extend_from_slice(&["--shard", "3/3", "--set", "k=6000"]);
    let other = table(&dir, "other.csv", &a);
    refuse(&[p[0], p[1], other.to_str().unwrap()], "params_toml");
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let dir = scratch("resume");
    let grid = [
        "--heights",
        "0.6:1.4:0.1",
        "--vels",
        "-0.3:0.3:0.3",
        "--threads",
        "1",
    ];
    let whole = table(&dir, "whole.csv", &grid);
    let out = dir.join("t.csv");
    let run = |extra: &[&str]| run_table(&out, &grid, extra);
    // Interrupted after 3 of 9 height rows: nothing under the final name.
    let o = run(&["--interrupt-after", "3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!out.exists());
    let partial = dir.join("t.csv.partial");
    assert!(partial.exists());
    // A torn last line, as a kill mid-write leaves.
    let mut text = std::fs::read_to_string(&partial).unwrap();
    text.push_str("0.9,-0.3,tr");
    std::fs::write(&partial, text).unwrap();
    // Other parameters cannot resume it.
    let o = run(&["--resume", "--set", "k=6000"]);
    assert_eq!(o.status.code(), Some(2));
    // The message says what differs, and only that.
    let why = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        why.contains("differs from this one in its parameters; start anew"),
        "{why}"
    );
    assert!(!why.contains("grid"), "{why}");
    // Nor another integration pair (a parameter: the `method` key).
    let o = run(&["--resume", "--method", "dop853"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("in its parameters"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run(&["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&out).unwrap());
    assert_eq!(
        std::fs::read(whole.with_extension("json")).unwrap(),
        std::fs::read(out.with_extension("json")).unwrap()
    );
    assert!(!partial.exists() && !dir.join("t.csv.journal").exists());
    assert!(!dir.join("t.lock").exists());
}

#[test]
fn plots_from_the_command_line() {
    let dir = scratch("plots");
    let out = table(
        &dir,
        "p.csv",
        &["--heights", "0.9,1.0,1.1", "--vels", "-0.5:0.5:0.5"],
    );
    let svg = dir.join("p.svg");
    let o = slipsearch(&[
        "plot",
        out.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.trim_end().ends_with("</svg>") && text.contains("u* (deg)"));
    let png = dir.join("o.png");
    let o = slipsearch(&command_line("orbit", &["--plot", png.to_str().unwrap()]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    // An unknown format is bad input, refused before any work.
    let pdf = dir.join("o.pdf");
    for args in [
        vec![
            "plot",
            out.to_str().unwrap(),
            "--out",
            pdf.to_str().unwrap(),
        ],
        vec![
            "orbit",
            "--height",
            "1.1",
            "--vel",
            "0",
            "--plot",
            pdf.to_str().unwrap(),
        ],
    ] {
        let o = slipsearch(&args);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(".pdf"));
        assert!(o.stdout.is_empty());
        assert!(!pdf.exists());
    }
}

/// A warning on the way (here the stroke limit, exceeded at a 5 m apex)
/// does not stop the continuation: a coarse grid gives the cells a fine one
/// gives.
#[test]
fn coarse_grids_continue_through_flagged_orbits() {
    let dir = scratch("coarse");
    let fine = table(&dir, "fine.csv", &["--heights", "5", "--vels", "0:1:0.1"]);
    let coarse = table(&dir, "coarse.csv", &["--heights", "5", "--vels", "0,1"]);
    let (hf, rf) = read_csv(&fine);
    let (hc, rc) = read_csv(&coarse);
    let last = |h: &[String], r: &[Vec<String>], c: &str| -> String {
        r.last().unwrap()[col(h, c)].clone()
    };
    assert_eq!(last(&hc, &rc, "converged"), "true");
    assert_eq!(last(&hc, &rc, "warning"), "stroke_exceeded");
    let (uf, uc): (f64, f64) = (
        last(&hf, &rf, "u_star").parse().unwrap(),
        last(&hc, &rc, "u_star").parse().unwrap(),
    );
    assert!((uf - uc).abs() < 1e-8, "{uf} vs {uc}");
}

/// An output that is a directory is bad input found before any work; a
/// resume whose journal lost its last records recomputes those rows.
#[test]
fn output_checks_and_a_torn_journal() {
    let dir = scratch("torn");
    let grid = [
        "--heights",
        "0.6:1.2:0.1",
        "--vels",
        "-4:4:2",
        "--threads",
        "1",
    ];
    let d = dir.join("isdir");
    std::fs::create_dir(&d).unwrap();
    let o = run_table(&d, &grid, &[]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!dir.join("isdir.partial").exists() && !dir.join("isdir.csv.journal").exists());

    let whole = table(&dir, "whole.csv", &grid);
    let out = dir.join("t.csv");
    let run = |extra: &[&str]| run_table(&out, &grid, extra);
    assert_eq!(run(&["--interrupt-after", "4"]).status.code(), Some(1));
    let journal = dir.join("t.csv.journal");
    let text = std::fs::read_to_string(&journal).unwrap();
    std::fs::write(&journal, &text[..text.len() - 20]).unwrap();
    let o = run(&["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&out).unwrap());
    assert_eq!(
        std::fs::read(whole.with_extension("json")).unwrap(),
        std::fs::read(out.with_extension("json")).unwrap()
    );
}
