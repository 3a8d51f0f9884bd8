use redarm::kinematics::ik::{self, Goal, IkOptions, IkScratch, IkStatus};
use redarm::kinematics::tool_pose;
use redarm::model::{Space, load_robot};
fn main() {
    let robot = load_robot(std::path::Path::new("tests/data/robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
    let mut rng = ik::rng(7);
    let mut s = IkScratch::new(&robot);
    let starts: usize = std::env::args().nth(1).map_or(16, |a| a.parse().unwrap());
    let iters: usize = std::env::args().nth(2).map_or(100, |a| a.parse().unwrap());
    let opts = IkOptions { starts, max_iterations: iters, ..IkOptions::default() };
    let mut q = vec![0.0; robot.dof()];
    let (mut ok, mut st, mut mi) = (0, 0, 0);
    let mut times = vec![];
    let mut single = [0usize;3];
    for _ in 0..1000 {
        ik::random_configuration(&robot, &mut rng, &mut q);
        let target = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(Space::Spatial, target.pos, target.rot);
        let one = ik::solve(&robot, &goal, &robot.home, &opts, &mut s);
        match one.status { IkStatus::Converged => single[0]+=1, IkStatus::Stalled => single[1]+=1, IkStatus::MaxIterations => single[2]+=1 }
        let t = std::time::Instant::now();
        let sol = ik::solve_first(&robot, &goal, &[&robot.home], &opts, &mut rng, &mut s);
        times.push(t.elapsed().as_secs_f64());
        match sol.status { IkStatus::Converged => ok += 1, IkStatus::Stalled => st += 1, IkStatus::MaxIterations => mi += 1 }
    }
    times.sort_by(f64::total_cmp);
    println!("ok {ok} stalled {st} maxit {mi}; single-start {single:?}; median {:.1} us p90 {:.1} us", times[500]*1e6, times[900]*1e6);
}
#[allow(dead_code)]
fn unused() {}
