//! The integrator and the map allocate nothing: the counting global
//! allocator (`crate::counting`) watches map evaluations after a warm-up. It
//! counts per thread, so the harness's and the other tests' threads do not
//! interfere.

use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;

use crate::counting::allocations;

#[test]
fn map_steps_allocate_nothing() {
    let mut map = PoincareMap::new(Params::pogox());
    let apex = Apex { z: 1.1, xd: 0.5 };
    map.step(apex, 0.036, 1.1).unwrap();
    let before = allocations();
    let mut z = 0.0;
    for i in 0..20 {
        let u = 0.03 + 0.001 * i as f64;
        z += map.step(apex, u, 1.1).unwrap().z_next;
        z += map.next_apex(apex, u, 1.1).unwrap().z_next;
    }
    let after = allocations();
    // The counter sees this thread's allocations.
    let v: Vec<u8> = Vec::with_capacity(16);
    assert_eq!(allocations(), after + 1);
    drop(v);
    assert!(z > 40.0);
    assert_eq!(
        after - before,
        0,
        "map steps allocated {} times",
        after - before
    );
}
