//! Biot-Savart kernel against closed forms (issue 5, show 1).

use crate::common::kernel_glam;
use crate::common::{assert_close, one_segment, one_trailing};
use refuel_wake::core_profile::{BurnhamHallock, LambOseen, Rankine, LAMB_OSEEN_ALPHA};
use refuel_wake::kernel::induced_velocity_at;
use std::f64::consts::PI;

const GAMMA: f64 = 319.0;
const RC: f64 = 1.2;

/// Filament from the origin along -x (aft, as the trailing filaments run).
fn aft_filament() -> refuel_wake::kernel::Horseshoes {
    one_trailing([0.0; 3], [-1.0, 0.0, 0.0], GAMMA, RC)
}

#[test]
fn far_from_the_start_a_rankine_filament_is_the_infinite_line_outside_the_core() {
    let h = aft_filament();
    for d in [2.0 * RC, 5.0, 20.0] {
        // A point 1e7 d behind the start, at distance d to starboard.
        let v = induced_velocity_at::<Rankine>(&h, &[-1e7 * d, d, 0.0]);
        // e x r = (-x) x (y d) = -d z: speed Gamma/(2 pi d) along -z.
        assert_close(v[2], -GAMMA / (2.0 * PI * d), 1e-12, "infinite-line limit");
        assert!(
            v[0].abs() < 1e-12 && v[1].abs() < 1e-12,
            "no axial or radial component: {v:?}"
        );
    }
}

#[test]
fn at_the_start_plane_a_semi_infinite_filament_induces_half_the_infinite_line() {
    let h = aft_filament();
    for d in [0.5 * RC, RC, 3.0, 15.0] {
        let p = [0.0, 0.0, d];
        // Burnham-Hallock: half of Gamma/(2 pi d) d^2/(d^2 + rc^2); direction (-x) x (d z) = +d y.
        let v = induced_velocity_at::<BurnhamHallock>(&h, &p);
        let want = 0.5 * GAMMA / (2.0 * PI * d) * d * d / (d * d + RC * RC);
        assert_close(v[1], want, 1e-13, "start-plane Burnham-Hallock");
        let v = induced_velocity_at::<Rankine>(&h, &p);
        let want = if d > RC {
            0.5 * GAMMA / (2.0 * PI * d)
        } else {
            0.5 * GAMMA * d / (2.0 * PI * RC * RC)
        };
        assert_close(v[1], want, 1e-13, "start-plane Rankine");
        assert!(v[0] == 0.0 && v[2] == 0.0, "purely tangential: {v:?}");
    }
}

#[test]
fn each_core_profile_has_its_closed_form_value_at_the_core_radius() {
    let h = aft_filament();
    let p = [-1e9, 0.0, RC];
    let potential = GAMMA / (2.0 * PI * RC);
    let bh = induced_velocity_at::<BurnhamHallock>(&h, &p)[1];
    assert_close(bh, 0.5 * potential, 1e-12, "Burnham-Hallock at rc");
    let lo = induced_velocity_at::<LambOseen>(&h, &p)[1];
    assert_close(
        lo,
        (1.0 - (-LAMB_OSEEN_ALPHA).exp()) * potential,
        1e-12,
        "Lamb-Oseen at rc",
    );
    assert_close(
        lo / potential,
        0.715_35,
        1e-4,
        "Lamb-Oseen at rc is about 0.7153 of potential",
    );
    let rk = induced_velocity_at::<Rankine>(&h, &p)[1];
    assert_close(rk, potential, 1e-12, "Rankine at rc");
    // On the axis every profile gives zero.
    for v in [
        induced_velocity_at::<BurnhamHallock>(&h, &[-10.0, 0.0, 0.0]),
        induced_velocity_at::<LambOseen>(&h, &[-10.0, 0.0, 0.0]),
        induced_velocity_at::<Rankine>(&h, &[-10.0, 0.0, 0.0]),
    ] {
        assert_eq!(v, [0.0; 3], "zero on the axis");
    }
}

#[test]
fn a_segment_is_the_difference_of_two_semi_infinite_filaments() {
    let e = [0.0, 1.0, 0.0];
    let (a, len) = ([-3.0, -15.0, 1.0], 30.0);
    let b = [a[0], a[1] + len, a[2]];
    let seg = one_segment(a, e, len, GAMMA, RC);
    let from_a = one_trailing(a, e, GAMMA, RC);
    let from_b = one_trailing(b, e, GAMMA, RC);
    for p in [[-25.0, 0.0, 6.5], [-3.0, 20.0, 2.0], [10.0, -4.0, -7.0]] {
        let vs = induced_velocity_at::<BurnhamHallock>(&seg, &p);
        let va = induced_velocity_at::<BurnhamHallock>(&from_a, &p);
        let vb = induced_velocity_at::<BurnhamHallock>(&from_b, &p);
        for k in 0..3 {
            assert!(
                (vs[k] - (va[k] - vb[k])).abs() < 1e-12,
                "component {k} at {p:?}: {vs:?} vs {va:?} - {vb:?}"
            );
        }
    }
}

