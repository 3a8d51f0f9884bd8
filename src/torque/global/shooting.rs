//! Shooting on the Hamiltonian form of the Euler-Lagrange equation: single shooting over
//! the two unknown initial costates, and multiple shooting over 2, 4, ... segments
//! matched at the joins when the flow is too unstable for one.

use nalgebra::{DMatrix, DVector};

use super::GlobalSolution;
use super::param::{Instant, Param};
use crate::dynamics::integrate::{Control, Integrator, OdeScratch, integrate};

/// The end of one integrated segment.
struct Shot {
    /// (phi, phidot, l1, l2, cost) at the end.
    y: [f64; 5],
    /// (t, phiddot) at the accepted steps.
    controls: Vec<(f64, f64)>,
}

/// Integrate the Hamiltonian system over [t0, t1] from (phi, phidot, l1, l2) = y0 with
/// the warm start `q_warm`; with `record`, append the motion to `sol`.
fn shoot(
    p: &mut Param,
    t0: f64,
    t1: f64,
    y0: [f64; 4],
    q_warm: &[f64],
    rtol: f64,
    mut sol: Option<&mut GlobalSolution>,
) -> Option<Shot> {
    p.q = q_warm.to_vec();
    let mut y = [y0[0], y0[1], y0[2], y0[3], 0.0];
    let mut ode = OdeScratch::default();
    let cell = std::cell::RefCell::new(&mut *p);
    let control = |p: &mut Param, t: f64, y: &[f64]| -> Option<(f64, Instant)> {
        let i = p.instant(t, y[0], y[1])?;
        let aa: f64 = i.a.iter().map(|x| x * x).sum();
        let at: f64 = i.a.iter().zip(&i.tau0).map(|(a, b)| a * b).sum();
        Some((-(y[3] / 2.0 + at) / aa, i))
    };
    let mut controls: Vec<(f64, f64)> = Vec::new();
    let result = integrate(
        &mut y,
        t0,
        t1,
        Integrator::DormandPrince {
            rtol,
            atol: rtol * 1e-2,
        },
        &mut ode,
        |t, y, dy| -> Result<(), ()> {
            let mut p = cell.borrow_mut();
            let (u, i) = control(&mut p, t, y).ok_or(())?;
            let tau2: f64 = i
                .tau0
                .iter()
                .zip(&i.a)
                .map(|(t0, a)| (t0 + a * u).powi(2))
                .sum();
            let hp = 1e-6 * (1.0 + y[0].abs());
            let hv = 1e-6 * (1.0 + y[1].abs());
            let dphi = (p.tau2(t, y[0] + hp, y[1], u).ok_or(())?
                - p.tau2(t, y[0] - hp, y[1], u).ok_or(())?)
                / (2.0 * hp);
            let dphidot = (p.tau2(t, y[0], y[1] + hv, u).ok_or(())?
                - p.tau2(t, y[0], y[1] - hv, u).ok_or(())?)
                / (2.0 * hv);
            // Back to this instant's configuration for the next warm start.
            p.configuration(t, y[0]).ok_or(())?;
            dy[0] = y[1];
            dy[1] = u;
            dy[2] = -dphi;
            dy[3] = -dphidot - y[2];
            dy[4] = tau2;
            Ok(())
        },
        |t, y| {
            let mut p = cell.borrow_mut();
            if let Some((u, i)) = control(&mut p, t, y) {
                controls.push((t, u));
                if let Some(sol) = sol.as_deref_mut() {
                    // A join repeats the previous segment's last sample.
                    if sol.t.last().is_none_or(|&last| t > last) {
                        sol.t.push(t);
                        sol.tau
                            .push(i.tau0.iter().zip(&i.a).map(|(t0, a)| t0 + a * u).collect());
                        sol.q.push(i.q);
                        sol.qdot.push(i.qdot);
                    }
                }
            }
            Control::Continue
        },
    );
    result.ok()?;
    Some(Shot { y, controls })
}

