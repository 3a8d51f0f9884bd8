//! The optimiser: particle swarm (argmin) over the continuous parameters, in unit
//! coordinates within their bounds, with the discrete parameters held at the best sampled
//! design's values; then Nelder-Mead (argmin) from the swarm's best to polish. Both are
//! seeded and evaluate designs one at a time, so the result is deterministic. The cost is
//! minus the study's score; a design that is invalid, infeasible or fails costs 1e9.

use std::sync::Mutex;

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use serde_json::{Value as Json, json};

use super::space::{self, Value};
use super::{Study, StudyError};
use crate::spec::study::{OptimiserSpec, ParameterSpec};

struct Objective<'a> {
    study: &'a Study,
    base: Vec<Value>,
    continuous: Vec<usize>,
    history: Mutex<Vec<Json>>,
}

impl Objective<'_> {
    fn values(&self, u: &[f64]) -> Vec<Value> {
        let mut v = self.base.clone();
        for (k, &i) in self.continuous.iter().enumerate() {
            v[i] = space::value_at(&self.study.params[i], u[k].clamp(0.0, 1.0));
        }
        v
    }
}

impl CostFunction for &Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        let mut history = self.history.lock().unwrap_or_else(|e| e.into_inner());
        let id = format!("opt-{}", history.len());
        let row = self.study.evaluate_values(json!(id), &self.values(u));
        let cost = if row["status"] == "ok" {
            -row["score"].as_f64().unwrap_or(f64::NEG_INFINITY)
        } else {
            1e9
        };
        history.push(row);
        Ok(cost)
    }
}

/// Optimise from the best sampled design (`best_index`): the optimum's row and every
/// evaluated candidate's row, in evaluation order.
pub fn optimise(
    study: &Study,
    best_index: usize,
    o: &OptimiserSpec,
) -> Result<(Json, Vec<Json>), StudyError> {
    let continuous: Vec<usize> = study
        .params
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            matches!(
                p,
                ParameterSpec::Length { .. } | ParameterSpec::Radius { .. }
            )
        })
        .map(|(i, _)| i)
        .collect();
    if continuous.is_empty() {
        return Err(StudyError::Invalid(
            "the optimiser needs a continuous parameter (length or radius)".into(),
        ));
    }
    let obj = Objective {
        study,
        base: study.values(best_index),
        continuous: continuous.clone(),
        history: Mutex::new(Vec::new()),
    };
    let d = continuous.len();
    let fail = |e: Error| StudyError::Invalid(format!("optimiser: {e}"));
    let swarm = ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), o.particles.max(2))
        .with_rng_generator(rand_chacha::ChaCha8Rng::seed_from_u64(o.seed));
    let res = Executor::new(&obj, swarm)
        .configure(|s| s.max_iters(o.iterations))
        .run()
        .map_err(fail)?;
    let mut best: Vec<f64> = res
        .state()
        .get_best_param()
        .map(|p| p.position.clone())
        .unwrap_or_else(|| study.points[best_index].clone());
    if o.polish > 0 {
        let mut simplex = vec![best.clone()];
        for k in 0..d {
            let mut v = best.clone();
            v[k] = if v[k] > 0.5 { v[k] - 0.05 } else { v[k] + 0.05 };
            simplex.push(v);
        }
        let nm = NelderMead::new(simplex)
            .with_sd_tolerance(1e-4)
            .map_err(fail)?;
        let res = Executor::new(&obj, nm)
            .configure(|s| s.max_iters(o.polish))
            .run()
            .map_err(fail)?;
        if let Some(p) = res.state().get_best_param() {
            best = p.clone();
        }
    }
    let history = obj.history.into_inner().unwrap_or_else(|e| e.into_inner());
    let row = study.evaluate_values(
        json!("optimum"),
        &obj_values(study, best_index, &continuous, &best),
    );
    Ok((row, history))
}

fn obj_values(study: &Study, best_index: usize, continuous: &[usize], u: &[f64]) -> Vec<Value> {
    let mut v = study.values(best_index);
    for (k, &i) in continuous.iter().enumerate() {
        v[i] = space::value_at(&study.params[i], u[k].clamp(0.0, 1.0));
    }
    v
}
