//! Study files (YAML): a base design, the parameters to vary, the scenes, the objective
//! and constraints, the sampler and the evaluation grid.
//!
//! ```yaml
//! name: planar-3r-wall
//! base: planar-3r.yaml                 # relative to the study file
//! scenes: [../obstacles/wall.yaml]
//! parameters:
//!   - { name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }
//!   - { name: r, type: radius, min: 0.0, max: 0.05 }        # every link
//!   - { name: t3, type: joint_type, joint: 3, choices: [revolute, prismatic] }
//!   - { name: n, type: joint_count, choices: [3, 4] }
//! objective:                            # maximised: a weighted sum of figures
//!   - { figure: w_free, weight: 1.0 }
//!   - { figure: reach_behind_area, obstacle: wall, weight: 2.0 }
//! pareto:                               # optional: figures for the Pareto front
//!   - { figure: reach_behind_depth, obstacle: wall, sense: max }
//!   - { figure: singular_interior, sense: min }
//! constraints: { total_length: { max: 3.2 }, mass: { max: 6.0 } }
//! sampler: { type: sobol, count: 64, seed: 1 }   # grid | random | latin_hypercube | sobol
//! evaluation: { resolution: 48, eps: 0.02 }
//! pareto_search: { population: 32, evaluations: 640, seed: 1 }   # optional: NSGA-II
//! sensitivity: { step: 0.1, tolerance: 0.001 }  # optional; on by default
//! ```

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;

use super::design::{JointType, at};
use super::error::{Location, SpecError, read_text};
use super::requirements::Figure;
use super::yaml::{FileKind, expect_kind, parse_yaml};

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    /// The base design file, relative to the study file.
    #[schemars(with = "String")]
    pub base: Spanned<String>,
    #[serde(default)]
    pub scenes: Vec<String>,
    #[schemars(with = "Vec<ParameterSpec>")]
    pub parameters: Vec<Spanned<ParameterSpec>>,
    #[schemars(with = "Vec<TermSpec>")]
    pub objective: Vec<Spanned<TermSpec>>,
    #[serde(default)]
    #[schemars(with = "Vec<ParetoSpec>")]
    pub pareto: Vec<Spanned<ParetoSpec>>,
    #[serde(default)]
    pub constraints: ConstraintsSpec,
    #[schemars(with = "SamplerSpec")]
    pub sampler: Spanned<SamplerSpec>,
    #[serde(default)]
    pub evaluation: EvaluationSpec,
    /// After sampling: particle swarm over the continuous parameters (the discrete ones
    /// held at the best sampled design's), then Nelder-Mead to polish.
    #[serde(default)]
    #[schemars(with = "Option<OptimiserSpec>")]
    pub optimiser: Option<Spanned<OptimiserSpec>>,
    /// After sampling: NSGA-II over every parameter, continuous and discrete, pushing
    /// the whole Pareto front of the `pareto` figures (see `study::nsga`).
    #[serde(default)]
    #[schemars(with = "Option<ParetoSearchSpec>")]
    pub pareto_search: Option<Spanned<ParetoSearchSpec>>,
    /// Derivatives of the figures at the optimum and the Pareto points, and the
    /// tolerance analysis (see `study::sensitivity`); on by default when the study has an
    /// optimiser or a Pareto front.
    #[serde(default)]
    #[schemars(with = "Option<SensitivitySpec>")]
    pub sensitivity: Option<Spanned<SensitivitySpec>>,
}

/// The multi-objective search (NSGA-II, see `study::nsga`).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParetoSearchSpec {
    /// Designs per generation (4 to 1000; rounded up to an even number).
    #[serde(default = "default_population")]
    pub population: usize,
    /// Designs the search evaluates in all, the samples not counted (1 to 1000000).
    pub evaluations: usize,
    /// Seed of the search's choices (selection, crossover, mutation).
    #[serde(default)]
    pub seed: u64,
}

