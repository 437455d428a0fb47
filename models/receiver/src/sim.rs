//! Closed-loop simulation of the receiver (plant + controller + reference) against a
//! given tanker motion, with optional wind, at a fixed step; virtual time t = k dt.
//!
//! Per step: the controller reads the plant state at t_k and the reference at t_k, its
//! command is held over [t_k, t_k+1] while the plant takes one RK4 step with the tanker's
//! motion evaluated inside the step and the wind evaluated at t_k.

use crate::actuators::Controls;
use crate::controller::{ControllerState, ReceiverController, ScheduleCommand};
use crate::design::{Allocation, DesignError, ReceiverDesign};
use crate::plant::{ReceiverPlant, StateVector, WindInput, I_DEFL, N_RIGID};
use crate::reference::Reference;
use crate::trim::{trim, TrimCondition, TrimError};
use nalgebra::Vector3;
use refuel_models::motion::TankerMotion;
use refuel_models::motion_builders::SteadyLevelTurn;

/// One recorded step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    /// Time t_k, s.
    pub t_s: f64,
    /// Plant state at t_k.
    pub x: StateVector,
    /// Command applied over [t_k, t_k+1].
    pub u: Controls,
    /// Reference position at t_k, B_T, m.
    pub xi_ref_bt_m: Vector3<f64>,
    /// Controller state at t_k (before its update).
    pub controller: ControllerState,
}

/// A recorded run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Rows, one per step, plus the final state (with its command) at the end.
    pub rows: Vec<TraceRow>,
}

/// The plant state at a trim, servos at the trim deflections.
#[must_use]
pub fn state_at_trim(t: &crate::trim::Trim) -> StateVector {
    let mut x = StateVector::zeros();
    x.fixed_rows_mut::<N_RIGID>(0).copy_from(&t.x);
    x.fixed_rows_mut::<5>(I_DEFL)
        .copy_from(&t.u.fixed_rows::<5>(0));
    x
}

/// Run `steps` steps of `dt` from `x0`. `tanker_at(t)` is the tanker's motion at time t,
/// `schedule(t)` the scheduling command, `wind(t, x, tanker)` the wind at t_k.
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    plant: &ReceiverPlant,
    controller: &mut ReceiverController,
    reference: &Reference,
    x0: StateVector,
    dt: f64,
    steps: u64,
    tanker_at: impl Fn(f64) -> TankerMotion,
    schedule: impl Fn(f64) -> ScheduleCommand,
    mut wind: impl FnMut(f64, &StateVector, &TankerMotion) -> WindInput,
) -> Trace {
    let mut rows = Vec::with_capacity(steps as usize + 1);
    let mut x = x0;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let xi_ref = reference.at(t).pos_bt_m;
        let cs = controller.state();
        let u = controller.step(&x, &xi_ref, &schedule(t), dt);
        rows.push(TraceRow {
            t_s: t,
            x,
            u,
            xi_ref_bt_m: xi_ref,
            controller: cs,
        });
        if k == steps {
            break;
        }
        let w = wind(t, &x, &tanker_at(t));
        x = plant.step(&x, &u, &w, dt, |tau| tanker_at(t + tau));
    }
    Trace { rows }
}

/// Why the approach scenario could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Design failed.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// Initial trim failed.
    #[error(transparent)]
    Trim(#[from] TrimError),
}

/// The paper's approach without wake: tanker straight and level at `v_mps`, receiver
/// trimmed at the observation point, reference from observation to contact, `duration_s`
/// at dt = 0.01 s, allocation `case`.
pub fn straight_approach(
    plant: &ReceiverPlant,
    case: Allocation,
    v_mps: f64,
    duration_s: f64,
) -> Result<Trace, ScenarioError> {
    straight_approach_with_wind(plant, case, v_mps, duration_s, |_, _, _| {
        WindInput::default()
    })
}

/// [`straight_approach`] with a wind input `wind(t, x, tanker)` (e.g. the wake model's).
pub fn straight_approach_with_wind(
    plant: &ReceiverPlant,
    case: Allocation,
    v_mps: f64,
    duration_s: f64,
    wind: impl FnMut(f64, &StateVector, &TankerMotion) -> WindInput,
) -> Result<Trace, ScenarioError> {
    let design = ReceiverDesign::new(plant, case)?;
    let reference = Reference::paper();
    let mut cond = TrimCondition::design_point(plant, v_mps, 0.0);
    cond.xi_bt_m = Vector3::from(reference.params.observation_bt_m);
    let mut x0 = state_at_trim(&trim(plant, &cond)?);
    let tanker: SteadyLevelTurn = cond.tanker;
    let mut ctl = ReceiverController::new(
        design.law(),
        case,
        plant.params.controller.schedule_filter_tau_s,
        0.0,
    );
    // Servos start at rest at the first command (the trim at the observation point
    // differs slightly from the contact design trim: density changes with the height
    // offset), so held effectors sit at their design trim from t = 0.
    let sched = ScheduleCommand {
        tanker_speed_mps: v_mps,
        yaw_rate_radps: 0.0,
    };
    let u0 = ctl.command(&x0, &reference.at(0.0).pos_bt_m, &sched);
    x0.fixed_rows_mut::<5>(I_DEFL)
        .copy_from(&u0.fixed_rows::<5>(0));
    let dt = 0.01;
    Ok(simulate(
        plant,
        &mut ctl,
        &reference,
        x0,
        dt,
        (duration_s / dt).round() as u64,
        |t| tanker.at(t),
        |_| sched,
        wind,
    ))
}
