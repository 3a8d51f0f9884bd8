//! Free windows between the samples of a self-motion curve.
//!
//! The lattice's self-motion curves are sampled every few tenths of a radian, so a
//! collision-free stretch narrower than a step (the last link through a slot, a posture
//! squeezed between two obstacles) can lie between two samples that are both in
//! collision. [`find_free`] looks between consecutive samples: from each end's clearance
//! c and its slope along the chord (the active pair's gradient, `collision::
//! clearance_gradient`), the two tangent lines predict the clearance's peak between them.
//! Where that peak comes within a slack of the contact tolerance (clearance is the min over
//! link-obstacle pairs, so a window is typically the kink where one pair's distance rises
//! through zero as another's falls), the curve is sampled there: the chord point is
//! projected back onto the self-motion manifold by the task corrector, and the two halves
//! are searched in turn, down to chords of [`WindowOptions::min_chord`].
//!
//! Units: clearances in m, chords in joint-space length (rad for revolute joints, m for
//! prismatic ones). The search is deterministic: it depends only on the two samples.

use crate::collision::{self, CONTACT_TOLERANCE, Scene};
use crate::model::Robot;
use crate::selfmotion::TracePoint;
use crate::task::{Goal, TaskScratch};

/// How far the search between two samples goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowOptions {
    /// Chords shorter than this are not split further (joint-space length).
    pub min_chord: f64,
    /// Corrector tolerance (unit-free residual) of a projected point.
    pub tolerance: f64,
    /// Slack on the predicted peak, as a fraction of the chord times the larger |slope|:
    /// a chord is split when the peak exceeds the contact tolerance minus this.
    pub slack: f64,
}

impl Default for WindowOptions {
    fn default() -> Self {
        Self {
            min_chord: 0.004,
            tolerance: 1e-9,
            slack: 0.1,
        }
    }
}

/// A sample's clearance and the gradient of its active pair.
pub(super) struct Probe {
    pub clearance: f64,
    pub gradient: Vec<f64>,
}

/// The clearance at q and its active pair's gradient with respect to q.
pub(super) fn probe(robot: &Robot, scene: &Scene, q: &[f64], s: &mut TaskScratch) -> Probe {
    s.data.forward(&robot.chain, q);
    let c = collision::clearance(robot, scene, &s.data, robot.characteristic_length);
    let mut gradient = vec![0.0; q.len()];
    collision::clearance_gradient(robot, &c, &s.data, &mut gradient);
    Probe {
        clearance: c.value,
        gradient,
    }
}

/// Some collision-free configuration on a self-motion curve of `goal` whose samples
/// `points` (closed: the last joins the first) are all in collision, if the search finds
/// one between two consecutive samples: the point, with its sigma_min and
/// manipulability; its `arc` is interpolated. Each sample is probed once.
pub(super) fn find_free(
    robot: &Robot,
    scene: &Scene,
    goal: &Goal,
    points: &[TracePoint],
    closed: bool,
    opts: &WindowOptions,
    s: &mut TaskScratch,
) -> Option<TracePoint> {
    let first = points.first()?;
    let p0 = probe(robot, scene, &first.q, s);
    let mut prev = (first, p0);
    let mut head: Option<Probe> = None;
    for b in &points[1..] {
        let pb = probe(robot, scene, &b.q, s);
        if let Some(hit) = split(robot, scene, goal, (prev.0, &prev.1), (b, &pb), opts, s, 0) {
            return Some(hit);
        }
        let old = std::mem::replace(&mut prev, (b, pb));
        if head.is_none() {
            head = Some(old.1);
        }
    }
    match (closed && points.len() > 2, head) {
        (true, Some(h)) => split(
            robot,
            scene,
            goal,
            (prev.0, &prev.1),
            (first, &h),
            opts,
            s,
            0,
        ),
        _ => None,
    }
}

#[allow(clippy::too_many_arguments)]
fn split(
    robot: &Robot,
    scene: &Scene,
    goal: &Goal,
    (a, pa): (&TracePoint, &Probe),
    (b, pb): (&TracePoint, &Probe),
    opts: &WindowOptions,
    s: &mut TaskScratch,
    depth: usize,
) -> Option<TracePoint> {
    let d: Vec<f64> = b.q.iter().zip(&a.q).map(|(y, x)| y - x).collect();
    let chord = d.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(chord >= opts.min_chord) || depth > 16 {
        return None;
    }
    // Slopes of the clearance along the chord, a towards b, at either end.
    let slope = |p: &Probe| p.gradient.iter().zip(&d).map(|(g, v)| g * v).sum::<f64>() / chord;
    let (sa, sb) = (slope(pa), slope(pb));
    let (ca, cb) = (pa.clearance, pb.clearance);
    // Peak of min(ca + sa x, cb + sb (x - chord)) over x in [0, chord].
    let line_a = |x: f64| ca + sa * x;
    let line_b = |x: f64| cb + sb * (x - chord);
    let mut x_peak = if sa > sb {
        ((cb - sb * chord - ca) / (sa - sb)).clamp(0.0, chord)
    } else {
        0.5 * chord
    };
    let peak = line_a(x_peak).min(line_b(x_peak));
    let slack = opts.slack * chord * sa.abs().max(sb.abs());
    if !(peak > CONTACT_TOLERANCE - slack) {
        return None;
    }
    // Sample away from the ends, so that both halves shrink.
    x_peak = x_peak.clamp(0.2 * chord, 0.8 * chord);
    let t = x_peak / chord;
    let mut q: Vec<f64> = a.q.iter().zip(&d).map(|(x, v)| x + t * v).collect();
    s.correct(robot, goal, &mut q, opts.tolerance, 8, None)?;
    // A correction that left the chord's neighbourhood has jumped to another branch.
    let off = q
        .iter()
        .zip(&a.q)
        .zip(&d)
        .map(|((y, x), v)| (y - x - t * v).powi(2))
        .sum::<f64>()
        .sqrt();
    if off > 0.5 * chord {
        return None;
    }
    let pm = probe(robot, scene, &q, s);
    let m = {
        s.linearise(robot, goal, &q);
        let (sigma_min, manipulability) = s.singular_measures();
        TracePoint {
            arc: a.arc + t * (b.arc - a.arc),
            q,
            sigma_min,
            manipulability,
        }
    };
    if pm.clearance > CONTACT_TOLERANCE {
        return Some(m);
    }
    // The half next to a first, then the other.
    split(robot, scene, goal, (a, pa), (&m, &pm), opts, s, depth + 1)
        .or_else(|| split(robot, scene, goal, (&m, &pm), (b, pb), opts, s, depth + 1))
}
