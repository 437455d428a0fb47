//! Mass properties that change with the fuel on board (issue 13: fuel transfer in contact).
//!
//! An aircraft's data file gives its mass and inertia at the start of the run (about its c.g.
//! then, the *reference point* of its body axes, where its aerodynamic moments are taken) and
//! where the fuel that is transferred sits: two tanks at `centroid +- (0, half_span, 0)` in
//! body axes from the reference point, the fuel split equally between them. With `f` kg taken
//! on (`f < 0`: given away):
//! - mass m = m0 + f;
//! - c.g. d = f c / m from the reference point (c the tanks' centroid);
//! - inertia about the reference point I_ref = I0 + sum (f/2) (|r|^2 E - r r^T) over the two
//!   tanks, and about the new c.g. I = I_ref - m (|d|^2 E - d d^T) (parallel axes).
//!
//! The equations of motion (Eqs. 2, 4, 6, 8) are then those of a rigid body of mass m and
//! inertia I about its c.g. d: force / m, Euler's equation with I, and the moments of the
//! aerodynamic and thrust forces F, computed about the reference point, taken about the
//! c.g.: M_cg = M_ref - d x F. Which time-varying terms are kept and which are neglected is
//! written where the plants use this (`refuel_receiver::plant`, `refuel_tanker::plant`).

use nalgebra::{Matrix3, Vector3};

/// Where the transferred fuel sits in an aircraft (data file `[fuel]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuelTanks {
    /// Centroid of the tanks in body axes from the reference point (x fwd, y right, z
    /// down), m.
    pub tank_centroid_m: [f64; 3],
    /// Half the lateral distance between the two tanks, m (the fuel is split equally
    /// between `centroid +- (0, half_span, 0)`).
    pub tank_half_span_m: f64,
}

/// Mass, inertia about the c.g., its inverse, and the c.g. from the reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Inertia matrix about the c.g. in body axes, kg m^2.
    pub inertia_kgm2: Matrix3<f64>,
    /// Its inverse, 1/(kg m^2).
    pub inertia_inv: Matrix3<f64>,
    /// c.g. from the reference point in body axes, m.
    pub cg_b_m: Vector3<f64>,
    /// The fuel flowing in or out at this instant (`None`: none, the rigid body).
    pub flow: Option<FuelFlow>,
}

/// Fuel crossing the airframe at a port (issue 13): the variable-mass terms of the equations
/// of motion. With q the signed rate (> 0 taken on), v_f the fuel's inertial velocity at the
/// port, r_p the port from the c.g. and v the c.g.'s velocity (a control volume fixed to the
/// airframe, the fuel inside moving with it):
/// - m dv/dt = F + q (v_f - v);
/// - I omega_dot = M - omega x I omega - I_dot omega + q r_p x (v_f - v).
///
/// The plant supplies v_f - v (it knows the port's motion); this holds q, I_dot and r_p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuelFlow {
    /// Rate, kg/s (> 0: taken on, < 0: given away).
    pub rate_kgps: f64,
    /// Rate of change of the inertia about the c.g., kg m^2/s.
    pub inertia_rate_kgm2ps: Matrix3<f64>,
    /// Where the fuel crosses the airframe, body axes from the c.g., m.
    pub port_b_m: Vector3<f64>,
}

impl FuelFlow {
    /// The force of the fuel's momentum crossing the port, q (v_f - v), N; `rel_vel_b_mps` is
    /// v_f - v in body axes.
    #[must_use]
    pub fn force_n(&self, rel_vel_b_mps: &Vector3<f64>) -> Vector3<f64> {
        rel_vel_b_mps * self.rate_kgps
    }

    /// The moment terms -I_dot omega + q r_p x (v_f - v), N m.
    #[must_use]
    pub fn moment_nm(
        &self,
        omega_b_radps: &Vector3<f64>,
        rel_vel_b_mps: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.port_b_m.cross(&self.force_n(rel_vel_b_mps)) - self.inertia_rate_kgm2ps * omega_b_radps
    }
}

impl MassProperties {
    /// The data file's properties: the c.g. at the reference point. `inertia_inv` is given
    /// (not inverted here) so that a plant keeps the bits of the inverse it always used.
    #[must_use]
    pub fn nominal(mass_kg: f64, inertia_kgm2: Matrix3<f64>, inertia_inv: Matrix3<f64>) -> Self {
        Self {
            mass_kg,
            inertia_kgm2,
            inertia_inv,
            cg_b_m: Vector3::zeros(),
            flow: None,
        }
    }

