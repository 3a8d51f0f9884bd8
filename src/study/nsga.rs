//! The multi-objective search: NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002) over
//! every parameter of a study at once, continuous and discrete, pushing the whole Pareto
//! front of its `pareto` figures.
//!
//! Why NSGA-II: a study's front is what the designer reads, so the search should move all
//! of it at once, not one scalarisation at a time; the figures are noisy (each has an
//! error estimate), and a population-based method that ranks by domination needs no
//! gradients and no weights. Its genes carry the discrete choices (joint counts, joint
//! types, axes) beside the lengths and radii, so a layout that no sampled design has is
//! reached by crossover and mutation: the search is mixed discrete and continuous.
//!
//! - **Genes:** one per parameter in the unit interval. A continuous one is the value's
//!   place in its range; a discrete one is choice k of n, held as (k + 1/2)/n.
//! - **First population:** the best sampled designs (they are already evaluated, and cost
//!   nothing), by the ranking below.
//! - **Ranking** (Deb's constrained domination): feasible designs first, by non-dominated
//!   rank and then crowding distance; then infeasible ones by their violation (a design
//!   that cannot be built or evaluated last).
//! - **Offspring:** binary tournaments; bounded simulated binary crossover (eta 15) on the
//!   continuous genes and uniform crossover on the discrete ones; polynomial mutation
//!   (eta 20) and, for a discrete gene, a change to another choice, each gene with
//!   probability 1/(parameters). A child equal to a design already evaluated is mutated
//!   again (ten tries) rather than evaluated twice.
//! - **Budget:** `evaluations` new designs at most, counting those that break a
//!   constraint (their figures are not computed: they are ranked by the violation
//!   alone); the last generation is cut to fit.
//!
//! Deterministic: one seeded ChaCha stream drives every choice, and a generation's
//! children are evaluated in parallel but kept in their order. Resumable: every evaluated
//! child is appended to `pareto_search.jsonl` as it finishes; a rerun replays the same
//! choices and takes each child's row from the file instead of evaluating it again, so a
//! killed search continues where it stopped. When the search is done the file is
//! rewritten in child order, so its bytes do not depend on threads or interruptions.

use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::row::{ParetoAxis, Row, RowId, Status, Value};
use super::space;
use super::{RunError, Study, StudyError};
use crate::spec::study::{ParameterSpec, ParetoSearchSpec};

/// The file a search keeps its children in.
pub const FILE: &str = "pareto_search.jsonl";

/// What the search did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ParetoSearch {
    pub population: usize,
    /// Generations of children (the first population not counted).
    pub generations: usize,
    /// Designs evaluated (the samples not counted).
    pub evaluations: usize,
    /// How many of them came from an earlier, interrupted run's file.
    pub resumed: usize,
    /// Every child, in the order they were made (`nsga-K`).
    pub history: Vec<Row>,
}

/// The first line of the search's file: what it belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    study: String,
    fingerprint: String,
    population: usize,
    evaluations: usize,
    seed: u64,
}

/// One member of the population.
#[derive(Clone)]
struct Member {
    genes: Vec<f64>,
    /// The `pareto` figures, larger is better (None: infeasible or not evaluated).
    objectives: Option<Vec<f64>>,
    /// 0 when feasible; infinite when it cannot be built or evaluated.
    violation: f64,
    /// Ties are broken by this (samples first, then children in order).
    order: usize,
}

fn is_discrete(p: &ParameterSpec) -> Option<usize> {
    match p {
        ParameterSpec::Length { .. } | ParameterSpec::Radius { .. } => None,
        _ => Some(space::choice_names(p).len().max(1)),
    }
}

/// A gene moved to its canonical value (a discrete one to its choice's centre).
fn canonical(p: &ParameterSpec, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    match is_discrete(p) {
        None => u,
        Some(n) => {
            let k = ((u * n as f64) as usize).min(n - 1);
            (k as f64 + 0.5) / n as f64
        }
    }
}

fn key(values: &[Value]) -> String {
    serde_json::to_string(values).expect("values serialise")
}

