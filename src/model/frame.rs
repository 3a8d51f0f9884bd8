//! A rigid transform as a rotation matrix and a translation: the form the kernels use
//! (cheaper to compose than quaternions, exact for axis permutations).

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Pose of a frame B in a frame A: a point p_B maps to `rot * p_B + pos` in A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub rot: Matrix3<f64>,
    pub pos: Vector3<f64>,
}

impl Default for Frame {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Frame {
    pub const IDENTITY: Frame = Frame {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Self {
            rot: iso.rotation.to_rotation_matrix().into_inner(),
            pos: iso.translation.vector,
        }
    }

    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rot));
        Isometry3::from_parts(Translation3::from(self.pos), rot)
    }

    /// `self * other`: other's pose (given in self's frame) in self's parent frame.
    #[inline(always)]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            rot: self.rot * other.rot,
            pos: self.pos + self.rot * other.pos,
        }
    }

    /// A point given in this frame, expressed in the parent frame.
    #[inline(always)]
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.pos + self.rot * p
    }

    pub fn inverse(&self) -> Frame {
        let rt = self.rot.transpose();
        Frame {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// 4x4 homogeneous matrix.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.pos);
        m
    }

    /// Row-major nested arrays, as in the reference JSON.
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        let m = self.to_matrix();
        std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
    }
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`: roll-pitch-yaw angles (rad) in the URDF convention.
pub fn rotation_rpy(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// A pose from a translation (m) and URDF roll-pitch-yaw angles (rad).
pub fn pose_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation_rpy(rpy))
}

/// A rotation that takes every axis onto a signed axis (a signed permutation matrix):
/// column `c` is `signs[c] * e_rows[c]`. Joint placements of real arms are mostly these
/// (URDF `rpy` in multiples of pi/2, DH twists of 0 and +-pi/2), and the kernels apply
/// them by moving numbers instead of multiplying a matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisPermutation {
    rows: [usize; 3],
    /// The inverse permutation: `rows[inverse[r]] == r`.
    inverse: [usize; 3],
    signs: [f64; 3],
}

/// `[v[idx[0]], v[idx[1]], v[idx[2]]]` for a permutation `idx`, with constant indices in
/// each arm (so the numbers stay in registers).
#[inline(always)]
fn gather<T: Copy>(idx: [usize; 3], [x, y, z]: [T; 3]) -> [T; 3] {
    match idx {
        [0, 1, 2] => [x, y, z],
        [0, 2, 1] => [x, z, y],
        [1, 0, 2] => [y, x, z],
        [1, 2, 0] => [y, z, x],
        [2, 0, 1] => [z, x, y],
        _ => [z, y, x],
    }
}

impl AxisPermutation {
    /// The proper rotation among the signed permutations within `tol` of `m`, entry by
    /// entry, if there is one.
    pub fn near(m: &Matrix3<f64>, tol: f64) -> Option<Self> {
        let mut rows = [0; 3];
        let mut signs = [0.0; 3];
        let mut used = [false; 3];
        for c in 0..3 {
            let mut found = None;
            for r in 0..3 {
                let x = m[(r, c)];
                if (x.abs() - 1.0).abs() <= tol && found.is_none() {
                    found = Some((r, x.signum()));
                } else if !(x.abs() <= tol) {
                    return None;
                }
            }
            let (r, sign) = found?;
            if std::mem::replace(&mut used[r], true) {
                return None;
            }
            (rows[c], signs[c]) = (r, sign);
        }
        let mut inverse = [0; 3];
        for (c, &r) in rows.iter().enumerate() {
            inverse[r] = c;
        }
        let p = Self {
            rows,
            inverse,
            signs,
        };
        (p.matrix().determinant() > 0.0).then_some(p)
    }

    /// Row of the one nonzero entry of each column.
    pub fn rows(&self) -> [usize; 3] {
        self.rows
    }

    /// That entry, +1 or -1, of each column.
    pub fn signs(&self) -> [f64; 3] {
        self.signs
    }

    pub fn matrix(&self) -> Matrix3<f64> {
        let mut m = Matrix3::zeros();
        for c in 0..3 {
            m[(self.rows[c], c)] = self.signs[c];
        }
        m
    }

    /// `P u` of any signed numbers: `out[rows[c]] = signs[c] u[c]`, that is
    /// `out[r] = sign(inverse[r]) u[inverse[r]]`, with `sign(c, x)` multiplying `x` by
    /// `signs[c]` exactly.
    #[inline(always)]
    pub fn apply_with<T: Copy>(&self, u: [T; 3], sign: impl Fn(usize, T) -> T) -> [T; 3] {
        let [a, b, c] = gather(self.inverse, [0, 1, 2]);
        let [x, y, z] = gather(self.inverse, u);
        [sign(a, x), sign(b, y), sign(c, z)]
    }

    /// `P^T v` of any signed numbers: `out[c] = signs[c] v[rows[c]]`.
    #[inline(always)]
    pub fn apply_transpose_with<T: Copy>(&self, v: [T; 3], sign: impl Fn(usize, T) -> T) -> [T; 3] {
        let [x, y, z] = gather(self.rows, v);
        [sign(0, x), sign(1, y), sign(2, z)]
    }

    /// `P u`.
    #[inline(always)]
    pub fn apply(&self, u: &Vector3<f64>) -> Vector3<f64> {
        self.apply_with((*u).into(), |c, x| self.signs[c] * x)
            .into()
    }

    /// `P^T v`.
    #[inline(always)]
    pub fn apply_transpose(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.apply_transpose_with((*v).into(), |c, x| self.signs[c] * x)
            .into()
    }

    /// `m P`: the columns of `m` moved and signed.
    #[inline(always)]
    pub fn right_of(&self, m: &Matrix3<f64>) -> Matrix3<f64> {
        Matrix3::from_fn(|r, c| self.signs[c] * m[(r, self.rows[c])])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn quarter_turns_are_axis_permutations_and_act_as_their_matrix() {
        let m = Matrix3::new(0.3, -1.2, 0.7, 2.0, 0.1, -0.4, 0.5, 0.9, 1.1);
        let u = Vector3::new(0.25, -1.5, 3.0);
        for (r, p, y) in [
            (1, 0, 0),
            (-1, 0, 0),
            (0, 1, 2),
            (1, 1, 1),
            (2, -1, 0),
            (0, 0, 0),
        ] {
            let rot = Rotation3::from_euler_angles(
                r as f64 * FRAC_PI_2,
                p as f64 * FRAC_PI_2,
                y as f64 * FRAC_PI_2,
            )
            .into_inner();
            let axes = AxisPermutation::near(&rot, 4.0 * f64::EPSILON).expect("a quarter turn");
            assert!((axes.matrix() - rot).abs().max() < 1e-15);
            let exact = axes.matrix();
            assert_eq!(axes.apply(&u), exact * u);
            assert_eq!(axes.apply_transpose(&u), exact.transpose() * u);
            assert_eq!(axes.right_of(&m), m * exact);
        }
    }

    #[test]
    fn other_matrices_are_not() {
        let tol = 4.0 * f64::EPSILON;
        let turn = Rotation3::from_euler_angles(0.3, 0.0, 0.0).into_inner();
        assert_eq!(AxisPermutation::near(&turn, tol), None);
        // A reflection is a signed permutation but not a rotation.
        let mirror = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        assert_eq!(AxisPermutation::near(&mirror, tol), None);
        // Two columns on one axis.
        let flat = Matrix3::new(1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(AxisPermutation::near(&flat, tol), None);
        let nan = Matrix3::from_element(f64::NAN);
        assert_eq!(AxisPermutation::near(&nan, tol), None);
    }
}
