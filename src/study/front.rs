//! The Pareto front of a study's designs over its `pareto` figures, with the errors of
//! every point, the [`hypervolume`](super::hypervolume) and its error, and which points
//! are tied within their errors.
//!
//! Values are in each figure's own units and sense (as the results hold them); inside,
//! every objective is multiplied by [`ParetoAxis::sign`] so that larger is better.
//!
//! - **Front:** the feasible designs (status ok) that no other feasible design dominates.
//! - **Errors:** a point's errors are its figures' error estimates. The hypervolume's
//!   range is that of the front with every point moved by its errors, all against it
//!   (low) or all for it (high); its error is the larger distance from the nominal value
//!   to either end.
//! - **Ties:** two front points are tied when every objective differs by at most the sum
//!   of their errors. A design off the front is *within errors* of it when no front point
//!   dominates it by more than the errors (by at least the sum of both errors in every
//!   objective).
//! - **Reference:** each axis's `reference` when the study gives one, else the worst value
//!   of that figure among the feasible designs considered.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::StudyError;
use super::hypervolume::hypervolume;
use super::pareto;
use super::row::{ParetoAxis, Row, RowId, Value};

/// One design on the front.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontPoint {
    pub index: RowId,
    pub parameters: BTreeMap<String, Value>,
    /// The `pareto` figures, in the axes' order, in their own units.
    pub values: Vec<f64>,
    /// Their error estimates, same order and units.
    pub errors: Vec<f64>,
    /// The other front points this one is tied with (every objective within the sum of
    /// both errors).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tied_with: Vec<RowId>,
}

/// The front of a set of designs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Front {
    pub axes: Vec<ParetoAxis>,
    /// The hypervolume's reference point, in the figures' own units.
    pub reference: Vec<f64>,
    /// Feasible designs the front was taken from.
    pub designs: usize,
    /// The front, best first in the first axis (ties by index).
    pub points: Vec<FrontPoint>,
    /// Designs off the front that no front point dominates by more than the errors.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub within_errors: Vec<RowId>,
    /// In the product of the axes' units.
    pub hypervolume: f64,
    pub hypervolume_error: f64,
    /// [low, high]: every point moved by its errors against, and for, the front.
    pub hypervolume_range: [f64; 2],
}

/// A point in the larger-is-better orientation, with its errors.
struct Oriented {
    v: Vec<f64>,
    e: Vec<f64>,
}

/// `a` dominates `b` by more than their errors.
fn dominates_beyond(a: &Oriented, b: &Oriented) -> bool {
    let gap = |k: usize| a.v[k] - a.e[k] - (b.v[k] + b.e[k]);
    (0..a.v.len()).all(|k| gap(k) >= 0.0) && (0..a.v.len()).any(|k| gap(k) > 0.0)
}

fn tied(a: &Oriented, b: &Oriented) -> bool {
    (0..a.v.len()).all(|k| (a.v[k] - b.v[k]).abs() <= a.e[k] + b.e[k])
}

fn oriented(axes: &[ParetoAxis], r: &Row) -> Option<Oriented> {
    let mut v = Vec::with_capacity(axes.len());
    let mut e = Vec::with_capacity(axes.len());
    for a in axes {
        let x = *r.figures.get(&a.column)?;
        if !x.is_finite() {
            return None;
        }
        v.push(a.sign() * x);
        e.push(r.errors.get(&a.column).copied().unwrap_or(0.0).abs());
    }
    Some(Oriented { v, e })
}