/// A row as a member: its objectives when feasible, else its violation.
fn member(study: &Study, axes: &[ParetoAxis], genes: Vec<f64>, row: &Row, order: usize) -> Member {
    let objectives = (row.status == Status::Ok)
        .then(|| {
            axes.iter()
                .map(|a| row.figures.get(&a.column).map(|v| a.sign() * v))
                .collect::<Option<Vec<f64>>>()
        })
        .flatten()
        .filter(|o| o.iter().all(|v| v.is_finite()));
    let violation = match (row.status, &objectives) {
        (Status::Ok, Some(_)) => 0.0,
        (Status::Infeasible, _) => row.violation.unwrap_or_else(|| {
            study.violation(
                row.reach.unwrap_or(f64::INFINITY),
                row.total_length.unwrap_or(f64::INFINITY),
                row.mass.unwrap_or(f64::INFINITY),
            )
        }),
        _ => f64::INFINITY,
    };
    Member {
        genes,
        objectives,
        violation: if violation.is_nan() {
            f64::INFINITY
        } else {
            violation
        },
        order,
    }
}

/// Rank and crowding distance of each member (lower rank, then larger crowding, is
/// better).
// The crowding loop runs over objectives, indexing each point's coordinate.
#[allow(clippy::needless_range_loop)]
fn rank(members: &[Member]) -> Vec<(usize, f64)> {
    let feasible: Vec<usize> = (0..members.len())
        .filter(|&i| members[i].objectives.is_some())
        .collect();
    let points: Vec<Vec<f64>> = feasible
        .iter()
        .map(|&i| members[i].objectives.clone().expect("feasible"))
        .collect();
    let ranks = super::pareto::ranks(&points);
    let mut out = vec![(usize::MAX, 0.0); members.len()];
    let top = ranks.iter().copied().max().map_or(0, |r| r + 1);
    for r in 0..top {
        let front: Vec<usize> = (0..feasible.len()).filter(|&k| ranks[k] == r).collect();
        let mut crowd = vec![0.0f64; front.len()];
        let d = points.first().map_or(0, Vec::len);
        for m in 0..d {
            let mut order: Vec<usize> = (0..front.len()).collect();
            order.sort_by(|&a, &b| {
                points[front[a]][m].total_cmp(&points[front[b]][m]).then(
                    members[feasible[front[a]]]
                        .order
                        .cmp(&members[feasible[front[b]]].order),
                )
            });
            let lo = points[front[order[0]]][m];
            let hi = points[front[order[order.len() - 1]]][m];
            crowd[order[0]] = f64::INFINITY;
            crowd[order[order.len() - 1]] = f64::INFINITY;
            if hi > lo {
                for w in 1..order.len().saturating_sub(1) {
                    crowd[order[w]] += (points[front[order[w + 1]]][m]
                        - points[front[order[w - 1]]][m])
                        / (hi - lo);
                }
            }
        }
        for (k, &f) in front.iter().enumerate() {
            out[feasible[f]] = (r, crowd[k]);
        }
    }
    // Infeasible members after every feasible rank, by violation.
    let mut infeasible: Vec<usize> = (0..members.len())
        .filter(|&i| members[i].objectives.is_none())
        .collect();
    infeasible.sort_by(|&a, &b| {
        members[a]
            .violation
            .total_cmp(&members[b].violation)
            .then(members[a].order.cmp(&members[b].order))
    });
    for (k, &i) in infeasible.iter().enumerate() {
        out[i] = (top + k, 0.0);
    }
    out
}

/// The `n` best members, best first.
fn best(members: Vec<Member>, n: usize) -> Vec<Member> {
    let ranks = rank(&members);
    let mut idx: Vec<usize> = (0..members.len()).collect();
    idx.sort_by(|&a, &b| {
        ranks[a]
            .0
            .cmp(&ranks[b].0)
            .then(ranks[b].1.total_cmp(&ranks[a].1))
            .then(members[a].order.cmp(&members[b].order))
    });
    idx.truncate(n);
    idx.into_iter().map(|i| members[i].clone()).collect()
}

