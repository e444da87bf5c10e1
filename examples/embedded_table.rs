//! The firmware path: a gain table compiled into the binary as constants
//! (`slipsearch export --rust`, here `data/gains_pogox.rs`), borrowed by the
//! embedded controller without any allocation or file, and run in closed
//! loop against the SLIP for ten seconds with a push at 3 s.
//!
//! ```text
//! cargo run --release --example embedded_table
//! ```
//!
//! On the robot, the loop below is the 200 Hz task: fill a `Measurement`
//! from the state estimate, call `tick`, send `[thrust, roll, pitch, yaw]`
//! to the flight controller.

#[allow(dead_code)]
#[rustfmt::skip]
#[path = "../data/gains_pogox.rs"]
mod gains_pogox;

use slipsearch::controller::{Gains, Target};
use slipsearch::params::Params;
use slipsearch::sim::{self, Push, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    use gains_pogox as g;
    // Constant arrays → a borrowed table: no heap, no parsing.
    let gains = Gains::new(
        &g::HEIGHTS,
        &g::VELS,
        g::CONVERGED.as_flattened(),
        g::U_STAR.as_flattened(),
        g::K.as_flattened(),
        g::A.as_flattened(),
        g::B.as_flattened(),
    )?;
    let params = Params::pogox();
    let config = params.controller();

    // One tick by hand, at the apex of the 1.1 m / 0.5 m/s orbit.
    let mut ctl = slipsearch::controller::Controller::new(config, gains, 0.0)?;
    let cmd = ctl.tick(&slipsearch::controller::Measurement {
        position: [0.0, 0.0, 1.1],
        velocity: [0.55, 0.0, 0.0],
        contact: false,
        target: Target {
            h_d: 1.1,
            v_x: 0.5,
            v_y: 0.0,
        },
    });
    let apex = ctl.apex().ok_or("no apex decision")?;
    println!(
        "apex at 0.55 m/s (target 0.5): u = {:.5} rad = u* {:.5} + K {:.5} x 0.05; command: \
         F_t {:.3} N, roll {:.4}, pitch {:.4}, yaw {:.4} rad",
        apex.u[0],
        apex.lookup[0].map_or(f64::NAN, |l| l.u_star),
        apex.lookup[0].map_or(f64::NAN, |l| l.k),
        cmd.thrust,
        cmd.roll,
        cmd.pitch,
        cmd.yaw
    );

    // Ten seconds of closed loop with a 10 N, 0.1 s push at 3 s.
    let mut scenario = Scenario::new(
        10.0,
        Target {
            h_d: 1.1,
            v_x: 0.5,
            v_y: 0.0,
        },
    );
    scenario.pushes.push(Push {
        force: [10.0, 0.0],
        start: 3.0,
        duration: 0.1,
    });
    let run = sim::run(&params, config, gains, &scenario)?;
    println!("       t (s)     z (m)   vx (m/s)");
    for a in &run.apexes {
        println!("{:12.3}{:10.4}{:11.4}", a.t, a.z, a.vx);
    }
    if run.fell {
        return Err(format!("fell: {:?}", run.failure).into());
    }
    Ok(())
}
