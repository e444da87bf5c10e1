//! The integrator and the map allocate nothing, with every pair: a
//! counting global allocator watches map evaluations after a warm-up. It
//! counts per thread, so the test harness's own threads do not interfere.

use slipsearch::integrate::Method;
use slipsearch::model::map::PoincareMap;
use slipsearch::params::Params;

use crate::counting::allocations;
use crate::fixtures::{APEX, H_D};

#[test]
fn map_steps_allocate_nothing() {
    for method in Method::ALL {
        steps_allocate_nothing(method);
    }
}

fn steps_allocate_nothing(method: Method) {
    let mut map = PoincareMap::new(Params::pogox().with_method(method));
    map.step(APEX, 0.036, H_D).unwrap();
    let before = allocations();
    let mut z = 0.0;
    for i in 0..20 {
        let u = 0.03 + 0.001 * i as f64;
        z += map.step(APEX, u, H_D).unwrap().z_next;
        z += map.next_apex(APEX, u, H_D).unwrap().z_next;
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
        "{method}: map steps allocated {} times",
        after - before
    );
}