/// Bounded simulated binary crossover of two genes in [0, 1].
fn sbx(rng: &mut ChaCha8Rng, x1: f64, x2: f64, eta: f64) -> (f64, f64) {
    if (x1 - x2).abs() < 1e-14 {
        return (x1, x2);
    }
    let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
    let u: f64 = rng.random();
    let spread = |beta: f64| {
        let alpha = 2.0 - beta.powf(-(eta + 1.0));
        if u <= 1.0 / alpha {
            (u * alpha).powf(1.0 / (eta + 1.0))
        } else {
            (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
        }
    };
    let b1 = spread(1.0 + 2.0 * y1 / (y2 - y1));
    let c1 = 0.5 * ((y1 + y2) - b1 * (y2 - y1));
    let b2 = spread(1.0 + 2.0 * (1.0 - y2) / (y2 - y1));
    let c2 = 0.5 * ((y1 + y2) + b2 * (y2 - y1));
    let (c1, c2) = (c1.clamp(0.0, 1.0), c2.clamp(0.0, 1.0));
    if rng.random_bool(0.5) {
        (c2, c1)
    } else {
        (c1, c2)
    }
}

/// Bounded polynomial mutation of a gene in [0, 1].
fn polynomial(rng: &mut ChaCha8Rng, y: f64, eta: f64) -> f64 {
    let u: f64 = rng.random();
    let pow = 1.0 / (eta + 1.0);
    let dq = if u < 0.5 {
        let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - y).powf(eta + 1.0);
        v.powf(pow) - 1.0
    } else {
        let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * y.powf(eta + 1.0);
        1.0 - v.powf(pow)
    };
    (y + dq).clamp(0.0, 1.0)
}

/// Mutate each gene with probability `pm` (at least one gene when `force`).
fn mutate(rng: &mut ChaCha8Rng, params: &[ParameterSpec], genes: &mut [f64], pm: f64, force: bool) {
    let forced = force.then(|| rng.random_range(0..genes.len()));
    for (i, p) in params.iter().enumerate() {
        if !(rng.random_bool(pm) || forced == Some(i)) {
            continue;
        }
        genes[i] = match is_discrete(p) {
            None => polynomial(rng, genes[i], 20.0),
            Some(1) => genes[i],
            Some(n) => {
                let k = ((genes[i] * n as f64) as usize).min(n - 1);
                let other = (k + rng.random_range(1..n)) % n;
                (other as f64 + 0.5) / n as f64
            }
        };
    }
}

/// Two children of two parents.
fn cross(rng: &mut ChaCha8Rng, params: &[ParameterSpec], a: &[f64], b: &[f64]) -> [Vec<f64>; 2] {
    let (mut c1, mut c2) = (a.to_vec(), b.to_vec());
    if rng.random_bool(0.9) {
        for (i, p) in params.iter().enumerate() {
            match is_discrete(p) {
                None => {
                    if rng.random_bool(0.5) {
                        (c1[i], c2[i]) = sbx(rng, a[i], b[i], 15.0);
                    }
                }
                Some(_) => {
                    if rng.random_bool(0.5) {
                        (c1[i], c2[i]) = (b[i], a[i]);
                    }
                }
            }
        }
    }
    [c1, c2]
}

fn tournament(rng: &mut ChaCha8Rng, ranks: &[(usize, f64)], members: &[Member]) -> usize {
    let (a, b) = (
        rng.random_range(0..members.len()),
        rng.random_range(0..members.len()),
    );
    let better = ranks[a]
        .0
        .cmp(&ranks[b].0)
        .then(ranks[b].1.total_cmp(&ranks[a].1))
        .then(members[a].order.cmp(&members[b].order));
    if better.is_le() { a } else { b }
}

/// Read the rows an earlier run of this search left (None when there is no file, or it
/// belongs to another study or settings: then the search starts over). A torn last
/// line is ignored.
fn earlier(path: &Path, header: &Header) -> BTreeMap<String, Row> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return BTreeMap::new();
    };
    let mut lines = text.lines();
    let same = lines
        .next()
        .and_then(|l| serde_json::from_str::<Header>(l).ok())
        .is_some_and(|h| &h == header);
    if !same {
        return BTreeMap::new();
    }
    lines
        .filter_map(|l| serde_json::from_str::<Row>(l).ok())
        .map(|r| (r.index.to_string(), r))
        .collect()
}