fn default_population() -> usize {
    32
}

/// Sensitivities and the tolerance analysis (see `study::sensitivity`).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySpec {
    /// Compute them at all (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// The central differences' larger step, as a fraction of each parameter's range
    /// (the check is at half of it; 0 < step <= 0.5, default 0.1).
    #[serde(default = "default_step")]
    pub step: f64,
    /// The manufacturing tolerance of every length and radius, m (default 0.001).
    #[serde(default = "default_manufacturing")]
    pub tolerance: f64,
    /// Pareto points to differentiate at most, spread evenly along the front (default 32).
    #[serde(default)]
    pub pareto_points: Option<usize>,
}

impl Default for SensitivitySpec {
    fn default() -> Self {
        Self {
            enabled: true,
            step: default_step(),
            tolerance: default_manufacturing(),
            pareto_points: None,
        }
    }
}

fn yes() -> bool {
    true
}
fn default_step() -> f64 {
    0.1
}
fn default_manufacturing() -> f64 {
    0.001
}

/// Limits on the optimiser's settings (refused beyond, with the location).
pub const MAX_PARTICLES: usize = 1000;
/// Designs per study at most (every sampler, grids included).
pub const MAX_DESIGNS: usize = 1_000_000;
/// Parameters of a Sobol study at most (the dimensions of its sequence).
pub const MAX_SOBOL_DIMENSIONS: usize = 256;
pub const MAX_ITERATIONS: u64 = 100_000;
pub const MAX_EVALUATIONS: usize = 1_000_000;

/// Local searches from the best sampled designs (see `study::optimise`).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimiserSpec {
    /// How many of the best sampled designs to search from, each with its own discrete
    /// choices (1 to 1000).
    #[serde(default = "default_particles")]
    pub particles: usize,
    /// Nelder-Mead iterations per search at most (1 to 100000).
    #[serde(default = "default_iterations")]
    pub iterations: u64,
    /// Designs the searches may evaluate in all (default: as many as the samples; at
    /// most 1000000).
    #[serde(default)]
    pub evaluations: Option<usize>,
}

fn default_particles() -> usize {
    4
}
fn default_iterations() -> u64 {
    400
}

/// One design parameter.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ParameterSpec {
    /// Length of the link after planar joint `joint` (1-based), m.
    Length {
        name: String,
        joint: usize,
        min: f64,
        max: f64,
    },
    /// Capsule radius of every link, m.
    Radius { name: String, min: f64, max: f64 },
    /// Revolute or prismatic, for planar joint `joint`.
    JointType {
        name: String,
        joint: usize,
        choices: Vec<JointType>,
    },
    /// Number of joints: the base design's joints, cut or extended by copies of its last.
    JointCount { name: String, choices: Vec<usize> },
    /// The axis of spatial joint `joint` (given by origin and axis, not DH), in its own
    /// frame: one of `choices`, each a named direction `x`, `"y"`, `z`, `-x`, ... (quote
    /// "y": YAML 1.1 reads a bare y as a boolean).
    Axis {
        name: String,
        joint: usize,
        choices: Vec<AxisChoice>,
    },
}

/// A joint axis direction in its joint frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
pub enum AxisChoice {
    #[serde(rename = "x")]
    X,
    #[serde(rename = "y")]
    Y,
    #[serde(rename = "z")]
    Z,
    #[serde(rename = "-x")]
    NegX,
    #[serde(rename = "-y")]
    NegY,
    #[serde(rename = "-z")]
    NegZ,
}

