//! The paper's axes (NED inertial I, body x forward, y right, z down) to the viewers' z-up
//! axes: each frame turned by 180 deg about its own x axis (NED -> north, west, up; FRD ->
//! FLU). The turn is its own inverse, so for rotations `R' = T R T` with `T = diag(1, -1, -1)`.

use nalgebra::{UnitQuaternion, Vector3};

/// A vector of a paper frame in its viewer frame: (x, -y, -z).
#[must_use]
pub fn viewer_vector(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

/// The rotation of a body frame relative to its reference frame, from the paper's z-y-x Euler
/// angles (phi, theta, psi) of the body relative to the reference (`R_ref_b = Rz(psi) Ry(theta)
/// Rx(phi)`, the transpose of `refuel_models::frames::r_b_ref_from_euler_zyx`), as the viewer
/// frames' quaternion (x, y, z, w): `T R_ref_b T`, i.e. (w, x, -y, -z) of the paper's.
#[must_use]
pub fn viewer_rotation(euler_zyx_rad: [f64; 3]) -> [f64; 4] {
    let [phi, theta, psi] = euler_zyx_rad;
    let q = UnitQuaternion::from_euler_angles(phi, theta, psi);
    [q.i, -q.j, -q.k, q.w]
}

/// `viewer_rotation` applied to a vector of the body's viewer frame (for the figure and tests).
#[must_use]
pub fn rotate(q_xyzw: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2],
    ));
    let r = q * Vector3::from(v);
    [r.x, r.y, r.z]
}

#[cfg(test)]
mod tests {
    use super::*;
    use refuel_models::frames::r_b_ref_from_euler_zyx;

    /// The viewer quaternion maps a body vector as the paper's DCM does, once both sides are
    /// turned to viewer axes: `T R_ref_b v = R' (T v)`.
    #[test]
    fn the_viewer_rotation_is_the_papers_turned_about_x() {
        for e in [[0.3, -0.2, 2.5], [-1.0, 0.7, -3.0], [0.0, 0.0, 0.0]] {
            let r_b_ref = r_b_ref_from_euler_zyx(e[0], e[1], e[2]);
            for v in [[1.0, 2.0, 3.0], [-0.5, 0.1, 4.0]] {
                let paper = r_b_ref.transpose() * Vector3::from(v);
                let want = viewer_vector([paper.x, paper.y, paper.z]);
                let got = rotate(viewer_rotation(e), viewer_vector(v));
                for i in 0..3 {
                    assert!(
                        (got[i] - want[i]).abs() < 1e-12,
                        "{e:?} {v:?}: {got:?} {want:?}"
                    );
                }
            }
        }
    }

    /// Down in NED is up in the viewer; a right bank (phi > 0) lowers the right wing tip,
    /// which is the viewer's -y side.
    #[test]
    fn down_is_minus_up_and_a_right_bank_lowers_the_right_wing() {
        assert_eq!(viewer_vector([0.0, 0.0, 7010.0])[2], -7010.0);
        let right_tip_viewer = viewer_vector([0.0, 10.0, 0.0]);
        let tip = rotate(viewer_rotation([0.3, 0.0, 0.0]), right_tip_viewer);
        assert!(tip[2] < -2.9 && tip[1] < 0.0, "{tip:?}");
    }
}