/// Run the search of `spec` from the study's sampled rows, keeping its children in
/// `dir/pareto_search.jsonl`. `progress(done, total)` is called as children finish.
pub fn search(
    study: &Study,
    dir: &Path,
    sampled: &[Row],
    spec: &ParetoSearchSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<ParetoSearch, StudyError> {
    let params = &study.params;
    let population = spec.population.div_ceil(2) * 2;
    let header = Header {
        study: study.desc.name.clone(),
        fingerprint: study.fingerprint.clone(),
        population,
        evaluations: spec.evaluations,
        seed: spec.seed,
    };
    let path = dir.join(FILE);
    let io = |source| StudyError::Io {
        path: path.clone(),
        source,
    };
    let known = earlier(&path, &header);
    // Start the file again: the header, then the rows already known, then each child as
    // it finishes.
    let mut text = serde_json::to_string(&header).expect("serialises") + "\n";
    for r in known.values() {
        text += &(serde_json::to_string(r).expect("rows serialise") + "\n");
    }
    crate::spec::output::write_atomic(&path, text.as_bytes()).map_err(io)?;
    let file = Mutex::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(io)?,
    );

    let axes = study.header().pareto;
    let values_of = |genes: &[f64]| -> Vec<Value> {
        params
            .iter()
            .zip(genes)
            .map(|(p, &u)| space::value_at(p, u))
            .collect()
    };
    let mut seen: HashSet<String> = HashSet::new();
    let mut pool: Vec<Member> = Vec::new();
    for row in sampled.iter().filter(|r| r.design().is_some()) {
        let i = row.design().expect("sampled");
        let Some(u) = study.points.get(i) else {
            continue;
        };
        let genes: Vec<f64> = params
            .iter()
            .zip(u)
            .map(|(p, &x)| canonical(p, x))
            .collect();
        seen.insert(key(&study.values(i)));
        pool.push(member(study, &axes, genes, row, i));
    }
    if pool.is_empty() {
        return Err(super::OptimiserError::NoFeasible.into());
    }
    let base_order = study.len();
    let mut parents = best(pool, population);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let pm = 1.0 / params.len().max(1) as f64;
    let mut history: Vec<Row> = Vec::new();
    let mut generations = 0;
    let mut resumed = 0;
    let done = std::sync::atomic::AtomicUsize::new(0);
    while history.len() < spec.evaluations {
        let ranks = rank(&parents);
        let want = population.min(spec.evaluations - history.len());
        // Each child's genes and the design they make.
        let mut children: Vec<(Vec<f64>, Vec<Value>)> = Vec::new();
        // A small discrete space can run out of new designs: give up after many pairs
        // that bring none.
        let mut barren = 0;
        while children.len() < want && barren < 100 {
            let before = children.len();
            let a = tournament(&mut rng, &ranks, &parents);
            let b = tournament(&mut rng, &ranks, &parents);
            for mut c in cross(&mut rng, params, &parents[a].genes, &parents[b].genes) {
                mutate(&mut rng, params, &mut c, pm, false);
                let mut v = values_of(&c);
                for _ in 0..10 {
                    if !seen.contains(&key(&v)) {
                        break;
                    }
                    mutate(&mut rng, params, &mut c, pm, true);
                    v = values_of(&c);
                }
                if children.len() < want && seen.insert(key(&v)) {
                    children.push((c, v));
                }
            }
            barren = if children.len() == before {
                barren + 1
            } else {
                0
            };
        }
        if children.is_empty() {
            break;
        }
        let first = history.len();
        let labels: Vec<String> = (0..children.len())
            .map(|k| format!("nsga-{}", first + k))
            .collect();
        resumed += labels.iter().filter(|l| known.contains_key(*l)).count();
        let rows: Vec<Result<Row, StudyError>> = children
            .par_iter()
            .zip(&labels)
            .map(|((_, values), label)| {
                let row = match known.get(label) {
                    Some(r) if r.parameters == study.parameters_of(values) => r.clone(),
                    _ => {
                        // A child that breaks a constraint is ranked by its violation
                        // alone, so its figures are not computed.
                        let row =
                            study.evaluate_values(RowId::Label(label.clone()), values, &study.eval);
                        let line = serde_json::to_string(&row).expect("rows serialise") + "\n";
                        let mut f = file.lock().unwrap_or_else(|e| e.into_inner());
                        f.write_all(line.as_bytes())
                            .and_then(|()| f.flush())
                            .map_err(|source| StudyError::Io {
                                path: path.clone(),
                                source,
                            })?;
                        row
                    }
                };
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(n, spec.evaluations);
                Ok(row)
            })
            .collect();
        let mut next = parents;
        for (k, (row, (genes, _))) in rows.into_iter().zip(children).enumerate() {
            let row = row?;
            next.push(member(study, &axes, genes, &row, base_order + first + k));
            history.push(row);
        }
        parents = best(next, population);
        generations += 1;
    }
    drop(file);
    // The finished file, in child order.
    let mut text = serde_json::to_string(&header).expect("serialises") + "\n";
    for r in &history {
        text += &(serde_json::to_string(r).expect("rows serialise") + "\n");
    }
    crate::spec::output::write_atomic(&path, text.as_bytes()).map_err(io)?;
    Ok(ParetoSearch {
        population,
        generations,
        evaluations: history.len(),
        resumed,
        history,
    })
}