impl AxisChoice {
    pub fn name(&self) -> &'static str {
        match self {
            AxisChoice::X => "x",
            AxisChoice::Y => "y",
            AxisChoice::Z => "z",
            AxisChoice::NegX => "-x",
            AxisChoice::NegY => "-y",
            AxisChoice::NegZ => "-z",
        }
    }

    pub fn vector(&self) -> [f64; 3] {
        match self {
            AxisChoice::X => [1.0, 0.0, 0.0],
            AxisChoice::Y => [0.0, 1.0, 0.0],
            AxisChoice::Z => [0.0, 0.0, 1.0],
            AxisChoice::NegX => [-1.0, 0.0, 0.0],
            AxisChoice::NegY => [0.0, -1.0, 0.0],
            AxisChoice::NegZ => [0.0, 0.0, -1.0],
        }
    }
}

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TermSpec {
    #[schemars(with = "super::requirements::FigureName")]
    pub figure: Figure,
    #[serde(default)]
    pub obstacle: Option<String>,
    pub weight: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    Max,
    Min,
}

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParetoSpec {
    #[schemars(with = "super::requirements::FigureName")]
    pub figure: Figure,
    #[serde(default)]
    pub obstacle: Option<String>,
    pub sense: Sense,
    /// The hypervolume's reference value of this figure, in its units (default: the
    /// worst value among the run's feasible designs). Give it to compare runs.
    #[serde(default)]
    pub reference: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundSpec {
    pub max: f64,
}

#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstraintsSpec {
    /// How far the tool can get from joint 1: the link lengths plus every prismatic
    /// joint's stroke, m. The bound on the arm's size that a prismatic joint cannot
    /// slip through.
    #[serde(default)]
    pub reach: Option<BoundSpec>,
    /// Sum of the link segment lengths (prismatic strokes not included), m.
    #[serde(default)]
    pub total_length: Option<BoundSpec>,
    /// Total link mass, kg.
    #[serde(default)]
    pub mass: Option<BoundSpec>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SamplerKind {
    /// Every combination of `levels` values per continuous parameter and every choice.
    Grid,
    Random,
    LatinHypercube,
    Sobol,
}

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SamplerSpec {
    #[serde(rename = "type")]
    pub kind: SamplerKind,
    /// Designs to sample (grid: ignored, the grid's size).
    #[serde(default)]
    pub count: Option<usize>,
    /// Values per continuous parameter of a grid.
    #[serde(default)]
    pub levels: Option<usize>,
    #[serde(default)]
    pub seed: u64,
}

#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluationSpec {
    /// Nodes per axis of the coarsest level.
    #[serde(default)]
    pub resolution: Option<usize>,
    /// Refine each design until every error is within this (`0.01`, `1%` or `none`).
    #[serde(default)]
    #[schemars(with = "Option<String>")]
    pub tolerance: Option<super::tolerance::ToleranceSetting>,
    #[serde(default)]
    pub eps: Option<f64>,
}

/// A validated study file, with its text (for the study's fingerprint).
#[derive(Debug, Clone)]
pub struct StudyDesc {
    pub name: String,
    pub path: PathBuf,
    pub base: PathBuf,
    pub scenes: Vec<PathBuf>,
    pub file: StudyFile,
    pub text: String,
    pub location: Location,
}

impl StudyDesc {
    /// A place in the study file.
    pub fn location_of(&self, loc: &serde_saphyr::Location) -> Location {
        at(&self.path, loc)
    }

