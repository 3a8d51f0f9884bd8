//! `redarm eval`: the figures of merit of a design in obstacle scenes
//! ([`crate::fom::evaluate`]), as JSON or a table, with SVG workspace maps.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::DesignArg;
use super::progress::Progress;
use super::{CliError, args, load, output};
use crate::collision::Scene;
use crate::fom::{self, EvalOptions};
use crate::model::Robot;
use crate::report::{EvalReport, SceneRef};
use crate::spec::scene::SceneDesc;
use crate::spec::tolerance::ToleranceSetting;

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub design: DesignArg,
    /// Scene files (YAML); obstacle names must be unique across them.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    #[command(flatten)]
    pub accuracy: AccuracyArgs,
    /// Threshold on sigma_min of singular_interior (unit-free).
    #[arg(long, default_value_t = crate::fom::DEFAULT_EPS, value_name = "E")]
    pub eps: f64,
    /// Seed of the random IK starts (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads, 1 to 1024 (default: one per core); results do not depend on it.
    #[arg(long, value_name = "T", value_parser = super::args::thread_count)]
    pub threads: Option<usize>,
    /// Refuse grids needing more memory than this (e.g. 512M, 4G; default: what is
    /// available).
    #[arg(long, value_name = "BYTES")]
    pub max_memory: Option<String>,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Directory for the SVG workspace maps.
    #[arg(long, value_name = "DIR")]
    pub svg: Option<PathBuf>,
}

/// How finely to evaluate: the coarsest lattice, the tolerance to refine to, the budget.
#[derive(Debug, Clone, clap::Args)]
pub struct AccuracyArgs {
    /// Nodes per axis of the coarsest level (default 33 for planar arms, 25 for spatial
    /// ones; at least 5; raised to the next 4k + 1).
    #[arg(long, value_name = "N")]
    pub resolution: Option<usize>,
    /// Refine (doubling the nodes per axis) until every error estimate is within this:
    /// `0.01` in the figure's unit (m^2, m^3, m), `1%` of W0 (of the reach for depths),
    /// or `none` to evaluate at --resolution only [default: 0.2%].
    #[arg(long, value_name = "TOL")]
    pub tolerance: Option<ToleranceSetting>,
    /// Never refine beyond this many nodes.
    #[arg(long, value_name = "N", default_value_t = fom::DEFAULT_MAX_NODES)]
    pub max_nodes: usize,
    /// Random IK starts per lattice node, after the warm starts from its neighbours and
    /// the home configuration (arms with a closed form need none) [default: 3].
    #[arg(long, value_name = "N")]
    pub starts: Option<usize>,
}

impl AccuracyArgs {
    /// Apply to `opts` for `robot`, with `tolerance` the default.
    pub fn apply(&self, opts: &mut EvalOptions, robot: &Robot, tolerance: Option<fom::Tolerance>) {
        opts.resolution = self
            .resolution
            .unwrap_or_else(|| fom::default_resolution(robot.space));
        opts.tolerance = self.tolerance.map_or(tolerance, |t| t.0);
        opts.max_nodes = self.max_nodes;
        if let Some(n) = self.starts {
            opts.search.ik.starts = n;
        }
    }
}

/// Read the scene files and build the collision scene for `robot`, warning (with where
/// it is written) of every obstacle out of the arm's reach.
pub(super) fn scene(robot: &Robot, files: &[PathBuf]) -> Result<(Vec<SceneDesc>, Scene), CliError> {
    let (descs, scene, warnings) = crate::spec::scene::read_for(robot, files)?;
    warnings.iter().for_each(|w| eprintln!("{w}"));
    Ok((descs, scene))
}

fn options(a: &EvalArgs, robot: &Robot) -> Result<EvalOptions, CliError> {
    let mut opts = EvalOptions {
        eps: a.eps,
        seed: a.seed,
        threads: a.threads,
        memory_limit: match a.max_memory.as_deref() {
            Some(m) => args::bytes(m)?,
            None => fom::available_memory(),
        },
        ..EvalOptions::default()
    };
    opts.search.ik.seed = a.seed;
    a.accuracy
        .apply(&mut opts, robot, Some(fom::default_tolerance(robot.space)));
    let nodes = fom::Grid::nested_resolution(opts.resolution);
    if nodes != opts.resolution {
        eprintln!(
            "note: --resolution {} taken as {nodes} nodes per axis (a lattice of 4k + 1 nodes, so that the error estimate's sub-lattices of every other and every fourth node span it)",
            opts.resolution
        );
    }
    Ok(opts)
}

pub fn run(a: &EvalArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let (descs, scene) = scene(&robot, &a.obstacles)?;
    let opts = options(a, &robot)?;
    let progress = Progress::new("eval", 1);
    let started = std::time::Instant::now();
    let e = fom::evaluate(&robot, &scene, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    eprintln!(
        "eval: {} nodes per axis ({}), {} self-motion searches in {:.2} s",
        e.levels
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" -> "),
        match (opts.tolerance, e.converged) {
            (None, _) => "no refinement".to_string(),
            (Some(t), true) => format!("every error within {t}"),
            (Some(t), false) => format!(
                "NOT every error within {t}: the next level would pass --max-nodes {}",
                opts.max_nodes
            ),
        },
        e.searches,
        started.elapsed().as_secs_f64()
    );
    output::print(
        &EvalReport::new(&robot, SceneRef::of(&descs), &opts, &e),
        a.json,
    )?;
    if let Some(dir) = &a.svg {
        let arms = e.drawn_postures(&robot, &scene, &opts);
        let maps = crate::report::plot::workspace_maps(&robot, &scene, &e, &arms, &robot.name)?;
        output::write_files(dir, &maps)?;
    }
    Ok(ExitCode::SUCCESS)
}
