//! The integrator and the map allocate nothing: a counting global
//! allocator watches one map evaluation after a warm-up.

use slipsearch::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn map_steps_allocate_nothing() {
    let mut map = PoincareMap::new(Params::pogox());
    let apex = Apex { z: 1.1, xd: 0.5 };
    map.step(apex, 0.036, 1.1).unwrap();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut z = 0.0;
    for i in 0..20 {
        let u = 0.03 + 0.001 * i as f64;
        z += map.step(apex, u, 1.1).unwrap().z_next;
        z += map.next_apex(apex, u, 1.1).unwrap().z_next;
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(z > 40.0);
    assert_eq!(
        after - before,
        0,
        "map steps allocated {} times",
        after - before
    );
}
