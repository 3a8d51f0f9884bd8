//! `redarm torque DESIGN --path FILE --method upi|iwpi|uns|wns|global|qp`: the joint
//! torques of a motion along a task path under a torque-oriented redundancy resolution,
//! with instability detection ([`crate::torque`]); `--sweep` compares the methods over
//! moves of increasing length ([`crate::torque::sweep`]); SVG torque histories.

use std::process::ExitCode;

use super::args::numbers;
use super::track::{PathArgs, setup};
use super::{CliError, output};
use crate::model::Robot;
use crate::report::{SweepReport, TorqueReport};
use crate::task::path::TaskPath;
use crate::torque::{TorqueError, TorqueMethod, TorqueOptions, TorqueStatus};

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

fn methods(a: &TorqueArgs) -> Result<Vec<TorqueMethod>, CliError> {
    let all = || TorqueMethod::ALL.map(|m| m.name()).join(", ");
    let Some(text) = &a.method else {
        if a.sweep.is_some() {
            return Ok(TorqueMethod::ALL.to_vec());
        }
        return Err(CliError::Usage(format!(
            "--method is required (one of {}) unless --sweep is given",
            all()
        )));
    };
    let mut out = Vec::new();
    for t in text.split(',') {
        let m = TorqueMethod::parse(t.trim()).ok_or_else(|| {
            CliError::Usage(format!("--method {text}: `{t}` is not one of {}", all()))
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

/// The library's error, with the flag that would mend it.
fn usage(e: TorqueError, a: &TorqueArgs) -> CliError {
    match e {
        TorqueError::TooManySteps { .. } => {
            CliError::Usage(format!("--control-step {}: {e}", a.control_step))
        }
        other => CliError::Usage(other.to_string()),
    }
}

pub fn run(a: &TorqueArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, _scene) = setup(&a.path)?;
    let methods = methods(a)?;
    let opts = options(a)?;
    let qdot0 = vec![0.0; robot.dof()];
    if let Some(text) = &a.sweep {
        let lengths = numbers("--sweep", text)?;
        return sweep(a, &robot, &path, &q0, &lengths, &methods, &opts);
    }
    let method = methods[0];
    let started = std::time::Instant::now();
    let opts = TorqueOptions { method, ..opts };
    let r = crate::torque::solve(&robot, &path, &q0, &qdot0, &opts).map_err(|e| usage(e, a))?;
    eprintln!(
        "torque: {} along {} in {:.3} s",
        method.name(),
        path.name,
        started.elapsed().as_secs_f64()
    );
    let report = TorqueReport::new(&robot, &path.name, &r);
    if a.path.json {
        output::print_json(&report)?;
    } else {
        summary(&report);
    }
    if let Some(dir) = &a.path.svg {
        let plots = crate::report::motion::torque_plots(&robot, &path.name, &[&r])?;
        output::write_files(dir, &plots)?;
    }
    Ok(if r.status == TorqueStatus::Ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn summary(r: &TorqueReport) {
    println!(
        "{} along {}: {} -> {}{}",
        r.design,
        r.path,
        r.method,
        r.status,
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
        println!("  {} at t = {:.4} s ({})", e.kind, e.t, e.detail);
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
        for s in &g.starts {
            println!(
                "    start from {}: {:.6e} ({})",
                s.method, s.int_tau2, s.status
            );
        }
    }
}

fn sweep(
    a: &TorqueArgs,
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    lengths: &[f64],
    methods: &[TorqueMethod],
    opts: &TorqueOptions,
) -> Result<ExitCode, CliError> {
    let started = std::time::Instant::now();
    let qdot0 = vec![0.0; robot.dof()];
    let rows = crate::torque::sweep(robot, path, q0, &qdot0, lengths, methods, opts, &|l| {
        eprintln!(
            "torque: {l} m done ({:.1} s)",
            started.elapsed().as_secs_f64()
        )
    })
    .map_err(|e| CliError::Usage(format!("--sweep {}: {e}", a.sweep.as_deref().unwrap_or(""))))?;
    let report = SweepReport::new(robot, &path.name, &rows);
    if a.path.json {
        output::print_json(&report)?;
    } else {
        println!(
            "{} from its start toward the end of {} ({} s moves)",
            robot.name, path.name, path.duration
        );
        println!(
            "{:>8} {:>7} {:>9} {:>14} {:>10} {:>12} {:>11}",
            "L (m)", "method", "status", "int tau^2", "peak/lim", "|qdot(T)|", "unstable at"
        );
        for row in &rows {
            let (l, m) = (row.length, row.method.name());
            match &row.result {
                Ok(r) => println!(
                    "{l:>8.3} {m:>7} {:>9} {:>14.6e} {:>10.3} {:>12.4e} {:>11}",
                    r.status.name(),
                    r.int_tau2,
                    r.peak_tau_ratio,
                    r.final_qdot,
                    r.unstable_at
                        .map(|t| format!("{t:.4} s"))
                        .unwrap_or_else(|| "-".into())
                ),
                Err(e) => println!("{l:>8.3} {m:>7} failed: {e}"),
            }
        }
        println!("(int tau^2 in N^2 m^2 s, peak |tau_i| / effort limit, |qdot(T)| in rad/s)");
    }
    if let Some(dir) = &a.path.svg {
        output::write_files(
            dir,
            &crate::report::motion::sweep_plot(robot, &rows, methods)?,
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