/// The front of `rows` (feasible rows with every axis's figure; the rest are left out)
/// over `axes`. None without at least one axis or one such row.
pub fn front<'a>(axes: &[ParetoAxis], rows: impl IntoIterator<Item = &'a Row>) -> Option<Front> {
    if axes.is_empty() {
        return None;
    }
    let mut kept: Vec<(&Row, Oriented)> = rows
        .into_iter()
        .filter(|r| r.is_ok())
        .filter_map(|r| oriented(axes, r).map(|o| (r, o)))
        .collect();
    if kept.is_empty() {
        return None;
    }
    kept.sort_by(|a, b| a.0.index.cmp(&b.0.index));
    // One design evaluated twice (an optimiser starts from a sample) counts once: the
    // first by index.
    let mut seen = std::collections::HashSet::new();
    kept.retain(|(r, _)| seen.insert(serde_json::to_string(&r.parameters).expect("serialises")));
    let d = axes.len();
    let reference: Vec<f64> = (0..d)
        .map(|k| match axes[k].reference {
            Some(r) => axes[k].sign() * r,
            None => kept
                .iter()
                .map(|(_, o)| o.v[k])
                .fold(f64::INFINITY, f64::min),
        })
        .collect();
    let values: Vec<Vec<f64>> = kept.iter().map(|(_, o)| o.v.clone()).collect();
    let ranks = pareto::ranks(&values);
    let mut on: Vec<usize> = (0..kept.len()).filter(|&i| ranks[i] == 0).collect();
    on.sort_by(|&a, &b| {
        kept[b].1.v[0]
            .total_cmp(&kept[a].1.v[0])
            .then(kept[a].0.index.cmp(&kept[b].0.index))
    });
    let shifted = |s: f64| -> Vec<Vec<f64>> {
        on.iter()
            .map(|&i| {
                let o = &kept[i].1;
                o.v.iter().zip(&o.e).map(|(v, e)| v + s * e).collect()
            })
            .collect()
    };
    let hv = hypervolume(&shifted(0.0), &reference);
    let low = hypervolume(&shifted(-1.0), &reference);
    let high = hypervolume(&shifted(1.0), &reference);
    let points = on
        .iter()
        .map(|&i| {
            let (r, o) = &kept[i];
            FrontPoint {
                index: r.index.clone(),
                parameters: r.parameters.clone(),
                values: (0..d).map(|k| axes[k].sign() * o.v[k]).collect(),
                errors: o.e.clone(),
                tied_with: on
                    .iter()
                    .filter(|&&j| j != i && tied(o, &kept[j].1))
                    .map(|&j| kept[j].0.index.clone())
                    .collect(),
            }
        })
        .collect();
    let within_errors = (0..kept.len())
        .filter(|&i| ranks[i] != 0)
        .filter(|&i| !on.iter().any(|&j| dominates_beyond(&kept[j].1, &kept[i].1)))
        .map(|i| kept[i].0.index.clone())
        .collect();
    Some(Front {
        axes: axes.to_vec(),
        reference: (0..d).map(|k| axes[k].sign() * reference[k]).collect(),
        designs: kept.len(),
        points,
        within_errors,
        hypervolume: hv,
        hypervolume_error: (hv - low).max(high - hv),
        hypervolume_range: [low, high],
    })
}

impl Front {
    /// How many of `other`'s points this front covers: a point is covered when one of
    /// ours dominates or ties it within both errors (is at least as good in every
    /// figure once both errors are allowed for: `a + e_a + e_b >= b`, larger better).
    /// Returns (covered, other's points).
    pub fn coverage(&self, other: &Front) -> (usize, usize) {
        let orient = |p: &FrontPoint| Oriented {
            v: p.values
                .iter()
                .zip(&self.axes)
                .map(|(v, a)| a.sign() * v)
                .collect(),
            e: p.errors.clone(),
        };
        let ours: Vec<Oriented> = self.points.iter().map(orient).collect();
        let covered = other
            .points
            .iter()
            .map(orient)
            .filter(|b| {
                ours.iter()
                    .any(|a| (0..a.v.len()).all(|k| a.v[k] + a.e[k] + b.e[k] >= b.v[k]))
            })
            .count();
        (covered, other.points.len())
    }

    /// The hypervolume of this front against another reference point (in the figures'
    /// units), to compare fronts of different runs on one reference.
    pub fn hypervolume_at(&self, reference: &[f64]) -> f64 {
        let pts: Vec<Vec<f64>> = self
            .points
            .iter()
            .map(|p| {
                p.values
                    .iter()
                    .zip(&self.axes)
                    .map(|(v, a)| a.sign() * v)
                    .collect()
            })
            .collect();
        let r: Vec<f64> = reference
            .iter()
            .zip(&self.axes)
            .map(|(v, a)| a.sign() * v)
            .collect();
        hypervolume(&pts, &r)
    }
}

/// Write `front.json` into `dir`, atomically.
pub fn write(dir: &Path, f: &Front) -> Result<(), StudyError> {
    super::write_json(dir, "front.json", f)
}

