//! Bumpless transfer between receiver controllers of different allocation cases (issue 7).
//!
//! Method: the new controller keeps the old one's scheduling-filter state and gets new
//! error integrals z chosen so that its first command matches the last applied command in
//! the least-squares sense over its active inputs. With the LQI law
//! u = u_trim(s) - Kx(s) dx - Ki(s) z (`ScheduledLqi`; the feedforward, when on, shifts
//! u_trim and dx, not z), u is affine in z:
//! u(z) = u(0) - Ki z, so z = argmin ||S (u(0) - Ki z - u_last)||^2, S selecting the active
//! inputs; solved by SVD (Ki has rank 3 over every case's active inputs). Inputs are in
//! their own units (rad, throttle fraction) with unit weights. The residual is the command
//! jump at the swap; it is zero only if u_last lies in the reach of the new law.

use nalgebra::{SMatrix, SVector, Vector3};
use refuel_receiver::actuators::Controls;
use refuel_receiver::controller::{ControllerState, ReceiverController, ScheduleCommand};
use refuel_receiver::plant::StateVector;

/// Integrals for `controller` (its filter state as it is) whose command at `x` matches
/// `u_last` best over the controller's active inputs.
#[must_use]
pub fn bumpless_integrals(
    controller: &ReceiverController,
    tau_s: f64,
    x: &StateVector,
    xi_ref_bt_m: &Vector3<f64>,
    sched: &ScheduleCommand,
    u_last: &Controls,
) -> [f64; 3] {
    let keep = controller.state();
    let zeroed = controller.restored(
        tau_s,
        &ControllerState {
            error_integral_m_s: [0.0; 3],
            schedule_yaw_rate_radps: keep.schedule_yaw_rate_radps,
        },
    );
    let u0 = zeroed.command(x, xi_ref_bt_m, sched);
    let ki = controller
        .law()
        .blend(sched.tanker_speed_mps, zeroed.schedule_yaw_rate(sched))
        .ki;
    let mut a = SMatrix::<f64, 6, 3>::zeros();
    let mut b = SVector::<f64, 6>::zeros();
    for &i in controller.allocation().active_inputs() {
        a.set_row(i, &ki.row(i));
        b[i] = u0[i] - u_last[i];
    }
    a.svd(true, true)
        .solve(&b, 1e-12)
        .map_or(keep.error_integral_m_s, |z| [z[0], z[1], z[2]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use refuel_receiver::design::{Allocation, ReceiverDesign};
    use refuel_receiver::params::ReceiverParams;
    use refuel_receiver::plant::ReceiverPlant;

    /// A command the new law can reach (made by the same law with integrals z0) is matched
    /// (to rounding: Ki is ill-conditioned, z0 comes back to 1e-8), and z0 is found again:
    /// the least squares has full rank over case 3's inputs.
    #[test]
    fn reachable_last_command_is_matched_and_its_integrals_recovered() {
        let plant = ReceiverPlant::new(ReceiverParams::load_default().unwrap());
        let tau_s = plant.params.controller.schedule_filter_tau_s;
        let law = ReceiverDesign::new(&plant, Allocation::Case3)
            .unwrap()
            .law();
        let sched = ScheduleCommand {
            tanker_speed_mps: 200.0,
            yaw_rate_radps: 0.01,
        };
        let z0 = [0.31, -0.17, 0.52];
        let with = |z: [f64; 3]| {
            ReceiverController::from_state(
                law.clone(),
                Allocation::Case3,
                tau_s,
                &ControllerState {
                    error_integral_m_s: z,
                    schedule_yaw_rate_radps: 0.01,
                },
            )
        };
        let mut x = StateVector::zeros();
        x[0] = -25.0;
        x[2] = 6.0;
        x[3] = 200.0;
        let xi_ref = Vector3::new(-25.33, 0.0, 6.46);
        let u_last = with(z0).command(&x, &xi_ref, &sched);
        let fresh = with([0.0; 3]);
        let z = bumpless_integrals(&fresh, tau_s, &x, &xi_ref, &sched, &u_last);
        for i in 0..3 {
            assert!((z[i] - z0[i]).abs() < 1e-7, "z {z:?} against {z0:?}");
        }
        let u = with(z).command(&x, &xi_ref, &sched);
        for &i in Allocation::Case3.active_inputs() {
            assert!(
                (u[i] - u_last[i]).abs() < 1e-9,
                "input {i}: {} vs {}",
                u[i],
                u_last[i]
            );
        }
    }
}
