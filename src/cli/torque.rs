//! `redarm torque DESIGN --path FILE --method upi|iwpi|uns|wns|global|qp`: the joint
//! torques of a motion along a task path under a torque-oriented redundancy resolution,
//! with instability detection ([`crate::torque`]); `--sweep` compares the methods over
//! moves of increasing length ([`crate::torque::sweep`]); SVG torque histories.

use std::process::ExitCode;

use super::args::{self, Numbers, numbers};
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
    #[arg(long, value_name = "M", value_delimiter = ',', value_parser = args::parsed::<TorqueMethod>, required_unless_present = "sweep")]
    pub method: Vec<TorqueMethod>,
    /// Feedback gain on the task position error, 1/s^2.
    #[arg(long, default_value_t = 100.0, value_name = "K", value_parser = args::within("[0, 1e6]", |v| (0.0..=1e6).contains(&v)))]
    pub kp: f64,
    /// Feedback gain on the task velocity error, 1/s.
    #[arg(long, default_value_t = 20.0, value_name = "K", value_parser = args::within("[0, 1e6]", |v| (0.0..=1e6).contains(&v)))]
    pub kv: f64,
    /// global: the arm must also come to rest at the end (qdot(T) = 0).
    #[arg(long)]
    pub come_to_rest: bool,
    /// global: intervals of the direct transcription that starts and checks the shooting.
    #[arg(long, default_value_t = 40, value_name = "N", value_parser = clap::value_parser!(u32).range(4..=10_000))]
    pub nodes: u32,
    /// qp: the control step, s.
    #[arg(long, default_value_t = 1e-3, value_name = "DT", value_parser = args::within("(0, 1] s", |v| v > 0.0 && v <= 1.0))]
    pub control_step: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-9, value_name = "TOL", value_parser = args::within("(0, 0.01)", |v| v > 0.0 && v < 0.01))]
    pub rtol: f64,
    /// Move lengths L1,L2,... (m): straight moves from the start toward the path's end
    /// point, each with the path's timing law and duration; prints the table across
    /// methods and lengths.
    #[arg(long, value_name = "LENGTHS", value_parser = numbers)]
    pub sweep: Option<Numbers>,
}

fn methods(a: &TorqueArgs) -> Result<Vec<TorqueMethod>, CliError> {
    TorqueMethod::selection(&a.method, a.sweep.is_some())
        .ok_or_else(|| CliError::Usage("--method: give one method, or several with --sweep".into()))
}

fn options(a: &TorqueArgs) -> TorqueOptions {
    TorqueOptions {
        kp: a.kp,
        kv: a.kv,
        rtol: a.rtol,
        come_to_rest: a.come_to_rest,
        nodes: a.nodes as usize,
        control_step: a.control_step,
        ..TorqueOptions::default()
    }
}

pub fn run(a: &TorqueArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let methods = methods(a)?;
    let opts = options(a);
    let qdot0 = vec![0.0; robot.dof()];
    if let Some(lengths) = &a.sweep {
        if a.path.html.is_some() {
            return Err(CliError::Usage(
                "--html: a sweep has no one motion to show; leave out --sweep or --html".into(),
            ));
        }
        return sweep(a, &robot, &path, &q0, &lengths.0, &methods, &opts);
    }
    let method = methods[0];
    let started = std::time::Instant::now();
    let opts = TorqueOptions { method, ..opts };
    let r = crate::torque::solve(&robot, &path, &q0, &qdot0, &opts).map_err(|e| {
        let flag = matches!(e, TorqueError::TooManySteps { .. }).then_some("--control-step: ");
        CliError::Usage(format!("{}{e}", flag.unwrap_or_default()))
    })?;
    let (name, secs) = (method.name(), started.elapsed().as_secs_f64());
    eprintln!("torque: {name} along {} in {secs:.3} s", path.name);
    let report = TorqueReport::new(&robot, &path.name, &r).with_clearance(&robot, &scene, &r);
    if let Some(file) = &a.path.html {
        let view = crate::report::motion3d::of_torque(&robot, &scene, &path, &r);
        let figures = [
            ("integral of |tau|^2 dt", r.int_tau2, "N^2 m^2 s"),
            ("peak |tau|", r.peak_tau, "N m or N"),
            ("max tracking error", r.max_tracking_error, "m"),
            ("integral of |qdot|^2 dt", r.int_qdot2, "rad^2/s"),
        ];
        let title = format!("{} along {} ({name})", robot.name, path.name);
        output::write_motion_page(
            file,
            &title,
            &format!("torque: {}, {} samples", r.status.name(), r.t.len()),
            &view,
            &figures,
        )?;
    }
    output::emit(&report, a.path.json, a.path.svg.as_deref(), || {
        crate::report::motion::torque_plots(&robot, &path.name, &[&r])
    })?;
    Ok(output::status(r.status == TorqueStatus::Ok))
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
    .map_err(|e| CliError::Usage(format!("--sweep: {e}")))?;
    let report = SweepReport::new(robot, &path.name, path.duration, &rows);
    output::emit(&report, a.path.json, a.path.svg.as_deref(), || {
        crate::report::motion::sweep_plot(robot, &rows, methods)
    })?;
    Ok(ExitCode::SUCCESS)
}
