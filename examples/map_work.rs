//! The work and accuracy of one map evaluation (README, "Speed"): at the
//! nominal orbit and four reference orbits, the right-hand-side evaluations
//! at the default tolerances and the difference of the next apex from the
//! same map at `rtol = 1e-13`.
//!
//! Run with `cargo run --release --example map_work`; with an argument
//! `loop N` it evaluates the nominal map N times (for callgrind).

use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use slipsearch::solve::orbit::{self, Guess, OrbitRequest, SolverSettings};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let nominal = (
        Apex {
            z: 1.09977939,
            xd: 0.5,
        },
        0.035972830,
        1.1,
    );
    if args.first().map(String::as_str) == Some("loose") {
        loose();
        return;
    }
    if args.first().map(String::as_str) == Some("loop") {
        let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
        let mut map = PoincareMap::new(Params::pogox());
        let mut acc = 0.0;
        for _ in 0..n {
            acc += map
                .next_apex(nominal.0, nominal.1, nominal.2)
                .unwrap()
                .z_next;
        }
        std::hint::black_box(acc);
        return;
    }
    let mut p = Params::pogox();
    if let Ok(r) = std::env::var("RTOL") {
        p.rtol = r.parse().expect("RTOL");
    }
    let mut tight = p;
    tight.rtol = 1e-13;
    tight.atol = 1e-15;
    let mut map = PoincareMap::new(p);
    let mut reference = PoincareMap::new(tight);
    let mut cases = vec![("nominal".to_string(), nominal)];
    for (h, v) in [(1.1, 0.5), (1.1, -1.0), (0.6, 1.2), (1.5, 1.4)] {
        let request = OrbitRequest { h_d: h, v_d: v };
        let o = orbit::solve(
            &mut map,
            request,
            Guess::NeutralPoint,
            &SolverSettings::default(),
        )
        .expect("orbit");
        let apex = Apex { z: o.z_star, xd: v };
        cases.push((format!("orbit ({h}, {v})"), (apex, o.u_star, h)));
    }
    for (name, (apex, u, h_d)) in cases {
        let a = map.step(apex, u, h_d).expect("map");
        let b = reference.step(apex, u, h_d).expect("reference");
        let n = map.next_apex(apex, u, h_d).expect("map").rhs_evals;
        println!(
            "{name:<18} evals {:>5} (next_apex {n:>5})  dz {:+.2e}  dv {:+.2e}",
            a.rhs_evals,
            a.z_next - b.z_next,
            a.v_next - b.v_next
        );
        if std::env::var("PHASES").is_ok() {
            println!(
                "    td: dt {:+.1e} dv {:+.1e} {:+.1e}   lo: dt {:+.1e} dv {:+.1e} {:+.1e}  ascent dt {:+.1e}",
                a.t_descent - b.t_descent,
                a.v_td[0] - b.v_td[0],
                a.v_td[1] - b.v_td[1],
                a.t_stance - b.t_stance,
                a.v_lo[0] - b.v_lo[0],
                a.v_lo[1] - b.v_lo[1],
                a.t_ascent - b.t_ascent
            );
        }
    }
}

#[allow(dead_code)]
fn loose() {
    for (rtol, h, v) in [
        (1e-2, 1.1, 0.0),
        (1e-2, 1.0, 0.5),
        (1e-2, 1.2, 0.5),
        (1e-3, 1.1, 0.0),
        (1e-3, 1.0, 1.0),
        (1e-2, 0.8, 0.5),
        (0.1, 1.1, 0.0),
        (3e-3, 1.1, 0.5),
    ] {
        let p = Params {
            rtol,
            ..Params::pogox()
        };
        let mut map = PoincareMap::new(p);
        let o = orbit::solve(
            &mut map,
            OrbitRequest { h_d: h, v_d: v },
            Guess::NeutralPoint,
            &SolverSettings::default(),
        )
        .unwrap();
        let s = o.step;
        println!(
            "rtol {rtol} {h} {v}: stop {:?} warnings {:?} conv {} imb {:e} of {} evals {}",
            o.stop,
            o.warnings,
            o.converged,
            s.thrust_work - s.damper_work - s.spring_loss,
            s.thrust_work,
            s.rhs_evals
        );
    }
}
