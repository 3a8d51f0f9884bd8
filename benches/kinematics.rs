//! Criterion benches of the kernels on the reference Panda and the planar 3R design:
//! FK (tool pose), Jacobian, RNEA and CRBA, each beside a naive nalgebra-isometry FK
//! baseline timed in the same run (compare the ratio, not the absolute time).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, Matrix6xX};
use redarm::dynamics::{CrbaScratch, RneaScratch, inertia_matrix, rnea};
use redarm::kinematics::baseline::tool_pose_naive;
use redarm::kinematics::{jacobian, tool_pose};
use redarm::model::{Frame, Robot};
use redarm::spec::load_robot;

fn bench_robot(c: &mut Criterion, label: &str, robot: &Robot) {
    let n = robot.dof();
    let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
    let v: Vec<f64> = (0..n).map(|i| 0.5 - 0.1 * i as f64).collect();
    let a: Vec<f64> = (0..n).map(|i| -0.2 + 0.05 * i as f64).collect();
    let mut g = c.benchmark_group(label);
    g.bench_function("baseline_naive_fk", |b| {
        b.iter(|| tool_pose_naive(&robot.chain, black_box(&q)))
    });
    g.bench_function("fk", |b| b.iter(|| tool_pose(&robot.chain, black_box(&q))));
    let mut frames = vec![Frame::IDENTITY; n];
    let mut jac = Matrix6xX::zeros(n);
    g.bench_function("jacobian", |b| {
        b.iter(|| jacobian(&robot.chain, black_box(&q), &mut frames, &mut jac))
    });
    let mut rs = RneaScratch::new(&robot.chain);
    let mut tau = vec![0.0; n];
    g.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(
                &robot.chain,
                &robot.gravity,
                black_box(&q),
                &v,
                &a,
                &mut rs,
                &mut tau,
            )
        })
    });
    let mut cs = CrbaScratch::new(&robot.chain);
    let mut h = DMatrix::zeros(n, n);
    g.bench_function("crba", |b| {
        b.iter(|| inertia_matrix(&robot.chain, black_box(&q), &mut cs, &mut h))
    });
    g.finish();
}

fn kernels(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let panda = load_robot(
        &root.join("tests/data/robots/panda.urdf"),
        Some("panda_hand_tcp"),
    )
    .unwrap();
    let planar = load_robot(&root.join("designs/planar-3r.yaml"), None).unwrap();
    bench_robot(c, "panda", &panda);
    bench_robot(c, "planar-3r", &planar);
}

criterion_group!(benches, kernels);
criterion_main!(benches);
