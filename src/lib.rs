//! slipsearch: periodic hopping orbits and step-to-step gains for the
//! energy-controlled damped SLIP of PogoX (Wang, Kang, Chen & Xiong,
//! *Terrestrial Locomotion of PogoX*), as specified in `docs/model.md`.
//!
//! The modules are the stages the data flows through:
//!
//! ```text
//! params ──▶ model ──────────────▶ solve ──────────▶ table ─────────▶ controller ──▶ sim / rigid
//! Params     phases, map           orbit, s2s        grid, batch,       tick at 200 Hz  closed loop
//!            (integrate)           (z*, u*), A B K   load, export
//! ```
//!
//! * [`params`]: one validated [`Params`](params::Params) struct, the `pogox`
//!   preset, TOML files and `key=value` overrides.
//! * [`integrate`]: the event-triggered integrator — Dormand–Prince 5(4) by
//!   default, DOP853 and Verner 6(5) beside it — with PI step control, each
//!   pair's dense output and directional events, fixed-size and
//!   allocation-free.
//! * [`model`]: the phases (descent, stance, ascent) as systems with their
//!   right-hand sides and guards, the apex-to-apex Poincaré map and its
//!   per-step report, the map's exact derivative by the variational
//!   equations with saltation at every event ([`model::sensitivity`]), and
//!   one hop sampled for plots.
//! * [`solve`]: periodic orbits by Newton's method with a line search, the
//!   step-to-step linearisation (central differences, or exact for the
//!   SLIP) and the deadbeat gain, and Brent's bracketed
//!   root finder, on the map of either plant ([`solve::plant`]: the SLIP's,
//!   or the rigid plant's closed-loop map); branches of orbits followed in
//!   one parameter with their folds, saddle-nodes, period doublings and
//!   other events ([`solve::continuation`]).
//! * [`table`]: the request grid, the gain table (of either plant) solved in
//!   parallel with resume, sidecar and merge, the validated CSV with the allocation-free
//!   bilinear look-up of `(u*, K, A, B)`, tables solved on the spot for a
//!   simulation, and the Rust, C and JSON exports for the embedded
//!   controller.
//! * [`report`]: the text and JSON the commands print.
//! * [`plot`]: the gain table as heatmaps, one hop in the style of the
//!   paper's Fig. 4, a closed-loop run, the design sweep of Fig. 5 (a, b)
//!   and the cost of transport of Fig. 5 (c), as SVG or PNG with an embedded
//!   font.
//! * [`io`]: the atomic writer every output file goes through, and CSV by
//!   the `csv` crate's writer.
//! * [`error`]: whether an error is bad input or a failed computation
//!   ([`ErrorClass`]), which every error type of the crate says itself.
//!
//! ```
//! use slipsearch::model::map::PoincareMap;
//! use slipsearch::solve::orbit::{self, Guess, OrbitRequest, SolverSettings};
//! use slipsearch::params::Params;
//! use slipsearch::solve::s2s;
//!
//! let mut map = PoincareMap::new(Params::pogox());
//! let request = OrbitRequest { h_d: 1.1, v_d: 0.5 };
//! let settings = SolverSettings::default();
//! let orbit = orbit::solve(&mut map, request, Guess::NeutralPoint, &settings)?;
//! assert!(orbit.converged && orbit.residual <= 1e-9);
//! let lin = s2s::linearize(&mut map, &orbit, settings.fd)?;
//! // Open-loop unstable, made deadbeat by K = −A/B.
//! assert!(lin.a > 1.0);
//! assert!((lin.a + lin.b * lin.k).abs() < 1e-12);
//! // The same gains from the variational equations.
//! let exact = s2s::linearize_exact(&mut map, &orbit)?;
//! assert!((exact.a - lin.a).abs() < 1e-5 * lin.a.abs());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! After the pipeline, the robot's side:
//!
//! * [`controller`]: the embedded controller the robot runs at 200 Hz
//!   (docs/model.md §8–9) — `core` and `libm` only, no heap, no panics — with the
//!   swing and the CLF-QP energy shaping it shares with the model, reading a
//!   borrowed gain table ([`controller::Gains`]), from a loaded
//!   [`GainTable`](table::load::GainTable) or compiled-in constants.
//! * [`sim`]: the controller in closed loop against the planar or 3-D SLIP
//!   with the command held between ticks: pushes, stepped ground, attitude
//!   lag, sensor noise, target changes.
//! * [`rigid`]: the rigid-body PogoX of the paper's Section III (floating
//!   base, prismatic leg, plastic impacts, rotors and the attitude loop) as
//!   a second plant ([`rigid::run`]).
//! * [`robust`]: robustness maps (docs/model.md §14): the closed loop's
//!   basin over a grid of start apexes, the largest recoverable push at
//!   each phase of the hop, and the viability kernel of the open-loop map.
//!
//! ```
//! use slipsearch::controller::Target;
//! use slipsearch::params::Params;
//! use slipsearch::sim::{self, Push, Scenario};
//! use slipsearch::solve::plant::PlantKind;
//! use slipsearch::table::spot::SpotTable;
//!
//! let p = Params::pogox();
//! let target = Target { h_d: 1.1, v_x: 0.5, v_y: 0.0 };
//! // The orbits this run looks up, solved on the spot on the SLIP's map.
//! let table = SpotTable::solve(&p, PlantKind::Slip, &[1.1], &[0.5])?;
//! let mut scenario = Scenario::new(8.0, target);
//! scenario.pushes.push(Push { force: [10.0, 0.0], start: 3.0, duration: 0.1 });
//! let run = sim::run(&p, p.controller(), table.gains()?, &scenario)?;
//! assert!(!run.fell);
//! let last = run.apexes.last().unwrap();
//! assert!((last.vx - 0.5).abs() < 0.01 && (last.z - 1.1).abs() < 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Beside the pipeline, the design tools of the paper:
//!
//! * [`analysis`]: vertical hopping with bang-bang thrust in closed form
//!   and the design sweep over stiffness, mass and apex height (docs/model.md
//!   §10, Fig. 5 a, b); the cost of transport of hopping (the closed loop of
//!   [`sim`] with `F_min = 0`) against level flight of a thrust-bounded
//!   point mass (docs/model.md §11, Fig. 5 c); and the S2S dynamics `A`, `B`
//!   fitted to logged steps by least squares, with standard errors, the
//!   residual bound `δ_max` and the deadbeat error invariant set; and the
//!   conservative SLIP's apex-height return map, its fixed points and stable
//!   band, for the validation against Seyfarth et al. (2003).
//!
//! ```
//! use slipsearch::analysis::design::VerticalHop;
//! use slipsearch::params::Params;
//!
//! // The pogox hopper (d = 15 N·s/m, F_lo = 0): thrust for a 1.3 m apex.
//! let hopper = VerticalHop::from_params(&Params::pogox());
//! let need = hopper.thrust_for_apex(1.3)?;
//! assert!((hopper.apex_after(1.3, need.f_hi)? - 1.3).abs() < 1e-9);
//! assert!(need.twr < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod analysis;
pub mod controller;
pub mod error;
pub mod integrate;
pub mod io;
pub mod model;
pub mod number;
pub mod params;
pub mod plot;
pub mod report;
pub mod rigid;
pub mod robust;
pub mod sim;
pub mod solve;
pub mod table;

pub use error::ErrorClass;
