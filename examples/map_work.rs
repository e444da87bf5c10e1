//! The work and accuracy of one map evaluation (README, "Speed"): at the
//! nominal orbit and four reference orbits, the right-hand-side evaluations
//! at the default tolerances and the difference of the next apex from the
//! same map at `rtol = 1e-13`.
//!
//! Run with `cargo run --release --example map_work` (`PHASES=1` adds the
//! touchdown and liftoff differences, `METHOD=dop853` or `vern65` another
//! pair at its default tolerances, `RTOL=…` another tolerance); with the
//! arguments `loop N` it
//! evaluates the nominal map N times (`loop N bench`: the benchmark's map,
//! from the apex at the target with u = 0.036), for callgrind:
//! `valgrind --tool=callgrind target/release/examples/map_work loop 101`
//! less `loop 1`, divided by 100, is the instructions of one map.

use slipsearch::integrate::{Method, Step};
use slipsearch::model::map::{Apex, PoincareMap, Recorder};
use slipsearch::model::phases::{Flight, Phase, Stance};
use slipsearch::params::Params;
use slipsearch::solve::orbit::{self, Guess, OrbitRequest, SolverSettings};

/// Accepted steps per phase: descent, stance, ascent.
struct Steps([usize; 3]);

impl Recorder for Steps {
    fn flight<const M: usize>(&mut self, sys: &Flight, _step: &Step<'_, M>) {
        self.0[if sys.phase == Phase::Descent { 0 } else { 2 }] += 1;
    }
    fn stance<const M: usize>(&mut self, _sys: &Stance, _step: &Step<'_, M>) {
        self.0[1] += 1;
    }
}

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
    // METHOD=dop853|vern65 steps with another pair, at its default
    // tolerances; the reference stays dp5 at rtol 1e-13.
    let method: Method = std::env::var("METHOD").ok().map_or(Method::Dp5, |m| {
        m.parse().expect("METHOD: dp5, dop853 or vern65")
    });
    let mut p = Params::pogox().with_method(method);
    if args.first().map(String::as_str) == Some("loop") {
        let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
        // `loop N bench`: the inputs of `cargo bench --bench map --
        // map_next_apex` (the apex at the target, u = 0.036) instead.
        let (apex, u, h_d) = if args.get(2).map(String::as_str) == Some("bench") {
            (Apex { z: 1.1, xd: 0.5 }, 0.036, 1.1)
        } else {
            nominal
        };
        let mut map = PoincareMap::new(p);
        let mut acc = 0.0;
        for _ in 0..n {
            acc += map.next_apex(apex, u, h_d).unwrap().z_next;
        }
        std::hint::black_box(acc);
        return;
    }
    // RTOL=… measures another tolerance against the same reference.
    if let Some(r) = std::env::var("RTOL").ok().and_then(|r| r.parse().ok()) {
        p.rtol = r;
    }
    let mut tight = Params::pogox();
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
        let mut steps = Steps([0; 3]);
        map.step_recorded(apex, u, h_d, &mut steps).expect("map");
        println!(
            "{name:<18} evals {:>5} (next_apex {n:>5})  accepted steps {:?}  dz {:+.2e}  dv {:+.2e}",
            a.rhs_evals,
            steps.0,
            a.z_next - b.z_next,
            a.v_next - b.v_next
        );
        if std::env::var_os("PHASES").is_some() {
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
