//! What `slipsearch cot` prints as text: the cost of transport of hopping
//! and of flying over the sweep of thrust-to-weight ratios, with the reason
//! of every infeasible run. (The JSON rows are
//! [`crate::analysis::cot::CotJson`].)

use super::cell::cell;
use crate::analysis::cot::{CotPoint, CotRequest, Start};
use crate::number::Num;

/// The sweep `points` of `request` for mass `m` (kg) under gravity `g`
/// (m/s²) as a text table, `-` for an infeasible run, its reasons below.
pub fn text(points: &[CotPoint], r: &CotRequest, m: f64, g: f64) -> String {
    let mut out = format!(
        "cost of transport COT = ∫|F| dt / (L m g): m = {} kg, g = {} m/s², {} m/s for {} s \
         from {}, hopping apex / flight altitude {} m\n\
         hopping: closed loop with F_min = 0; flying: point mass with |F| ≤ F_max\n\
         \x20   TWR   F_max (N)   COT hop   L hop (m)   COT fly   L fly (m)\n",
        Num(m),
        Num(g),
        Num(r.v_d),
        Num(r.duration),
        match r.start {
            Start::Rest => "rest",
            Start::Cruise => "cruise",
        },
        Num(r.h_d)
    );
    let mut reasons = Vec::new();
    for p in points {
        out += &format!(
            "  {:>5}  {:>10.3}  {:>8}  {:>10.3}  {:>8}  {:>10.3}\n",
            Num(p.twr),
            Num(p.f_max),
            cell(p.hop.cot()),
            Num(p.hop.distance),
            cell(p.fly.cot()),
            Num(p.fly.distance)
        );
        for (mode, run) in [("hopping", &p.hop), ("flying", &p.fly)] {
            if let Err(why) = &run.cot {
                reasons.push(format!("  TWR {}: {mode} infeasible: {why}\n", Num(p.twr)));
            }
        }
    }
    if !reasons.is_empty() {
        out += "infeasible (-):\n";
        for r in reasons {
            out += &r;
        }
    }
    out
}