/// The children a finished (or interrupted) search left in `dir`, in child order; empty
/// when there is no file.
pub fn read(dir: &Path) -> Result<Vec<Row>, StudyError> {
    let path = dir.join(FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => return Err(StudyError::Io { path, source }),
    };
    text.lines()
        .enumerate()
        .skip(1)
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            serde_json::from_str(l).map_err(|e| {
                RunError::BadFile {
                    at: format!("{}:{}", path.display(), k + 1),
                    why: e.to_string(),
                }
                .into()
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_stay_in_the_unit_interval_and_keep_choices() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..2000 {
            let (a, b): (f64, f64) = (rng.random(), rng.random());
            let (c, d) = sbx(&mut rng, a, b, 15.0);
            assert!((0.0..=1.0).contains(&c) && (0.0..=1.0).contains(&d));
            let m = polynomial(&mut rng, a, 20.0);
            assert!((0.0..=1.0).contains(&m));
        }
        // SBX keeps the parents' mean when neither child is clamped.
        let (c, d) = sbx(&mut ChaCha8Rng::seed_from_u64(3), 0.4, 0.6, 15.0);
        assert!((c + d - 1.0).abs() < 1e-12);
        // A forced mutation of a discrete gene always picks another choice.
        let p = vec![ParameterSpec::JointCount {
            name: "n".into(),
            choices: vec![3, 4, 5],
        }];
        for _ in 0..50 {
            let mut g = vec![canonical(&p[0], 0.5)];
            mutate(&mut rng, &p, &mut g, 0.0, true);
            assert_ne!(space::value_at(&p[0], g[0]), Value::Count(4));
            assert_eq!(g[0], canonical(&p[0], g[0]));
        }
    }

    #[test]
    fn ranking_puts_feasible_fronts_first() {
        let m = |o: Option<Vec<f64>>, v: f64, order: usize| Member {
            genes: vec![],
            objectives: o,
            violation: v,
            order,
        };
        let ms = vec![
            m(Some(vec![1.0, 0.0]), 0.0, 0),
            m(Some(vec![0.0, 1.0]), 0.0, 1),
            m(Some(vec![0.5, 0.5]), 0.0, 2),
            m(Some(vec![0.0, 0.0]), 0.0, 3),
            m(None, 0.5, 4),
            m(None, f64::INFINITY, 5),
            m(None, 0.1, 6),
        ];
        let r = rank(&ms);
        assert_eq!(
            r.iter().map(|x| x.0).collect::<Vec<_>>(),
            vec![0, 0, 0, 1, 3, 4, 2]
        );
        // The ends of a front are infinitely crowded, the middle finitely.
        assert!(r[0].1.is_infinite() && r[1].1.is_infinite() && r[2].1.is_finite());
        let b: Vec<usize> = best(ms, 4).iter().map(|m| m.order).collect();
        assert_eq!(b, vec![0, 1, 2, 3]);
    }
}
