//! What the command line prints: one orbit or one map step, as a readable
//! summary or as one JSON object. Angles in JSON are radians.

use crate::model::map::{Apex, StepReport};
use crate::params::Params;
use crate::solve::orbit::{Orbit, OrbitWarning};
use crate::solve::plant::PlantKind;
use crate::solve::s2s::{Complex, JacobianMethod, S2s};
use serde::Serialize;
use std::fmt::Write as _;

/// One orbit with its S2S linearisation, flat, as `slipsearch orbit --json`
/// prints it.
#[derive(Clone, Debug, Serialize)]
pub struct OrbitSummary {
    /// The plant whose map the orbit is of (`"slip"` or `"rigid"`).
    pub plant: PlantKind,
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// Whether Newton met the residual tolerance.
    pub converged: bool,
    /// Why Newton stopped.
    pub stop: crate::solve::newton::NewtonStop,
    /// Apex height of the orbit (m).
    pub z_star: f64,
    /// Touchdown angle of the orbit (rad).
    pub u_star: f64,
    /// `z* − h_d` (m).
    pub height_error: f64,
    /// `‖r‖∞` at the returned point.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// `A = ∂xd'/∂xd` (None when the linearisation failed).
    #[serde(rename = "A")]
    pub a: Option<f64>,
    /// `B = ∂xd'/∂u` (m/s/rad).
    #[serde(rename = "B")]
    pub b: Option<f64>,
    /// `K = −A/B` (rad/(m/s)).
    #[serde(rename = "K")]
    pub k: Option<f64>,
    /// `Bz = ∂z'/∂u` (m/rad).
    #[serde(rename = "Bz")]
    pub bz: Option<f64>,
    /// `J = ∂(z', xd')/∂(z, xd)`, row-major.
    #[serde(rename = "J")]
    pub j: Option<[[f64; 2]; 2]>,
    /// Eigenvalues of `J` as `{re, im}`, the larger modulus first.
    pub eigenvalues: Option<[Complex; 2]>,
    /// How A, B, K, Bz and J were computed: `"fd"` (central differences)
    /// or `"exact"` (variational equations).
    pub jacobian: JacobianMethod,
    /// The report of one step at the orbit (flattened: `t_descent`,
    /// `t_stance`, `t_ascent`, `theta_td`, `theta_lo`, `max_compression`,
    /// `stroke_ok`, `peak_thrust`, `thrust_impulse`, `step_length`,
    /// `rhs_evals` of that step, …).
    #[serde(flatten)]
    pub step: StepReport,
    /// Right-hand-side evaluations of the whole solve (Newton, report and
    /// S2S).
    pub solve_rhs_evals: usize,
    /// Warnings, as sentences.
    pub warnings: Vec<String>,
    /// Warnings, as data.
    pub warning_kinds: Vec<OrbitWarning>,
}

impl OrbitSummary {
    /// Flattens an orbit of `plant`'s map, its linearisation by `method`
    /// and the work it took.
    pub fn new(
        plant: PlantKind,
        orbit: &Orbit,
        s2s: Option<&S2s>,
        method: JacobianMethod,
        rhs_evals: usize,
    ) -> OrbitSummary {
        OrbitSummary {
            plant,
            h_d: orbit.request.h_d,
            v_d: orbit.request.v_d,
            converged: orbit.converged,
            stop: orbit.stop,
            z_star: orbit.z_star,
            u_star: orbit.u_star,
            height_error: orbit.height_error,
            residual: orbit.residual,
            iterations: orbit.iterations,
            a: s2s.map(|s| s.a),
            b: s2s.map(|s| s.b),
            k: s2s.map(|s| s.k),
            bz: s2s.map(|s| s.bz),
            j: s2s.map(|s| s.j),
            eigenvalues: s2s.map(|s| s.eigenvalues),
            jacobian: method,
            step: orbit.step,
            solve_rhs_evals: rhs_evals,
            warnings: orbit.warnings.iter().map(|w| w.to_string()).collect(),
            warning_kinds: orbit.warnings.clone(),
        }
    }

