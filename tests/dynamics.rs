//! Invariants of the dynamics: H symmetric positive definite; tau = H a + C v + g;
//! C v equals the Coriolis torques; Hdot - 2C skew-symmetric with Hdot from finite
//! differences; dH/dq against finite differences; forward dynamics inverts RNEA; a free
//! planar 3R conserves energy and the momentum conjugate to its first joint.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use redarm::dynamics::*;
use redarm::model::Robot;
use redarm::spec::load_robot;

fn h_of(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let n = robot.dof();
    let mut s = CrbaScratch::new(&robot.chain);
    let mut h = DMatrix::zeros(n, n);
    inertia_matrix(&robot.chain, q, &mut s, &mut h);
    h
}

fn vecs(n: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    let v = || prop::collection::vec(-2.0f64..2.0, n);
    (v(), v(), v())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn equation_of_motion_invariants(k in 0usize..14, (q, v, a) in vecs(9)) {
        let robot = &reference_robots()[k % reference_robots().len()];
        let n = robot.dof();
        let (q, v, a) = (&q[..n], &v[..n], &a[..n]);
        let chain = &robot.chain;
        let h = h_of(robot, q);
        // Symmetric positive definite.
        prop_assert!((&h - h.transpose()).norm() < 1e-12 * h.norm());
        prop_assert!(h.clone().cholesky().is_some());
        prop_assert!(h.symmetric_eigenvalues().min() > 0.0);
        // tau = H a + C v + g, and C v = c.
        let mut rs = RneaScratch::new(chain);
        let mut cs = CrbaScratch::new(chain);
        let (mut tau, mut g, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        rnea(chain, &robot.gravity, q, v, a, &mut rs, &mut tau);
        gravity_torque(robot, q, &mut rs, &mut g);
        coriolis_torque(chain, q, v, &mut rs, &mut c);
        let mut dh = vec![DMatrix::zeros(n, n); n];
        let mut cm = DMatrix::zeros(n, n);
        coriolis_matrix(chain, q, v, &mut cs, &mut dh, &mut cm);
        let (av, vv) = (DVector::from_column_slice(a), DVector::from_column_slice(v));
        let rebuilt = &h * &av + &cm * &vv + DVector::from_column_slice(&g);
        let tau = DVector::from_column_slice(&tau);
        prop_assert!((&rebuilt - &tau).norm() < 1e-9 * (1.0 + tau.norm()), "{} vs {}", rebuilt, tau);
        prop_assert!((&cm * &vv - DVector::from_column_slice(&c)).norm() < 1e-9 * (1.0 + tau.norm()));
        // Hdot by central differences along v; Hdot - 2C is skew.
        let eps = 1e-6;
        let qp: Vec<f64> = q.iter().zip(v).map(|(x, y)| x + eps * y).collect();
        let qm: Vec<f64> = q.iter().zip(v).map(|(x, y)| x - eps * y).collect();
        let hdot = (h_of(robot, &qp) - h_of(robot, &qm)) / (2.0 * eps);
        let s = &hdot - &cm * 2.0;
        prop_assert!((&s + s.transpose()).norm() < 1e-6 * (1.0 + hdot.norm()), "not skew: {}", (&s + s.transpose()).norm());
        // dH/dq_k against central differences.
        for kk in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[kk] += eps;
            qm[kk] -= eps;
            let fd = (h_of(robot, &qp) - h_of(robot, &qm)) / (2.0 * eps);
            prop_assert!((&fd - &dh[kk]).norm() < 1e-6 * (1.0 + fd.norm()), "dH/dq{kk}");
        }
        // Forward dynamics inverts inverse dynamics.
        let mut fs = ForwardScratch::new(robot);
        let mut acc = vec![0.0; n];
        forward_dynamics(robot, q, v, tau.as_slice(), &mut fs, &mut acc).unwrap();
        prop_assert!(max_abs_diff(&acc, a) < 1e-8);
    }
}

