//! The step path allocates nothing and is bit-identical between calls with the same inputs.
use nalgebra::Vector3;
use refuel_wake::{Wake, WakeParams};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations of each thread (the test harness's own thread may allocate while
/// the test runs: a binary-wide count saw 4 of them once on a loaded machine).
struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn allocs() -> usize {
    ALLOCS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn inputs(k: usize) -> (Vector3<f64>, Vector3<f64>, f64) {
    let s = k as f64;
    (
        Vector3::new(-25.33 - 0.01 * s, 0.3 * s, 6.46 + 0.02 * s),
        Vector3::new(0.01 * s, 0.02, -0.01 * s),
        10.0 + 0.2 * s,
    )
}

fn run(wake: &mut Wake, m: &refuel_models::motion::TankerMotion) -> [[u64; 6]; 40] {
    let mut out = [[0_u64; 6]; 40];
    for (k, slot) in out.iter_mut().enumerate() {
        let (xi, eu, t) = inputs(k);
        let e = wake.effective_wind(m, &xi, &eu, t);
        let (w, r) = (e.w_br_mps, e.pqr_w_radps);
        *slot = [w[0], w[1], w[2], r[0], r[1], r[2]].map(f64::to_bits);
    }
    out
}

#[test]
fn effective_wind_allocates_nothing_and_repeats_bit_for_bit() {
    // One test (not several) so that no other test thread allocates while counting.
    let probe = allocs();
    let v = std::hint::black_box(vec![1_u8; 3]);
    assert!(
        allocs() > probe && v.len() == 3,
        "the counting allocator counts"
    );
    for profile in ["burnham-hallock", "lamb-oseen", "rankine"] {
        let text = refuel_wake::params::DEFAULT_WAKE_TOML
            .replace("\"burnham-hallock\"", &format!("\"{profile}\""));
        let p = WakeParams::from_toml_str(&text, "test").unwrap();
        assert_eq!(
            format!("{:?}", p.core.profile).to_lowercase(),
            profile.replace('-', "")
        );
        let m = p.nominal_tanker.motion();
        let mut a = Wake::new(p);
        let mut b = Wake::new(p);
        let before = allocs();
        let first = run(&mut a, &m);
        let second = run(&mut a, &m);
        let other = run(&mut b, &m);
        assert_eq!(allocs() - before, 0, "{profile}: effective_wind allocated");
        assert_eq!(
            first, second,
            "{profile}: two calls with the same inputs differ"
        );
        assert_eq!(
            first, other,
            "{profile}: two wakes with the same inputs differ"
        );
        assert!(first
            .iter()
            .flatten()
            .all(|b| f64::from_bits(*b).is_finite()));
        assert!(
            f64::from_bits(first[39][2]) > 0.0,
            "{profile}: downwash near contact"
        );
    }
}
