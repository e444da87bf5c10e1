//! What `slipsearch thrust-bounds` prints: the least and greatest total
//! thrust of an X quadrotor for one body moment, as a readable summary or as
//! one JSON object.

use crate::number::Num;
use crate::rigid::airframe::{Airframe, Moment, ThrustBounds};
use serde::Serialize;

/// The thrust bounds with the moment, the airframe and the cap they were
/// computed for, flat, as `slipsearch thrust-bounds --json` prints them.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ThrustBoundsSummary {
    /// The least total thrust that realises the moment (N).
    pub f_min: f64,
    /// The greatest total thrust, after the cap (N).
    pub f_max: f64,
    /// The greatest total thrust the rotors allow, before the cap (N).
    pub f_max_uncapped: f64,
    /// The cap `r m g` (N).
    pub cap: f64,
    /// The thrust-to-weight ratio `r` of the cap (-).
    pub twr: f64,
    /// Rotor thrusts 1–4 at `f_min` (N).
    pub rotors_at_f_min: [f64; 4],
    /// Rotor thrusts 1–4 at `f_max` (N).
    pub rotors_at_f_max: [f64; 4],
    /// The body moment asked for (N·m).
    pub moment: Moment,
    /// The rotor layout and limits.
    pub airframe: Airframe,
}

impl ThrustBoundsSummary {
    /// The summary of `bounds`, computed for `moment` on `airframe` with the
    /// greatest thrust capped at `cap = twr m g` (N).
    pub fn new(
        bounds: &ThrustBounds,
        cap: f64,
        twr: f64,
        moment: Moment,
        airframe: Airframe,
    ) -> ThrustBoundsSummary {
        ThrustBoundsSummary {
            f_min: bounds.f_min,
            f_max: bounds.f_max,
            f_max_uncapped: bounds.f_max_uncapped,
            cap,
            twr,
            rotors_at_f_min: bounds.rotors_at_f_min,
            rotors_at_f_max: bounds.rotors_at_f_max,
            moment,
            airframe,
        }
    }

    /// The human-readable summary: the moment, the airframe, both bounds
    /// with the rotor thrusts that realise them, and whether the cap cut the
    /// greatest.
    pub fn text(&self) -> String {
        let rotors = |f: &[f64; 4]| {
            f.iter()
                .map(|&x| format!("{:.4}", Num(x)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let Moment { roll, pitch, yaw } = self.moment;
        let (roll, pitch, yaw) = (Num(roll), Num(pitch), Num(yaw));
        let frame = &self.airframe;
        format!(
            "total thrust bounds for roll {roll} N·m, pitch {pitch} N·m, yaw {yaw} N·m\n\
             (X quadrotor: arm {} m, rotors {} to {} N, c_tau {} m; cap r m g = {:.4} N, r = {:.4})\n\
             \x20 F_t min = {:.6} N   rotors 1-4 [{}] N\n\
             \x20 F_t max = {:.6} N   rotors 1-4 [{}] N{}\n",
            Num(frame.arm),
            Num(frame.rotor_min),
            Num(frame.rotor_max),
            Num(frame.c_tau),
            Num(self.cap),
            Num(self.twr),
            Num(self.f_min),
            rotors(&self.rotors_at_f_min),
            Num(self.f_max),
            rotors(&self.rotors_at_f_max),
            if self.f_max < self.f_max_uncapped {
                format!(
                    " (capped; the rotors allow {:.6} N)",
                    Num(self.f_max_uncapped)
                )
            } else {
                String::new()
            },
        )
    }
}
