//! The closed-form self-motion of a planar 3R arm (revolute joints without limits, no
//! joint offsets) on a position task: fix the last link's absolute angle phi, then the
//! wrist point w = x - l3 (cos phi, sin phi) is a planar 2R problem with up to two
//! solutions (elbow signs). Used to cross-check the tracer.

use nalgebra::Vector3;

use crate::kinematics::forward::aligned_frames;
use crate::model::{Frame, JointKind, Robot, Space};

/// The link lengths of a planar 3R arm without offsets or limits, if `robot` is one.
pub fn lengths(robot: &Robot) -> Option<[f64; 3]> {
    let joints = robot.chain.joints();
    if robot.space != Space::Planar
        || joints.len() != 3
        || joints.iter().any(|j| {
            j.kind != JointKind::Revolute
                || j.limits.is_bounded()
                || j.limits.lower.is_finite()
                || j.limits.upper.is_finite()
        })
    {
        return None;
    }
    let l = robot.chain.segment_lengths();
    // At q = 0 every joint origin and the tool lie along +x.
    let mut frames = vec![Frame::IDENTITY; 3];
    let last = aligned_frames(&robot.chain, &[0.0; 3], &mut frames);
    let tool = last.compose(robot.chain.aligned_tool()).pos;
    let mut along = 0.0;
    for (k, f) in frames.iter().enumerate() {
        if (f.pos - Vector3::new(along, 0.0, 0.0)).norm() > 1e-12 {
            return None;
        }
        along += l[k];
    }
    if (tool - Vector3::new(along, 0.0, 0.0)).norm() > 1e-12 {
        return None;
    }
    Some([l[0], l[1], l[2]])
}

/// The number of self-motion components at distance `rho` from the base (generic rho:
/// not one of the critical radii where components touch).
///
/// |w| runs monotonically from |rho - l3| (phi pointing at x) to rho + l3 (phi pointing
/// away) on each half-turn of phi, and the wrist problem is solvable when |w| lies in
/// [|l1 - l2|, l1 + l2]. Both extremes solvable: every phi works and the two elbow
/// branches are two closed curves. One extreme: one arc of phi whose two branches join
/// at its ends, one curve. Neither, but the band is crossed: two arcs, two curves.
pub fn component_count(l: [f64; 3], rho: f64) -> usize {
    let (a, b) = ((l[0] - l[1]).abs(), l[0] + l[1]);
    let (lo, hi) = ((rho - l[2]).abs(), rho + l[2]);
    let ok = |w: f64| w >= a && w <= b;
    match (ok(lo), ok(hi)) {
        (true, true) => 2,
        (true, false) | (false, true) => 1,
        (false, false) if lo < a && hi > b => 2,
        _ => 0,
    }
}

/// The configurations (absolute joint angles q1, q2, q3 of an arm without offsets)
/// reaching `x` with last-link angle `phi`: none, or the two elbow solutions.
pub fn configurations(l: [f64; 3], x: [f64; 2], phi: f64) -> Vec<[f64; 3]> {
    let w = [x[0] - l[2] * phi.cos(), x[1] - l[2] * phi.sin()];
    let r2 = w[0] * w[0] + w[1] * w[1];
    let c2 = (r2 - l[0] * l[0] - l[1] * l[1]) / (2.0 * l[0] * l[1]);
    if !(c2.abs() <= 1.0) {
        return Vec::new();
    }
    [1.0, -1.0]
        .iter()
        .map(|sign| {
            let t2 = sign * c2.acos();
            let t1 = w[1].atan2(w[0]) - (l[1] * t2.sin()).atan2(l[0] + l[1] * t2.cos());
            [t1, t2, phi - t1 - t2]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_reach_the_point() {
        let l = [1.0, 0.7, 0.4];
        let x = [1.1, 0.5];
        for k in 0..36 {
            let phi = k as f64 * 0.17;
            for q in configurations(l, x, phi) {
                let a1 = q[0];
                let a2 = a1 + q[1];
                let a3 = a2 + q[2];
                let px = l[0] * a1.cos() + l[1] * a2.cos() + l[2] * a3.cos();
                let py = l[0] * a1.sin() + l[1] * a2.sin() + l[2] * a3.sin();
                assert!((px - x[0]).abs() < 1e-12 && (py - x[1]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn counts_of_unit_arm() {
        let l = [1.0, 1.0, 1.0];
        assert_eq!(component_count(l, 0.5), 2);
        assert_eq!(component_count(l, 2.0), 1);
        assert_eq!(component_count(l, 3.5), 0);
        // Unequal links give the two-arc case.
        assert_eq!(component_count([1.0, 0.4, 1.0], 1.0), 2);
        assert_eq!(component_count([1.0, 0.4, 1.0], 2.0), 1);
    }
}
