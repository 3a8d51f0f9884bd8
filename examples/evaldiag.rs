use redarm::collision::Scene;
use redarm::fom::{self, EvalOptions};
use redarm::model::load_robot;
use redarm::spec::scene::SceneDesc;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let robot = load_robot(std::path::Path::new(&args[1]), None).unwrap();
    let res: usize = args[2].parse().unwrap();
    let threads: usize = args[3].parse().unwrap();
    let scenes: Vec<SceneDesc> = args[4..].iter().map(|p| SceneDesc::read(std::path::Path::new(p)).unwrap()).collect();
    let scene = Scene::new(&scenes, robot.space).unwrap();
    let mut opts = EvalOptions { resolution: res, threads: Some(threads), ..EvalOptions::default() };
    if let Ok(v) = std::env::var("MAXSTEP") { opts.search.trace.max_step = v.parse().unwrap(); }
    if let Ok(v) = std::env::var("STARTS") { opts.search.ik.starts = v.parse().unwrap(); }
    if let Ok(v) = std::env::var("TOL") { opts.search.trace.tolerance = v.parse().unwrap(); }
    let t = std::time::Instant::now();
    let e = fom::evaluate(&robot, &scene, &opts, &|_, _| {}).unwrap();
    println!("{:.3} s", t.elapsed().as_secs_f64());
    println!("{}", serde_json::to_string_pretty(&e.figures).unwrap());
}
