//! The sine and cosine of a joint angle, computed the same way for one angle and for a
//! group of lanes, so that a batch kernel that works on several configurations at once
//! returns the scalar kernel's bits.
//!
//! The algorithm is FreeBSD msun's (`s_sin.c`, `e_rem_pio2.c`, `k_sin.c`, `k_cos.c`,
//! Copyright (C) 1993 by Sun Microsystems, Inc., freely distributable; the same code as
//! musl and the `libm` crate): reduction by a three-part pi/2 (Cody and Waite, up to three
//! rounds where the first one cancels) into a double-double in [-pi/4, pi/4], then the
//! degree-13 and degree-14 kernels. Its error is below one unit in the last place. Every
//! branch is taken by data (a select), so lanes vectorise; |x| >= 2^20 pi/2 (about
//! 1.6e6 rad), infinities and NaN go to the platform's `sin_cos`.
//!
//! Why not the platform's: it is one library call per angle (two-thirds of a 7-joint
//! forward pass on this project's machine), it cannot be called on a group of lanes, and
//! its last bits depend on the C library and the CPU it picks a variant for.

pub(super) const TO_INT: f64 = 1.5 / f64::EPSILON;
pub(super) const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
pub(super) const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
pub(super) const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// 2^20 pi/2: below it the three-part reduction is exact enough.
pub(super) const MEDIUM: f64 = f64::from_bits(0x4139_21FB_0000_0000);

pub(super) const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
pub(super) const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
pub(super) const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
pub(super) const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
pub(super) const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
pub(super) const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);

pub(super) const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
pub(super) const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
pub(super) const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
pub(super) const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
pub(super) const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
pub(super) const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// `(sin x, cos x)`, x in rad. The same bits as lane `l` of [`sin_cos_lanes`].
///
/// ```
/// use redarm::kinematics::trig::sin_cos;
///
/// let (s, c) = sin_cos(std::f64::consts::FRAC_PI_6);
/// assert!((s - 0.5).abs() <= f64::EPSILON && (c - 0.75f64.sqrt()).abs() <= f64::EPSILON);
/// assert_eq!(sin_cos(0.0), (0.0, 1.0));
/// ```
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos_lanes([x]);
    (s[0], c[0])
}

/// `(sin x_l, cos x_l)` for every lane, each with the bits [`sin_cos`] gives it.
///
/// Lanes are independent: a group of angles (a configuration's joints, or one joint over
/// several configurations) computed together overlaps their latencies.
#[inline(always)]
pub fn sin_cos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    // n = rint(x / (pi/2)), ties to even; the first round of the reduction, good to 85
    // bits.
    let f = x.map(|x| (x * INV_PIO2 + TO_INT) - TO_INT);
    let mut r = [0.0; N];
    let mut w = [0.0; N];
    let mut y = [0.0; N];
    let mut again = false;
    for l in 0..N {
        r[l] = x[l] - f[l] * PIO2_1;
        w[l] = f[l] * PIO2_1T;
        y[l] = r[l] - w[l];
        again |= exponent(x[l]) - exponent(y[l]) > 16;
    }
    if again {
        further_rounds(&x, &f, &mut r, &mut w, &mut y);
    }
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for l in 0..N {
        let tail = (r[l] - y[l]) - w[l];
        let ks = kernel_sin(y[l], tail);
        let kc = kernel_cos(y[l], tail);
        let n = (f[l] as i64) & 3;
        let (a, b) = if n & 1 == 0 { (ks, kc) } else { (kc, ks) };
        s[l] = if n & 2 == 0 { a } else { -a };
        c[l] = if (n + 1) & 2 == 0 { b } else { -b };
    }
    for l in 0..N {
        if !(x[l].abs() < MEDIUM) {
            (s[l], c[l]) = platform(x[l]);
        }
    }
    (s, c)
}

