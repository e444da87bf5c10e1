//! The figures: SVG structure checked element by element (panel titles,
//! one grey cell per panel for each failed cell, the colour map's ends on
//! the extreme cells, one polyline point per sample), PNG signature and
//! size, and the refusals (unknown format, unwritable path, nothing left
//! behind).

use slipsearch::model::map::PoincareMap;
use slipsearch::model::phases::Phase;
use slipsearch::model::trajectory::{self, Sample};
use slipsearch::params::Params;
use slipsearch::plot::{self, PlotError, ORBIT_SIZE, TABLE_SIZE};
use slipsearch::table::load::GainTable;
use std::path::Path;

use crate::fixtures::{solve_orbit, H_D, REQUEST};
use crate::util::Scratch;

const HEADER: &str = "h_d,v_d,converged,z_star,u_star,A,B,K,Bz,height_error,residual,\
                      max_compression,stroke_ok";
const HEIGHTS: [f64; 3] = [1.0, 1.1, 1.2];
const VELS: [f64; 4] = [-0.5, 0.0, 0.5, 1.0];
/// The failed cell `(i, j)`: neither the minimum nor the maximum of any
/// field, so the extreme cells stay converged.
const FAILED: (usize, usize) = (1, 2);

/// The SVG fill of a failed cell (`plot::FAILED_COLOR`).
const FAILED_FILL: &str = "fill=\"#A0A0A0\"";
/// The first and last colours of the viridis map.
const LOW_FILL: &str = "fill=\"#440154\"";
const HIGH_FILL: &str = "fill=\"#FDE725\"";
/// The mass path's stroke (`plot::PATH_COLOR`).
const PATH_STROKE: &str = "stroke=\"#1F77B4\"";

/// Fields strictly monotone in `(h, v)` so that each has a unique minimum
/// at `(0, 0)` and a unique maximum at `(2, 3)`.
fn fields(h: f64, v: f64) -> (f64, f64, f64, f64) {
    let u = 0.1 + 0.2 * h + 0.05 * v; // rad
    let a = 1.2 + 0.3 * h + 0.1 * v;
    let b = 4.0 + h + v;
    (u, a, b, -a / b + 2.0 * h)
}

fn table_csv(failed: Option<(usize, usize)>) -> String {
    let mut s = format!("{HEADER}\n");
    for (i, &h) in HEIGHTS.iter().enumerate() {
        for (j, &v) in VELS.iter().enumerate() {
            if failed == Some((i, j)) {
                s += &format!("{h},{v},false,,,,,,,,,,\n");
            } else {
                let (u, a, b, k) = fields(h, v);
                s += &format!("{h},{v},true,{h},{u},{a},{b},{k},0.25,1e-12,1e-11,0.03,true\n");
            }
        }
    }
    s
}

fn table(failed: Option<(usize, usize)>) -> GainTable {
    GainTable::from_csv_reader(table_csv(failed).as_bytes()).expect("valid table")
}

fn read_svg(path: &Path) -> String {
    let svg = std::fs::read_to_string(path).expect("read svg");
    let trimmed = svg.trim();
    assert!(
        trimmed.starts_with("<svg") || trimmed.starts_with("<?xml"),
        "not an SVG document: {:?}",
        &trimmed[..trimmed.len().min(80)]
    );
    assert!(trimmed.ends_with("</svg>"), "SVG not closed");
    assert_eq!(svg.matches("<svg").count(), 1);
    // Every text element is closed.
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
    svg
}

/// The content of each `<text …>…</text>` element.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|s| {
            let body = &s[s.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// Each `<tag …/>` element (single-line, as plotters writes them).
fn elements<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    svg.lines()
        .map(str::trim)
        .filter(|l| l.starts_with(&format!("<{tag} ")))
        .collect()
}

/// The points of a polyline element.
fn points(polyline: &str) -> Vec<(i32, i32)> {
    let start = polyline.find("points=\"").expect("points attribute") + 8;
    let rest = &polyline[start..];
    rest[..rest.find('"').expect("closing quote")]
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').expect("x,y");
            (x.parse().expect("x"), y.parse().expect("y"))
        })
        .collect()
}

