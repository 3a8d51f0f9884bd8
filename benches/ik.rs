//! Inverse kinematics: all postures of a UR5 pose in closed form (the bare closed form,
//! and with the Newton polish and limit mapping that `ik` and `eval` use), a spherical
//! wrist (PUMA 560), two general 6R arms (FANUC CRX-10iA, Kinova JACO2 curved wrist: the
//! algebraic elimination), against the multi-start search they replace (the baseline of the
//! same run), and one multi-start Panda solve.
//!
//! `cargo bench --bench ik`.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use redarm::ik::closed_form::ClosedForm;
use redarm::ik::{self, Adaptive, IkOptions, IkScratch};
use redarm::kinematics::tool_pose;
use redarm::model::joint_space::{random_configuration, rng};
use redarm::model::{Robot, Space};
use redarm::spec::load_robot;
use redarm::task::Goal;

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn poses(robot: &Robot, n: usize) -> Vec<Goal> {
    let mut g = rng(7);
    let mut q = vec![0.0; robot.dof()];
    (0..n)
        .map(|_| {
            random_configuration(robot, &mut g, &mut q);
            let t = tool_pose(&robot.chain, &q);
            Goal::pose(Space::Spatial, t.pos, t.rot)
        })
        .collect()
}

fn closed_forms(c: &mut Criterion) {
    for (name, path, tip) in [
        ("ur5", repo("tests/data/robots/ur5.urdf"), Some("tool0")),
        ("puma560", repo("tests/data/arms/puma-560.yaml"), None),
        // General 6R (the algebraic elimination): a non-spherical wrist with two
        // parallel axes, and a curved wrist.
        (
            "crx10ia",
            repo("tests/data/general-6r/fanuc-crx-10ia.urdf"),
            None,
        ),
        (
            "jaco2",
            repo("tests/data/general-6r/kinova-jaco2-6dof-curved.urdf"),
            None,
        ),
    ] {
        let robot = load_robot(&path, tip).unwrap();
        let cf = ClosedForm::detect(&robot).unwrap();
        let goals = poses(&robot, 64);
        let mut out = Vec::with_capacity(8);
        let mut k = 0;
        c.bench_function(&format!("ik_{name}_closed_form_bare"), |b| {
            b.iter(|| {
                k = (k + 1) % goals.len();
                cf.solve(&goals[k].rotation, &goals[k].position, &mut out)
                    .unwrap();
                out.len()
            })
        });
        let mut s = IkScratch::with_dim(&robot, 6);
        let opts = IkOptions::default();
        c.bench_function(&format!("ik_{name}_closed_form_polished"), |b| {
            b.iter(|| {
                k = (k + 1) % goals.len();
                ik::solve_closed_form(&robot, &goals[k], &cf, &opts, 1e-4, &mut s)
            })
        });
        let multi = IkOptions {
            starts: 2000,
            adaptive: Some(Adaptive::default()),
            ..IkOptions::default()
        };
        let mut g = c.benchmark_group(format!("ik_{name}_multistart"));
        g.sample_size(10);
        g.bench_function("adaptive", |b| {
            b.iter(|| {
                k = (k + 1) % goals.len();
                ik::solve_all(&robot, &goals[k], &[], &multi, 1e-4, &mut s)
            })
        });
        g.finish();
    }
}

fn panda_multistart(c: &mut Criterion) {
    let robot = load_robot(
        &repo("tests/data/robots/panda.urdf"),
        Some("panda_hand_tcp"),
    )
    .unwrap();
    let goals = poses(&robot, 64);
    let mut s = IkScratch::new(&robot, &goals[0]);
    let opts = IkOptions {
        starts: 40,
        ..IkOptions::default()
    };
    let mut g = rng(3);
    let mut k = 0;
    c.bench_function("ik_panda_pose_first", |b| {
        b.iter(|| {
            k = (k + 1) % goals.len();
            ik::solve_first(&robot, &goals[k], &[&robot.home], &opts, &mut g, &mut s)
        })
    });
}

criterion_group!(benches, closed_forms, panda_multistart);
criterion_main!(benches);