/// Kinetic energy and the momentum conjugate to joint 1 (a cyclic coordinate: H does not
/// depend on q1) of a free planar 3R without gravity stay constant over 10 s.
#[test]
fn free_planar_3r_conserves_energy_and_momentum() {
    let robot = load_robot(&repo("designs/planar-3r.yaml"), None).unwrap();
    assert_eq!(robot.gravity.norm(), 0.0);
    let q0 = [0.2, 1.1, -0.7];
    let v0 = [1.5, -2.0, 3.0];
    let energy = |q: &[f64], v: &[f64]| {
        let h = h_of(&robot, q);
        let v = DVector::from_column_slice(v);
        0.5 * (v.transpose() * &h * &v)[(0, 0)]
    };
    let momentum = |q: &[f64], v: &[f64]| (h_of(&robot, q) * DVector::from_column_slice(v))[0];
    for integrator in [
        Integrator::DormandPrince {
            rtol: 1e-13,
            atol: 1e-13,
        },
        Integrator::Rk4 { step: 1e-3 },
    ] {
        let traj = simulate(&robot, &q0, &v0, 10.0, integrator, |_, _, _, tau| {
            tau.fill(0.0)
        })
        .unwrap();
        assert!((traj.t.last().unwrap() - 10.0).abs() < 1e-12);
        let (e0, p0) = (energy(&q0, &v0), momentum(&q0, &v0));
        let mut worst_e: f64 = 0.0;
        let mut worst_p: f64 = 0.0;
        for (q, v) in traj.q.iter().zip(&traj.v) {
            worst_e = worst_e.max(((energy(q, v) - e0) / e0).abs());
            worst_p = worst_p.max(((momentum(q, v) - p0) / p0.abs()).abs());
        }
        assert!(worst_e < 1e-9, "{integrator:?}: energy drift {worst_e:e}");
        assert!(worst_p < 1e-9, "{integrator:?}: momentum drift {worst_p:e}");
        // The motion is not trivial: the arm moved.
        assert!(max_abs_diff(traj.q.last().unwrap(), &q0) > 0.5);
    }
}

/// Under gravity, a pendulum-like drop from rest: energy (kinetic + potential) is
/// conserved by the adaptive integrator on the spatial Panda.
#[test]
fn panda_falling_under_gravity_conserves_total_energy() {
    let robot = load_robot(&data("robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
    let n = robot.dof();
    let q0 = vec![0.1, -0.5, 0.3, -1.8, 0.2, 1.2, 0.4];
    let v0 = vec![0.0; n];
    let total = |q: &[f64], v: &[f64]| {
        let h = h_of(&robot, q);
        let vv = DVector::from_column_slice(v);
        let ke = 0.5 * (vv.transpose() * &h * &vv)[(0, 0)];
        // Potential: -m g . c summed over links, from the aligned bodies.
        let mut frames = vec![redarm::model::Frame::IDENTITY; n];
        redarm::kinematics::forward(&robot.chain, q, &mut frames);
        let pe: f64 = robot
            .chain
            .aligned()
            .iter()
            .zip(&frames)
            .map(|(j, g)| -j.body.mass * robot.gravity.dot(&g.point(&j.body.com)))
            .sum();
        ke + pe
    };
    let traj = simulate(
        &robot,
        &q0,
        &v0,
        1.0,
        Integrator::DormandPrince {
            rtol: 1e-12,
            atol: 1e-12,
        },
        |_, _, _, tau| tau.fill(0.0),
    )
    .unwrap();
    let e0 = total(&q0, &v0);
    let scale = e0.abs().max(1.0);
    for (q, v) in traj.q.iter().zip(&traj.v) {
        assert!(((total(q, v) - e0) / scale).abs() < 1e-8);
    }
    assert!(
        max_abs_diff(traj.q.last().unwrap(), &q0) > 0.1,
        "the arm should have fallen"
    );
}