    pub fn read(path: &Path) -> Result<Self, SpecError> {
        let text = read_text(path)?;
        expect_kind(path, &text, FileKind::Study)?;
        let file: StudyFile = parse_yaml(path, &text)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let loc = |l: &serde_saphyr::Location| at(path, l);
        if file.parameters.is_empty() {
            return Err(SpecError::invalid(
                Location::start(path),
                "a study needs at least one parameter",
            ));
        }
        let mut names = std::collections::BTreeSet::new();
        for p in &file.parameters {
            let l = loc(&p.referenced);
            let name = match &p.value {
                ParameterSpec::Length {
                    name,
                    joint,
                    min,
                    max,
                } => {
                    if *joint == 0 {
                        return Err(SpecError::invalid(l, "joints are numbered from 1"));
                    }
                    range(*min, *max, 1e-9, &l)?;
                    name
                }
                ParameterSpec::Radius { name, min, max } => {
                    range(*min, *max, 0.0, &l)?;
                    name
                }
                ParameterSpec::JointType {
                    name,
                    joint,
                    choices,
                } => {
                    joint_choices(*joint, choices.len(), &l)?;
                    name
                }
                ParameterSpec::Axis {
                    name,
                    joint,
                    choices,
                } => {
                    joint_choices(*joint, choices.len(), &l)?;
                    name
                }
                ParameterSpec::JointCount { name, choices } => {
                    if choices.is_empty()
                        || choices.iter().any(|&c| c == 0 || c > super::MAX_JOINTS)
                    {
                        return Err(SpecError::invalid(
                            l,
                            format!(
                                "choices must be joint counts from 1 to {}",
                                super::MAX_JOINTS
                            ),
                        ));
                    }
                    name
                }
            };
            if !names.insert(name.clone()) {
                return Err(SpecError::invalid(
                    l,
                    format!("duplicate parameter name `{name}`"),
                ));
            }
        }
        if file.objective.is_empty() {
            return Err(SpecError::invalid(
                Location::start(path),
                "a study needs an objective: a list of {figure, weight}",
            ));
        }
        for t in &file.objective {
            per_obstacle(t.value.figure, &t.value.obstacle, &loc(&t.referenced))?;
            if !t.value.weight.is_finite() {
                return Err(SpecError::invalid(
                    loc(&t.referenced),
                    "weight must be finite",
                ));
            }
        }
        for t in &file.pareto {
            per_obstacle(t.value.figure, &t.value.obstacle, &loc(&t.referenced))?;
            if t.value.reference.is_some_and(|r| !r.is_finite()) {
                return Err(SpecError::invalid(
                    loc(&t.referenced),
                    "reference must be finite",
                ));
            }
        }
        if let Some(p) = &file.pareto_search {
            let l = loc(&p.referenced);
            if file.pareto.len() < 2 {
                return Err(SpecError::invalid(
                    l,
                    "pareto_search needs at least two `pareto` figures",
                ));
            }
            if !(4..=MAX_PARTICLES).contains(&p.value.population) {
                return Err(SpecError::invalid(
                    l,
                    format!(
                        "pareto_search.population must be 4 to {MAX_PARTICLES}, found {}",
                        p.value.population
                    ),
                ));
            }
            if !(1..=MAX_EVALUATIONS).contains(&p.value.evaluations) {
                return Err(SpecError::invalid(
                    l,
                    format!(
                        "pareto_search.evaluations must be 1 to {MAX_EVALUATIONS}, found {}",
                        p.value.evaluations
                    ),
                ));
            }
        }
        if let Some(s) = &file.sensitivity {
            let v = &s.value;
            if !(v.step > 0.0 && v.step <= 0.5) {
                return Err(SpecError::invalid(
                    loc(&s.referenced),
                    format!("sensitivity.step must be in (0, 0.5], found {}", v.step),
                ));
            }
            if !(v.tolerance.is_finite() && v.tolerance >= 0.0) {
                return Err(SpecError::invalid(
                    loc(&s.referenced),
                    format!(
                        "sensitivity.tolerance must be a length >= 0 (m), found {}",
                        v.tolerance
                    ),
                ));
            }
        }
        let s = &file.sampler;
        match s.value.kind {
            SamplerKind::Grid => {
                if s.value.levels.is_some_and(|l| l < 2) {
                    return Err(SpecError::invalid(
                        loc(&s.referenced),
                        "a grid needs at least 2 levels per parameter",
                    ));
                }
            }
            _ => {
                if s.value.count.is_none_or(|c| c == 0) {
                    return Err(SpecError::invalid(
                        loc(&s.referenced),
                        "this sampler needs `count` (designs to sample, > 0)",
                    ));
                }
                if let Some(c) = s.value.count.filter(|&c| c > MAX_DESIGNS) {
                    return Err(SpecError::invalid(
                        loc(&s.referenced),
                        format!(
                            "count {c}: a study samples at most {MAX_DESIGNS} designs (split it into several studies)"
                        ),
                    ));
                }
            }
        }
        if s.value.kind == SamplerKind::Sobol {
            if file.parameters.len() > MAX_SOBOL_DIMENSIONS {
                return Err(SpecError::invalid(
                    loc(&s.referenced),
                    format!(
                        "{} parameters: the Sobol sampler supports at most {MAX_SOBOL_DIMENSIONS}",
                        file.parameters.len()
                    ),
                ));
            }
            if s.value.seed > u64::from(u32::MAX) {
                return Err(SpecError::invalid(
                    loc(&s.referenced),
                    format!(
                        "seed {}: the Sobol sampler's seed is 0 to {} (32 bits)",
                        s.value.seed,
                        u32::MAX
                    ),
                ));
            }
        }
        if let Some(o) = &file.optimiser {
            let l = loc(&o.referenced);
            let o = &o.value;
            if !(1..=MAX_PARTICLES).contains(&o.particles) {
                return Err(SpecError::invalid(
                    l,
                    format!(
                        "optimiser.particles must be 1 to {MAX_PARTICLES}, found {}",
                        o.particles
                    ),
                ));
            }
            if !(1..=MAX_ITERATIONS).contains(&o.iterations) {
                return Err(SpecError::invalid(
                    l,
                    format!(
                        "optimiser.iterations must be 1 to {MAX_ITERATIONS}, found {}",
                        o.iterations
                    ),
                ));
            }
            if o.evaluations
                .is_some_and(|e| !(1..=MAX_EVALUATIONS).contains(&e))
            {
                return Err(SpecError::invalid(
                    l,
                    format!(
                        "optimiser.evaluations must be 1 to {MAX_EVALUATIONS}, found {}",
                        o.evaluations.unwrap_or(0)
                    ),
                ));
            }
        }
        if file.evaluation.resolution.is_some_and(|r| r < 5) {
            return Err(SpecError::invalid(
                Location::start(path),
                "evaluation.resolution must be at least 5 nodes per axis",
            ));
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("study".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Self {
            name,
            path: path.to_path_buf(),
            base: dir.join(&file.base.value),
            scenes: file.scenes.iter().map(|s| dir.join(s)).collect(),
            location: loc(&file.base.referenced),
            file,
            text,
        })
    }
}

/// A per-joint discrete parameter: joints count from 1, and there is something to choose.
fn joint_choices(joint: usize, choices: usize, l: &Location) -> Result<(), SpecError> {
    if joint == 0 {
        return Err(SpecError::invalid(l.clone(), "joints are numbered from 1"));
    }
    if choices == 0 {
        return Err(SpecError::invalid(l.clone(), "choices must not be empty"));
    }
    Ok(())
}

fn range(min: f64, max: f64, least: f64, l: &Location) -> Result<(), SpecError> {
    if !(min.is_finite() && max.is_finite() && min >= least && min <= max) {
        return Err(SpecError::invalid(
            l.clone(),
            format!("expected finite bounds with {least} <= min <= max, got [{min}, {max}]"),
        ));
    }
    Ok(())
}

fn per_obstacle(f: Figure, obstacle: &Option<String>, l: &Location) -> Result<(), SpecError> {
    match (f.per_obstacle(), obstacle) {
        (true, None) => Err(SpecError::invalid(
            l.clone(),
            format!(
                "{} belongs to one obstacle: name it with `obstacle`",
                f.name()
            ),
        )),
        (false, Some(_)) => Err(SpecError::invalid(
            l.clone(),
            format!(
                "{} is a figure of the whole design: remove `obstacle`",
                f.name()
            ),
        )),
        _ => Ok(()),
    }
}
