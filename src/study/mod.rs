//! Design studies. A study varies parameters of a base design ([`space`]),
//! samples the space ([`sampler`]), evaluates every candidate's figures of merit in the
//! study's scenes, scores it, and streams one typed [`row::Row`] per design ([`run`]);
//! `merge` joins the parts of a study run as shards; [`optimise`] searches beyond the
//! samples.
//!
//! A design's row depends only on the study and its index (never on threads, shards or
//! the order designs finish), so every way of running a study gives the same results.

pub mod analysis;
pub mod export;
pub mod front;
pub mod hypervolume;
pub mod nsga;
pub mod optimise;
pub mod pareto;
pub mod row;
pub mod run;
pub mod sampler;
pub mod sensitivity;
pub mod space;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::collision::Scene;
use crate::fom::Figure;
use crate::fom::{self, EvalOptions, Figures};
use crate::model::Robot;
use crate::spec::build_robot;
use crate::spec::design::LoadedDesign;
use crate::spec::scene::{self, SceneDesc};
use crate::spec::study::{ParameterSpec, StudyDesc};
use row::{Column, Header, ObjectiveTerm, ParameterColumn, ParetoAxis, Row, RowId, Status, Value};

/// Why a study cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    #[error(transparent)]
    Spec(#[from] crate::spec::SpecError),
    /// The output directory, a journal or a results file does not fit this run.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Shards that do not make one whole run.
    #[error(transparent)]
    Merge(#[from] MergeError),
    #[error("optimiser: {0}")]
    Optimiser(#[from] OptimiserError),
    #[error("cannot start {threads} threads: {message}")]
    Threads { threads: usize, message: String },
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// A run directory, journal or results file that does not fit this run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    #[error("{} is in use by another run (process {pid})", .dir.display())]
    InUse { dir: PathBuf, pid: String },
    #[error("{}: cannot take the lock", .dir.display())]
    Lock { dir: PathBuf },
    #[error("{}:1: no study header line", .path.display())]
    NoHeader { path: PathBuf },
    #[error(
        "{} belongs to another study or shard, or was written by another version of redarm (fingerprint {found}, shard {found_shard}; this run: {expected}, {expected_shard})",
        .path.display()
    )]
    Foreign {
        path: PathBuf,
        found: String,
        found_shard: String,
        expected: String,
        expected_shard: String,
    },
    #[error("{at}: {why}: the journal is corrupt")]
    CorruptJournal { at: String, why: String },
    #[error("{} exists", .journal.display())]
    Exists { journal: PathBuf },
    /// The caller asked the run to stop ([`run::RunOptions::stop`]); the journal keeps
    /// every finished row.
    #[error("stopped on request; {} keeps the finished rows: resume to continue", .journal.display())]
    Stopped { journal: PathBuf },
    #[error("{} holds the results of another study", .dir.display())]
    OtherStudy { dir: PathBuf },
    #[error("design {design} has no row in {}", .journal.display())]
    MissingRow { design: usize, journal: PathBuf },
    /// A results or optimum file that cannot be read (`file:line`, and why).
    #[error("{at}: {why}")]
    BadFile { at: String, why: String },
}

/// Shards that do not make one whole run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    #[error("{} has shards of {a} and of {b} parts: they are not one run", .dir.display())]
    Mixed { dir: PathBuf, a: usize, b: usize },
    #[error("{}: no shard-K-of-N directories", .dir.display())]
    NoShards { dir: PathBuf },
    #[error("{}: shards {missing:?} of {n} are missing", .dir.display())]
    Missing {
        dir: PathBuf,
        missing: Vec<usize>,
        n: usize,
    },
    #[error("shard {k} of {n} is not finished ({} missing)", .results.display())]
    Unfinished {
        k: usize,
        n: usize,
        results: PathBuf,
    },
    #[error("shard {k} belongs to another study (fingerprint {found} vs {first})")]
    OtherStudy {
        k: usize,
        found: String,
        first: String,
    },
    #[error("shard {k} of {n} holds design {design}, which belongs to shard {belongs}")]
    WrongShard {
        k: usize,
        n: usize,
        design: usize,
        belongs: usize,
    },
    #[error("design {0} appears twice")]
    Twice(usize),
    #[error("design {design} of {designs} is in no shard")]
    Uncovered { design: usize, designs: usize },
}