    /// These (nominal) properties with `fuel_kg` taken on in `tanks` (negative: given
    /// away); `fuel_kg == 0` returns `self` unchanged, bit for bit. Allocation-free.
    ///
    /// # Panics
    /// If the inertia stops being invertible (the fuel taken away exceeds what the
    /// aircraft's inertia allows: not for any transfer a data file's checks admit).
    #[must_use]
    pub fn with_fuel(&self, tanks: &FuelTanks, fuel_kg: f64) -> Self {
        if fuel_kg == 0.0 {
            return *self;
        }
        let c = Vector3::from(tanks.tank_centroid_m);
        let s = Vector3::new(0.0, tanks.tank_half_span_m, 0.0);
        let point = |r: Vector3<f64>, m: f64| {
            (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
        };
        let inertia_ref =
            self.inertia_kgm2 + point(c + s, 0.5 * fuel_kg) + point(c - s, 0.5 * fuel_kg);
        let mass_kg = self.mass_kg + fuel_kg;
        let cg_b_m = (self.cg_b_m * self.mass_kg + c * fuel_kg) / mass_kg;
        // The nominal inertia is about the nominal c.g. (the reference point here).
        let inertia_kgm2 = inertia_ref - point(cg_b_m, mass_kg);
        let inertia_inv = inertia_kgm2
            .try_inverse()
            .expect("the inertia with the transferred fuel stays positive definite");
        Self {
            mass_kg,
            inertia_kgm2,
            inertia_inv,
            cg_b_m,
            flow: None,
        }
    }

    /// These (nominal: c.g. at the reference point) properties with `fuel_kg` on board and
    /// `rate_kgps` flowing (> 0 in), crossing the airframe at `port_ref_m` (body axes from the
    /// reference point). `rate_kgps == 0` gives [`Self::with_fuel`], bit for bit.
    ///
    /// I_dot is the exact derivative of [`Self::with_fuel`]'s inertia in the fuel on board:
    /// with P(r) = |r|^2 E - r r^T, m0 the nominal mass, c the tanks' centroid, m = m0 + f,
    /// I(f) = I0 + sum_tanks P(r)/2 f - f^2 P(c) / m, so dI/df = sum P(r)/2 - P(c) f (2 m0 + f)
    /// / m^2 and I_dot = q dI/df.
    ///
    /// # Panics
    /// As [`Self::with_fuel`].
    #[must_use]
    pub fn with_fuel_flow(
        &self,
        tanks: &FuelTanks,
        fuel_kg: f64,
        rate_kgps: f64,
        port_ref_m: &Vector3<f64>,
    ) -> Self {
        let mut p = self.with_fuel(tanks, fuel_kg);
        if rate_kgps == 0.0 {
            return p;
        }
        let c = Vector3::from(tanks.tank_centroid_m);
        let s = Vector3::new(0.0, tanks.tank_half_span_m, 0.0);
        let point = |r: Vector3<f64>| Matrix3::identity() * r.norm_squared() - r * r.transpose();
        let m = p.mass_kg;
        let d_inertia_d_fuel = (point(c + s) + point(c - s)) * 0.5
            - point(c) * (fuel_kg * (2.0 * self.mass_kg + fuel_kg) / (m * m));
        p.flow = Some(FuelFlow {
            rate_kgps,
            inertia_rate_kgm2ps: d_inertia_d_fuel * rate_kgps,
            port_b_m: port_ref_m - p.cg_b_m,
        });
        p
    }

    /// `M_cg = M_ref - d x F`: a moment about the reference point taken about the c.g.
    /// (`force_n`: the forces acting at the airframe, aerodynamic and thrust, not gravity);
    /// unchanged, bit for bit, while the c.g. is at the reference point.
    #[must_use]
    pub fn moment_about_cg(
        &self,
        moment_ref_nm: Vector3<f64>,
        force_n: &Vector3<f64>,
    ) -> Vector3<f64> {
        if self.cg_b_m == Vector3::zeros() {
            moment_ref_nm
        } else {
            moment_ref_nm - self.cg_b_m.cross(force_n)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> MassProperties {
        let i = Matrix3::new(4.0e4, 0.0, -100.0, 0.0, 1.1e5, 0.0, -100.0, 0.0, 1.4e5);
        MassProperties::nominal(14_855.0, i, i.try_inverse().unwrap())
    }

    /// MODEL-DATA.md's receiver estimate: 3 000 kg at 0.3 m ahead, +-1.5 m spanwise, grows
    /// Ixx, Iyy, Izz by about m_f 1.5^2, m_f 0.3^2, m_f (1.5^2 + 0.3^2) about the old c.g.;
    /// about the new c.g. the 0.3 m offset's share is less by the parallel-axis term.
    #[test]
    fn fuel_moves_the_cg_and_grows_the_inertia_as_the_parallel_axis_theorem_says() {
        let n = nominal();
        let tanks = FuelTanks {
            tank_centroid_m: [0.3, 0.0, 0.0],
            tank_half_span_m: 1.5,
        };
        let f = 3000.0;
        let p = n.with_fuel(&tanks, f);
        let m = n.mass_kg + f;
        assert_eq!(p.mass_kg, m);
        let d = 0.3 * f / m;
        assert!((p.cg_b_m - Vector3::new(d, 0.0, 0.0)).norm() < 1e-15);
        let di = p.inertia_kgm2 - n.inertia_kgm2;
        assert!((di[(0, 0)] - f * 2.25).abs() < 1e-6);
        assert!((di[(1, 1)] - (f * 0.09 - m * d * d)).abs() < 1e-6);
        assert!((di[(2, 2)] - (f * 2.34 - m * d * d)).abs() < 1e-6);
        assert!((p.inertia_kgm2 * p.inertia_inv - Matrix3::identity()).norm() < 1e-12);
        assert_eq!(
            n.with_fuel(&tanks, 0.0),
            n,
            "no fuel: bit for bit the nominal"
        );
    }

    #[test]
    fn the_moment_is_taken_about_the_moved_cg() {
        let n = nominal();
        let m = Vector3::new(1.0, 2.0, 3.0);
        let f = Vector3::new(0.0, 0.0, -1.0e5);
        assert_eq!(n.moment_about_cg(m, &f), m);
        let p = n.with_fuel(
            &FuelTanks {
                tank_centroid_m: [0.3, 0.0, 0.0],
                tank_half_span_m: 1.5,
            },
            3000.0,
        );
        // Lift (-z) acting at the old c.g., behind the new one: nose down (-y moment).
        let mc = p.moment_about_cg(m, &f);
        assert!((mc.y - (2.0 - p.cg_b_m.x * 1.0e5)).abs() < 1e-9, "{mc}");
    }

    /// I_dot is the derivative of the inertia in the fuel on board (central difference), the
    /// port is taken from the moved c.g., and no flow is bit for bit `with_fuel`.
    #[test]
    fn the_inertia_rate_is_the_derivative_of_the_inertia_in_the_fuel() {
        let n = nominal();
        let tanks = FuelTanks {
            tank_centroid_m: [-1.0, 0.2, 0.5],
            tank_half_span_m: 1.5,
        };
        let (f, q, h) = (1200.0, 13.0, 1e-3);
        let port = Vector3::new(2.0, 0.0, -1.0);
        let p = n.with_fuel_flow(&tanks, f, q, &port);
        let flow = p.flow.expect("a flow");
        let fd = (n.with_fuel(&tanks, f + h).inertia_kgm2
            - n.with_fuel(&tanks, f - h).inertia_kgm2)
            * (q / (2.0 * h));
        assert!(
            (flow.inertia_rate_kgm2ps - fd).norm() < 1e-6 * fd.norm(),
            "{} vs {fd}",
            flow.inertia_rate_kgm2ps
        );
        assert_eq!(flow.port_b_m, port - p.cg_b_m);
        assert_eq!(
            n.with_fuel_flow(&tanks, f, 0.0, &port),
            n.with_fuel(&tanks, f)
        );
        // -I_dot omega: fuel taken on (q > 0) slows the spin it must be brought up to.
        let w = Vector3::new(0.0, 0.0, 0.04);
        let mz = flow.moment_nm(&w, &Vector3::zeros());
        assert!(mz.z < 0.0, "{mz}");
    }
}
