//! Lane algebra for the batch kernels (the tool pose of [`super::batch`], the inverse
//! dynamics of `dynamics::batch`): numbers that hold [`LANES`] values, one per
//! configuration, in one AVX register, and 3-vectors and 3 x 3 matrices of them
//! (column-major, as nalgebra stores them).
//!
//! Every operation is IEEE arithmetic lane by lane, written in the order of evaluation of
//! the scalar kernel it mirrors (a matrix-vector product's element is
//! `(a_0 b_0 + a_1 b_1) + a_2 b_2` as nalgebra's; a cross product's as `Vector3::cross`;
//! no fused multiply-add), so a lane's result is the scalar kernel's bit for bit.
//!
//! A [`V`] exists only where the CPU has AVX2: its constructors take an [`Avx2`] token,
//! and the only way to get one is [`Avx2::detect`]. The kernels that use these are
//! compiled with AVX2 enabled and called after that check; elsewhere the batch entry
//! points run the scalar kernel lane by lane (the same bits).

use std::arch::x86_64::*;
use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix3, Vector3};

use super::trig;
use crate::model::AlignedJoint;

pub use super::batch::LANES;
const _: () = assert!(LANES == 4, "a V is one 256-bit register of f64");

/// Proof that the CPU running this has AVX2.
#[derive(Debug, Clone, Copy)]
pub struct Avx2(());

impl Avx2 {
    pub fn detect() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }
}

/// One number per lane.
#[derive(Clone, Copy)]
pub struct V(__m256d);
/// A 3-vector per lane.
pub type Vec3 = [V; 3];
/// A 3 x 3 matrix per lane, column-major: element (i, j) at `3 j + i`.
pub type Mat3 = [V; 9];

// SAFETY (every `unsafe` block below): a `V` is only made from an `Avx2` token, so the CPU
// has AVX2 wherever one exists; the intrinsics need nothing else.
impl V {
    #[inline(always)]
    pub fn splat(_: Avx2, x: f64) -> V {
        V(unsafe { _mm256_set1_pd(x) })
    }

    #[inline(always)]
    pub fn load(_: Avx2, x: [f64; LANES]) -> V {
        V(unsafe { _mm256_loadu_pd(x.as_ptr()) })
    }

    #[inline(always)]
    pub fn gather(t: Avx2, f: impl Fn(usize) -> f64) -> V {
        V::load(t, std::array::from_fn(f))
    }

    #[inline(always)]
    pub fn to_array(self) -> [f64; LANES] {
        let mut out = [0.0; LANES];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }

    /// `sign * self` for a sign of +1 or -1 (exact either way).
    #[inline(always)]
    fn signed(self, sign: f64) -> V {
        if sign < 0.0 { -self } else { self }
    }

    /// Each lane of `yes` where `mask`'s lane is all ones, of `self` elsewhere.
    #[inline(always)]
    fn select(self, yes: V, mask: __m256d) -> V {
        V(unsafe { _mm256_blendv_pd(self.0, yes.0, mask) })
    }
}

impl Add for V {
    type Output = V;
    #[inline(always)]
    fn add(self, o: V) -> V {
        V(unsafe { _mm256_add_pd(self.0, o.0) })
    }
}

impl Sub for V {
    type Output = V;
    #[inline(always)]
    fn sub(self, o: V) -> V {
        V(unsafe { _mm256_sub_pd(self.0, o.0) })
    }
}

impl Mul for V {
    type Output = V;
    #[inline(always)]
    fn mul(self, o: V) -> V {
        V(unsafe { _mm256_mul_pd(self.0, o.0) })
    }
}

impl Neg for V {
    type Output = V;
    /// The sign bit flipped, as scalar negation.
    #[inline(always)]
    fn neg(self) -> V {
        V(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

/// The same vector in every lane.
#[inline(always)]
pub fn splat3(t: Avx2, v: &Vector3<f64>) -> Vec3 {
    std::array::from_fn(|i| V::splat(t, v[i]))
}

/// The same matrix in every lane.
#[inline(always)]
pub fn splat33(t: Avx2, m: &Matrix3<f64>) -> Mat3 {
    std::array::from_fn(|k| V::splat(t, m[(k % 3, k / 3)]))
}

/// Lane `l` of a vector.
#[inline(always)]
pub fn lane3(v: &Vec3, l: usize) -> Vector3<f64> {
    let a = v.map(V::to_array);
    Vector3::new(a[0][l], a[1][l], a[2][l])
}

#[inline(always)]
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| a[i] + b[i])
}

#[inline(always)]
pub fn neg(a: &Vec3) -> Vec3 {
    a.map(|x| -x)
}

/// `a * s` with a scalar per lane.
#[inline(always)]
pub fn scale(a: &Vec3, s: V) -> Vec3 {
    a.map(|x| x * s)
}

/// `a x b`, as `Vector3::cross`.
#[inline(always)]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `m * v`.
#[inline(always)]
pub fn mul_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| m[i] * v[0] + m[3 + i] * v[1] + m[6 + i] * v[2])
}

/// `m^T * v`.
#[inline(always)]
pub fn tr_mul_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2])
}

/// `a * b`, each element in nalgebra's order: `(a_i0 b_0j + a_i1 b_1j) + a_i2 b_2j`.
#[inline(always)]
pub fn mul_mat(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|k| {
        let (i, j) = (k % 3, k / 3);
        a[i] * b[3 * j] + a[3 + i] * b[3 * j + 1] + a[6 + i] * b[3 * j + 2]
    })
}

