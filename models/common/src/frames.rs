//! Frames and rotations, named `r_<to>_<from>` (a passive rotation: `v_to = r_to_from * v_from`).
//!
//! Frames as in the paper: I (NED, z down), B (body: x forward, y right, z down),
//! W (wind: x along the air-relative velocity). Euler angles are always the aerospace
//! z-y-x sequence: yaw psi about z, then pitch theta about y', then roll phi about x''.

use nalgebra::{Matrix3, Vector3};

/// The cross-product matrix `[v x]`: `skew(v) * x = v x x`.
///
/// This is the negative of the paper's S(.): its Eqs. (3) and (7), R R_dot^T = -S(omega),
/// fix S(a) b = -(a x b) = b x a (see `refuel-receiver`'s plant), so S(a) = -skew(a).
#[must_use]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation from a reference frame to a body frame by z-y-x Euler angles (rad):
/// `R_x(phi) R_y(theta) R_z(psi)`.
#[must_use]
pub fn r_b_ref_from_euler_zyx(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    Matrix3::new(
        ct * cp,
        ct * sp,
        -st,
        sf * st * cp - cf * sp,
        sf * st * sp + cf * cp,
        sf * ct,
        cf * st * cp + sf * sp,
        cf * st * sp - sf * cp,
        cf * ct,
    )
}

/// z-y-x Euler angles `(phi, theta, psi)` (rad) of a rotation built by
/// [`r_b_ref_from_euler_zyx`]; theta in [-pi/2, pi/2], phi and psi in (-pi, pi].
#[must_use]
pub fn euler_zyx_from_r_b_ref(r: &Matrix3<f64>) -> (f64, f64, f64) {
    let theta = (-r[(0, 2)]).clamp(-1.0, 1.0).asin();
    let phi = r[(1, 2)].atan2(r[(2, 2)]);
    let psi = r[(0, 1)].atan2(r[(0, 0)]);
    (phi, theta, psi)
}

/// Rotation from the wind frame W to the body frame B for angle of attack `alpha`
/// and sideslip `beta` (rad). Its first column is the unit air-relative velocity in B:
/// (cos a cos b, sin b, sin a cos b).
#[must_use]
pub fn r_b_w(alpha: f64, beta: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Matrix3::new(ca * cb, -ca * sb, -sa, sb, cb, 0.0, sa * cb, -sa * sb, ca)
}

/// Air-relative velocity in the body frame, m/s: `r_b_w(alpha, beta) * [V, 0, 0]`.
#[must_use]
pub fn body_velocity_from_wind(v_mps: f64, alpha: f64, beta: f64) -> Vector3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Vector3::new(v_mps * ca * cb, v_mps * sb, v_mps * sa * cb)
}

/// `(V, alpha, beta)` of a body-frame air-relative velocity.
#[must_use]
pub fn wind_from_body_velocity(v_b: &Vector3<f64>) -> (f64, f64, f64) {
    let v = v_b.norm();
    (v, v_b.z.atan2(v_b.x), (v_b.y / v).clamp(-1.0, 1.0).asin())
}

/// The paper's E matrix: Jacobian d(u, v, w)/d(V, beta, alpha) of the body velocity
/// with respect to the wind-axis variables (Eq. 2 uses its inverse).
#[must_use]
pub fn wind_axis_jacobian(v_mps: f64, beta: f64, alpha: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Matrix3::new(
        ca * cb,
        -v_mps * ca * sb,
        -v_mps * sa * cb,
        sb,
        v_mps * cb,
        0.0,
        sa * cb,
        -v_mps * sa * sb,
        v_mps * ca * cb,
    )
}

/// `E^-1 vdot_b` in closed form: rates `(V_dot, beta_dot, alpha_dot)` from the body-frame
/// acceleration of the air-relative velocity `vdot_b` at body velocity `v_b`.
#[must_use]
pub fn wind_axis_rates(v_b: &Vector3<f64>, vdot_b: &Vector3<f64>) -> Vector3<f64> {
    let (u, v, w) = (v_b.x, v_b.y, v_b.z);
    let vt = v_b.norm();
    let vdot = v_b.dot(vdot_b) / vt;
    let uw2 = u * u + w * w;
    let beta_dot = (vt * vdot_b.y - v * vdot) / (vt * uw2.sqrt());
    let alpha_dot = (u * vdot_b.z - w * vdot_b.x) / uw2;
    Vector3::new(vdot, beta_dot, alpha_dot)
}

