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
        }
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
}
