//! `eval`: the figures of merit of a design in its scenes, with the lattice they were
//! measured on. Measures are areas (m^2, planar arms) or volumes (m^3, spatial arms),
//! depths m, each with its error estimate in the same unit.

use serde::Serialize;

use crate::fom::{EvalOptions, Evaluation, Figures};
use crate::model::{Robot, Space};

/// A scene the design was evaluated in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneRef {
    pub name: String,
    /// The scene file (empty for a scene built in memory).
    pub file: String,
}

impl SceneRef {
    /// The scenes of files read.
    pub fn of(scenes: &[crate::spec::scene::SceneDesc]) -> Vec<SceneRef> {
        scenes
            .iter()
            .map(|s| SceneRef {
                name: s.name.clone(),
                file: s.path.display().to_string(),
            })
            .collect()
    }
}

/// The finest lattice and how it was reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridReport {
    /// Nodes per axis.
    pub resolution: usize,
    pub nodes: usize,
    /// Node spacing, m.
    pub cell: f64,
    /// The lattice's lowest corner, m, base frame.
    pub lower: Vec<f64>,
    /// The unit of the measures: `m^2` or `m^3`.
    pub unit: &'static str,
    /// Nodes per axis of each level, coarsest first.
    pub levels: Vec<usize>,
    /// Self-motion searches run over all levels.
    pub searches: usize,
    /// The tolerance asked (`0.01`, `2%`, `none`).
    pub tolerance: String,
    /// Whether every error estimate met it.
    pub converged: bool,
}

/// `redarm eval`: the figures of merit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalReport {
    pub design: String,
    pub task: &'static str,
    pub space: Space,
    pub redundancy: isize,
    pub scenes: Vec<SceneRef>,
    pub grid: GridReport,
    /// Seed of the random IK starts.
    pub seed: u64,
    pub figures: Figures,
}

impl EvalReport {
    pub fn new(robot: &Robot, scenes: Vec<SceneRef>, opts: &EvalOptions, e: &Evaluation) -> Self {
        Self {
            design: robot.name.clone(),
            task: robot.task.name(),
            space: robot.space,
            redundancy: robot.redundancy(),
            scenes,
            grid: GridReport {
                resolution: e.grid.resolution,
                nodes: e.grid.len(),
                cell: e.grid.cell,
                lower: e.grid.lower.as_slice().to_vec(),
                unit: unit(e.grid.space),
                levels: e.levels.clone(),
                searches: e.searches,
                tolerance: opts
                    .tolerance
                    .map_or_else(|| "none".to_string(), |t| t.to_string()),
                converged: e.converged,
            },
            seed: opts.seed,
            figures: e.figures.clone(),
        }
    }
}

impl GridReport {
    /// One line on the refinement: the levels, whether every error came within the
    /// tolerance, and the self-motion searches it took.
    pub fn summary(&self) -> String {
        let levels: Vec<String> = self.levels.iter().map(|n| n.to_string()).collect();
        let outcome = match (self.tolerance.as_str(), self.converged) {
            ("none", _) => "no refinement".to_string(),
            (t, true) => format!("every error within {t}"),
            (t, false) => {
                format!("NOT every error within {t}: the next level would pass the node cap")
            }
        };
        let (levels, searches) = (levels.join(" -> "), self.searches);
        format!("{levels} nodes per axis ({outcome}), {searches} self-motion searches")
    }
}

/// `m^2` in the plane, `m^3` in space.
pub fn unit(space: Space) -> &'static str {
    match space {
        Space::Planar => "m^2",
        Space::Spatial => "m^3",
    }
}