/// Why the optimiser cannot search.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OptimiserError {
    #[error("it needs a continuous parameter (length or radius)")]
    NoContinuous,
    #[error("no feasible sampled design to start from")]
    NoFeasible,
    #[error("{0}")]
    Search(String),
}

/// Why parameter values do not make a valid design.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    #[error("axis parameters need a spatial base design given by origin and axis (not DH rows)")]
    AxisNeedsOriginAxis,
    #[error("length, joint type and joint count parameters need a planar base design")]
    NeedsPlanarBase,
    #[error("the base design has no joints")]
    NoJoints,
    #[error("{}", .0.message())]
    Invalid(#[from] crate::spec::SpecError),
}

/// A study ready to run: the base design, the scene, the sampled points.
pub struct Study {
    pub desc: StudyDesc,
    pub base: LoadedDesign,
    pub scene: Scene,
    pub params: Vec<ParameterSpec>,
    pub points: Vec<Vec<f64>>,
    pub eval: EvalOptions,
    /// Per-obstacle figure columns use these names.
    pub obstacles: Vec<String>,
    /// FNV-1a fingerprint of the study, base design and scene files, and of the build
    /// (crate version and [`fom::FIGURES_VERSION`]).
    pub fingerprint: String,
    /// Planar or spatial (fixes the figures' units).
    pub space: crate::model::Space,
}

/// Write `value` as pretty JSON (and a newline) to `dir/name`, atomically: the run
/// directory's records (`front.json`, `sensitivity.json`).
pub(crate) fn write_json<T: serde::Serialize>(
    dir: &Path,
    name: &str,
    value: &T,
) -> Result<(), StudyError> {
    let path = dir.join(name);
    let text = format!(
        "{}\n",
        serde_json::to_string_pretty(value).expect("serialises")
    );
    crate::spec::output::write_atomic(&path, text.as_bytes())
        .map_err(|source| StudyError::Io { path, source })
}

