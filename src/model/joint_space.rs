//! Joint-space utilities: angle wrapping, distances between configurations, limits,
//! random configurations and the seed streams every sampler derives its randomness from.
//!
//! Units: radians for revolute joints, metres for prismatic ones. A revolute joint
//! without limits is periodic: q and q + 2 pi are the same configuration. A revolute
//! joint with limits wider than 2 pi is not (the cable wraps), but q and q + 2 pi still
//! put the arm in the same *posture* ([`posture_distance`]).

use std::f64::consts::{PI, TAU};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Joint, JointKind, Robot};

/// An angle in (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a - TAU * ((a + PI) / TAU).floor();
    if w <= -PI { w + TAU } else { w }
}

/// Whether the joint is revolute with no position limits (periodic).
pub fn is_periodic(joint: &Joint) -> bool {
    joint.kind == JointKind::Revolute
        && joint.limits.lower == f64::NEG_INFINITY
        && joint.limits.upper == f64::INFINITY
}

/// Wrap revolute joints without limits into (-pi, pi] (the same configuration).
pub fn wrap_unlimited(robot: &Robot, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
        if is_periodic(j) {
            *qi = wrap_angle(*qi);
        }
    }
}

/// A joint-coordinate difference, wrapped into (-pi, pi] for revolute joint `i` without
/// limits (unchanged otherwise).
pub fn wrap_if_unlimited(robot: &Robot, i: usize, d: f64) -> f64 {
    if is_periodic(&robot.chain.joints()[i]) {
        wrap_angle(d)
    } else {
        d
    }
}

/// Joint-space distance between two configurations, with revolute joints without limits
/// compared modulo 2 pi.
pub fn joint_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (x, y))| {
            let d = wrap_if_unlimited(robot, i, x - y);
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Distance between two arm postures: like [`joint_distance`] but with every revolute
/// joint compared modulo 2 pi (q and q + 2 pi put the arm in the same place even when
/// the limits allow both).
pub fn posture_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(robot.chain.joints())
        .map(|((x, y), j)| {
            let d = match j.kind {
                JointKind::Revolute => wrap_angle(x - y),
                JointKind::Prismatic => x - y,
            };
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Clamp q into the robot's joint limits.
pub fn clamp_to_limits(robot: &Robot, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
        *qi = qi.clamp(j.limits.lower, j.limits.upper);
    }
}

/// The first joint outside its limits, if any.
pub fn out_of_limits(robot: &Robot, q: &[f64]) -> Option<usize> {
    robot
        .chain
        .joints()
        .iter()
        .zip(q)
        .position(|(j, v)| !j.limits.contains(*v))
}

/// The interval random starts of joint `j` are drawn from: its whole range when it has
/// limits on both sides (however wide: a joint of +-2 pi has configurations beyond pi);
/// one period [-pi, pi] for a revolute joint without limits; for an unlimited prismatic
/// joint [-L, L] around zero (L the characteristic length), cut by whichever limit it has.
pub fn sampling_range(robot: &Robot, j: &Joint) -> (f64, f64) {
    let l = &j.limits;
    if l.is_bounded() {
        return (l.lower, l.upper);
    }
    let w = match j.kind {
        JointKind::Revolute => PI,
        JointKind::Prismatic => robot.characteristic_length,
    };
    // One-sided limits: a window of width 2w from the limit that exists.
    match (l.lower.is_finite(), l.upper.is_finite()) {
        (true, false) => (l.lower, l.lower + 2.0 * w),
        (false, true) => (l.upper - 2.0 * w, l.upper),
        _ => (-w, w),
    }
}

/// A random configuration, each joint uniform over its [`sampling_range`].
pub fn random_configuration(robot: &Robot, rng: &mut ChaCha8Rng, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
        let (lo, hi) = sampling_range(robot, j);
        *qi = lo + (hi - lo) * rng.random::<f64>();
    }
}

/// The seed of stream `i` of a run seeded with `seed` (SplitMix64 finaliser): cells,
/// designs and samples each get their own, so results do not depend on order.
pub fn stream_seed(seed: u64, i: u64) -> u64 {
    let mut z = seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seeded random-number generator for starts and samples.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        for a in [-7.0, -PI, -1.0, 0.0, 1.0, PI, 3.5, 100.0] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let k = (a - w) / TAU;
            assert!((k - k.round()).abs() < 1e-12, "{a} -> {w}");
        }
        assert_eq!(wrap_angle(-PI), PI);
    }

    #[test]
    fn stream_seeds_differ_by_stream() {
        let s: Vec<u64> = (0..100).map(|i| stream_seed(7, i)).collect();
        let mut sorted = s.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), s.len());
    }
}
