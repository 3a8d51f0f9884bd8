//! Global torque optimisation (seed section 5.2): the motion along the whole path that
//! minimises the integral of |tau|^2, for r = 1.
//!
//! The redundancy is parametrised by phi = m^T q (m the unit null vector at the start):
//! x(t) and phi fix q = Q(t, phi) (Newton on [f(q) - x; m^T q - phi] = 0, continued in
//! time from the start so that the branch never jumps), and with J_e = [J; m^T],
//! qdot = J_e^-1 [xdot; phidot] and qddot = J_e^-1 ([xddot; phiddot] - [Jdot qdot; 0]),
//! so tau = tau0 + a phiddot with a = H J_e^-1 e_n. The cost is a functional of phi,
//! phidot and phiddot; its Euler-Lagrange equation is of fourth order in phi. It is
//! integrated in its Hamiltonian form (the same equation, first order): state
//! (phi, phidot), costates (l1, l2), phiddot = -(l2 / 2 + a^T tau0) / |a|^2
//! (stationarity), l1' = -d|tau|^2/dphi, l2' = -d|tau|^2/dphidot - l1 (partials at fixed
//! phiddot, by central differences).
//!
//! Start: the given configuration (phi(0), phidot(0)). Free end: the transversality
//! conditions l1(T) = l2(T) = 0; come to rest: l1(T) = 0 and phidot(T) = 0 (qdot(T) = 0
//! on a rest-to-rest path). Shooting over the two unknown initial values (equivalently the
//! unknown initial derivatives phiddot(0) and phidddot(0)) by Newton. The Hamiltonian
//! flow is unstable (costates grow exponentially on long moves), so when single shooting
//! fails the same problem is solved by multiple shooting: 2, 4, ... segments whose start
//! states and costates are unknowns too, matched at the joins.
//!
//! The direct transcription: phi(t) as a uniform cubic B-spline clamped at the start (and
//! at the end when coming to rest), the cost by three-point Gauss per interval. The cost is
//! a sum of squares of torques, so it is minimised by Levenberg-Marquardt on the torques
//! at the Gauss points (d tau / d phiddot = a exactly, the other partials by central
//! differences), from the local methods' motions. Its optimum gives the shooting its
//! initial costates (l2 = -2 a^T tau, l1 = -l2' - d|tau|^2/dphidot along it), and the two
//! must agree.

mod param;
mod shooting;
mod transcription;

pub use param::{Instant, Linear, Param};

use super::local::TorqueError;
use crate::model::Robot;
use crate::task::path::TaskPath;
use shooting::multiple_shooting;
use transcription::Transcription;

/// A global solution (the shooting's or the transcription's motion).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GlobalSolution {
    /// Integral of |tau|^2 dt, N^2 m^2 s.
    pub cost: f64,
    /// phiddot(0) and phidddot(0): the unknown initial derivatives found.
    pub phi_ddot0: f64,
    pub phi_dddot0: f64,
    /// The end and matching conditions left unmet (0 for the transcription).
    pub residual: f64,
    /// Shooting segments (1: single shooting; 0: the transcription).
    pub segments: usize,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
}

/// What the global method found: the shooting's solution (when it converged) and the
/// transcription's.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalOutcome {
    pub shooting: Option<GlobalSolution>,
    pub transcription: Option<GlobalSolution>,
}

/// The global optimum from q0 at rest: the transcription from each of `starts` (earlier
/// motions as (t, q) lists) and from phi = phi(0), then shooting from the best, on 1, 2,
/// 4, ... segments until it converges.
pub fn solve(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    starts: &[(Vec<f64>, Vec<Vec<f64>>)],
    nodes: usize,
    rest: bool,
    rtol: f64,
) -> Result<GlobalOutcome, TorqueError> {
    let mut p = Param::new(robot, path, q0)?;
    let phi0 = p.phi_of(q0);
    let nodes = nodes.max(4);
    let big_t = path.duration;
    let mut tr = Transcription {
        p: &mut p,
        q0: q0.to_vec(),
        h: big_t / nodes as f64,
        n: nodes,
        phi0,
        rest,
    };
    let count = tr.free_count();
    // Knot values of phi from each start, as the free control points.
    let mut guesses = vec![vec![phi0; count]];
    for (ts, qs) in starts {
        if ts.len() < 2 {
            continue;
        }
        let at = |t: f64| -> f64 {
            let i = ts
                .partition_point(|&s| s <= t)
                .saturating_sub(1)
                .min(ts.len() - 2);
            let w = ((t - ts[i]) / (ts[i + 1] - ts[i]).max(1e-300)).clamp(0.0, 1.0);
            let (a, b) = (tr.p.phi_of(&qs[i]), tr.p.phi_of(&qs[i + 1]));
            a + w * (b - a)
        };
        guesses.push(
            (0..count)
                .map(|k| at(((k + 1) as f64 * tr.h).min(big_t)))
                .collect(),
        );
    }
    let mut best: Option<(f64, Vec<f64>)> = None;
    for g in guesses {
        if let Some((cost, free)) = tr.minimise(g)
            && best.as_ref().is_none_or(|b| cost < b.0)
        {
            best = Some((cost, free));
        }
    }
    let Some((cost, free)) = best else {
        return Ok(GlobalOutcome {
            shooting: None,
            transcription: None,
        });
    };
    let c = tr.controls(&free);
    let transcription = tr.motion(&c, cost, 8);
    let mut shooting = None;
    for k in [1, 2, 4, 8, 16] {
        let ts: Vec<f64> = (0..k).map(|s| big_t * s as f64 / k as f64).collect();
        let Some(guesses) = tr.costates(&c, &ts) else {
            break;
        };
        if let Some(sol) = multiple_shooting(tr.p, q0, &guesses, rest, rtol) {
            shooting = Some(sol);
            break;
        }
    }
    Ok(GlobalOutcome {
        shooting,
        transcription,
    })
}
