//! Zero allocation in everything called per step: plant step and motion, autopilot
//! command and advance, turn-command advance. Counted by a global allocator wrapper.

use refuel_tanker::autopilot::AutopilotDesign;
use refuel_tanker::params::TankerParams;
use refuel_tanker::plant::motion;
use refuel_tanker::sim::{ClosedLoop, SimConfig};
use refuel_tanker::turn::TankerCase;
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
fn closed_loop_step_and_motion_do_not_allocate() {
    let p = TankerParams::kc135r();
    let ap = AutopilotDesign::paper(&p).unwrap().autopilot();
    let cfg = SimConfig::paper(TankerCase::Two, 0.5);
    let mut cl = ClosedLoop::new(&p, &ap, &cfg).unwrap();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut bank = 0.0f64;
    for _ in 0..2_000 {
        let (_, u) = cl.step(&p);
        let m = motion(&p, &cl.state, &u);
        bank = bank.max(m.euler_bt_i_rad.x);
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(bank > 0.01, "the loop was turning: {bank}");
    assert_eq!(after - before, 0, "allocations in the step path");
}
