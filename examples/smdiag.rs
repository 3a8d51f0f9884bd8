use nalgebra::Vector3;
use redarm::kinematics::ik::Goal;
use redarm::model::load_robot;
use redarm::selfmotion::{self, SearchOptions, SearchScratch, SelfMotion};
fn main() {
    let a: Vec<f64> = std::env::args().skip(2).map(|v| v.parse().unwrap()).collect();
    let robot = load_robot(std::path::Path::new(&std::env::args().nth(1).unwrap()), None).unwrap();
    let x = Vector3::new(a[0], a[1], a.get(2).copied().unwrap_or(0.0));
    let goal = Goal::for_task(&robot, x, None);
    let mut s = SearchScratch::new(&robot, &goal);
    let t = std::time::Instant::now();
    let mut so = redarm::fom::EvalOptions::default().search; if let Ok(v) = std::env::var("MAXSTEP") { so.trace.max_step = v.parse().unwrap(); } let _ = SearchOptions::default();
    let sm = selfmotion::find_components(&robot, &goal, &[&robot.home], &so, &mut s);
    println!("{:?}", t.elapsed());
    if let SelfMotion::Curves(c) = sm {
        for c in c { check(&robot, &goal, &c); println!("len {} pts {} ends {:?} first {:?} last {:?}", c.length, c.points.len(), c.ends, c.points[0].q, c.points.last().unwrap().q); }
    }
}
#[allow(dead_code)]
fn check(robot: &redarm::model::Robot, goal: &Goal, c: &selfmotion::Trace) {
    for (i, p) in c.points.iter().enumerate() {
        let t = redarm::kinematics::tool_pose(&robot.chain, &p.q);
        let e = (t.rot - goal.rotation).norm() + (t.pos - goal.position).norm();
        if e > 1e-9 { println!("point {i} of {}: err {e:e}", c.points.len()); }
    }
}