/// Euler-angle rates `(phi_dot, theta_dot, psi_dot)` from body rates `(p, q, r)` (rad/s)
/// relative to the same reference frame the angles are measured from.
#[must_use]
pub fn euler_rates_zyx(phi: f64, theta: f64, omega: &Vector3<f64>) -> Vector3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (p, q, r) = (omega.x, omega.y, omega.z);
    Vector3::new(
        p + (q * sf + r * cf) * st / ct,
        q * cf - r * sf,
        (q * sf + r * cf) / ct,
    )
}

/// Body rates `(p, q, r)` from Euler-angle rates, the inverse of [`euler_rates_zyx`].
#[must_use]
pub fn body_rates_from_euler_rates(phi: f64, theta: f64, euler_dot: &Vector3<f64>) -> Vector3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (fd, td, pd) = (euler_dot.x, euler_dot.y, euler_dot.z);
    Vector3::new(
        fd - pd * st,
        td * cf + pd * sf * ct,
        -td * sf + pd * cf * ct,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn angle() -> impl Strategy<Value = f64> {
        -3.0f64..3.0
    }

    proptest! {
        #[test]
        fn euler_round_trip(phi in angle(), theta in -1.5f64..1.5, psi in angle()) {
            let r = r_b_ref_from_euler_zyx(phi, theta, psi);
            let (f, t, p) = euler_zyx_from_r_b_ref(&r);
            prop_assert!((f - phi).abs() < 1e-9 && (t - theta).abs() < 1e-9 && (p - psi).abs() < 1e-9);
            prop_assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
        }

        #[test]
        fn wind_body_round_trip(v in 50.0f64..300.0, a in -0.5f64..0.5, b in -0.5f64..0.5) {
            let vb = body_velocity_from_wind(v, a, b);
            prop_assert!((r_b_w(a, b) * Vector3::new(v, 0.0, 0.0) - vb).norm() < 1e-10);
            let (v2, a2, b2) = wind_from_body_velocity(&vb);
            prop_assert!((v2 - v).abs() < 1e-9 && (a2 - a).abs() < 1e-12 && (b2 - b).abs() < 1e-12);
        }

        #[test]
        fn wind_axis_rates_invert_jacobian(v in 50.0f64..300.0, a in -0.5f64..0.5, b in -0.5f64..0.5,
                                           x in -5.0f64..5.0, y in -5.0f64..5.0, z in -5.0f64..5.0) {
            let e = wind_axis_jacobian(v, b, a);
            let rates = wind_axis_rates(&body_velocity_from_wind(v, a, b), &Vector3::new(x, y, z));
            prop_assert!((e * rates - Vector3::new(x, y, z)).norm() < 1e-9);
        }

        #[test]
        fn euler_rate_maps_are_inverse(phi in angle(), theta in -1.4f64..1.4,
                                       p in -1.0f64..1.0, q in -1.0f64..1.0, r in -1.0f64..1.0) {
            let w = Vector3::new(p, q, r);
            let back = body_rates_from_euler_rates(phi, theta, &euler_rates_zyx(phi, theta, &w));
            prop_assert!((back - w).norm() < 1e-9);
        }

        /// d/dt r_b_i = -S(omega) r_b_i (Eq. 3), checked by a finite difference.
        #[test]
        fn euler_rates_match_rotation_kinematics(phi in -1.0f64..1.0, theta in -1.0f64..1.0, psi in angle(),
                                                 p in -0.5f64..0.5, q in -0.5f64..0.5, r in -0.5f64..0.5) {
            let w = Vector3::new(p, q, r);
            let ed = euler_rates_zyx(phi, theta, &w);
            let h = 1e-6;
            let r1 = r_b_ref_from_euler_zyx(phi + h * ed.x, theta + h * ed.y, psi + h * ed.z);
            let r0 = r_b_ref_from_euler_zyx(phi - h * ed.x, theta - h * ed.y, psi - h * ed.z);
            let rdot = (r1 - r0) / (2.0 * h);
            let expect = -skew(&w) * r_b_ref_from_euler_zyx(phi, theta, psi);
            prop_assert!((rdot - expect).norm() < 1e-6);
        }
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(1.0, -2.0, 3.0);
        let b = Vector3::new(0.5, 4.0, -1.0);
        assert_eq!(skew(&a) * b, a.cross(&b));
    }
}
