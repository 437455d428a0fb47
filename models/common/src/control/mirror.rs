//! The lateral mirror symmetry of an aircraft: reflection through its x-z plane.
//!
//! A symmetric aircraft in a left turn flies the mirror image of the right turn: the
//! lateral variables (sideslip, roll and yaw rates, bank, heading, sideways positions,
//! the roll and yaw effectors, the sideways thrust-vector angle) change sign, the
//! longitudinal ones do not. A linear model about a mirrored trim is the mirrored model,
//! so an LQR gain designed at +psi_dot serves at -psi_dot as `M_u K M_x` (`M` the diagonal
//! sign matrices below): the closed loop is the mirror image, with no new design.
//! Multiplying by +-1 is exact in floating point, so a mirrored design point is the
//! original one bit for bit, up to sign.

use nalgebra::{SMatrix, SVector};

/// A diagonal sign matrix of order `N`: `true` marks a lateral (sign-changing) entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mirror<const N: usize> {
    /// `lateral[i]`: entry i changes sign under the reflection.
    pub lateral: [bool; N],
}

impl<const N: usize> Mirror<N> {
    /// The reflection with the given lateral entries.
    #[must_use]
    pub const fn new(lateral: [bool; N]) -> Self {
        Self { lateral }
    }

    /// The sign of entry `i`: -1 for a lateral entry, +1 otherwise.
    #[must_use]
    pub fn sign(&self, i: usize) -> f64 {
        if self.lateral[i] {
            -1.0
        } else {
            1.0
        }
    }

    /// `M v`.
    #[must_use]
    pub fn vector(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.sign(i) * v[i])
    }

    /// The mirror-symmetric part `(v + M v) / 2` (lateral entries zeroed).
    #[must_use]
    pub fn symmetric_part(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| if self.lateral[i] { 0.0 } else { v[i] })
    }
}

/// `M_rows K M_cols`: a gain (or any map from the `cols` space to the `rows` space) seen
/// in the mirror image.
#[must_use]
pub fn mirror_gain<const R: usize, const C: usize>(
    rows: &Mirror<R>,
    cols: &Mirror<C>,
    k: &SMatrix<f64, R, C>,
) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| rows.sign(i) * cols.sign(j) * k[(i, j)])
}

/// The mirror-symmetric part `(K + M_rows K M_cols) / 2` of a gain: the entries that
/// couple a lateral variable to a longitudinal one are zeroed. Straight-flight designs
/// are symmetric up to the finite-difference noise of the linearisation; this removes it.
#[must_use]
pub fn symmetric_gain<const R: usize, const C: usize>(
    rows: &Mirror<R>,
    cols: &Mirror<C>,
    k: &SMatrix<f64, R, C>,
) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| {
        if rows.lateral[i] == cols.lateral[j] {
            k[(i, j)]
        } else {
            0.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_is_an_exact_involution_and_symmetrises() {
        let m = Mirror::new([false, true, true]);
        let v = SVector::from([1.5, -2.25, 0.1]);
        assert_eq!(m.vector(&m.vector(&v)), v);
        assert_eq!(m.vector(&v), SVector::from([1.5, 2.25, -0.1]));
        assert_eq!(m.symmetric_part(&v), SVector::from([1.5, 0.0, 0.0]));
        let mu = Mirror::new([true, false]);
        let k = SMatrix::<f64, 2, 3>::from_fn(|i, j| (i * 3 + j) as f64 + 0.5);
        let km = mirror_gain(&mu, &m, &k);
        assert_eq!(mirror_gain(&mu, &m, &km), k);
        // K M_x v mirrors to M_u (K v): the mirrored law maps mirrored states to mirrored inputs.
        assert_eq!(km * m.vector(&v), mu.vector(&(k * v)));
        let ks = symmetric_gain(&mu, &m, &k);
        assert_eq!(mirror_gain(&mu, &m, &ks), ks);
        assert_eq!(ks * 2.0, k + km);
    }
}