/// `Rz(q)^T u` per lane for `(s, c) = (sin q, cos q)`, as the scalar kernel's `turn_back`.
#[inline(always)]
pub fn turn_back(u: &Vec3, s: V, c: V) -> Vec3 {
    [c * u[0] + s * u[1], c * u[1] - s * u[0], u[2]]
}

/// `Rz(q) u` per lane, as the scalar kernel's `turn`.
#[inline(always)]
pub fn turn(u: &Vec3, s: V, c: V) -> Vec3 {
    [c * u[0] - s * u[1], s * u[0] + c * u[1], u[2]]
}

/// `placement.rot^T v` per lane, as [`AlignedJoint::unplace`].
#[inline(always)]
pub fn unplace(t: Avx2, joint: &AlignedJoint, v: &Vec3) -> Vec3 {
    match &joint.axes {
        Some(p) => {
            let signs = p.signs();
            p.apply_transpose_with(*v, |c, x: V| x.signed(signs[c]))
        }
        None => tr_mul_vec(&splat33(t, &joint.placement.rot), v),
    }
}

/// `placement.rot * u` per lane, as [`AlignedJoint::place`].
#[inline(always)]
pub fn place(t: Avx2, joint: &AlignedJoint, u: &Vec3) -> Vec3 {
    match &joint.axes {
        Some(p) => {
            let signs = p.signs();
            p.apply_with(*u, |c, x: V| x.signed(signs[c]))
        }
        None => mul_vec(&splat33(t, &joint.placement.rot), u),
    }
}

/// `m * placement.rot` per lane, as [`AlignedJoint::placed`].
#[inline(always)]
pub fn placed(t: Avx2, joint: &AlignedJoint, m: &Mat3) -> Mat3 {
    match &joint.axes {
        Some(p) => {
            let (rows, signs) = (p.rows(), p.signs());
            std::array::from_fn(|k| {
                let (r, c) = (k % 3, k / 3);
                m[3 * rows[c] + r].signed(signs[c])
            })
        }
        None => mul_mat(m, &splat33(t, &joint.placement.rot)),
    }
}

/// `(sin x, cos x)` per lane, each with the bits of [`trig::sin_cos`]: its reduction's
/// first round and its kernels in AVX registers; a group with a lane that needs a further
/// round (next to a multiple of pi/2) or the platform (|x| >= 2^20 pi/2, inf, NaN) goes
/// through [`trig::sin_cos_lanes`] instead.
#[inline(always)]
pub fn sin_cos(t: Avx2, x: V) -> (V, V) {
    let k = |c: f64| V::splat(t, c);
    let f = (x * k(trig::INV_PIO2) + k(trig::TO_INT)) - k(trig::TO_INT);
    let r = x - f * k(trig::PIO2_1);
    let w = f * k(trig::PIO2_1T);
    let y = r - w;
    // SAFETY: see the impl of V.
    let plain = unsafe {
        let exponent = |v: V| {
            _mm256_and_si256(
                _mm256_srli_epi64::<52>(_mm256_castpd_si256(v.0)),
                _mm256_set1_epi64x(0x7ff),
            )
        };
        let drop = _mm256_sub_epi64(exponent(x), exponent(y));
        let again = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpgt_epi64(
            drop,
            _mm256_set1_epi64x(16),
        )));
        let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), x.0);
        let medium = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(abs, k(trig::MEDIUM).0));
        again == 0 && medium == 0b1111
    };
    if !plain {
        let (s, c) = trig::sin_cos_lanes(x.to_array());
        return (V::load(t, s), V::load(t, c));
    }
    let tail = (r - y) - w;
    let (ks, kc) = (kernel_sin(t, y, tail), kernel_cos(t, y, tail));
    // SAFETY: see the impl of V.
    let (odd, half, half_next) = unsafe {
        let n = _mm_and_si128(_mm256_cvttpd_epi32(f.0), _mm_set1_epi32(3));
        let bit = |n: __m128i, b: i32| {
            let set = _mm_cmpeq_epi32(_mm_and_si128(n, _mm_set1_epi32(b)), _mm_set1_epi32(b));
            _mm256_castsi256_pd(_mm256_cvtepi32_epi64(set))
        };
        let next = _mm_add_epi32(n, _mm_set1_epi32(1));
        (bit(n, 1), bit(n, 2), bit(next, 2))
    };
    let a = ks.select(kc, odd);
    let b = kc.select(ks, odd);
    (a.select(-a, half), b.select(-b, half_next))
}

/// `trig`'s kernel_sin, lane by lane.
#[inline(always)]
fn kernel_sin(t: Avx2, x: V, y: V) -> V {
    let k = |c: f64| V::splat(t, c);
    let z = x * x;
    let w = z * z;
    let r =
        k(trig::S2) + z * (k(trig::S3) + z * k(trig::S4)) + z * w * (k(trig::S5) + z * k(trig::S6));
    let v = z * x;
    x - ((z * (k(0.5) * y - v * r) - y) - v * k(trig::S1))
}

/// `trig`'s kernel_cos, lane by lane.
#[inline(always)]
fn kernel_cos(t: Avx2, x: V, y: V) -> V {
    let k = |c: f64| V::splat(t, c);
    let z = x * x;
    let w = z * z;
    let r = z * (k(trig::C1) + z * (k(trig::C2) + z * k(trig::C3)))
        + w * w * (k(trig::C4) + z * (k(trig::C5) + z * k(trig::C6)));
    let hz = k(0.5) * z;
    let w = k(1.0) - hz;
    w + (((k(1.0) - w) - hz) + (z * r - x * y))
}