/// Width and height from the IHDR chunk, after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).expect("read png");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// Pixels of exactly `rgb` in an 8-bit RGB PNG.
fn count_pixels(path: &Path, rgb: [u8; 3]) -> usize {
    let decoder = png::Decoder::new(std::fs::File::open(path).expect("open png"));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("png frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf[..info.buffer_size()]
        .chunks_exact(3)
        .filter(|p| *p == rgb)
        .count()
}

// ---------------------------------------------------------------------------
// Gain table

#[test]
fn table_svg_has_titles_colour_ends_and_one_grey_cell_per_panel() {
    let dir = Scratch::new("plot-table-svg");
    let path = dir.join("table.svg");
    let t = table(Some(FAILED));
    plot::plot_table(&t, &path).expect("plot");
    assert_eq!(dir.names(), ["table.svg"], "no partial file left");
    let svg = read_svg(&path);
    let texts = texts(&svg);
    for title in ["u* (deg)", "K (rad/(m/s))", "A (-)"] {
        assert!(
            texts.iter().any(|t| t == title),
            "no text element {title:?}"
        );
    }
    // Axis titles with units.
    assert_eq!(texts.iter().filter(|t| *t == "v_d (m/s)").count(), 3);
    assert_eq!(texts.iter().filter(|t| *t == "h_d (m)").count(), 3);

    let rects = elements(&svg, "rect");
    let count = |fill: &str| rects.iter().filter(|r| r.contains(fill)).count();
    // One failed cell, drawn once in each of the three panels.
    assert_eq!(count(FAILED_FILL), 3);
    // The unique minimum and maximum cell of each panel take the two ends
    // of the colour map (the colour-bar steps are sampled at mid-step, so
    // never exactly at the ends).
    assert_eq!(count(LOW_FILL), 3);
    assert_eq!(count(HIGH_FILL), 3);
    // Cells: 12 per panel; colour bar: 64 steps per panel.
    let coloured = rects
        .iter()
        .filter(|r| !r.contains("fill=\"#FFFFFF\"") && !r.contains("fill=\"none\""))
        .count();
    assert_eq!(coloured, 3 * (12 + 64));

    // The printed range of u* is that of the converged cells, in degrees.
    let (lo, hi) = (fields(1.0, -0.5).0, fields(1.2, 1.0).0);
    let max = format!("max {:.4}", hi.to_degrees());
    let min = format!("min {:.4}", lo.to_degrees());
    assert!(texts.contains(&max), "no {max:?} in {texts:?}");
    assert!(texts.contains(&min), "no {min:?}");
}

#[test]
fn table_without_failed_cells_has_no_grey_cell() {
    let dir = Scratch::new("plot-table-ok");
    let path = dir.join("ok.SVG");
    plot::plot_table(&table(None), &path).expect("plot (upper-case extension)");
    let svg = read_svg(&path);
    assert_eq!(svg.matches(FAILED_FILL).count(), 0);
}

#[test]
fn table_png_has_signature_size_and_grey_pixels_only_when_failed() {
    let dir = Scratch::new("plot-table-png");
    let failed = dir.join("failed.png");
    let ok = dir.join("ok.png");
    plot::plot_table(&table(Some(FAILED)), &failed).expect("plot");
    plot::plot_table(&table(None), &ok).expect("plot");
    assert_eq!(dir.names(), ["failed.png", "ok.png"]);
    assert_eq!(png_size(&failed), TABLE_SIZE);
    assert_eq!(png_size(&ok), TABLE_SIZE);
    // Three cells of roughly 75 × 140 px each (less the crosses) against a
    // few anti-aliased text pixels that happen to hit the same grey.
    let grey = [0xA0, 0xA0, 0xA0];
    let (n_failed, n_ok) = (count_pixels(&failed, grey), count_pixels(&ok, grey));
    assert!(n_failed > 10_000, "{n_failed} grey pixels");
    assert!(n_ok < 1_000, "{n_ok} grey pixels without a failed cell");
}

// ---------------------------------------------------------------------------
// Orbit

fn orbit_samples() -> (slipsearch::model::map::StepReport, Vec<Sample>) {
    let mut map = PoincareMap::new(Params::pogox());
    let o = solve_orbit(&mut map, REQUEST).expect("orbit");
    assert!(o.converged);
    trajectory::sample_step(&mut map, o.apex(), o.u_star, H_D, 1e-3).expect("samples")
}

/// How far the first stance sample may be from the touchdown point: one
/// sample interval (1 ms) at the touchdown speed (a few m/s).
const TD_TOL: f64 = 1e-2;

#[test]
fn orbit_svg_has_four_panels_and_one_point_per_sample() {
    let (report, samples) = orbit_samples();
    let params = Params::pogox();
    let n = samples.len();
    assert!(n > 100, "{n} samples");

    // The convention the leg drawing relies on: the first stance sample
    // is the mass at touchdown, l0 from the foot at angle theta_td.
    let td = samples
        .iter()
        .find(|s| s.phase == Phase::Stance)
        .expect("a stance sample");
    let x_td = report.foot_x - params.l0 * report.theta_td.sin();
    let z_td = params.l0 * report.theta_td.cos();
    assert!((td.x - x_td).abs() < TD_TOL, "{} vs {x_td}", td.x);
    assert!((td.z - z_td).abs() < TD_TOL, "{} vs {z_td}", td.z);

    let dir = Scratch::new("plot-orbit-svg");
    let path = dir.join("orbit.svg");
    plot::plot_orbit(&report, &samples, &params, &path).expect("plot");
    assert_eq!(dir.names(), ["orbit.svg"]);
    let svg = read_svg(&path);
    let texts = texts(&svg);
    for title in [
        "(a) path of the mass, x-z plane",
        "(b) leg angle",
        "(c) thrust",
        "(d) ground force",
    ] {
        assert!(texts.iter().any(|t| t == title), "no panel {title:?}");
    }
    for label in [
        "F_min = 0.00 N".replace("0.00", &format!("{:.2}", params.f_min)),
        format!("F_max = {:.2} N", params.f_max),
    ] {
        assert!(texts.contains(&label), "no {label:?}");
    }
    // Touchdown and liftoff marked in each of the three time panels.
    assert_eq!(texts.iter().filter(|t| *t == "touchdown").count(), 3);
    assert_eq!(texts.iter().filter(|t| *t == "liftoff").count(), 3);

    let lines = elements(&svg, "polyline");
    // Five series through every sample: path, angle, thrust, F_z, F_x.
    let full = lines.iter().filter(|l| points(l).len() == n).count();
    assert_eq!(full, 5);
    // The path is the one in the path colour (its legend swatch has 2).
    let path_line: Vec<_> = lines
        .iter()
        .filter(|l| l.contains(PATH_STROKE))
        .map(|l| points(l))
        .filter(|p| p.len() > 2)
        .collect();
    assert_eq!(path_line.len(), 1);
    let p = &path_line[0];
    assert_eq!(p.len(), n);
    // The mass moves forward throughout (v_d > 0), so pixel x never
    // decreases; it starts at the apex and ends at the next, level with it
    // (a periodic orbit) in pixel height.
    assert!(p.windows(2).all(|w| w[1].0 >= w[0].0));
    assert!(
        (p[0].1 - p[n - 1].1).abs() <= 1,
        "{:?} {:?}",
        p[0],
        p[n - 1]
    );
}

#[test]
fn orbit_png_has_signature_and_size() {
    let (report, samples) = orbit_samples();
    let dir = Scratch::new("plot-orbit-png");
    let path = dir.join("orbit.png");
    plot::plot_orbit(&report, &samples, &Params::pogox(), &path).expect("plot");
    assert_eq!(png_size(&path), ORBIT_SIZE);
    assert_eq!(dir.names(), ["orbit.png"]);
}

#[test]
fn orbit_refuses_empty_and_non_finite_samples() {
    let (report, mut samples) = orbit_samples();
    let dir = Scratch::new("plot-orbit-bad");
    let path = dir.join("orbit.svg");
    let params = Params::pogox();
    match plot::plot_orbit(&report, &[], &params, &path) {
        Err(PlotError::NoSamples { path: p }) => assert_eq!(p, path),
        other => panic!("expected NoSamples, got {other:?}"),
    }
    samples[3].thrust = f64::NAN;
    match plot::plot_orbit(&report, &samples, &params, &path) {
        Err(PlotError::NonFinite {
            field: "thrust",
            index: Some(3),
            ..
        }) => {}
        other => panic!("expected NonFinite thrust at 3, got {other:?}"),
    }
    assert!(dir.names().is_empty(), "{:?}", dir.names());
}

// ---------------------------------------------------------------------------
// Refusals

#[test]
fn unknown_extension_is_refused_before_writing() {
    let dir = Scratch::new("plot-format");
    let t = table(Some(FAILED));
    for (name, ext) in [
        ("x.pdf", Some("pdf")),
        ("x", None),
        ("x.svg.txt", Some("txt")),
    ] {
        let path = dir.join(name);
        match plot::plot_table(&t, &path) {
            Err(e @ PlotError::Format { .. }) => {
                let PlotError::Format { path: p, extension } = &e else {
                    unreachable!()
                };
                assert_eq!(p, &path);
                assert_eq!(extension.as_deref(), ext);
                assert!(e.to_string().contains(&path.display().to_string()));
            }
            other => panic!("{name}: expected Format, got {other:?}"),
        }
    }
    assert!(dir.names().is_empty(), "{:?}", dir.names());
}

#[test]
fn unwritable_path_is_an_io_error_naming_it() {
    let path = Path::new("/nonexistent-dir/x.svg");
    match plot::plot_table(&table(None), path) {
        Err(e @ PlotError::Io { .. }) => {
            assert!(e.to_string().contains("/nonexistent-dir/x.svg"), "{e}");
        }
        other => panic!("expected Io, got {other:?}"),
    }
    assert!(!Path::new("/nonexistent-dir/x.svg.partial").exists());
}

#[test]
fn failed_rename_leaves_nothing_behind_and_overwrite_works() {
    let dir = Scratch::new("plot-rename");
    // A directory where the file should go: the partial file is written,
    // the rename onto the directory fails, and the partial is removed.
    let target = dir.join("busy.svg");
    std::fs::create_dir(&target).expect("mkdir");
    match plot::plot_table(&table(None), &target) {
        Err(PlotError::Io { path, .. }) => assert_eq!(path, target),
        other => panic!("expected Io, got {other:?}"),
    }
    assert_eq!(dir.names(), ["busy.svg"]);
    assert!(target.is_dir());

    // An existing file is replaced.
    let file = dir.join("t.svg");
    std::fs::write(&file, "old").expect("write");
    plot::plot_table(&table(None), &file).expect("overwrite");
    read_svg(&file);
    assert_eq!(dir.names(), ["busy.svg", "t.svg"]);
}
