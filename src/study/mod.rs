//! Stage 7: design studies. A study varies parameters of a base design ([`space`]),
//! samples the space ([`sampler`]), evaluates every candidate's figures of merit in the
//! study's scenes, scores it, and streams one row per design ([`run`]); `merge` joins
//! the parts of a study run as shards.
//!
//! A design's row depends only on the study and its index (never on threads, shards or
//! the order designs finish), so every way of running a study gives the same results.

pub mod optimise;
pub mod pareto;
pub mod run;
pub mod sampler;
pub mod space;

use std::path::Path;

use serde_json::{Map, Value as Json, json};

use crate::collision::Scene;
use crate::fom::{self, EvalOptions, Figures};
use crate::model::build_robot;
use crate::spec::design::LoadedDesign;
use crate::spec::requirements::Figure;
use crate::spec::scene::SceneDesc;
use crate::spec::study::{ParameterSpec, StudyDesc};
use space::Value;

/// Why a study cannot run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Spec(#[from] crate::spec::SpecError),
    #[error(transparent)]
    Collision(#[from] crate::collision::CollisionError),
    #[error("{0}")]
    Invalid(String),
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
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
    /// FNV-1a fingerprint of the study, base design and scene files.
    pub fingerprint: String,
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
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let desc = StudyDesc::read(path)?;
        let base = LoadedDesign::read(&desc.base)?;
        // The base design must itself be valid.
        let robot = build_robot(&base, None).map_err(|crate::model::ModelError::Spec(e)| e)?;
        let scenes: Vec<SceneDesc> = desc
            .scenes
            .iter()
            .map(|p| SceneDesc::read(p))
            .collect::<Result<_, _>>()?;
        let scene = Scene::new(&scenes, robot.space)?;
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
        let points =
            sampler::points(&desc.file.sampler.value, &params).map_err(StudyError::Invalid)?;
        let mut eval = EvalOptions {
            resolution: desc
                .file
                .evaluation
                .resolution
                .unwrap_or_else(|| fom::study_resolution(robot.space)),
            eps: desc.file.evaluation.eps.unwrap_or(fom::DEFAULT_EPS),
            // Designs and their grid lines share the study's thread pool (results do
            // not depend on how rayon spreads them).
            threads: None,
            memory_limit: fom::available_memory(),
            ..EvalOptions::default()
        };
        eval.search.ik.starts = 3;
        let base_text = std::fs::read_to_string(&desc.base).unwrap_or_default();
        let scene_texts: Vec<String> = desc
            .scenes
            .iter()
            .map(|p| std::fs::read_to_string(p).unwrap_or_default())
            .collect();
        let mut texts: Vec<&str> = vec![&desc.text, &base_text];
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
        let mut cols: Vec<(Figure, Option<String>)> = [
            Figure::W0,
            Figure::WFree,
            Figure::Excluded,
            Figure::Occupied,
            Figure::SingularInterior,
            Figure::SigmaMinMedian,
            Figure::ManipulabilityMedian,
        ]
        .into_iter()
        .map(|f| (f, None))
        .collect();
        for o in &self.obstacles {
            for f in [
                Figure::Shadow,
                Figure::ReachBehindArea,
                Figure::ReachBehindDepth,
            ] {
                cols.push((f, Some(o.clone())));
            }
        }
        cols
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
    pub fn evaluate(&self, index: usize) -> Json {
        self.evaluate_values(json!(index), &self.values(index))
    }

    /// A row for arbitrary parameter values (the optimiser's candidates), labelled `id`.
    pub fn evaluate_values(&self, id: Json, values: &[Value]) -> Json {
        let mut row = Map::new();
        row.insert("index".into(), id);
        row.insert(
            "parameters".into(),
            Json::Object(
                self.params
                    .iter()
                    .zip(values)
                    .map(|(p, v)| (space::parameter_name(p).to_string(), v.to_json()))
                    .collect(),
            ),
        );
        let status = self.evaluate_into(values, &mut row);
        row.insert("status".into(), json!(status));
        Json::Object(row)
    }

    /// The robot of design `index` (Err: why the values do not make a valid design).
    pub fn robot(&self, index: usize) -> Result<crate::model::Robot, String> {
        let values = self.values(index);
        self.robot_of(&values)
    }

    fn robot_of(&self, values: &[Value]) -> Result<crate::model::Robot, String> {
        let file = space::apply(&self.base.file, &self.params, values)?;
        let design = LoadedDesign {
            path: self.base.path.clone(),
            file,
        };
        let mut robot =
            build_robot(&design, None).map_err(|crate::model::ModelError::Spec(e)| e.message())?;
        robot.notes.clear();
        Ok(robot)
    }

    fn evaluate_into(&self, values: &[Value], row: &mut Map<String, Json>) -> String {
        let robot = match self.robot_of(values) {
            Ok(r) => r,
            Err(e) => return format!("invalid: {e}"),
        };
        let total_length: f64 = robot.chain.segment_lengths().iter().sum();
        let mass = robot.chain.mass();
        row.insert("total_length".into(), json!(total_length));
        row.insert("mass".into(), json!(mass));
        let c = &self.desc.file.constraints;
        if let Some(b) = &c.total_length
            && total_length > b.max
        {
            return format!("infeasible: total_length {total_length} > {}", b.max);
        }
        if let Some(b) = &c.mass
            && mass > b.max
        {
            return format!("infeasible: mass {mass} > {}", b.max);
        }
        let e = match fom::evaluate(&robot, &self.scene, &self.eval, &|_, _| {}) {
            Ok(e) => e,
            Err(e) => return format!("failed: {e}"),
        };
        let (figures, errors) = self.figure_maps(&e.figures);
        row.insert("figures".into(), Json::Object(figures));
        row.insert("errors".into(), Json::Object(errors));
        let score: f64 = self
            .desc
            .file
            .objective
            .iter()
            .map(|t| {
                let m = fom::check::figure_value(
                    &e.figures,
                    t.value.figure,
                    t.value.obstacle.as_deref(),
                )
                .map_or(0.0, |m| m.value);
                t.value.weight * m
            })
            .sum();
        row.insert("score".into(), json!(score));
        "ok".to_string()
    }

    fn figure_maps(&self, f: &Figures) -> (Map<String, Json>, Map<String, Json>) {
        let mut values = Map::new();
        let mut errors = Map::new();
        for (fig, obstacle) in self.figure_columns() {
            let m = fom::check::figure_value(f, fig, obstacle.as_deref()).unwrap_or(fom::Measure {
                value: f64::NAN,
                error: f64::NAN,
            });
            let key = column_name(fig, obstacle.as_deref());
            values.insert(key.clone(), json!(m.value));
            errors.insert(key, json!(m.error));
        }
        (values, errors)
    }
}

/// `figure` or `figure[obstacle]`.
pub fn column_name(f: Figure, obstacle: Option<&str>) -> String {
    match obstacle {
        Some(o) => format!("{}[{o}]", f.name()),
        None => f.name().to_string(),
    }
}