#[test]
fn a_bound_vortex_along_y_induces_downwash_behind_it() {
    // Port -> starboard with +Gamma: behind (x < 0) the induced w is positive (+z down).
    let h = one_segment([0.0, -15.0, 0.0], [0.0, 1.0, 0.0], 30.0, GAMMA, RC);
    let v = induced_velocity_at::<BurnhamHallock>(&h, &[-20.0, 0.0, 0.0]);
    assert!(v[2] > 0.0, "downwash behind a bound vortex: {v:?}");
    // Closed form of a finite line: Gamma/(4 pi d) (cos t1 - cos t2), here far outside the core.
    let d: f64 = 20.0;
    let want = GAMMA / (4.0 * PI * d) * 2.0 * 15.0 / (15.0f64 * 15.0 + d * d).sqrt();
    assert_close(
        v[2],
        want,
        5e-3,
        "finite line (core correction rc^2/d^2 < 0.4 %)",
    );
}

#[test]
fn the_glam_variant_agrees_with_the_soa_kernel() {
    let p = refuel_wake::WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let wake = refuel_wake::Wake::new(p);
    let h = wake.horseshoes_bt(&m, 100.0, &[-25.0, 0.0, 6.0]);
    let fil = kernel_glam::from_horseshoes(&h);
    let pts: Vec<glam::DVec3> = (0..40)
        .map(|i| {
            glam::DVec3::new(
                -25.0 + 0.3 * i as f64,
                -20.0 + i as f64,
                6.46 - 0.2 * i as f64,
            )
        })
        .collect();
    let mut out = vec![glam::DVec3::ZERO; pts.len()];
    kernel_glam::induced_velocities::<BurnhamHallock>(&fil, &pts, &mut out);
    for (p, o) in pts.iter().zip(&out) {
        let v = induced_velocity_at::<BurnhamHallock>(&h, &p.to_array());
        let d = (glam::DVec3::from_array(v) - *o).length();
        assert!(d < 1e-12 * (1.0 + o.length()), "at {p}: soa {v:?} glam {o}");
    }
}

/// Horseshoes of the shipped wake and a cloud of points around the receiver's region,
/// including points on the filament axes and at the vertices.
fn shipped_case() -> (refuel_wake::kernel::Horseshoes, [Vec<f64>; 3]) {
    let p = refuel_wake::WakeParams::project_default();
    let m = p.nominal_tanker.motion();
    let wake = refuel_wake::Wake::new(p);
    let h = wake.horseshoes_bt(&m, 100.0, &[-25.0, 0.0, 6.0]);
    let n = 37; // not a multiple of the vector width: exercises the remainder loop
    let mut x: Vec<f64> = (0..n).map(|i| -30.0 + 0.37 * i as f64).collect();
    let mut y: Vec<f64> = (0..n).map(|i| -20.0 + 1.1 * i as f64).collect();
    let mut z: Vec<f64> = (0..n).map(|i| 8.0 - 0.3 * i as f64).collect();
    let t = &h.trailing;
    for f in 0..4 {
        // A vertex, and a point on a trailing axis 30 m behind it.
        x.extend([t.ax[f], t.ax[f] + 30.0 * t.ex[f]]);
        y.extend([t.ay[f], t.ay[f] + 30.0 * t.ey[f]]);
        z.extend([t.az[f], t.az[f] + 30.0 * t.ez[f]]);
    }
    x.push(h.bound.ax[1]);
    y.push(h.bound.ay[1]);
    z.push(h.bound.az[1]);
    (h, [x, y, z])
}

/// Which build of a kernel runs: the dispatching call (AVX2 if the CPU has it), the
/// portable (baseline) one, or the AVX2 one called directly (only where the CPU has AVX2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Build {
    Dispatch,
    Portable,
    Avx2,
}

/// Whether this CPU runs AVX2 code (the kernels' run-time check).
fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn run_general<C: refuel_wake::core_profile::CoreKernel>(
    h: &refuel_wake::kernel::Horseshoes,
    p: &[Vec<f64>; 3],
    build: Build,
) -> [Vec<f64>; 3] {
    use refuel_wake::kernel::{
        induced_velocities, induced_velocities_portable, Points, VelocitiesMut,
    };
    let n = p[0].len();
    let (mut u, mut v, mut w) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let pts = Points {
        x: &p[0],
        y: &p[1],
        z: &p[2],
    };
    let out = VelocitiesMut {
        u: &mut u,
        v: &mut v,
        w: &mut w,
    };
    match build {
        Build::Dispatch => induced_velocities::<C>(h, pts, out),
        Build::Portable => induced_velocities_portable::<C>(h, pts, out),
        Build::Avx2 => {
            assert!(
                avx2_detected(),
                "the AVX2 build runs only on a CPU with AVX2"
            );
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports AVX2 (asserted just above).
            unsafe {
                refuel_wake::kernel::induced_velocities_avx2::<C>(h, pts, out);
            }
        }
    }
    [u, v, w]
}

