//! Lane algebra for the batch kernels ([`super::batch`]):
//! 3-vectors and 3 x 3 matrices (column-major, as nalgebra stores them) whose every
//! number holds [`LANES`] values, one per configuration. Each operation is written in
//! nalgebra's order of evaluation (a matrix-vector product's element is (a_0 b_0 + a_1 b_1) + a_2 b_2;
//! a cross product's as `Vector3::cross`), so a lane's result is the scalar kernel's bit
//! for bit.

use nalgebra::{Matrix3, Vector3};

/// Configurations per batch-kernel call.
pub const LANES: usize = 4;

/// One number per lane.
pub type V = [f64; LANES];
/// A 3-vector per lane.
pub type Vec3 = [V; 3];
/// A 3 x 3 matrix per lane, column-major: element (i, j) at `3 j + i`.
pub type Mat3 = [V; 9];

#[inline(always)]
pub fn lanes(f: impl Fn(usize) -> f64) -> V {
    std::array::from_fn(f)
}

/// The same value in every lane.
#[inline(always)]
pub fn splat3(v: &Vector3<f64>) -> Vec3 {
    std::array::from_fn(|i| [v[i]; LANES])
}

#[inline(always)]
pub fn splat33(m: &Matrix3<f64>) -> Mat3 {
    std::array::from_fn(|k| [m[(k % 3, k / 3)]; LANES])
}

#[inline(always)]
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| lanes(|l| a[i][l] + b[i][l]))
}

#[inline(always)]
pub fn neg(a: &Vec3) -> Vec3 {
    std::array::from_fn(|i| lanes(|l| -a[i][l]))
}

/// `a * s` with a scalar per lane.
#[inline(always)]
pub fn scale(a: &Vec3, s: &V) -> Vec3 {
    std::array::from_fn(|i| lanes(|l| a[i][l] * s[l]))
}

/// `a * s` with one scalar for every lane.
#[inline(always)]
pub fn scale_by(a: &Vec3, s: f64) -> Vec3 {
    std::array::from_fn(|i| lanes(|l| a[i][l] * s))
}

/// `a x b`, as `Vector3::cross`.
#[inline(always)]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        lanes(|l| a[1][l] * b[2][l] - a[2][l] * b[1][l]),
        lanes(|l| a[2][l] * b[0][l] - a[0][l] * b[2][l]),
        lanes(|l| a[0][l] * b[1][l] - a[1][l] * b[0][l]),
    ]
}

/// `m * v`.
#[inline(always)]
pub fn mul_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| {
        lanes(|l| m[i][l] * v[0][l] + m[3 + i][l] * v[1][l] + m[6 + i][l] * v[2][l])
    })
}

/// `m^T * v`.
#[inline(always)]
pub fn tr_mul_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| {
        lanes(|l| m[3 * i][l] * v[0][l] + m[3 * i + 1][l] * v[1][l] + m[3 * i + 2][l] * v[2][l])
    })
}

/// `rot` with its first two columns turned by the angle whose (sin, cos) is `sc`:
/// `rot * Rz(q)` as the scalar kernels form it (c0 = r0 c + r1 s, c1 = r1 c - r0 s).
#[inline(always)]
pub fn turn_z(rot: &Mat3, sc: &[(f64, f64); LANES]) -> Mat3 {
    let mut out = *rot;
    for i in 0..3 {
        let (r0, r1) = (rot[i], rot[3 + i]);
        out[i] = lanes(|l| r0[l] * sc[l].1 + r1[l] * sc[l].0);
        out[3 + i] = lanes(|l| r1[l] * sc[l].1 - r0[l] * sc[l].0);
    }
    out
}

/// Column `j` of `m`.
#[inline(always)]
pub fn column(m: &Mat3, j: usize) -> Vec3 {
    [m[3 * j], m[3 * j + 1], m[3 * j + 2]]
}