/// The `front.json` of a run directory; None when it has none.
pub fn read(dir: &Path) -> Result<Option<Front>, StudyError> {
    super::read_json(dir, "front.json")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::row::Status;

    fn row(i: usize, a: f64, b: f64, e: f64) -> Row {
        let params = BTreeMap::from([("l".to_string(), Value::Real(i as f64))]);
        let mut r = Row::new(RowId::Design(i), params, Status::Ok);
        r.figures.insert("a".into(), a);
        r.figures.insert("b".into(), b);
        r.errors.insert("a".into(), e);
        r.errors.insert("b".into(), e);
        r
    }

    fn axes() -> Vec<ParetoAxis> {
        vec![
            ParetoAxis {
                column: "a".into(),
                sense: "max".into(),
                reference: Some(0.0),
            },
            ParetoAxis {
                column: "b".into(),
                sense: "min".into(),
                reference: Some(10.0),
            },
        ]
    }

    #[test]
    fn front_hypervolume_errors_and_ties() {
        // b is minimised: (a, b) = (2, 8) and (1, 6) are on the front; (1, 9) is
        // dominated by (2, 8) and (1.05, 6.05) is within the errors of (1, 6).
        let rows = vec![
            row(0, 2.0, 8.0, 0.1),
            row(1, 1.0, 6.0, 0.1),
            row(2, 1.0, 9.0, 0.1),
            row(3, 0.95, 6.05, 0.1),
        ];
        let f = front(&axes(), &rows).unwrap();
        let idx: Vec<RowId> = f.points.iter().map(|p| p.index.clone()).collect();
        assert_eq!(idx, vec![RowId::Design(0), RowId::Design(1)]);
        // Against (0, 10): 2 * 2 + 1 * (4 - 2) = 6 in (max a, -b) coordinates.
        assert!((f.hypervolume - 6.0).abs() < 1e-12);
        // Moved by 0.1 against: 1.9 * 1.9 + 0.9 * (3.9 - 1.9) = 5.41; for: 2.1 * 2.1 +
        // 1.1 * (4.1 - 2.1) = 6.61.
        assert!((f.hypervolume_range[0] - 5.41).abs() < 1e-12);
        assert!((f.hypervolume_range[1] - 6.61).abs() < 1e-12);
        assert!((f.hypervolume_error - 0.61).abs() < 1e-12);
        assert_eq!(f.within_errors, vec![RowId::Design(3)]);
        assert!(f.points.iter().all(|p| p.tied_with.is_empty()));
        assert_eq!(f.points[0].values, vec![2.0, 8.0]);
        // Two points within each other's errors are tied.
        let close = vec![row(0, 2.0, 8.0, 0.1), row(1, 1.9, 7.9, 0.1)];
        let g = front(&axes(), &close).unwrap();
        assert_eq!(g.points[0].tied_with, vec![RowId::Design(1)]);
        // Coverage: the first front covers itself, and the second's (1.9, 7.9) only
        // within the errors (by (2, 8)).
        assert_eq!(f.coverage(&f), (2, 2));
        assert_eq!(f.coverage(&g), (2, 2));
        let far = vec![row(0, 5.0, 1.0, 0.1)];
        assert_eq!(f.coverage(&front(&axes(), &far).unwrap()), (0, 1));
        assert!((f.hypervolume_at(&[0.0, 10.0]) - 6.0).abs() < 1e-12);
        // Better beyond the errors in one figure and within them in the other covers.
        let near = vec![row(0, 2.5, 7.9, 0.01)];
        assert_eq!(front(&axes(), &near).unwrap().coverage(&f), (1, 2));
        assert_eq!(f.coverage(&front(&axes(), &near).unwrap()), (0, 1));
    }

    #[test]
    fn nothing_to_front() {
        assert!(front(&[], &[row(0, 1.0, 1.0, 0.0)]).is_none());
        let mut bad = row(0, 1.0, 1.0, 0.0);
        bad.status = Status::Infeasible;
        assert!(front(&axes(), &[bad]).is_none());
        // The same design twice counts once.
        let mut again = row(0, 1.0, 1.0, 0.0);
        again.index = RowId::Label("opt-0".into());
        let f = front(&axes(), &[row(0, 1.0, 1.0, 0.0), again]).unwrap();
        assert_eq!((f.designs, f.points.len()), (1, 1));
    }
}
