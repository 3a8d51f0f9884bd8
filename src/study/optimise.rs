//! The optimiser: local searches from the best sampled designs, each with its own
//! discrete choices, over the continuous parameters (lengths, radii) in unit coordinates.
//!
//! 1. Leaders: the `particles` best sampled designs (feasible, ranked by score).
//! 2. From each leader, Nelder-Mead (argmin) in the unit cube of the continuous
//!    parameters, with a first simplex of the samples' spacing around the leader itself.
//!    The budget (`evaluations`, default: as many as the samples) is spent mostly near
//!    the best: half on the first leader, the rest shared by the others.
//! 3. Constraints enter as an exact penalty: an infeasible candidate is evaluated anyway
//!    and costs its score less `penalty` times its relative violation, so that the search
//!    can follow an optimum that lies on a constraint (it usually does: a longer arm
//!    reaches more).
//! 4. The best sample and the [`VERIFIED`] best candidates are evaluated again on a finer
//!    lattice at half the tolerance. The best candidate there is the optimum; it counts as
//!    an improvement only when it beats the best sample there by more than their combined
//!    error estimate.
//!
//! Every step is seeded and evaluates one design at a time (each design's grid in
//! parallel), so the result is the same for any thread count.

use std::collections::HashMap;
use std::sync::Mutex;

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::neldermead::NelderMead;

use super::row::{Row, RowId, Status, Value};
use super::space;
use super::{OptimiserError, RunError, Study, StudyError};
use crate::fom::EvalOptions;
use crate::spec::study::{OptimiserSpec, ParameterSpec};

/// How many of the best candidates (by their score at the study's tolerance) are
/// evaluated again at the verification resolution; the best of them there is the optimum.
pub const VERIFIED: usize = 3;

/// What the optimiser did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Optimum {
    /// The sampled design the best search started from.
    pub from_design: usize,
    /// Designs evaluated by the searches (the verification runs not counted).
    pub evaluations: usize,
    /// Whether the optimum beats the best sample by more than their errors, at the
    /// verification resolution (when it beats it by less, the two are tied).
    pub improved: bool,
    /// The best sample, evaluated again at the verification resolution.
    pub best_sample: Row,
    /// The optimum: the best search result, or the best sample when nothing scored
    /// higher, at the verification resolution.
    pub optimum: Row,
    /// The coarsest level of the verification runs (nodes per axis).
    pub verification_resolution: usize,
    /// Every candidate, in evaluation order.
    pub history: Vec<Row>,
    /// The best [`VERIFIED`] candidates at the verification resolution, in the order of
    /// their scores at the study's tolerance (empty when no candidate was feasible).
    pub verified: Vec<Row>,
}

struct Search<'a> {
    study: &'a Study,
    /// Which search (each has its own discrete choices).
    id: usize,
    continuous: Vec<usize>,
    base: Vec<Value>,
    penalty: f64,
    budget: usize,
    state: &'a Mutex<State>,
    /// Called with (candidates so far, total work).
    progress: &'a (dyn Fn(usize, usize) + Sync),
    total: usize,
}

#[derive(Default)]
struct State {
    history: Vec<Row>,
    /// Costs by (search, continuous coordinates' bits): a simplex revisits points.
    cache: HashMap<(usize, Vec<u64>), f64>,
    /// (cost, values) of every feasible candidate, in evaluation order.
    feasible: Vec<(f64, Vec<Value>)>,
}

impl Search<'_> {
    fn values(&self, u: &[f64]) -> Vec<Value> {
        let mut v = self.base.clone();
        for (k, &i) in self.continuous.iter().enumerate() {
            v[i] = space::value_at(&self.study.params[i], u[k].clamp(0.0, 1.0));
        }
        v
    }
}

impl CostFunction for &Search<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        let values = self.values(u);
        let key = (
            self.id,
            values
                .iter()
                .filter_map(|v| match v {
                    Value::Real(x) => Some(x.to_bits()),
                    _ => None,
                })
                .collect::<Vec<u64>>(),
        );
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(&c) = st.cache.get(&key) {
            return Ok(c);
        }
        if st.history.len() >= self.budget {
            // Out of budget: no more designs; the simplex collapses onto what it has.
            return Ok(f64::MAX);
        }
        let id = RowId::Label(format!("opt-{}", st.history.len()));
        let row = self.study.evaluate_candidate(id, &values, &self.study.eval);
        let cost = cost_of(&row, self.penalty);
        // The optimum is the best feasible candidate: an infeasible one whose penalty
        // is smaller than its lead in score guides the search, but is no answer.
        let feasible = row.status == Status::Ok;
        st.history.push(row);
        st.cache.insert(key, cost);
        (self.progress)(st.history.len(), self.total);
        if feasible {
            st.feasible.push((cost, values));
        }
        Ok(cost)
    }
}