/// The second round of the reduction (118 bits) for the lanes whose first round
/// cancelled more than 16 bits, and the third (151 bits, every double below
/// [`MEDIUM`]) where the second cancelled more than 49: angles next to a multiple of pi/2.
#[cold]
#[inline(never)]
fn further_rounds<const N: usize>(
    x: &[f64; N],
    f: &[f64; N],
    r: &mut [f64; N],
    w: &mut [f64; N],
    y: &mut [f64; N],
) {
    for l in 0..N {
        let ex = exponent(x[l]);
        if ex - exponent(y[l]) <= 16 {
            continue;
        }
        let t = r[l];
        let u = f[l] * PIO2_2;
        r[l] = t - u;
        w[l] = f[l] * PIO2_2T - ((t - r[l]) - u);
        y[l] = r[l] - w[l];
        if ex - exponent(y[l]) <= 49 {
            continue;
        }
        let t = r[l];
        let u = f[l] * PIO2_3;
        r[l] = t - u;
        w[l] = f[l] * PIO2_3T - ((t - r[l]) - u);
        y[l] = r[l] - w[l];
    }
}

/// The platform's sin and cos, out of line so that the common path never computes it.
#[cold]
#[inline(never)]
fn platform(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// The biased exponent of `x`.
#[inline(always)]
fn exponent(x: f64) -> i64 {
    ((x.to_bits() >> 52) & 0x7ff) as i64
}

/// sin(x + y) for |x| <= pi/4, y the tail of x.
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x| <= pi/4, y the tail of x.
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |x: f64| {
            let b = x.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        key(a).abs_diff(key(b))
    }

    /// Angles where the reduction is hardest: next to multiples of pi/4 and pi/2, both
    /// signs, up to 1e4 turns; and a seeded spread over [-100, 100] and [-1e6, 1e6].
    fn angles() -> Vec<f64> {
        let mut xs = vec![0.0, -0.0, 1e-300, -1e-300, 1e-9, 0.5, 1.0, 2.0, 3.0];
        for k in (0..200).chain([1_000, 10_000, 100_000, 600_000]) {
            let m = k as f64 * std::f64::consts::FRAC_PI_4;
            let mut x = m;
            for _ in 0..4 {
                xs.extend([x, -x]);
                x = f64::from_bits(x.to_bits() + 1);
            }
            let mut x = m;
            for _ in 0..4 {
                x = f64::from_bits(x.to_bits().saturating_sub(1));
                xs.extend([x, -x]);
            }
        }
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200_000 {
            xs.push(200.0 * next() - 100.0);
        }
        for _ in 0..20_000 {
            xs.push(2e6 * next() - 1e6);
        }
        xs
    }

    #[test]
    fn within_one_ulp_of_the_platform_sin_and_cos() {
        let mut worst = 0;
        for x in angles() {
            let (s, c) = sin_cos(x);
            let (ps, pc) = x.sin_cos();
            let (ds, dc) = (ulps(s, ps), ulps(c, pc));
            assert!(ds <= 1, "sin({x:e}) = {s:e}, platform {ps:e}");
            assert!(dc <= 1, "cos({x:e}) = {c:e}, platform {pc:e}");
            worst = worst.max(ds.max(dc));
        }
        assert!(worst <= 1, "worst {worst} ulp");
    }

    #[test]
    fn signs_and_exact_values() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(-0.0);
        assert!(s == 0.0 && s.is_sign_negative() && c == 1.0);
        assert_eq!(sin_cos(1e-300), (1e-300, 1.0));
        let (s, c) = sin_cos(std::f64::consts::PI);
        assert_eq!((s, c), std::f64::consts::PI.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        let big = 1e7;
        assert_eq!(sin_cos(big), big.sin_cos());
    }

    #[test]
    fn lanes_return_the_scalar_bits() {
        let xs = angles();
        for group in xs.chunks_exact(4) {
            let x: [f64; 4] = group.try_into().unwrap();
            let (s, c) = sin_cos_lanes(x);
            for l in 0..4 {
                let (ss, cc) = sin_cos(x[l]);
                assert_eq!(
                    (s[l].to_bits(), c[l].to_bits()),
                    (ss.to_bits(), cc.to_bits())
                );
            }
        }
    }
}