fn run_horseshoe<C: refuel_wake::core_profile::CoreKernel>(
    h: &refuel_wake::kernel::Horseshoes,
    p: &[Vec<f64>; 3],
    build: Build,
) -> [Vec<f64>; 3] {
    use refuel_wake::kernel::{Points, VelocitiesMut};
    use refuel_wake::kernel_horseshoe::{
        induced_velocities, induced_velocities_portable, HorseshoeSoa,
    };
    let hs = HorseshoeSoa::from_horseshoes(h);
    let n = p[0].len();
    let (mut u, mut v, mut w) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let pts = Points {
        x: &p[0],
        y: &p[1],
        z: &p[2],
    };
    let out = VelocitiesMut {
        u: &mut u,
        v: &mut v,
        w: &mut w,
    };
    match build {
        Build::Dispatch => induced_velocities::<C>(&hs, pts, out),
        Build::Portable => induced_velocities_portable::<C>(&hs, pts, out),
        Build::Avx2 => {
            assert!(
                avx2_detected(),
                "the AVX2 build runs only on a CPU with AVX2"
            );
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports AVX2 (asserted just above).
            unsafe {
                refuel_wake::kernel_horseshoe::induced_velocities_avx2::<C>(&hs, pts, out);
            }
        }
    }
    [u, v, w]
}

fn bits(v: &[Vec<f64>; 3]) -> Vec<u64> {
    v.iter().flatten().map(|f| f.to_bits()).collect()
}

#[test]
fn the_horseshoe_kernel_equals_the_general_kernel_for_every_profile() {
    let (h, p) = shipped_case();
    fn check<C: refuel_wake::core_profile::CoreKernel>(
        h: &refuel_wake::kernel::Horseshoes,
        p: &[Vec<f64>; 3],
    ) {
        let a = run_general::<C>(h, p, Build::Dispatch);
        let b = run_horseshoe::<C>(h, p, Build::Dispatch);
        for c in 0..3 {
            for i in 0..p[0].len() {
                let (x, y) = (a[c][i], b[c][i]);
                assert!(
                    x.is_finite() && y.is_finite(),
                    "{:?} finite at point {i}",
                    C::PROFILE
                );
                assert!(
                    (x - y).abs() <= 1e-12 * (1.0 + x.abs()),
                    "{:?} comp {c} point {i}: {x:e} vs {y:e}",
                    C::PROFILE
                );
            }
        }
    }
    check::<BurnhamHallock>(&h, &p);
    check::<LambOseen>(&h, &p);
    check::<Rankine>(&h, &p);
}

/// Both kernels, every core profile: the AVX2 build called directly and the portable
/// (baseline) build give the same bits, and so does the dispatching call. On a CPU without
/// AVX2 there is one build only: the test says so (its output) and checks the dispatching
/// call against the portable one, which is all such a machine can compare.
#[test]
fn the_avx2_and_baseline_builds_of_both_kernels_are_bit_identical() {
    fn check<C: refuel_wake::core_profile::CoreKernel>(
        h: &refuel_wake::kernel::Horseshoes,
        p: &[Vec<f64>; 3],
        avx2: bool,
    ) {
        type Run = fn(&refuel_wake::kernel::Horseshoes, &[Vec<f64>; 3], Build) -> [Vec<f64>; 3];
        let runs: [(&str, Run); 2] = [
            ("general", run_general::<C>),
            ("horseshoe", run_horseshoe::<C>),
        ];
        for (kernel, run) in runs {
            let base = run(h, p, Build::Portable);
            assert!(
                base.iter().flatten().any(|v| v.abs() > 0.1),
                "{:?} {kernel}: non-trivial field",
                C::PROFILE
            );
            assert_eq!(
                bits(&run(h, p, Build::Dispatch)),
                bits(&base),
                "{:?} {kernel} kernel: dispatching and baseline differ",
                C::PROFILE
            );
            if avx2 {
                assert_eq!(
                    bits(&run(h, p, Build::Avx2)),
                    bits(&base),
                    "{:?} {kernel} kernel: AVX2 and baseline differ",
                    C::PROFILE
                );
            }
        }
    }
    let (h, p) = shipped_case();
    let avx2 = avx2_detected();
    check::<BurnhamHallock>(&h, &p, avx2);
    check::<LambOseen>(&h, &p, avx2);
    check::<Rankine>(&h, &p, avx2);
    assert!(
        run_general::<BurnhamHallock>(&h, &p, Build::Portable)[2][0].abs() > 0.1,
        "non-trivial field"
    );
    if avx2 {
        eprintln!("AVX2 present: the AVX2 and the portable builds compared, 3 core profiles, both kernels");
    } else {
        eprintln!("AVX2 ABSENT on this CPU: no AVX2 build to compare; only the dispatching call against the portable build (the same code here), 3 core profiles, both kernels");
    }
}
