//! Workspace evaluation: time against resolution (it should grow with the number of
//! cells), the speed-up from one to two threads, and one IK solve on the Panda.
//!
//! `cargo bench --bench workspace`. The full-size figures of the issue (planar 3R with a
//! wall at 256 x 256, Panda-like 7R at 32^3) take seconds per run and are measured with
//! `redarm eval ... --resolution N` (it prints the elapsed time on stderr).

use std::path::Path;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use redarm::fom::{self, EvalOptions};
use redarm::ik::{self, IkOptions, IkScratch};
use redarm::kinematics::tool_pose;
use redarm::model::Space;
use redarm::model::joint_space::{random_configuration, rng};
use redarm::spec::load_robot;
use redarm::spec::scene::SceneDesc;
use redarm::task::Goal;

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn eval_resolution(c: &mut Criterion) {
    let robot = load_robot(&repo("designs/planar-3r.yaml"), None).unwrap();
    let scene = redarm::spec::scene::scene(
        &[SceneDesc::read(&repo("obstacles/wall.yaml")).unwrap()],
        robot.space,
    )
    .unwrap();
    let mut g = c.benchmark_group("eval_planar3r_wall");
    g.sample_size(10);
    for res in [32usize, 64, 128] {
        for threads in [1usize, 2] {
            let opts = EvalOptions {
                resolution: res,
                threads: Some(threads),
                ..EvalOptions::default()
            };
            g.bench_with_input(
                BenchmarkId::new(format!("threads{threads}"), res),
                &opts,
                |b, o| b.iter(|| fom::evaluate(&robot, &scene, o, &|_, _| {}).unwrap()),
            );
        }
    }
    g.finish();
}

fn ik_panda(c: &mut Criterion) {
    let robot = load_robot(
        &repo("tests/data/robots/panda.urdf"),
        Some("panda_hand_tcp"),
    )
    .unwrap();
    let mut rng = rng(7);
    let mut q = vec![0.0; robot.dof()];
    let goals: Vec<Goal> = (0..64)
        .map(|_| {
            random_configuration(&robot, &mut rng, &mut q);
            let t = tool_pose(&robot.chain, &q);
            Goal::pose(Space::Spatial, t.pos, t.rot)
        })
        .collect();
    let mut s = IkScratch::new(&robot, &goals[0]);
    let opts = IkOptions {
        starts: 40,
        ..IkOptions::default()
    };
    let mut k = 0;
    c.bench_function("ik_panda_pose", |b| {
        b.iter(|| {
            k = (k + 1) % goals.len();
            ik::solve_first(&robot, &goals[k], &[&robot.home], &opts, &mut rng, &mut s)
        })
    });
}

criterion_group!(benches, eval_resolution, ik_panda);
criterion_main!(benches);
