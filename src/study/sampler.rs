//! Samplers over the unit cube of a study's parameters, all seeded and deterministic:
//! grid, random, Latin hypercube and Sobol (Owen-scrambled, addressable by index).

use rand::Rng;
use rand::seq::SliceRandom;

use super::space::choices;
use crate::model::joint_space::{rng, stream_seed};
use crate::spec::study::{ParameterSpec, SamplerKind, SamplerSpec};

pub use crate::spec::study::MAX_DESIGNS;

/// A sampler that would yield too many designs.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the grid has more than {MAX_DESIGNS} designs: lower `levels`")]
pub struct TooManyDesigns;

/// Number of designs the sampler yields.
pub fn count(s: &SamplerSpec, params: &[ParameterSpec]) -> Result<usize, TooManyDesigns> {
    match s.kind {
        SamplerKind::Grid => {
            let levels = s.levels.unwrap_or(5);
            params
                .iter()
                .try_fold(1usize, |acc, p| {
                    acc.checked_mul(choices(p).unwrap_or(levels))
                })
                .filter(|&c| c <= MAX_DESIGNS)
                .ok_or(TooManyDesigns)
        }
        _ => Ok(s.count.unwrap_or(0)),
    }
}

/// Unit coordinates of every design, in index order.
pub fn points(s: &SamplerSpec, params: &[ParameterSpec]) -> Result<Vec<Vec<f64>>, TooManyDesigns> {
    let n = count(s, params)?;
    let d = params.len();
    Ok(match s.kind {
        SamplerKind::Grid => {
            let levels = s.levels.unwrap_or(5);
            let sizes: Vec<usize> = params
                .iter()
                .map(|p| choices(p).unwrap_or(levels))
                .collect();
            (0..n)
                .map(|mut k| {
                    sizes
                        .iter()
                        .zip(params)
                        .map(|(&size, p)| {
                            let i = k % size;
                            k /= size;
                            match choices(p) {
                                // Continuous: the ends and evenly between.
                                None => i as f64 / (size - 1) as f64,
                                // Discrete: the middle of choice i's slot.
                                Some(_) => (i as f64 + 0.5) / size as f64,
                            }
                        })
                        .collect()
                })
                .collect()
        }
        SamplerKind::Random => (0..n)
            .map(|k| {
                let mut rng = rng(stream_seed(s.seed, k as u64));
                (0..d).map(|_| rng.random::<f64>()).collect()
            })
            .collect(),
        SamplerKind::LatinHypercube => {
            let perms: Vec<Vec<usize>> = (0..d)
                .map(|j| {
                    let mut p: Vec<usize> = (0..n).collect();
                    p.shuffle(&mut rng(stream_seed(s.seed, 0x5EED_0000 + j as u64)));
                    p
                })
                .collect();
            (0..n)
                .map(|k| {
                    let mut rng = rng(stream_seed(s.seed, k as u64));
                    (0..d)
                        .map(|j| (perms[j][k] as f64 + rng.random::<f64>()) / n as f64)
                        .collect()
                })
                .collect()
        }
        SamplerKind::Sobol => (0..n)
            .map(|k| {
                (0..d)
                    .map(|j| f64::from(sobol_burley::sample(k as u32, j as u32, s.seed as u32)))
                    .collect()
            })
            .collect(),
    })
}
