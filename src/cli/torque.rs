//! `redarm torque DESIGN --path FILE --method upi|iwpi|uns|wns|global|qp`: the joint
//! torques of a motion along a task path under a torque-oriented redundancy resolution,
//! with instability detection; `--sweep` compares the methods over moves of increasing
//! length; SVG torque histories.

use std::process::ExitCode;

use nalgebra::Vector3;
use serde_json::json;

use super::args::numbers;
use super::track::{PathArgs, setup};
use super::{CliError, output};
use crate::kinematics::tool_pose;
use crate::model::Robot;
use crate::spec::path::{EndDesc, PathDesc, SegmentDesc};
use crate::task::path::TaskPath;
use crate::torque::{Method, Status, TorqueOptions, TorqueResult, run as run_method};

#[derive(Debug, clap::Args)]
pub struct TorqueArgs {
    #[command(flatten)]
    pub path: PathArgs,
    /// upi | iwpi | uns | wns | global | qp, or a comma-separated list (default with
    /// --sweep: all of them).
    #[arg(long, value_name = "M")]
    pub method: Option<String>,
    /// Feedback gain on the task position error, 1/s^2.
    #[arg(long, default_value_t = 100.0, value_name = "K")]
    pub kp: f64,
    /// Feedback gain on the task velocity error, 1/s.
    #[arg(long, default_value_t = 20.0, value_name = "K")]
    pub kv: f64,
    /// global: the arm must also come to rest at the end (qdot(T) = 0).
    #[arg(long)]
    pub come_to_rest: bool,
    /// global: intervals of the direct transcription that starts and checks the shooting.
    #[arg(long, default_value_t = 40, value_name = "N")]
    pub nodes: usize,
    /// qp: the control step, s.
    #[arg(long, default_value_t = 1e-3, value_name = "DT")]
    pub control_step: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-9, value_name = "TOL")]
    pub rtol: f64,
    /// Move lengths L1,L2,... (m): straight moves from the start toward the path's end
    /// point, each with the path's timing law and duration; prints the table across
    /// methods and lengths.
    #[arg(long, value_name = "LENGTHS")]
    pub sweep: Option<String>,
}

fn methods(a: &TorqueArgs) -> Result<Vec<Method>, CliError> {
    let Some(text) = &a.method else {
        if a.sweep.is_some() {
            return Ok(Method::ALL.to_vec());
        }
        return Err(CliError::Usage(format!(
            "--method is required (one of {}) unless --sweep is given",
            Method::ALL.map(|m| m.name()).join(", ")
        )));
    };
    let mut out = Vec::new();
    for t in text.split(',') {
        let m = Method::parse(t.trim()).ok_or_else(|| {
            CliError::Usage(format!(
                "--method {text}: `{t}` is not one of {}",
                Method::ALL.map(|m| m.name()).join(", ")
            ))
        })?;
        if !out.contains(&m) {
            out.push(m);
        }
    }
    if out.len() > 1 && a.sweep.is_none() {
        return Err(CliError::Usage(format!(
            "--method {text}: give one method, or several with --sweep"
        )));
    }
    Ok(out)
}

fn options(a: &TorqueArgs) -> Result<TorqueOptions, CliError> {
    let gain = |v: f64, flag: &str| {
        if (0.0..=1e6).contains(&v) {
            Ok(v)
        } else {
            Err(CliError::Usage(format!(
                "{flag} {v}: expected a gain in [0, 1e6]"
            )))
        }
    };
    if !(a.rtol > 0.0 && a.rtol < 1e-2) {
        return Err(CliError::Usage(format!(
            "--rtol {}: expected a tolerance in (0, 0.01)",
            a.rtol
        )));
    }
    if !(a.control_step > 0.0 && a.control_step <= 1.0) {
        return Err(CliError::Usage(format!(
            "--control-step {}: expected a step in (0, 1] s",
            a.control_step
        )));
    }
    if !(4..=10_000).contains(&a.nodes) {
        return Err(CliError::Usage(format!(
            "--nodes {}: expected 4 to 10000 intervals",
            a.nodes
        )));
    }
    Ok(TorqueOptions {
        kp: gain(a.kp, "--kp")?,
        kv: gain(a.kv, "--kv")?,
        rtol: a.rtol,
        come_to_rest: a.come_to_rest,
        nodes: a.nodes,
        control_step: a.control_step,
        ..TorqueOptions::default()
    })
}

