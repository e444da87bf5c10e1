//! What `slipsearch basin`, `push-limit` and `viability` print: the
//! basin's counts by outcome ([`BasinSummary`]), the push limit at each
//! phase ([`PushReport`]) and the viability kernel counted
//! ([`KernelSummary`]).

use crate::number::{Num, Sig};
use crate::robust::{BasinCell, Direction, Kernel, PushPoint, SteadyHop, ViabilityRequest};
use crate::solve::plant::PlantKind;
use serde::Serialize;
use std::collections::BTreeMap;

/// A finished basin, counted.
#[derive(Clone, Debug, Serialize)]
pub struct BasinSummary {
    /// The plant.
    pub plant: PlantKind,
    /// Target apex height (m).
    pub h_d: f64,
    /// Target forward velocity (m/s).
    pub v_d: f64,
    /// Most hops a recovered cell may take.
    pub max_hops: usize,
    /// Cells.
    pub cells: usize,
    /// Cells recovered.
    pub recovered: usize,
    /// Recovered cells by their hops.
    pub hops: BTreeMap<usize, usize>,
    /// Cells not recovered, by reason.
    pub reasons: BTreeMap<String, usize>,
    /// The cell at the target apex, when it is on the grid.
    pub target_cell: Option<BasinCell>,
    /// Wall-clock time of this run (s; a resumed run's own).
    pub seconds: f64,
    /// Worker threads.
    pub threads: usize,
    /// The CSV written.
    pub out: String,
}

impl BasinSummary {
    /// The summary of `cells` towards `(h_d, v_d)`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        plant: PlantKind,
        h_d: f64,
        v_d: f64,
        max_hops: usize,
        cells: &[BasinCell],
        seconds: f64,
        threads: usize,
        out: String,
    ) -> BasinSummary {
        let mut hops = BTreeMap::new();
        let mut reasons = BTreeMap::new();
        for c in cells {
            match c.recovery.reason {
                None => *hops.entry(c.recovery.hops.unwrap_or(0)).or_insert(0) += 1,
                Some(r) => *reasons.entry(r.name()).or_insert(0) += 1,
            }
        }
        BasinSummary {
            plant,
            h_d,
            v_d,
            max_hops,
            cells: cells.len(),
            recovered: cells.iter().filter(|c| c.recovery.recovered).count(),
            hops,
            reasons,
            target_cell: cells.iter().copied().find(|c| c.z0 == h_d && c.vx0 == v_d),
            seconds,
            threads,
            out,
        }
    }

    /// The summary as text.
    pub fn text(&self) -> String {
        let mut s = format!(
            "basin of the {} plant towards {} m, {} m/s: {} of {} cells recovered (within {} \
             hops)\n",
            self.plant,
            Num(self.h_d),
            Num(self.v_d),
            self.recovered,
            self.cells,
            self.max_hops
        );
        for (h, n) in &self.hops {
            s += &format!(
                "  {n:>6} recovered in {h} hop{}\n",
                if *h == 1 { "" } else { "s" }
            );
        }
        for (r, n) in &self.reasons {
            s += &format!("  {n:>6} {r}\n");
        }
        if let Some(c) = &self.target_cell {
            s += &match (c.recovery.reason, c.recovery.hops) {
                (None, h) => format!("the target cell recovered in {} hops\n", h.unwrap_or(0)),
                (Some(r), _) => format!("the target cell did not recover: {r}\n"),
            };
        }
        s += &format!(
            "{} s on {} thread{}; wrote {}\n",
            Sig(self.seconds),
            self.threads,
            if self.threads == 1 { "" } else { "s" },
            self.out
        );
        s
    }
}

/// The push limits of `slipsearch push-limit`.
#[derive(Clone, Debug, Serialize)]
pub struct PushReport {
    /// The plant.
    pub plant: PlantKind,
    /// Target apex height (m).
    pub h_d: f64,
    /// Target forward velocity (m/s).
    pub v_d: f64,
    /// Which way the pushes act.
    pub direction: Direction,
    /// How long each lasts (s).
    pub push_duration: f64,
    /// The steady hop they are placed on.
    pub steady: SteadyHop,
    /// The limit at each phase.
    pub points: Vec<PushPoint>,
}

impl PushReport {
    /// The limits as a text table.
    pub fn text(&self) -> String {
        let mut s = format!(
            "largest {} push of {} s the {} plant recovers from, towards {} m, {} m/s (steady \
             hop: apex at {} s, period {} s)\n",
            self.direction.name(),
            Num(self.push_duration),
            self.plant,
            Num(self.h_d),
            Num(self.v_d),
            Sig(self.steady.t_apex),
            Sig(self.steady.period)
        );
        s += &format!(
            "{:>8} {:>10} {:>12}  {}\n",
            "phase", "t (s)", "force (N)", "fails above by"
        );
        for p in &self.points {
            let force = match (p.max_force, p.min_failing) {
                (Some(f), _) => format!("{}", Sig(f)),
                (None, _) => "none".into(),
            };
            let why = match (p.reason, p.min_failing) {
                (Some(r), _) => r.name(),
                (None, None) => {
                    format!("(recovers up to {} N)", Num(crate::robust::push::MAX_FORCE))
                }
                (None, Some(_)) => String::new(),
            };
            s += &format!(
                "{:>8} {:>10} {:>12}  {why}\n",
                Num(p.phase).to_string(),
                Sig(p.t).to_string(),
                force
            );
        }
        s
    }
}

/// The viability kernel of `slipsearch viability`, counted.
#[derive(Clone, Debug, Serialize)]
pub struct KernelSummary {
    /// Desired apex height of the energy controller (m).
    pub h_d: f64,
    /// Touchdown-angle limit (rad).
    pub u_max: f64,
    /// Apex states of the grid.
    pub states: usize,
    /// Touchdown angles tried.
    pub angles: usize,
    /// Viable states.
    pub viable: usize,
    /// Viable states over states (-).
    pub fraction: f64,
    /// Iterations to the fixed point.
    pub iterations: usize,
    /// Wall-clock time of the kernel (s).
    pub seconds: f64,
}

impl KernelSummary {
    /// The summary of `kernel`, computed for `request` with the limit
    /// `u_max` (rad) in `seconds`.
    pub fn new(
        request: &ViabilityRequest,
        u_max: f64,
        kernel: &Kernel,
        seconds: f64,
    ) -> KernelSummary {
        KernelSummary {
            h_d: request.h_d,
            u_max,
            states: kernel.viable.len(),
            angles: request.angles.len(),
            viable: kernel.size(),
            fraction: kernel.size() as f64 / kernel.viable.len() as f64,
            iterations: kernel.iterations,
            seconds,
        }
    }

    /// The summary as text, for a kernel computed on `threads` threads.
    pub fn text(&self, threads: usize) -> String {
        format!(
            "viability kernel of the open-loop map (h_d = {} m, {} angles in ±{} rad): {} of {} \
             apex states ({} %), fixed point after {} iteration{}, {} s on {threads} thread{}\n",
            Num(self.h_d),
            self.angles,
            Sig(self.u_max),
            self.viable,
            self.states,
            Sig(100.0 * self.fraction),
            self.iterations,
            if self.iterations == 1 { "" } else { "s" },
            Sig(self.seconds),
            if threads == 1 { "" } else { "s" }
        )
    }
}
