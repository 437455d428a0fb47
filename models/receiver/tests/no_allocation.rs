//! Zero allocation in everything the receiver does per step: the controller scheduled over
//! the envelope (trim-table lookup, gain blend, the left-turn mirror) on either scheduling
//! signal, and the plant step. Counted by a global allocator wrapper.

use refuel_models::motion_builders::SteadyLevelTurn;
use refuel_receiver::controller::{ReceiverController, ScheduleCommand, ScheduleSignal};
use refuel_receiver::design::{Allocation, ReceiverDesign};
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::plant::{ReceiverPlant, WindInput};
use refuel_receiver::sim::state_at_trim;
use refuel_receiver::trim::{trim, TrimCondition};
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
fn scheduled_controller_and_plant_steps_do_not_allocate() {
    let p = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
    let law = ReceiverDesign::new(&p, Allocation::Case1).unwrap().law();
    let r = (-2.2f64).to_radians();
    let cond = TrimCondition::design_point(&p, 200.0, r);
    let turn: SteadyLevelTurn = cond.tanker;
    for signal in [ScheduleSignal::StepLag, ScheduleSignal::TankerCommand] {
        let mut ctl =
            ReceiverController::new(law.clone(), Allocation::Case1, 10.0, 0.0).with_signal(signal);
        let mut x = state_at_trim(&trim(&p, &cond).unwrap());
        let sched = ScheduleCommand {
            tanker_speed_mps: 205.0,
            yaw_rate_radps: r,
        };
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for k in 0..1_000u64 {
            let t = k as f64 * 0.01;
            let u = ctl.step(&x, &cond.xi_bt_m, &sched, 0.01);
            x = p.step(&x, &u, &WindInput::default(), 0.01, |tau| turn.at(t + tau));
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(
            ctl.schedule_yaw_rate(&sched) < -0.01,
            "scheduled in a left turn"
        );
        assert_eq!(
            after - before,
            0,
            "allocations in the step path ({signal:?})"
        );
    }
}
