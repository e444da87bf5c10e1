//! `slipsearch viability`: the viability kernel of the open-loop SLIP map
//! on a grid of apex states and touchdown angles, optionally drawn beside a
//! closed-loop basin.

use crate::cli::{finite, plot_format, ModelArgs};
use crate::failure::Failure;
use crate::stdout::{emit, print_json};
use clap::Args;
use slipsearch::controller::Target;
use slipsearch::io::{CsvFile, Files};
use slipsearch::plot::robust::BasinPanel;
use slipsearch::report::robust::KernelSummary;
use slipsearch::robust::basin::BasinGrid;
use slipsearch::robust::file::parse_line;
use slipsearch::robust::viability::{kernel, ViabilityRequest};
use slipsearch::robust::BasinCell;
use slipsearch::table::grid::Axis;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The options of `slipsearch viability`.
#[derive(Args)]
pub(crate) struct ViabilityArgs {
    /// Desired apex height h_d of the energy controller (m).
    #[arg(long, allow_hyphen_values = true)]
    height: f64,
    /// Target velocity, only to mark the target in the figure (m/s).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    vel: f64,
    /// Apex heights z (m): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    z: String,
    /// Apex velocities xd (m/s): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    vx: String,
    /// Touchdown angles (rad), each within ±u_max [default: 41 evenly
    /// spaced from −u_max to u_max].
    #[arg(long, allow_hyphen_values = true)]
    angles: Option<String>,
    /// Touchdown-angle limit (rad, or degrees with a deg suffix).
    #[arg(long = "u-max", default_value = "0.35", allow_hyphen_values = true)]
    u_max: String,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the kernel as CSV (z,xd,viable) here.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Draw the kernel to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// A basin from `slipsearch basin` to draw beside the kernel.
    #[arg(long, value_name = "FILE")]
    basin: Option<PathBuf>,
    #[command(flatten)]
    model: ModelArgs,
}

/// Runs the command.
pub(crate) fn run(args: ViabilityArgs) -> Result<ExitCode, Failure> {
    let mut files = Files::new();
    args.model.params.inputs(&mut files);
    if let Some(path) = &args.basin {
        files.input("--basin", path);
    }
    for (flag, path) in [("--out", &args.out), ("--plot", &args.plot)] {
        if let Some(path) = path {
            files.output(flag, path);
        }
    }
    files.check()?;
    if let Some(path) = &args.plot {
        plot_format(path)?;
    }
    let p = crate::cli::params(&args.model.params)?;
    let h_d = finite("height", args.height)?;
    let target = Target {
        h_d,
        v_x: finite("vel", args.vel)?,
        v_y: 0.0,
    };
    let u_max = slipsearch::params::parse_angle(&args.u_max)
        .filter(|u| *u > 0.0 && *u < std::f64::consts::FRAC_PI_2)
        .ok_or_else(|| {
            Failure::Input(format!(
                "--u-max `{}` is not an angle in (0, π/2): give radians (0.35) or degrees (20deg)",
                args.u_max
            ))
        })?;
    let angles = match &args.angles {
        Some(text) => Axis::parse("--angles", text)?.values,
        None => slipsearch::robust::viability::default_angles(u_max),
    };
    if let Some(u) = angles.iter().find(|u| u.abs() > u_max) {
        return Err(Failure::Input(format!(
            "--angles includes {u:?} rad, beyond --u-max {u_max:?} rad"
        )));
    }
    let grid = BasinGrid::new(Axis::parse("--z", &args.z)?, Axis::parse("--vx", &args.vx)?)
        .map_err(|e| Failure::Input(format!("--z and --vx: {e}; coarsen the grid")))?;
    let evaluations = grid.cells().saturating_mul(angles.len());
    if evaluations > 10_000_000 {
        return Err(Failure::Input(format!(
            "{evaluations} map evaluations (states × angles), more than 1e7: coarsen the grid or \
             the angles"
        )));
    }
    let basin = match &args.basin {
        Some(path) => Some(read_basin(path)?),
        None => None,
    };
    let threads = crate::cli::threads(args.threads)?;
    let request = ViabilityRequest { grid, angles, h_d };
    let started = std::time::Instant::now();
    let k = kernel(&p, &request, threads)?;
    let seconds = started.elapsed().as_secs_f64();
    if let Some(path) = &args.out {
        let mut csv = CsvFile::create(path, ["z", "xd", "viable"])?;
        let nv = request.grid.vx0.len();
        for (s, v) in k.viable.iter().enumerate() {
            let (z, xd) = (
                request.grid.z0.values[s / nv],
                request.grid.vx0.values[s % nv],
            );
            csv.record([
                slipsearch::io::csv::num(z),
                slipsearch::io::csv::num(xd),
                v.to_string(),
            ])?;
        }
        csv.commit()?;
        say!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        let panel = basin.as_ref().map(|(cells, grid)| BasinPanel {
            cells,
            grid,
            max_hops: cells
                .iter()
                .filter_map(|c| c.recovery.reason.is_none().then_some(c.recovery.hops?))
                .max()
                .unwrap_or(0)
                .max(slipsearch::robust::criterion::MAX_HOPS),
        });
        slipsearch::plot::plot_viability(&k.viable, &request.grid, target, panel, path)?;
        say!("wrote {}", path.display());
    }
    let summary = KernelSummary::new(&request, u_max, &k, seconds);
    if args.model.json {
        print_json(&summary)?;
    } else {
        emit(&summary.text(threads))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A basin CSV read back, with its grid (the distinct `z0` and `vx0` in the
/// order the rows list them, which must be grid order).
fn read_basin(path: &Path) -> Result<(Vec<BasinCell>, BasinGrid), Failure> {
    let bad = |why: String| Failure::Input(format!("--basin {}: {why}", path.display()));
    let text = slipsearch::io::input::read_to_string(path, slipsearch::io::input::InputKind::Basin)
        .map_err(|e| bad(e.to_string()))?;
    let mut lines = text.lines();
    if lines.next() != Some(slipsearch::robust::file::header().as_str()) {
        return Err(bad(
            "not a basin: its header is not that of `slipsearch basin`".into(),
        ));
    }
    let cells = lines
        .enumerate()
        .map(|(i, l)| parse_line(l).map_err(|e| bad(format!("line {}: {e}", i + 2))))
        .collect::<Result<Vec<_>, _>>()?;
    let mut zs: Vec<f64> = Vec::new();
    let mut vs: Vec<f64> = Vec::new();
    for c in &cells {
        if zs.last() != Some(&c.z0) {
            zs.push(c.z0);
        }
        if !vs.contains(&c.vx0) {
            vs.push(c.vx0);
        }
    }
    let ordered = cells.len() == zs.len() * vs.len()
        && cells
            .iter()
            .enumerate()
            .all(|(k, c)| c.z0 == zs[k / vs.len()] && c.vx0 == vs[k % vs.len()]);
    if cells.is_empty() || !ordered {
        return Err(bad("its rows are not a full grid in grid order".into()));
    }
    let axis = |values: Vec<f64>| Axis {
        spec: String::new(),
        values,
    };
    Ok((
        cells,
        BasinGrid {
            z0: axis(zs),
            vx0: axis(vs),
        },
    ))
}
