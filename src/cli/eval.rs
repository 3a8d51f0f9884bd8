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
    #[command(flatten)]
    pub scenes: SceneArgs,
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
    #[arg(long, value_name = "BYTES", value_parser = args::parsed::<fom::ByteSize>)]
    pub max_memory: Option<fom::ByteSize>,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Directory for the SVG workspace maps.
    #[arg(long, value_name = "DIR")]
    pub svg: Option<PathBuf>,
    /// Write the arm at its home, the obstacles and (spatial designs) every set's
    /// boundary surface as binary glTF 2.0 (a .glb file; metres, z up).
    #[arg(long, value_name = "FILE")]
    pub gltf: Option<PathBuf>,
    /// Write an interactive 3D view (one self-contained HTML file that works offline):
    /// the arm, the obstacles and every set's surface from every other node of the
    /// finest lattice, with the figures.
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
    /// With --gltf or --html: the arm also at this configuration q1,q2,... (rad, m),
    /// beside its home (meshes `posture/<body>`).
    #[arg(long, allow_hyphen_values = true, value_name = "Q", value_parser = args::numbers)]
    pub posture: Option<args::Numbers>,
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
    /// The settings of a single evaluation in `space`, with these applied.
    pub fn options(&self, space: crate::model::Space) -> EvalOptions {
        let mut opts = EvalOptions::single(space);
        opts.resolution = self.resolution.unwrap_or(opts.resolution);
        opts.tolerance = self.tolerance.map_or(opts.tolerance, |t| t.0);
        opts.max_nodes = self.max_nodes;
        opts.search.ik.starts = self.starts.unwrap_or(opts.search.ik.starts);
        opts
    }
}

/// The obstacles a command works among.
#[derive(Debug, Clone, clap::Args)]
pub struct SceneArgs {
    /// Scene files (YAML) of obstacles, their names unique across the files.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
}

impl SceneArgs {
    /// The scene files read, and their collision scene for `robot`, warning (with where
    /// it is written) of every obstacle out of the arm's reach.
    pub fn read(&self, robot: &Robot) -> Result<(Vec<SceneDesc>, Scene), CliError> {
        let (descs, scene, warnings) = crate::spec::scene::read_for(robot, &self.obstacles)?;
        warnings.iter().for_each(|w| eprintln!("{w}"));
        Ok((descs, scene))
    }

    /// The collision scene for `robot`.
    pub fn load(&self, robot: &Robot) -> Result<Scene, CliError> {
        Ok(self.read(robot)?.1)
    }
}

fn options(a: &EvalArgs, robot: &Robot) -> EvalOptions {
    let mut opts = EvalOptions {
        eps: a.eps,
        seed: a.seed,
        threads: a.threads,
        ..a.accuracy.options(robot.space)
    };
    opts.memory_limit = a.max_memory.map_or(opts.memory_limit, |m| m.0);
    opts.search.ik.seed = a.seed;
    let (n, nodes) = (
        opts.resolution,
        fom::Grid::nested_resolution(opts.resolution),
    );
    if nodes != n {
        eprintln!(
            "note: --resolution {n} taken as {nodes} nodes per axis (a lattice of 4k + 1 nodes, so that the error estimate's sub-lattices of every other and every fourth node span it)"
        );
    }
    opts
}

pub fn run(a: &EvalArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let (descs, scene) = a.scenes.read(&robot)?;
    if let Some(q) = &a.posture {
        if q.0.len() != robot.dof() {
            return Err(CliError::Usage(format!(
                "--posture: {} values for {} joints",
                q.0.len(),
                robot.dof()
            )));
        }
        if a.gltf.is_none() && a.html.is_none() {
            return Err(CliError::Usage(
                "--posture: draws the arm in the --gltf or --html view; give one of them".into(),
            ));
        }
    }
    let mut opts = options(a, &robot);
    // The export takes the finest lattice's surfaces, the page every other node's.
    opts.surfaces = [
        (a.gltf.is_some(), 1),
        (a.html.is_some(), crate::report::html3d::PAGE_STRIDE),
    ]
    .into_iter()
    .filter_map(|(want, stride)| want.then_some(stride))
    .collect();
    let progress = Progress::new("eval", 1);
    let started = std::time::Instant::now();
    let e = fom::evaluate(&robot, &scene, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    let report = EvalReport::new(&robot, SceneRef::of(&descs), &opts, &e);
    let seconds = started.elapsed().as_secs_f64();
    eprintln!("eval: {} in {seconds:.2} s", report.grid.summary());
    if !e.converged && opts.tolerance.is_some() {
        eprintln!(
            "note: raise --max-nodes (now {}) to refine further",
            opts.max_nodes
        );
    }
    if let Some(path) = &a.gltf {
        write_gltf(&robot, &scene, &e, posture(a), path)?;
    }
    if let Some(path) = &a.html {
        write_page(&robot, &scene, &e, posture(a), path)?;
    }
    output::emit(&report, a.json, a.svg.as_deref(), || {
        let arms = e.drawn_postures(&robot, &scene, &opts);
        crate::report::plot::workspace_maps(&robot, &scene, &e, &arms, &robot.name)
    })?;
    Ok(ExitCode::SUCCESS)
}

/// The configuration `--posture` gives.
fn posture(a: &EvalArgs) -> Option<&[f64]> {
    a.posture.as_ref().map(|q| q.0.as_slice())
}

/// The evaluation's interactive 3D page at `path` (written atomically).
fn write_page(
    robot: &Robot,
    scene: &Scene,
    e: &fom::Evaluation,
    posture: Option<&[f64]>,
    path: &std::path::Path,
) -> Result<(), CliError> {
    let html = crate::report::html3d::eval_page(
        robot,
        scene,
        e,
        posture,
        crate::report::html3d::PAGE_STRIDE,
    );
    crate::spec::output::write_atomic(path, html.as_bytes()).map_err(|source| CliError::Write {
        path: path.to_path_buf(),
        source,
    })?;
    eprintln!(
        "eval: wrote {} ({:.1} KiB)",
        path.display(),
        html.len() as f64 / 1024.0
    );
    Ok(())
}

/// The evaluation's 3D view as a .glb at `path` (written atomically).
fn write_gltf(
    robot: &Robot,
    scene: &Scene,
    e: &fom::Evaluation,
    posture: Option<&[f64]>,
    path: &std::path::Path,
) -> Result<(), CliError> {
    let started = std::time::Instant::now();
    let view = crate::report::view3d::View3d::new(robot, scene, e, &robot.home, 1)
        .with_posture(robot, posture);
    let bytes = crate::report::gltf::to_glb(&view).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::spec::output::write_atomic(path, &bytes).map_err(|source| CliError::Write {
        path: path.to_path_buf(),
        source,
    })?;
    let triangles: usize = view.meshes.iter().map(|m| m.triangles.len()).sum();
    eprintln!(
        "eval: wrote {} ({} meshes, {triangles} triangles, {:.1} KiB) in {:.2} s{}",
        path.display(),
        view.meshes
            .iter()
            .filter(|m| !m.triangles.is_empty())
            .count(),
        bytes.len() as f64 / 1024.0,
        started.elapsed().as_secs_f64(),
        if robot.space == crate::model::Space::Planar {
            "; a planar design's sets are drawn by --svg, not exported"
        } else {
            ""
        }
    );
    Ok(())
}
