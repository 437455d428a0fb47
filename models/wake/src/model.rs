//! The wake model (paper Sec. IV): the tanker's wing and tail horseshoes built from its
//! instantaneous state, evaluated at the receiver and averaged into the effective wind.
//!
//! Frames: B_T (tanker body, x forward, y right, z down, origin at the tanker c.g.) and
//! B_R (receiver body, origin at the receiver c.g.). Each lifting surface sheds a
//! horseshoe: a bound vortex along its swept quarter-chord line from the port tip to the
//! starboard tip (+Gamma), and two semi-infinite filaments trailing from the tips along
//! the tanker's air-relative velocity (wind axes), +Gamma starboard and -Gamma port, so
//! the centreline behind the wing sees downwash (+z). Gamma = L/(rho V b0) (elliptic
//! loading, b0 = pi b/4); the wing carries L_T - L_tail, the tail L_tail.

use crate::averaging::{EffectiveWind, SamplePoints};
use crate::core_profile::{BurnhamHallock, CoreKernel, LambOseen, Rankine};
use crate::kernel::{self, FilamentSoa, Horseshoes, Points, VelocitiesMut};
use crate::kernel_horseshoe::{self, HorseshoeSoa};
use crate::params::{CoreProfile, LiftingSurface, WakeParams};
use nalgebra::{Matrix3, Vector3};
use refuel_models::frames::{r_b_ref_from_euler_zyx, r_b_w};
use refuel_models::motion::TankerMotion;

const INV_4PI: f64 = 0.25 * std::f64::consts::FRAC_1_PI;

/// The wake of one tanker as seen by one receiver, with preallocated scratch so that
/// [`Wake::effective_wind`] allocates nothing.
#[derive(Debug, Clone)]
pub struct Wake {
    params: WakeParams,
    surfaces: [SurfaceGeometry; 2],
    points: SamplePoints,
    u: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
}

/// Constant horseshoe geometry of one surface in B_T (computed once: no trigonometry per call).
#[derive(Debug, Clone, Copy)]
struct SurfaceGeometry {
    stb: [f64; 3],
    port: [f64; 3],
    apex: [f64; 3],
    d_in: [f64; 3],
    l_in: f64,
    d_out: [f64; 3],
    l_out: f64,
    b0_m: f64,
    rc0_m: f64,
}

impl SurfaceGeometry {
    fn new(s: &LiftingSurface) -> Self {
        let stb = s.starboard_tip_bt_m();
        let port = [stb[0], -stb[1], stb[2]];
        let apex = s.apex_bt_m();
        let (d_in, l_in) = direction(&port, &apex);
        let (d_out, l_out) = direction(&apex, &stb);
        Self {
            stb,
            port,
            apex,
            d_in,
            l_in,
            d_out,
            l_out,
            b0_m: s.vortex_span_m(),
            rc0_m: s.core_radius_m(),
        }
    }
}

/// Row-major copy of a nalgebra 3x3 matrix.
fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// Unit direction and length from `a` to `b`.
fn direction(a: &[f64; 3], b: &[f64; 3]) -> ([f64; 3], f64) {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    ([d[0] / len, d[1] / len, d[2] / len], len)
}

/// Writes filament `f` of `soa`.
fn set(soa: &mut FilamentSoa, f: usize, a: &[f64; 3], e: &[f64; 3], len: f64, g4pi: f64, rc2: f64) {
    soa.ax[f] = a[0];
    soa.ay[f] = a[1];
    soa.az[f] = a[2];
    soa.ex[f] = e[0];
    soa.ey[f] = e[1];
    soa.ez[f] = e[2];
    soa.len_m[f] = len;
    soa.g4pi_m2ps[f] = g4pi;
    soa.rc2_m2[f] = rc2;
}