/// Multiple shooting over `k` segments from the transcription's states and costates at
/// the joins. Unknowns: (l1, l2) at the start, (phi, phidot, l1, l2) at each later join;
/// conditions: continuity at the joins and the end conditions.
pub(super) fn multiple_shooting(
    p: &mut Param,
    q0: &[f64],
    guesses: &[(Vec<f64>, [f64; 4])],
    rest: bool,
    rtol: f64,
) -> Option<GlobalSolution> {
    let k = guesses.len();
    let big_t = p.path.duration;
    let times: Vec<f64> = (0..=k).map(|s| big_t * s as f64 / k as f64).collect();
    let warm: Vec<Vec<f64>> = std::iter::once(q0.to_vec())
        .chain(guesses[1..].iter().map(|g| g.0.clone()))
        .collect();
    let (phi0, phidot0) = (guesses[0].1[0], 0.0);
    let dim = 4 * k - 2;
    let mut x: Vec<f64> = std::iter::once(&guesses[0].1[2..4])
        .chain(guesses[1..].iter().map(|g| &g.1[..]))
        .flatten()
        .copied()
        .collect();
    let start = |x: &[f64], s: usize| -> [f64; 4] {
        if s == 0 {
            [phi0, phidot0, x[0], x[1]]
        } else {
            [x[4 * s - 2], x[4 * s - 1], x[4 * s], x[4 * s + 1]]
        }
    };
    // The residual block of segment s from its end state.
    let block = |x: &[f64], s: usize, y: &[f64; 5]| -> Vec<f64> {
        if s + 1 < k {
            let next = start(x, s + 1);
            (0..4).map(|i| y[i] - next[i]).collect()
        } else if rest {
            vec![y[2], y[1]]
        } else {
            vec![y[2], y[3]]
        }
    };
    let ends = |p: &mut Param, x: &[f64]| -> Option<Vec<[f64; 5]>> {
        (0..k)
            .map(|s| {
                shoot(p, times[s], times[s + 1], start(x, s), &warm[s], rtol, None).map(|sh| sh.y)
            })
            .collect()
    };
    let assemble = |x: &[f64], ends: &[[f64; 5]]| -> Vec<f64> {
        (0..k).flat_map(|s| block(x, s, &ends[s])).collect()
    };
    let mut y_ends = ends(p, &x)?;
    let mut r = assemble(&x, &y_ends);
    let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
    let scale = |x: &[f64]| 1.0 + x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for _ in 0..40 {
        let nr = norm(&r);
        if nr < 1e-10 * scale(&x) {
            break;
        }
        // The Jacobian: a segment's start variables move its own end (forward
        // differences) and, through the matching, the previous block (exactly -1).
        let mut jac = DMatrix::<f64>::zeros(dim, dim);
        for s in 0..k {
            let vars: Vec<usize> = if s == 0 {
                vec![0, 1]
            } else {
                (4 * s - 2..4 * s + 2).collect()
            };
            for &v in &vars {
                let h = 1e-6 * (1.0 + x[v].abs());
                let mut xp = x.clone();
                xp[v] += h;
                let yp = shoot(
                    p,
                    times[s],
                    times[s + 1],
                    start(&xp, s),
                    &warm[s],
                    rtol,
                    None,
                )?
                .y;
                let (bp, b0) = (block(&xp, s, &yp), block(&x, s, &y_ends[s]));
                for (i, (a, b)) in bp.iter().zip(&b0).enumerate() {
                    jac[(4 * s + i, v)] = (a - b) / h;
                }
                if s > 0 {
                    // Block s - 1 is y_{s-1}(end) - start(s): d/dv = -1 on its own row.
                    jac[(4 * (s - 1) + (v + 2 - 4 * s), v)] = -1.0;
                }
            }
        }
        let step = jac
            .lu()
            .solve(&DVector::from_iterator(dim, r.iter().map(|v| -v)))?;
        let mut t = 1.0;
        let mut improved = false;
        for _ in 0..12 {
            let cand: Vec<f64> = x.iter().zip(step.iter()).map(|(a, d)| a + t * d).collect();
            if let Some(ye) = ends(p, &cand) {
                let rc = assemble(&cand, &ye);
                if norm(&rc) < nr {
                    x = cand;
                    r = rc;
                    y_ends = ye;
                    improved = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !improved {
            break;
        }
    }
    let residual = norm(&r);
    if !(residual < 1e-6 * scale(&x)) {
        return None;
    }
    let mut sol = GlobalSolution {
        residual,
        segments: k,
        ..GlobalSolution::default()
    };
    for s in 0..k {
        let shot = shoot(
            p,
            times[s],
            times[s + 1],
            start(&x, s),
            &warm[s],
            rtol,
            Some(&mut sol),
        )?;
        sol.cost += shot.y[4];
        if s == 0
            && let [(t0, u0), (t1, u1), ..] = shot.controls[..]
        {
            sol.phi_ddot0 = u0;
            sol.phi_dddot0 = (u1 - u0) / (t1 - t0).max(1e-300);
        }
    }
    p.q = q0.to_vec();
    Some(sol)
}