    /// The readable summary.
    pub fn text(&self, params: &Params) -> String {
        let mut s = String::new();
        let status = if self.converged {
            format!(
                "converged in {} Newton iterations, residual {:.1e}",
                self.iterations, self.residual
            )
        } else {
            format!(
                "NOT CONVERGED ({} after {} iterations, residual {:.1e}): best iterate shown",
                self.stop, self.iterations, self.residual
            )
        };
        let _ = writeln!(
            s,
            "periodic orbit of {} for h_d = {} m, v_d = {} m/s: {status}",
            plant_words(self.plant),
            self.h_d,
            self.v_d
        );
        // Eight decimals: the map's own noise in z' is ~1e-9 m at the
        // default tolerances (a 100× tighter rtol moves z* by ~2e-9).
        let _ = writeln!(
            s,
            "  apex height      z*  = {:.8} m    (z* − h_d = {:+.3e} m)",
            self.z_star, self.height_error
        );
        let _ = writeln!(
            s,
            "  touchdown angle  u*  = {:.9} rad ({:.5}°)",
            self.u_star,
            self.u_star.to_degrees()
        );
        match (self.a, self.b, self.k, self.bz, self.j, self.eigenvalues) {
            (Some(a), Some(b), Some(k), Some(bz), Some(j), Some(e)) => {
                // Six significant digits: step halving moves A, B and K by
                // less than 1e-6 relative (tests/integration/orbit.rs).
                // The default method is not named (the summary of the
                // paper's method reads as it always has).
                let label = match self.jacobian {
                    JacobianMethod::Fd => "S2S      ",
                    JacobianMethod::Exact => "S2S exact",
                };
                let _ = writeln!(s, "  {label}        A   = {}", sig(a, 6));
                let _ = writeln!(s, "                   B   = {} m/s/rad", sig(b, 6));
                let _ = writeln!(s, "  deadbeat gain    K   = {} rad/(m/s)", sig(k, 6));
                // ∂z'/∂(z, xd, u) are ≈ 0 by design of the energy controller;
                // their differences sit on the map's noise in z' (~1e-9 m),
                // about ±1e-5 here, so two digits are all that is shown.
                let _ = writeln!(s, "                   Bz  = {bz:.2e} m/rad");
                let _ = writeln!(
                    s,
                    "  J = ∂(z',xd')/∂(z,xd) = [[{:.2e}, {:.2e}], [{:.4e}, {:.5e}]]",
                    j[0][0], j[0][1], j[1][0], j[1][1]
                );
                let _ = writeln!(
                    s,
                    "  eigenvalues of J      = {}, {}",
                    fmt_complex(e[0]),
                    fmt_complex(e[1])
                );
            }
            _ => {
                let _ = writeln!(s, "  S2S              not available (linearisation failed)");
            }
        }
        write_step(&mut s, &self.step, params);
        let _ = match self.plant {
            PlantKind::Slip => writeln!(
                s,
                "  energy per step  thrust work {:.6} J = damper {:.6} J + leg spring {:.6} J",
                self.step.thrust_work, self.step.damper_work, self.step.spring_loss
            ),
            // The touchdown impact takes its share too; the step report
            // does not separate it.
            PlantKind::Rigid => writeln!(
                s,
                "  energy per step  rotor work {:.6} J, damper {:.6} J",
                self.step.thrust_work, self.step.damper_work
            ),
        };
        let _ = writeln!(
            s,
            "  work             {} right-hand-side evaluations for the whole solve ({})",
            self.solve_rhs_evals,
            integration(params)
        );
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        s
    }
}

/// The plant, as the summaries' first line names it.
fn plant_words(plant: PlantKind) -> &'static str {
    match plant {
        PlantKind::Slip => "the SLIP",
        PlantKind::Rigid => "the rigid-body plant",
    }
}

/// The lines of a step report both summaries show.
fn write_step(s: &mut String, st: &StepReport, params: &Params) {
    let _ = writeln!(
        s,
        "  phases           descent {:.4} s, stance {:.4} s, ascent {:.4} s",
        st.t_descent, st.t_stance, st.t_ascent
    );
    let _ = writeln!(
        s,
        "  leg angles       touchdown {:.5} rad, liftoff {:.5} rad; foot {:.5} m ahead of the apex",
        st.theta_td, st.theta_lo, st.foot_x
    );
    let _ = writeln!(
        s,
        "  peak compression {:.5} m of {} m stroke ({})",
        st.max_compression,
        params.s_max,
        if st.stroke_ok { "ok" } else { "EXCEEDED" }
    );
    let _ = writeln!(
        s,
        "  thrust           peak {:.4} N, impulse {:.5} N·s per step",
        st.peak_thrust, st.thrust_impulse
    );
    let _ = writeln!(s, "  step length      {:.5} m", st.step_length);
}

/// `x` with `digits` significant digits, in fixed notation.
fn sig(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (digits - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

fn fmt_complex(c: Complex) -> String {
    if c.im == 0.0 {
        format!("{:.6}", c.re)
    } else {
        format!(
            "{:.6} {} {:.6}i",
            c.re,
            if c.im < 0.0 { '−' } else { '+' },
            c.im.abs()
        )
    }
}

/// One map step, as `slipsearch map --json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct MapSummary {
    /// The plant whose map was evaluated (`"slip"` or `"rigid"`).
    pub plant: PlantKind,
    /// Apex height in (m).
    pub z: f64,
    /// Apex velocity in (m/s).
    pub v: f64,
    /// Touchdown command (rad).
    pub u: f64,
    /// Desired apex height of the energy controller (m).
    pub h_d: f64,
    /// Everything the step reports (flattened).
    #[serde(flatten)]
    pub step: StepReport,
}

impl MapSummary {
    /// The summary of one step of `plant`'s map from `apex` with command
    /// `u` towards `h_d`.
    pub fn new(plant: PlantKind, apex: Apex, u: f64, h_d: f64, step: StepReport) -> MapSummary {
        MapSummary {
            plant,
            z: apex.z,
            v: apex.xd,
            u,
            h_d,
            step,
        }
    }

    /// The readable summary.
    pub fn text(&self, params: &Params) -> String {
        let st = &self.step;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "one step of {} from apex z = {} m, xd = {} m/s with u = {} rad ({:.4}°), h_d = {} m",
            plant_words(self.plant),
            self.z,
            self.v,
            self.u,
            self.u.to_degrees(),
            self.h_d
        );
        let _ = writeln!(
            s,
            "  next apex        z' = {:.8} m, xd' = {:.9} m/s",
            st.z_next, st.v_next
        );
        write_step(&mut s, st, params);
        let _ = writeln!(
            s,
            "  work             {} right-hand-side evaluations ({})",
            st.rhs_evals,
            integration(params)
        );
        s
    }
}

/// The pair and tolerances the work was done with, e.g. `dp5, rtol 1e-10`.
fn integration(params: &Params) -> String {
    format!("{}, rtol {:?}", params.method, params.rtol)
}