impl Wake {
    /// A wake model with the receiver's sample points laid out from `params.receiver`.
    #[must_use]
    pub fn new(params: WakeParams) -> Self {
        let points = SamplePoints::new(&params.receiver);
        let n = points.len();
        Self {
            params,
            surfaces: [
                SurfaceGeometry::new(&params.wing),
                SurfaceGeometry::new(&params.tail),
            ],
            points,
            u: vec![0.0; n],
            v: vec![0.0; n],
            w: vec![0.0; n],
        }
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &WakeParams {
        &self.params
    }

    /// The receiver's sample points and averaging weights.
    #[must_use]
    pub fn points(&self) -> &SamplePoints {
        &self.points
    }

    /// Unit direction in B_T along which the filaments trail: minus the tanker's
    /// air-relative velocity direction, `-r_b_w(alpha, beta) [1 0 0]`.
    #[must_use]
    pub fn trailing_direction_bt(motion: &TankerMotion) -> [f64; 3] {
        let c = r_b_w(motion.alpha_rad, motion.beta_rad);
        [-c[(0, 0)], -c[(1, 0)], -c[(2, 0)]]
    }

    /// The filaments in B_T at scenario time `t_s`, with decay evaluated at the age of
    /// the wake at `age_point_bt_m` (the receiver c.g. or the field point).
    ///
    /// Requires `motion.airspeed_mps > 0` and `motion.density_kgpm3 > 0` once the wake is on.
    #[must_use]
    pub fn horseshoes_bt(
        &self,
        motion: &TankerMotion,
        t_s: f64,
        age_point_bt_m: &[f64; 3],
    ) -> Horseshoes {
        let ramp = self.params.switch.factor(t_s);
        let e = Self::trailing_direction_bt(motion);
        let mut h = Horseshoes::default();
        let wing_load = motion.lift_n - motion.tail_lift_n;
        let loads = [wing_load, motion.tail_lift_n];
        for (k, (g, load_n)) in self.surfaces.iter().zip(loads).enumerate() {
            let (g4pi, rc2) = self.strength(g, load_n, ramp, motion, &e, age_point_bt_m);
            set(&mut h.trailing, 2 * k, &g.stb, &e, f64::INFINITY, g4pi, rc2);
            set(
                &mut h.trailing,
                2 * k + 1,
                &g.port,
                &e,
                f64::INFINITY,
                -g4pi,
                rc2,
            );
            set(&mut h.bound, 2 * k, &g.port, &g.d_in, g.l_in, g4pi, rc2);
            set(
                &mut h.bound,
                2 * k + 1,
                &g.apex,
                &g.d_out,
                g.l_out,
                g4pi,
                rc2,
            );
        }
        h
    }

    /// Gamma/(4 pi) and rc^2 of one surface: Gamma0 = load/(rho V b0), times the ramp and
    /// the decay at the age of `age_point` behind the surface's tips.
    fn strength(
        &self,
        g: &SurfaceGeometry,
        load_n: f64,
        ramp: f64,
        motion: &TankerMotion,
        e: &[f64; 3],
        age_point: &[f64; 3],
    ) -> (f64, f64) {
        let b0 = g.b0_m;
        // Distance behind the midpoint of the tips (on the centreline), along the filaments.
        let mid = [g.stb[0], 0.0, g.stb[2]];
        let behind_m = (0..3).map(|i| (age_point[i] - mid[i]) * e[i]).sum::<f64>();
        let tau_s = behind_m.max(0.0) / motion.airspeed_mps;
        let rc2 = self.params.decay.core_radius2_m2(tau_s, g.rc0_m);
        if ramp == 0.0 {
            return (0.0, rc2);
        }
        let gamma0 = load_n / (motion.density_kgpm3 * motion.airspeed_mps * b0);
        let gamma = gamma0 * ramp * self.params.decay.circulation_factor(tau_s, gamma0, b0);
        (gamma * INV_4PI, rc2)
    }

    /// Induced velocity at `point_bt_m` (B_T, m) in B_T, m/s, at scenario time `t_s`.
    #[must_use]
    pub fn induced_velocity_bt(
        &self,
        motion: &TankerMotion,
        point_bt_m: &[f64; 3],
        t_s: f64,
    ) -> [f64; 3] {
        let h = self.horseshoes_bt(motion, t_s, point_bt_m);
        match self.params.core.profile {
            CoreProfile::BurnhamHallock => {
                kernel::induced_velocity_at::<BurnhamHallock>(&h, point_bt_m)
            }
            CoreProfile::LambOseen => kernel::induced_velocity_at::<LambOseen>(&h, point_bt_m),
            CoreProfile::Rankine => kernel::induced_velocity_at::<Rankine>(&h, point_bt_m),
        }
    }

    /// The filaments in B_R about the receiver c.g., for a receiver at `xi_bt_m` (c.g. in
    /// B_T, m) with z-y-x Euler angles `euler_br_bt_rad` = (phi, theta, psi) of B_R
    /// relative to B_T, at scenario time `t_s`.
    #[must_use]
    pub fn horseshoes_br(
        &self,
        motion: &TankerMotion,
        xi_bt_m: &Vector3<f64>,
        euler_br_bt_rad: &Vector3<f64>,
        t_s: f64,
    ) -> Horseshoes {
        let r_br_bt =
            r_b_ref_from_euler_zyx(euler_br_bt_rad.x, euler_br_bt_rad.y, euler_br_bt_rad.z);
        self.horseshoes_br_with_rotation(motion, xi_bt_m, &r_br_bt, t_s)
    }

    /// As [`Self::horseshoes_br`], with the rotation `r_br_bt` (B_T to B_R) given instead
    /// of the Euler angles (the receiver has it from Eqs. 5-8; saves three sin/cos pairs).
    #[must_use]
    pub fn horseshoes_br_with_rotation(
        &self,
        motion: &TankerMotion,
        xi_bt_m: &Vector3<f64>,
        r_br_bt: &Matrix3<f64>,
        t_s: f64,
    ) -> Horseshoes {
        let xi = [xi_bt_m.x, xi_bt_m.y, xi_bt_m.z];
        self.horseshoes_bt(motion, t_s, &xi)
            .transformed(&rows(r_br_bt), &xi)
    }

    /// The effective wind on a receiver at `xi_bt_m` with attitude `euler_br_bt_rad`
    /// (see [`Self::horseshoes_br`]) at scenario time `t_s`. Allocation-free.
    pub fn effective_wind(
        &mut self,
        motion: &TankerMotion,
        xi_bt_m: &Vector3<f64>,
        euler_br_bt_rad: &Vector3<f64>,
        t_s: f64,
    ) -> EffectiveWind {
        let r_br_bt =
            r_b_ref_from_euler_zyx(euler_br_bt_rad.x, euler_br_bt_rad.y, euler_br_bt_rad.z);
        self.effective_wind_with_rotation(motion, xi_bt_m, &r_br_bt, t_s)
    }

    /// As [`Self::effective_wind`], with the rotation `r_br_bt` (B_T to B_R) given.
    /// Allocation-free.
    pub fn effective_wind_with_rotation(
        &mut self,
        motion: &TankerMotion,
        xi_bt_m: &Vector3<f64>,
        r_br_bt: &Matrix3<f64>,
        t_s: f64,
    ) -> EffectiveWind {
        let h = self.horseshoes_br_with_rotation(motion, xi_bt_m, r_br_bt, t_s);
        match self.params.core.profile {
            CoreProfile::BurnhamHallock => self.evaluate::<BurnhamHallock>(&h),
            CoreProfile::LambOseen => self.evaluate::<LambOseen>(&h),
            CoreProfile::Rankine => self.evaluate::<Rankine>(&h),
        }
    }

    /// Kernel plus averaging for filaments already expressed in B_R about the receiver c.g.
    pub fn evaluate<C: CoreKernel>(&mut self, h_br: &Horseshoes) -> EffectiveWind {
        let p = &self.points;
        kernel_horseshoe::induced_velocities::<C>(
            &HorseshoeSoa::from_horseshoes(h_br),
            Points {
                x: &p.x_m,
                y: &p.y_m,
                z: &p.z_m,
            },
            VelocitiesMut {
                u: &mut self.u,
                v: &mut self.v,
                w: &mut self.w,
            },
        );
        p.average(&self.u, &self.v, &self.w)
    }

    /// Point velocities in B_R of the last [`Self::effective_wind`] or [`Self::evaluate`] call.
    #[must_use]
    pub fn last_point_velocities(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.u, &self.v, &self.w)
    }
}
