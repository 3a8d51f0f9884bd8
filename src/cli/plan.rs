//! `redarm plan DESIGN --path FILE --bvp initial|natural|two-point|periodic`: the
//! velocity-optimal joint motions along a task path ([`crate::plan::solve`]), every
//! shooting solution with its cost, against the pseudo-inverse and a direct
//! transcription; SVG plots.

use std::process::ExitCode;

use super::args::numbers;
use super::track::{PathArgs, setup};
use super::{CliError, output};
use crate::plan::{Bvp, End, Formulation, PlanOptions};
use crate::report::PlanReport;

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub path: PathArgs,
    /// initial | natural | two-point | periodic.
    #[arg(long, value_name = "BVP")]
    pub bvp: String,
    /// two-point: the end configuration q1,q2,... (rad, m); default where pinv ends.
    #[arg(long, allow_hyphen_values = true, value_name = "Q")]
    pub end: Option<String>,
    /// initial: the initial null-space velocity (rad/s, r values).
    #[arg(
        long,
        allow_hyphen_values = true,
        default_value = "0",
        value_name = "A"
    )]
    pub alpha0: String,
    /// direct | nullspace-velocity | reduced: the form of the optimality condition.
    #[arg(long, default_value = "direct", value_name = "F")]
    pub formulation: String,
    /// Shooting samples per self-motion component (or over alpha0).
    #[arg(long, default_value_t = 32, value_name = "N")]
    pub scan: usize,
    /// Nodes of the direct transcription that checks the optimum (0: skip it).
    #[arg(long, default_value_t = 80, value_name = "N")]
    pub nodes: usize,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-10, value_name = "TOL")]
    pub rtol: f64,
}

fn options(a: &PlanArgs) -> Result<PlanOptions, CliError> {
    let formulation = Formulation::parse(&a.formulation).ok_or_else(|| {
        CliError::Usage(format!(
            "--formulation {}: expected direct, nullspace-velocity or reduced",
            a.formulation
        ))
    })?;
    let bvp = match a.bvp.as_str() {
        "initial" => Bvp::Initial {
            alpha0: numbers("--alpha0", &a.alpha0)?,
        },
        "natural" => Bvp::Natural,
        "periodic" => Bvp::Periodic,
        "two-point" => Bvp::TwoPoint {
            end: match &a.end {
                Some(e) => End::At(numbers("--end", e)?),
                None => End::WherePinvEnds,
            },
        },
        other => {
            return Err(CliError::Usage(format!(
                "--bvp {other}: expected initial, natural, two-point or periodic"
            )));
        }
    };
    if !(a.rtol > 0.0 && a.rtol < 1e-2) {
        return Err(CliError::Usage(format!(
            "--rtol {}: expected a tolerance in (0, 0.01)",
            a.rtol
        )));
    }
    Ok(PlanOptions {
        bvp,
        formulation,
        scan: a.scan.clamp(4, 100_000),
        transcription_nodes: a.nodes.min(100_000),
        rtol: a.rtol,
        ..PlanOptions::default()
    })
}

pub fn run(a: &PlanArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let opts = options(a)?;
    let started = std::time::Instant::now();
    let p = crate::plan::solve(&robot, &path, &q0, &opts)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    eprintln!(
        "plan: {} initial value problems in {:.3} s",
        p.evaluations,
        started.elapsed().as_secs_f64()
    );
    let r = PlanReport::new(&robot, &path.name, &p, opts.formulation);
    if a.path.json {
        output::print_json(&r)?;
    } else {
        summary(&r);
    }
    if let Some(dir) = &a.path.svg {
        let plots = crate::report::motion::plan_plots(&robot, &scene, &path.name, &p)?;
        output::write_files(dir, &plots)?;
    }
    Ok(if p.solutions.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

fn summary(r: &PlanReport) {
    let n = r.solutions.len();
    println!(
        "{} along {}: {} boundary value problem, {n} solution{} ({} formulation)",
        r.design,
        r.path,
        r.bvp,
        if n == 1 { "" } else { "s" },
        r.formulation
    );
    for (k, s) in r.solutions.iter().enumerate() {
        let q: Vec<String> = s.q_start.iter().map(|v| format!("{v:.4}")).collect();
        println!(
            "  {}: cost {:.6} rad^2/s, start [{}] (rad, m), |qdot(T)| {:.3e} rad/s, tracking {:.1e} m",
            k + 1,
            s.cost,
            q.join(", "),
            s.qdot_end.iter().map(|x| x * x).sum::<f64>().sqrt(),
            s.max_tracking_error.position
        );
    }
    println!(
        "  pinv cost {:.6} rad^2/s{}",
        r.pinv_cost,
        if r.bvp == "periodic" {
            " per cycle (settled orbit)"
        } else {
            ""
        }
    );
    if let Some(c) = r.transcription_cost {
        println!("  direct transcription cost {c:.6} rad^2/s");
    }
}