/// Read `dir/name` as written by [`write_json`]; None when there is no such file.
pub(crate) fn read_json<T: serde::de::DeserializeOwned>(
    dir: &Path,
    name: &str,
) -> Result<Option<T>, StudyError> {
    let path = dir.join(name);
    match std::fs::read_to_string(&path) {
        Ok(t) => serde_json::from_str(&t).map(Some).map_err(|e| {
            RunError::BadFile {
                at: path.display().to_string(),
                why: e.to_string(),
            }
            .into()
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(StudyError::Io { path, source }),
    }
}

fn fnv(texts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for t in texts {
        for b in t.bytes().chain(std::iter::once(0)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

impl Study {
    /// The run directory a study writes to by default: `studies/<name>` (relative to
    /// the working directory).
    pub fn default_dir(&self) -> PathBuf {
        Path::new("studies").join(&self.desc.name)
    }

    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let desc = StudyDesc::read(path)?;
        let base = LoadedDesign::read(&desc.base)?;
        // The base design must itself be valid.
        let robot = build_robot(&base, None)?;
        space::check_joints(&desc, &base)?;
        let scenes: Vec<SceneDesc> = desc
            .scenes
            .iter()
            .map(|p| SceneDesc::read(p))
            .collect::<Result<_, _>>()?;
        let scene = scene::scene(&scenes, robot.space)?;
        let obstacles: Vec<String> = scene.obstacles().iter().map(|o| o.name.clone()).collect();
        for t in desc
            .file
            .objective
            .iter()
            .map(|t| (&t.value.obstacle, &t.referenced))
            .chain(
                desc.file
                    .pareto
                    .iter()
                    .map(|t| (&t.value.obstacle, &t.referenced)),
            )
        {
            if let (Some(name), loc) = t
                && !obstacles.contains(name)
            {
                return Err(crate::spec::SpecError::invalid(
                    crate::spec::Location::from_yaml(&desc.path, loc),
                    format!("no obstacle `{name}` in the study's scenes"),
                )
                .into());
            }
        }
        let params: Vec<ParameterSpec> = desc
            .file
            .parameters
            .iter()
            .map(|p| p.value.clone())
            .collect();
        let points = sampler::points(&desc.file.sampler.value, &params).map_err(|e| {
            crate::spec::SpecError::invalid(
                desc.location_of(&desc.file.sampler.referenced),
                e.to_string(),
            )
        })?;
        let eval = EvalOptions {
            resolution: desc
                .file
                .evaluation
                .resolution
                .unwrap_or_else(|| fom::study_resolution(robot.space)),
            tolerance: desc
                .file
                .evaluation
                .tolerance
                .map_or(Some(fom::STUDY_TOLERANCE), |t| t.0),
            eps: desc.file.evaluation.eps.unwrap_or(fom::DEFAULT_EPS),
            // Designs and their grid lines share the study's thread pool (results do
            // not depend on how rayon spreads them).
            threads: None,
            memory_limit: fom::available_memory(),
            ..EvalOptions::default()
        };
        let base_text = std::fs::read_to_string(&desc.base).unwrap_or_default();
        let scene_texts: Vec<String> = desc
            .scenes
            .iter()
            .map(|p| std::fs::read_to_string(p).unwrap_or_default())
            .collect();
        // The build's figures too: rows evaluated by another version never mix.
        let build = format!(
            "redarm {} figures {}",
            env!("CARGO_PKG_VERSION"),
            fom::FIGURES_VERSION
        );
        let mut texts: Vec<&str> = vec![&build, &desc.text, &base_text];
        texts.extend(scene_texts.iter().map(|s| s.as_str()));
        let fingerprint = fnv(&texts);
        Ok(Self {
            desc,
            base,
            scene,
            params,
            points,
            eval,
            obstacles,
            fingerprint,
            space: robot.space,
        })
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Figure columns, in order: whole-design figures, then per obstacle.
    pub fn figure_columns(&self) -> Vec<(Figure, Option<String>)> {
        let mut cols: Vec<(Figure, Option<String>)> =
            Figure::WHOLE_DESIGN.iter().map(|&f| (f, None)).collect();
        for o in &self.obstacles {
            for &f in Figure::PER_OBSTACLE {
                cols.push((f, Some(o.clone())));
            }
        }
        cols
    }

    /// The header of this study's results files.
    pub fn header(&self) -> Header {
        Header {
            study: self.desc.name.clone(),
            fingerprint: self.fingerprint.clone(),
            designs: self.len(),
            parameters: self
                .params
                .iter()
                .map(|p| ParameterColumn {
                    name: space::parameter_name(p).to_string(),
                    unit: space::parameter_unit(p).to_string(),
                    choices: space::choice_names(p),
                })
                .collect(),
            figures: self
                .figure_columns()
                .iter()
                .map(|(f, o)| Column {
                    name: column_name(*f, o.as_deref()),
                    unit: f.unit(self.space).to_string(),
                })
                .collect(),
            objective: self
                .desc
                .file
                .objective
                .iter()
                .map(|t| ObjectiveTerm {
                    column: column_name(t.value.figure, t.value.obstacle.as_deref()),
                    weight: t.value.weight,
                })
                .collect(),
            pareto: self
                .desc
                .file
                .pareto
                .iter()
                .map(|t| ParetoAxis {
                    column: column_name(t.value.figure, t.value.obstacle.as_deref()),
                    sense: match t.value.sense {
                        crate::spec::study::Sense::Max => "max",
                        crate::spec::study::Sense::Min => "min",
                    }
                    .to_string(),
                    reference: t.value.reference,
                })
                .collect(),
            shard: None,
        }
    }

    /// The values of design `index`.
    pub fn values(&self, index: usize) -> Vec<Value> {
        self.params
            .iter()
            .zip(&self.points[index])
            .map(|(p, &u)| space::value_at(p, u))
            .collect()
    }

    /// Evaluate design `index`: one row. A design that is invalid, breaks a constraint
    /// or fails to evaluate gets a status saying so, never an error.
    pub fn evaluate(&self, index: usize) -> Row {
        self.evaluate_values(RowId::Design(index), &self.values(index), &self.eval)
    }

    /// A row for arbitrary parameter values (the optimiser's candidates), labelled `id`,
    /// evaluated with `eval` (the study's own options, or finer ones).
    pub fn evaluate_values(&self, id: RowId, values: &[Value], eval: &EvalOptions) -> Row {
        self.evaluate_with(id, values, eval, true)
    }

    /// A candidate of the optimiser: like [`Study::evaluate_values`], but a design that
    /// breaks a constraint is evaluated anyway (status infeasible, with its figures,
    /// score and [`Row::violation`]).
    pub fn evaluate_candidate(&self, id: RowId, values: &[Value], eval: &EvalOptions) -> Row {
        self.evaluate_with(id, values, eval, false)
    }

    /// The parameters of a design by name, as its row holds them.
    pub fn parameters_of(&self, values: &[Value]) -> BTreeMap<String, Value> {
        self.params
            .iter()
            .zip(values)
            .map(|(p, v)| (space::parameter_name(p).to_string(), v.clone()))
            .collect()
    }

    fn evaluate_with(&self, id: RowId, values: &[Value], eval: &EvalOptions, enforce: bool) -> Row {
        let mut row = Row::new(id, self.parameters_of(values), Status::Ok);
        let robot = match self.robot_of(values) {
            Ok(r) => r,
            Err(e) => {
                row.status = Status::Invalid;
                row.reason = Some(e.to_string());
                return row;
            }
        };
        let reach = robot.chain.reach();
        let total_length: f64 = robot.chain.segment_lengths().iter().sum();
        let mass = robot.chain.mass();
        row.reach = reach;
        row.total_length = Some(total_length);
        row.mass = Some(mass);
        let broken = self.constraint_broken(reach, total_length, mass);
        if enforce && let Some(why) = broken {
            row.status = Status::Infeasible;
            row.reason = Some(why);
            return row;
        }
        let e = match fom::evaluate(&robot, &self.scene, eval, &|_, _| {}) {
            Ok(e) => e,
            Err(e) => {
                row.status = Status::Failed;
                row.reason = Some(e.to_string());
                return row;
            }
        };
        self.fill_figures(&mut row, &e.figures);
        if row.score.is_none() {
            row.status = Status::Failed;
            row.reason =
                Some("the score is not a finite number: check the objective weights".to_string());
        } else if let Some(why) = broken {
            row.status = Status::Infeasible;
            row.reason = Some(why);
            row.violation =
                Some(self.violation(reach.unwrap_or(f64::INFINITY), total_length, mass));
        }
        row
    }

    /// The sum of each broken bound's relative excess (0 when feasible).
    pub fn violation(&self, reach: f64, total_length: f64, mass: f64) -> f64 {
        let c = &self.desc.file.constraints;
        let excess = |v: f64, b: &Option<crate::spec::study::BoundSpec>| {
            b.as_ref()
                .map_or(0.0, |b| ((v - b.max) / b.max.abs().max(1e-12)).max(0.0))
        };
        excess(reach, &c.reach) + excess(total_length, &c.total_length) + excess(mass, &c.mass)
    }

    fn fill_figures(&self, row: &mut Row, figures: &Figures) {
        for (fig, obstacle) in self.figure_columns() {
            if let Some(m) = fig.value(figures, obstacle.as_deref()) {
                let key = column_name(fig, obstacle.as_deref());
                row.figures.insert(key.clone(), m.value);
                row.errors.insert(key, m.error);
            }
        }
        let (score, error) = self.score(figures);
        if score.is_finite() && error.is_finite() {
            row.score = Some(score);
            row.score_error = Some(error);
        }
    }

    /// The objective and its error estimate: sum of weight times figure, and of |weight|
    /// times the figure's error.
    pub fn score(&self, f: &Figures) -> (f64, f64) {
        self.desc
            .file
            .objective
            .iter()
            .map(|t| {
                let m = t
                    .value
                    .figure
                    .value(f, t.value.obstacle.as_deref())
                    .unwrap_or(fom::Measure {
                        value: 0.0,
                        error: 0.0,
                    });
                (t.value.weight * m.value, t.value.weight.abs() * m.error)
            })
            .fold((0.0, 0.0), |(a, b), (c, d)| (a + c, b + d))
    }

    /// The first constraint the design breaks, said in words.
    fn constraint_broken(
        &self,
        reach: Option<f64>,
        total_length: f64,
        mass: f64,
    ) -> Option<String> {
        let c = &self.desc.file.constraints;
        if let Some(b) = &c.reach {
            match reach {
                None => return Some("unbounded reach (a prismatic joint without limits)".into()),
                Some(r) if r > b.max => {
                    return Some(format!("reach {r:.4} m > {} m", b.max));
                }
                _ => {}
            }
        }
        if let Some(b) = &c.total_length
            && total_length > b.max
        {
            return Some(format!("total_length {total_length:.4} m > {} m", b.max));
        }
        if let Some(b) = &c.mass
            && mass > b.max
        {
            return Some(format!("mass {mass:.4} kg > {} kg", b.max));
        }
        None
    }

    /// The robot of design `index`.
    pub fn robot(&self, index: usize) -> Result<Robot, DesignError> {
        self.robot_of(&self.values(index))
    }

    /// The robot for parameter values.
    pub fn robot_of(&self, values: &[Value]) -> Result<Robot, DesignError> {
        let design = self.design_of(values)?;
        let mut robot = build_robot(&design, None)?;
        robot.notes.clear();
        Ok(robot)
    }

    /// The design file for parameter values (the base design with them applied; its
    /// locations point into the base design's file).
    pub fn design_of(&self, values: &[Value]) -> Result<LoadedDesign, DesignError> {
        let file = space::apply(&self.base.file, &self.params, values)?;
        Ok(LoadedDesign {
            path: self.base.path.clone(),
            file,
        })
    }
}

/// `figure` or `figure[obstacle]`.
pub fn column_name(f: Figure, obstacle: Option<&str>) -> String {
    match obstacle {
        Some(o) => format!("{}[{o}]", f.name()),
        None => f.name().to_string(),
    }
}

/// Every figure of `f` as a study's column names it (whole-design figures, then each
/// obstacle's: `reach_behind_area[wall]`), as (name, value and error, unit for an arm
/// in `space`).
pub fn named_figures(
    f: &crate::fom::Figures,
    space: crate::model::Space,
) -> Vec<(String, crate::fom::Measure, &'static str)> {
    let named = |fig: &Figure, obstacle: Option<&str>| {
        Some((
            column_name(*fig, obstacle),
            fig.value(f, obstacle)?,
            fig.unit(space),
        ))
    };
    let whole = Figure::WHOLE_DESIGN
        .iter()
        .filter_map(|fig| named(fig, None));
    let each = f.obstacles.iter().flat_map(|o| {
        (Figure::PER_OBSTACLE.iter()).filter_map(|fig| named(fig, Some(o.name.as_str())))
    });
    whole.chain(each).collect()
}