/// A straight move of `length` from the start's tool point toward the path's end,
/// keeping the path's timing and orientation.
fn line_of_length(
    robot: &Robot,
    desc: &PathDesc,
    path: &TaskPath,
    q0: &[f64],
    length: f64,
) -> Result<TaskPath, CliError> {
    let start = tool_pose(&robot.chain, q0);
    let end = path.at(path.duration).position;
    let d: Vector3<f64> = end - start.pos;
    if !(d.norm() > 1e-9) {
        return Err(CliError::Usage(format!(
            "--sweep: path {} ends where it starts: no direction to sweep along",
            path.name
        )));
    }
    let to = start.pos + d * (length / d.norm());
    let mut desc = desc.clone();
    let location = desc.location.clone();
    let to: Vec<f64> = to.as_slice()[..desc.dim].to_vec();
    desc.segments = vec![(SegmentDesc::Line { to }, EndDesc::Keep, location)];
    desc.cycles = 1;
    desc.name = format!("{} (line of {length} m)", path.name);
    Ok(TaskPath::new(&desc, robot, &start)?)
}

pub fn run(a: &TorqueArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, _scene) = setup(&a.path)?;
    let methods = methods(a)?;
    let opts = options(a)?;
    if methods.contains(&Method::Qp) {
        super::args::check_steps(
            path.duration,
            path.cycles,
            opts.control_step,
            "--control-step",
        )?;
    }
    let qdot0 = vec![0.0; robot.dof()];
    if let Some(text) = &a.sweep {
        let lengths = numbers("--sweep", text)?;
        if lengths.is_empty() || lengths.len() > 1000 || lengths.iter().any(|&l| !(l > 0.0)) {
            return Err(CliError::Usage(format!(
                "--sweep {text}: expected 1 to 1000 lengths > 0 (m)"
            )));
        }
        return sweep(a, &robot, &path, &q0, &qdot0, &lengths, &methods, &opts);
    }
    let method = methods[0];
    let started = std::time::Instant::now();
    let r = run_method(
        &robot,
        &path,
        &q0,
        &qdot0,
        &TorqueOptions { method, ..opts },
    )
    .map_err(|e| CliError::Usage(e.to_string()))?;
    eprintln!(
        "torque: {} along {} in {:.3} s",
        method.name(),
        path.name,
        started.elapsed().as_secs_f64()
    );
    if a.path.json {
        output::print_json(&document(&robot, &path.name, &r))?;
    } else {
        summary(&robot, &path.name, &r);
    }
    if let Some(dir) = &a.path.svg {
        plots(dir, &robot, &path.name, &[&r])?;
    }
    Ok(if r.status == Status::Ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn number(v: f64) -> serde_json::Value {
    if v.is_finite() { json!(v) } else { json!(null) }
}

pub(super) fn document(robot: &Robot, path: &str, r: &TorqueResult) -> serde_json::Value {
    json!({
        "design": robot.name,
        "path": path,
        "method": r.method.name(),
        "status": r.status.name(),
        "message": r.message,
        "int_tau2": number(r.int_tau2),
        "int_tau2_unit": "N^2 m^2 s",
        "peak_tau": number(r.peak_tau),
        "peak_tau_ratio": number(r.peak_tau_ratio),
        "final_qdot": number(r.final_qdot),
        "final_qdot_unit": "rad/s",
        "unstable_at": r.unstable_at,
        "max_tracking_error": number(r.max_tracking_error),
        "max_tracking_error_unit": "m",
        "int_qdot2": number(r.int_qdot2),
        "events": r.events.iter().map(|e| json!({"kind": e.kind.name(), "t": e.t, "detail": e.detail})).collect::<Vec<_>>(),
        // Figures that do not exist (no residual when the shooting did not converge) are
        // left out rather than written as null.
        "global": r.global.as_ref().map(|g| {
            let mut o = serde_json::Map::new();
            for (k, v) in [
                ("transcription_cost", g.transcription_cost),
                ("phi_ddot0", g.phi_ddot0),
                ("phi_dddot0", g.phi_dddot0),
                ("residual", g.residual),
            ] {
                if v.is_finite() {
                    o.insert(k.into(), json!(v));
                }
            }
            o.insert("shooting_converged".into(), json!(g.shooting_converged));
            o.insert("segments".into(), json!(g.segments));
            o.insert(
                "starts".into(),
                g.starts
                    .iter()
                    .map(|(m, c, s)| {
                        let mut e = json!({"method": m.name(), "status": s});
                        if c.is_finite() {
                            e["int_tau2"] = json!(c);
                        }
                        e
                    })
                    .collect::<Vec<_>>()
                    .into(),
            );
            serde_json::Value::Object(o)
        }),
        "samples": r.t.len(),
    })
}

fn summary(robot: &Robot, path: &str, r: &TorqueResult) {
    println!(
        "{} along {}: {} -> {}{}",
        robot.name,
        path,
        r.method.name(),
        r.status.name(),
        r.message
            .as_ref()
            .map(|m| format!(" ({m})"))
            .unwrap_or_default()
    );
    println!("  integral of |tau|^2 dt  {:.6e} N^2 m^2 s", r.int_tau2);
    println!(
        "  peak |tau_i|            {:.4} N m ({:.3} of the effort limit)",
        r.peak_tau, r.peak_tau_ratio
    );
    println!("  |qdot| at the end       {:.4e} rad/s", r.final_qdot);
    println!("  max tracking error      {:.3e} m", r.max_tracking_error);
    match r.unstable_at {
        Some(t) => println!("  unstable from t = {t:.4} s"),
        None => println!("  stable throughout"),
    }
    for e in &r.events {
        println!("  {} at t = {:.4} s ({})", e.kind.name(), e.t, e.detail);
    }
    if let Some(g) = &r.global {
        println!(
            "  direct transcription {:.6e} N^2 m^2 s; shooting {} (phiddot(0) = {:.6}, phidddot(0) = {:.6}, end residual {:.1e})",
            g.transcription_cost,
            if g.shooting_converged {
                format!("converged on {} segment(s)", g.segments)
            } else {
                "did not converge".to_string()
            },
            g.phi_ddot0,
            g.phi_dddot0,
            g.residual
        );
        for (m, c, s) in &g.starts {
            println!("    start from {}: {c:.6e} ({s})", m.name());
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    a: &TorqueArgs,
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    qdot0: &[f64],
    lengths: &[f64],
    methods: &[Method],
    opts: &TorqueOptions,
) -> Result<ExitCode, CliError> {
    let desc = PathDesc::read(&a.path.path)?;
    let mut rows = Vec::new();
    let started = std::time::Instant::now();
    for &length in lengths {
        let p = line_of_length(robot, &desc, path, q0, length)?;
        for &m in methods {
            let r = run_method(
                robot,
                &p,
                q0,
                qdot0,
                &TorqueOptions {
                    method: m,
                    ..opts.clone()
                },
            );
            rows.push((length, m, r));
        }
        eprintln!(
            "torque: {length} m done ({:.1} s)",
            started.elapsed().as_secs_f64()
        );
    }
    if a.path.json {
        let doc = json!({
            "design": robot.name,
            "path": path.name,
            "rows": rows.iter().map(|(l, m, r)| {
                let mut v = match r {
                    Ok(r) => document(robot, &path.name, r),
                    Err(e) => json!({"method": m.name(), "status": "failed", "message": e.to_string()}),
                };
                v["length"] = json!(l);
                v
            }).collect::<Vec<_>>(),
        });
        output::print_json(&doc)?;
    } else {
        println!(
            "{} from its start toward the end of {} ({} s moves)",
            robot.name, path.name, path.duration
        );
        println!(
            "{:>8} {:>7} {:>9} {:>14} {:>10} {:>12} {:>11}",
            "L (m)", "method", "status", "int tau^2", "peak/lim", "|qdot(T)|", "unstable at"
        );
        for (l, m, r) in &rows {
            match r {
                Ok(r) => println!(
                    "{:>8.3} {:>7} {:>9} {:>14.6e} {:>10.3} {:>12.4e} {:>11}",
                    l,
                    m.name(),
                    r.status.name(),
                    r.int_tau2,
                    r.peak_tau_ratio,
                    r.final_qdot,
                    r.unstable_at
                        .map(|t| format!("{t:.4} s"))
                        .unwrap_or_else(|| "-".into())
                ),
                Err(e) => println!("{:>8.3} {:>7} failed: {e}", l, m.name()),
            }
        }
        println!("(int tau^2 in N^2 m^2 s, peak |tau_i| / effort limit, |qdot(T)| in rad/s)");
    }
    if let Some(dir) = &a.path.svg {
        use crate::report::motion;
        let series: Vec<(String, Vec<(f64, f64)>)> = methods
            .iter()
            .map(|m| {
                let pts = rows
                    .iter()
                    .filter(|(_, mm, _)| mm == m)
                    .filter_map(|(l, _, r)| match r {
                        Ok(r) if r.status == Status::Ok => Some((*l, r.int_tau2.log10())),
                        _ => None,
                    })
                    .collect();
                (m.name().to_string(), pts)
            })
            .collect();
        let svg = motion::lines(
            &format!(
                "{}: torque cost over move length (stable motions)",
                robot.name
            ),
            "move length (m)",
            "log10 integral of |tau|^2 dt (N^2 m^2 s)",
            &series,
        )?;
        let file = dir.join("sweep.svg");
        output::write_atomic(&file, svg.as_bytes())?;
        eprintln!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn plots(
    dir: &std::path::Path,
    robot: &Robot,
    path: &str,
    results: &[&TorqueResult],
) -> Result<(), CliError> {
    use crate::report::motion;
    let n = robot.dof();
    let mut files = Vec::new();
    for r in results {
        let title = format!("{} along {} ({})", robot.name, path, r.method.name());
        let joint = |i: usize, data: &[Vec<f64>]| -> Vec<(f64, f64)> {
            r.t.iter().zip(data).map(|(t, v)| (*t, v[i])).collect()
        };
        let names = |i: usize| robot.chain.joints()[i].name.clone();
        let tau: Vec<_> = (0..n).map(|i| (names(i), joint(i, &r.tau))).collect();
        let qdot: Vec<_> = (0..n).map(|i| (names(i), joint(i, &r.qdot))).collect();
        let m = r.method.name();
        files.push((
            format!("torque-{m}.svg"),
            motion::lines(
                &format!("{title}: joint torques"),
                "t (s)",
                "tau (N m or N)",
                &tau,
            )?,
        ));
        files.push((
            format!("speed-{m}.svg"),
            motion::lines(
                &format!("{title}: joint speeds"),
                "t (s)",
                "qdot (rad/s or m/s)",
                &qdot,
            )?,
        ));
    }
    for (name, svg) in files {
        let file = dir.join(name);
        output::write_atomic(&file, svg.as_bytes())?;
        eprintln!("wrote {}", file.display());
    }
    Ok(())
}
