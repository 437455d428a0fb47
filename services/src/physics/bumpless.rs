//! Bumpless transfer between receiver controllers of different allocation cases (issue 7).
//!
//! Method: the new controller keeps the old one's scheduling-filter state and gets new
//! error integrals z chosen so that its first command matches the last applied command in
//! the least-squares sense over its active inputs. With the LQI law
//! u = u_trim(s) - Kx(s) dx - Ki(s) z (`ScheduledLqi`), u is affine in z:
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
    let zeroed = ReceiverController::from_state(
        controller.law().clone(),
        controller.allocation(),
        tau_s,
        &ControllerState {
            error_integral_m_s: [0.0; 3],
            schedule_yaw_rate_radps: keep.schedule_yaw_rate_radps,
        },
    );
    let u0 = zeroed.command(x, xi_ref_bt_m, sched);
    let ki = controller
        .law()
        .blend(sched.tanker_speed_mps, keep.schedule_yaw_rate_radps)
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
