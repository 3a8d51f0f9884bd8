//! Criterion benches of one resolution step of each local method (linearise at q, then
//! map a task velocity to joint velocities) on the Panda-like design, beside a naive FK
//! timed in the same run (compare the ratio, not the absolute time).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use redarm::kinematics::baseline::tool_pose_naive;
use redarm::kinematics::tool_pose;
use redarm::resolve::{Constraint, Method, Options, Resolver};
use redarm::spec::load_robot;
use redarm::task::Goal;

fn resolve(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot = load_robot(&root.join("designs/panda-like-7r.yaml"), None).unwrap();
    let n = robot.dof();
    let q: Vec<f64> = robot
        .home
        .iter()
        .enumerate()
        .map(|(i, h)| h + 0.05 * i as f64)
        .collect();
    let t = tool_pose(&robot.chain, &q);
    let goal = Goal::for_task(&robot, t.pos, Some(t.rot));
    let v = [0.1, -0.05, 0.08, 0.2, -0.1, 0.05];
    let mut g = c.benchmark_group("resolve-panda-like");
    g.bench_function("baseline_naive_fk", |b| {
        b.iter(|| tool_pose_naive(&robot.chain, black_box(&q)))
    });
    for method in Method::ALL {
        let opts = Options {
            method,
            constraint: Constraint::Optimal {
                weights: vec![1.0; n],
            },
            ..Options::default()
        };
        let mut r = Resolver::new(&robot, &goal, opts, None).unwrap();
        let mut qdot = vec![0.0; n];
        g.bench_function(method.name(), |b| {
            b.iter(|| {
                r.task.linearise(&robot, &goal, black_box(&q));
                r.velocity(&goal, &q, &v[..goal.dim()], 1e-3, &mut qdot)
                    .unwrap();
                black_box(&qdot);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, resolve);
criterion_main!(benches);