/// Minus the score, plus the penalty times the relative constraint violation; invalid
/// or failed designs cost the most.
fn cost_of(row: &Row, penalty: f64) -> f64 {
    match (row.status, row.score) {
        (Status::Ok, Some(s)) => -s,
        (Status::Infeasible, Some(s)) => -s + penalty * row.violation.unwrap_or(1.0),
        _ => 1e300,
    }
}

/// The verification runs' accuracy: a lattice twice as fine at half the tolerance.
pub fn verification_options(study: &Study) -> EvalOptions {
    EvalOptions {
        resolution: study.eval.resolution * 2 - 1,
        tolerance: study.eval.tolerance.map(|t| match t {
            crate::fom::Tolerance::Absolute(a) => crate::fom::Tolerance::Absolute(a / 2.0),
            crate::fom::Tolerance::Relative(r) => crate::fom::Tolerance::Relative(r / 2.0),
        }),
        ..study.eval.clone()
    }
}

/// Write `optimum.json` (the decision and both verified rows) and `optimiser.jsonl`
/// (every candidate) into `dir`, atomically.
pub fn write(dir: &std::path::Path, o: &Optimum) -> Result<(), StudyError> {
    let io = |path: std::path::PathBuf| {
        move |source| StudyError::Io {
            path: path.clone(),
            source,
        }
    };
    let mut lines = String::new();
    for h in &o.history {
        lines.push_str(&serde_json::to_string(h).expect("rows serialise"));
        lines.push('\n');
    }
    let p = dir.join("optimiser.jsonl");
    crate::spec::output::write_atomic(&p, lines.as_bytes()).map_err(io(p.clone()))?;
    let doc = serde_json::json!({
        "from_design": o.from_design,
        "evaluations": o.evaluations,
        "improved": o.improved,
        "verification_resolution": o.verification_resolution,
        "best_sample": o.best_sample,
        "optimum": o.optimum,
        "verified": o.verified,
    });
    let p = dir.join("optimum.json");
    let text = format!(
        "{}\n",
        serde_json::to_string_pretty(&doc).expect("serialises")
    );
    crate::spec::output::write_atomic(&p, text.as_bytes()).map_err(io(p.clone()))
}

/// The optimiser's record in a run directory (`optimum.json` and `optimiser.jsonl`, as
/// [`write()`] leaves them); None when the run has none.
pub fn read(dir: &std::path::Path) -> Result<Option<Optimum>, StudyError> {
    let p = dir.join("optimum.json");
    let text = match std::fs::read_to_string(&p) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(StudyError::Io { path: p, source }),
    };
    let bad = |why: String| {
        StudyError::from(RunError::BadFile {
            at: p.display().to_string(),
            why,
        })
    };
    let doc: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let row = |k: &str| -> Result<Row, StudyError> {
        serde_json::from_value(doc[k].clone()).map_err(|e| bad(format!("{k}: {e}")))
    };
    let count = |k: &str| doc[k].as_u64().map(|v| v as usize);
    let (Some(from_design), Some(evaluations), Some(verification_resolution), Some(improved)) = (
        count("from_design"),
        count("evaluations"),
        count("verification_resolution"),
        doc["improved"].as_bool(),
    ) else {
        return Err(bad(
            "expected from_design, evaluations, verification_resolution and improved".into(),
        ));
    };
    let h = dir.join("optimiser.jsonl");
    let mut history = Vec::new();
    if let Ok(lines) = std::fs::read_to_string(&h) {
        for (k, line) in lines
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            history.push(serde_json::from_str(line).map_err(|e| {
                StudyError::from(RunError::BadFile {
                    at: format!("{}:{}", h.display(), k + 1),
                    why: e.to_string(),
                })
            })?);
        }
    }
    Ok(Some(Optimum {
        from_design,
        evaluations,
        improved,
        best_sample: row("best_sample")?,
        optimum: row("optimum")?,
        verification_resolution,
        history,
        verified: match &doc["verified"] {
            serde_json::Value::Null => Vec::new(),
            v => serde_json::from_value(v.clone()).map_err(|e| bad(format!("verified: {e}")))?,
        },
    }))
}

