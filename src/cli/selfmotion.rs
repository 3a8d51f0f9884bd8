//! `redarm selfmotion`: the self-motion set at a task point, component by component.

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;

use super::args::DesignArg;
use super::{CliError, args, load, output};
use crate::kinematics::Data;
use crate::selfmotion::{self, SearchOptions, SearchScratch, SelfMotion, TracePoint, planar3r};
use crate::task::Goal;

#[derive(Debug, clap::Args)]
pub struct SelfMotionArgs {
    #[command(flatten)]
    pub design: DesignArg,
    /// Tool position X,Y (planar) or X,Y,Z (spatial), m.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y[,Z]")]
    pub point: String,
    /// Scene files (YAML) for the clearance along each component.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    /// Seed of the random starts and samples (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// SVG file for the self-motion plot.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

pub fn run(a: &SelfMotionArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let (_, scene) = super::eval::scene(&robot, &a.obstacles)?;
    let x = args::point(&robot, &a.point)?;
    if robot.redundancy() < 0 {
        return Err(CliError::Usage(format!(
            "the task prescribes {} coordinates but the arm has only {} joints",
            robot.task_dim(),
            robot.dof()
        )));
    }
    let goal = Goal::for_task(&robot, x, None);
    let mut opts = SearchOptions::default();
    opts.ik.seed = a.seed;
    opts.sample.seed = a.seed;
    let mut s = SearchScratch::new(&robot, &goal);
    let sm = selfmotion::find_components(&robot, &goal, &[&robot.home], &opts, &mut s);
    if sm.is_empty() {
        return Err(CliError::Usage(format!(
            "--point {}: unreachable: no configuration within the joint limits reaches it",
            a.point
        )));
    }
    let mut data = Data::new(&robot.chain);
    let horizon = robot.characteristic_length;
    let mut summarise = |points: &[TracePoint]| {
        let clear: Vec<f64> = points
            .iter()
            .map(|p| {
                data.forward(&robot.chain, &p.q);
                crate::collision::clearance(&robot, &scene, &data, horizon).value
            })
            .collect();
        let free = clear.iter().filter(|c| **c > 0.0).count();
        let smin = points
            .iter()
            .map(|p| p.sigma_min)
            .fold(f64::INFINITY, f64::min);
        let smax = points.iter().map(|p| p.sigma_min).fold(0.0, f64::max);
        json!({
            "points": points.len(),
            "sigma_min": {"min": smin, "max": smax},
            "clearance": if scene.is_empty() { serde_json::Value::Null } else { json!({
                "min": clear.iter().copied().fold(f64::INFINITY, f64::min),
                "max": clear.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            })},
            "free_fraction": free as f64 / points.len().max(1) as f64,
        })
    };
    let components: Vec<serde_json::Value> = match &sm {
        SelfMotion::Curves(c) => c
            .iter()
            .map(|c| {
                let mut d = summarise(&c.points);
                d["closed"] = json!(c.closed());
                d["ends"] = json!(c.ends.iter().map(|e| format!("{e:?}")).collect::<Vec<_>>());
                d["length"] = json!(c.length);
                d["singular_crossings"] = json!(c.singular_crossings(opts.trace.singular_eps));
                d["q"] = json!(c.points.iter().map(|p| p.q.clone()).collect::<Vec<_>>());
                d
            })
            .collect(),
        SelfMotion::Isolated(p) => p
            .iter()
            .map(|p| {
                let mut d = summarise(std::slice::from_ref(p));
                d["q"] = json!([p.q]);
                d
            })
            .collect(),
        // One entry per component counted: the random walk from its IK solution.
        SelfMotion::Sampled { walks, .. } => walks
            .iter()
            .map(|w| {
                let mut d = summarise(w);
                d["sampled"] = json!(true);
                d["walk_length"] = json!(w.last().map_or(0.0, |p| p.arc));
                d["q"] = json!(w.iter().map(|p| p.q.clone()).collect::<Vec<_>>());
                d
            })
            .collect(),
    };
    let closed_form = planar3r::lengths(&robot)
        .filter(|_| robot.task_dim() == 2)
        .map(|l| planar3r::component_count(l, (x - robot.chain.base_point()).norm()));
    let doc = json!({
        "design": robot.name,
        "point": x.as_slice(),
        "redundancy": robot.redundancy(),
        "components": sm.components(),
        "closed_form_components": closed_form,
        "self_motion": components,
    });
    if a.json {
        output::print_json(&doc)?;
    } else {
        println!(
            "{}: {} self-motion component{} at {:?} (r = {})",
            robot.name,
            sm.components(),
            if sm.components() == 1 { "" } else { "s" },
            x.as_slice(),
            robot.redundancy()
        );
        for (k, c) in components.iter().enumerate() {
            println!(
                "  {k}: {} points, closed {}, length {}, sigma_min {} .. {}, free fraction {:.3}, singular crossings {}",
                c["points"],
                c.get("closed").unwrap_or(&json!(false)),
                c.get("length").map_or("-".to_string(), |v| format!(
                    "{:.4}",
                    v.as_f64().unwrap_or(0.0)
                )),
                c["sigma_min"]["min"],
                c["sigma_min"]["max"],
                c["free_fraction"].as_f64().unwrap_or(0.0),
                c.get("singular_crossings").unwrap_or(&json!(0)),
            );
        }
        if let Some(k) = closed_form {
            println!("  closed form (planar 3R): {k} components");
        }
    }
    if let Some(path) = &a.svg {
        let title = format!("{}: self-motion at {:?}", robot.name, x.as_slice());
        let svg = crate::report::plot::self_motion(&robot, &scene, &sm, &title)?;
        output::write_atomic(path, svg.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
