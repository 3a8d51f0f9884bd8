//! Criterion benches of whole torque-resolved motions on planar-3r along line-3r (1 s,
//! rest to rest): each local method, the torque QP and the global optimum, beside a naive
//! FK timed in the same run (compare the ratio, not the absolute time).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use redarm::kinematics::baseline::tool_pose_naive;
use redarm::kinematics::tool_pose;
use redarm::spec::load_robot;
use redarm::spec::path::PathDesc;
use redarm::task::path::TaskPath;
use redarm::torque::{TorqueMethod, TorqueOptions, solve as run};

fn torque(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot = load_robot(&root.join("designs/planar-3r.yaml"), None).unwrap();
    let desc = PathDesc::read(&root.join("designs/paths/line-3r.yaml")).unwrap();
    let path = TaskPath::new(&desc.def, &robot, &tool_pose(&robot.chain, &robot.home)).unwrap();
    let qdot0 = vec![0.0; robot.dof()];
    let mut g = c.benchmark_group("torque-planar-3r-line");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("baseline_naive_fk", |b| {
        b.iter(|| tool_pose_naive(&robot.chain, black_box(&robot.home)))
    });
    for method in TorqueMethod::ALL {
        let opts = TorqueOptions {
            method,
            ..TorqueOptions::default()
        };
        g.bench_function(method.name(), |b| {
            b.iter(|| {
                black_box(
                    run(&robot, &path, &robot.home, &qdot0, &opts)
                        .unwrap()
                        .int_tau2,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, torque);
criterion_main!(benches);