/// Optimise from the sampled rows `sampled` (the study's results). `progress(done,
/// total)` is called as candidates and verifications finish (the total is the budget
/// The optimiser of a whole run in `dir`: from its results, with its record written
/// there (`optimum.json`, `optimiser.jsonl`).
pub fn optimise_run(
    study: &Study,
    dir: &std::path::Path,
    o: &OptimiserSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Optimum, StudyError> {
    let (_, rows) = super::run::read_results(&dir.join("results.jsonl"))?;
    let optimum = optimise(study, &rows, o, progress)?;
    write(dir, &optimum)?;
    Ok(optimum)
}

/// plus the verification runs: a search that converges early finishes below it).
pub fn optimise(
    study: &Study,
    sampled: &[Row],
    o: &OptimiserSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Optimum, StudyError> {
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
        return Err(OptimiserError::NoContinuous.into());
    }
    let mut ranked: Vec<&Row> = sampled
        .iter()
        .filter(|r| r.is_ok() && r.design().is_some())
        .collect();
    ranked.sort_by(|a, b| {
        b.score_or_worst()
            .total_cmp(&a.score_or_worst())
            .then(a.design().cmp(&b.design()))
    });
    let Some(first) = ranked.first() else {
        return Err(OptimiserError::NoFeasible.into());
    };
    let from_design = first.design().expect("sampled rows have indices");
    let d = continuous.len();
    let budget = o.evaluations.unwrap_or(study.len()).max(d + 1);
    let leaders: Vec<usize> = ranked
        .iter()
        .take(o.particles.max(1))
        .filter_map(|r| r.design())
        .collect();
    // The samples' spacing in the unit cube of the continuous parameters.
    let spacing = (1.0 / (study.len().max(1) as f64).powf(1.0 / d as f64)).clamp(0.01, 0.25);
    let penalty = 10.0 * (first.score_or_worst().abs() + 1.0);
    let state = Mutex::new(State::default());
    let fail = |e: Error| StudyError::from(OptimiserError::Search(e.to_string()));
    let mut spent = 0usize;
    for (k, &leader) in leaders.iter().enumerate() {
        // Half the budget on the best leader, the rest in equal parts.
        let share = if k == 0 {
            if leaders.len() == 1 {
                budget
            } else {
                budget / 2
            }
        } else {
            (budget - budget / 2) / (leaders.len() - 1)
        };
        let limit = (spent + share).min(budget);
        let u0: Vec<f64> = continuous
            .iter()
            .map(|&i| study.points[leader][i])
            .collect();
        let search = Search {
            study,
            id: k,
            continuous: continuous.clone(),
            base: study.values(leader),
            penalty,
            budget: limit,
            state: &state,
            progress,
            total: budget + 1 + VERIFIED,
        };
        let mut simplex = vec![u0.clone()];
        for j in 0..d {
            let mut v = u0.clone();
            v[j] = if v[j] + spacing <= 1.0 {
                v[j] + spacing
            } else {
                v[j] - spacing
            };
            simplex.push(v);
        }
        let nm = NelderMead::new(simplex)
            .with_sd_tolerance(1e-7)
            .map_err(fail)?;
        Executor::new(&search, nm)
            .configure(|s| s.max_iters(o.iterations.max(1)))
            .run()
            .map_err(fail)?;
        spent = state
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .history
            .len();
        if spent >= budget {
            break;
        }
    }
    let st = state.into_inner().unwrap_or_else(|e| e.into_inner());
    // Verify on a finer lattice at half the tolerance: the best sample and the best
    // candidate.
    let fine = verification_options(study);
    let total = st.history.len() + 1 + VERIFIED;
    let best_sample = study.evaluate_values(
        RowId::Design(from_design),
        &study.values(from_design),
        &fine,
    );
    progress(st.history.len() + 1, total);
    // The leading candidates, not only the first: at the study's tolerance their scores
    // are within each other's errors, and the finer evaluation ranks them.
    let mut leading: Vec<&(f64, Vec<Value>)> = st.feasible.iter().collect();
    leading.sort_by(|a, b| a.0.total_cmp(&b.0));
    leading.dedup_by(|a, b| a.1 == b.1);
    let verified: Vec<Row> = leading
        .iter()
        .take(VERIFIED)
        .enumerate()
        .map(|(k, (_, v))| {
            let row = study.evaluate_values(RowId::Label(format!("verified-{k}")), v, &fine);
            progress(st.history.len() + 2 + k, total);
            row
        })
        .collect();
    progress(total, total);
    let candidate = verified
        .iter()
        .filter(|r| r.is_ok())
        .max_by(|a, b| a.score_or_worst().total_cmp(&b.score_or_worst()))
        .map(|r| {
            let mut r = r.clone();
            r.index = RowId::Label("optimum".into());
            r
        });
    let beats = |c: &Row| {
        c.is_ok()
            && best_sample.is_ok()
            && c.score_or_worst() - best_sample.score_or_worst()
                > c.score_error.unwrap_or(0.0) + best_sample.score_error.unwrap_or(0.0)
    };
    let improved = candidate.as_ref().is_some_and(beats);
    let better = candidate
        .as_ref()
        .is_some_and(|c| c.is_ok() && c.score_or_worst() > best_sample.score_or_worst());
    let optimum = match candidate {
        Some(c) if better => c,
        _ => {
            let mut b = best_sample.clone();
            b.index = RowId::Label("optimum".into());
            b
        }
    };
    Ok(Optimum {
        from_design,
        evaluations: st.history.len(),
        improved,
        best_sample,
        optimum,
        verification_resolution: fine.resolution,
        history: st.history,
        verified,
    })
}
