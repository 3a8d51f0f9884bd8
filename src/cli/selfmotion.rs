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
    /// Tool position X,Y (planar) or X,Y,Z (spatial), m; the task's orientation (fixed,
    /// or the home one for a full-pose task) applies.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y[,Z]")]
    pub point: Option<String>,
    /// Tool pose X,Y,ANGLE (planar) or X,Y,Z,ROLL,PITCH,YAW (spatial), m and rad.
    #[arg(long, allow_hyphen_values = true, value_name = "POSE")]
    pub pose: Option<String>,
    /// Scene files (YAML) for the clearance along each component.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    #[command(flatten)]
    pub search: args::StartsArgs,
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
    let (goal, flag) = match (a.point.as_deref(), a.pose.as_deref()) {
        (Some(p), None) => (
            Goal::for_task(&robot, args::point(&robot, p)?, None),
            format!("--point {p}"),
        ),
        (None, Some(p)) => {
            let (x, r) = args::pose(&robot, p)?;
            (Goal::pose(robot.space, x, r), format!("--pose {p}"))
        }
        _ => {
            return Err(CliError::Usage(
                "give exactly one of --point or --pose".into(),
            ));
        }
    };
    let x = goal.position;
    let redundancy = robot.dof() as isize - goal.dim() as isize;
    if redundancy < 0 {
        return Err(CliError::Usage(format!(
            "{flag}: the goal prescribes {} coordinates but the arm has only {} joints",
            goal.dim(),
            robot.dof()
        )));
    }
    let opts = SearchOptions {
        ik: a.search.ik_options(),
        complete: true,
        sample: selfmotion::SampleOptions {
            seed: a.search.seed,
            ..Default::default()
        },
        ..SearchOptions::default()
    };
    let mut s = SearchScratch::new(&robot, &goal);
    let (sm, report) = selfmotion::search(&robot, &goal, &[&robot.home], &opts, &mut s);
    if sm.is_empty() {
        return Err(CliError::Usage(format!(
            "{flag}: unreachable: no configuration within the joint limits reaches it"
        )));
    }
    let mut data = Data::new(&robot.chain);
    let horizon = robot.characteristic_length;
    let mut summarise = |points: &[TracePoint]| {
        let clearances: Vec<crate::collision::Clearance> = points
            .iter()
            .map(|p| {
                data.forward(&robot.chain, &p.q);
                crate::collision::clearance(&robot, &scene, &data, horizon)
            })
            .collect();
        // Free as the figures of merit count it: clearance above the contact tolerance.
        let free = clearances.iter().filter(|c| c.is_free()).count();
        let clear: Vec<f64> = clearances.iter().map(|c| c.value).collect();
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
        // One entry per component counted: the random walk from its IK solution, then
        // the later starts' solutions that landed on it (as the figures of merit see it).
        SelfMotion::Sampled { walks, joined, .. } => walks
            .iter()
            .zip(joined)
            .map(|(w, j)| {
                let samples: Vec<TracePoint> = w.iter().chain(j).cloned().collect();
                let mut d = summarise(&samples);
                d["sampled"] = json!(true);
                d["walk_length"] = json!(w.last().map_or(0.0, |p| p.arc));
                d["joined"] = json!(j.len());
                d["q"] = json!(samples.iter().map(|p| p.q.clone()).collect::<Vec<_>>());
                d
            })
            .collect(),
    };
    let closed_form = planar3r::lengths(&robot)
        .filter(|_| goal.dim() == 2)
        .map(|l| planar3r::component_count(l, (x - robot.chain.base_point()).norm()));
    let doc = json!({
        "design": robot.name,
        "point": x.as_slice(),
        "redundancy": redundancy,
        "components": sm.components(),
        "search": args::search_json(&report),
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
            redundancy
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
        println!("{}", args::search_line(&report));
    }
    if let Some(path) = &a.svg {
        let title = format!("{}: self-motion at {:?}", robot.name, x.as_slice());
        let svg = crate::report::plot::self_motion(&robot, &scene, &sm, &title)?;
        output::write_atomic(path, svg.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
