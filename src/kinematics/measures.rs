//! Singularity measures of a (unit-free) Jacobian from its singular values: sigma_min,
//! the condition number, Yoshikawa's manipulability and the numerical rank. The task
//! layer ([`crate::task`]) builds the scaled task Jacobian and decomposes it; this is the
//! summary of that decomposition.

use super::svd::SvdScratch;

/// Singularity measures of one configuration.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Measures {
    /// The min(m, n) singular values of the scaled task Jacobian, largest first.
    pub singular_values: Vec<f64>,
    pub sigma_min: f64,
    /// sigma_max / sigma_min (infinite at a singularity, and wherever sigma_min is below
    /// n eps sigma_max).
    pub condition: f64,
    /// Yoshikawa's manipulability sqrt(det(J J^T)) = product of the singular values.
    pub manipulability: f64,
    /// Singular values above the rank tolerance.
    pub rank: usize,
}

/// Default threshold on sigma_min (unit-free) below which a configuration counts as
/// near-singular: `singular_interior(eps)`, `singular_trap(eps)` and the tracer's
/// singular crossings all default to it.
pub const DEFAULT_SINGULAR_EPS: f64 = 0.02;

/// Default rank tolerance on singular values of the scaled (unit-free) task Jacobian.
pub const RANK_TOL: f64 = 1e-10;

impl Default for Measures {
    fn default() -> Self {
        Self::empty()
    }
}

impl Measures {
    pub fn empty() -> Self {
        Self {
            singular_values: Vec::with_capacity(6),
            sigma_min: 0.0,
            condition: f64::INFINITY,
            manipulability: 0.0,
            rank: 0,
        }
    }

    /// Summarise the last decomposition in `svd` (of an m x n matrix) into `self`,
    /// reusing `singular_values` (no allocation once it has capacity).
    pub fn update(&mut self, svd: &SvdScratch, rank_tol: f64) {
        let (m, n) = svd.w.shape();
        let k = m.min(n);
        self.singular_values.clear();
        self.singular_values.extend((0..k).map(|i| svd.sigma(i)));
        let smax = self.singular_values.first().copied().unwrap_or(0.0);
        // With fewer joints than task coordinates the task Jacobian is rank-deficient.
        let smin = if n < m {
            0.0
        } else {
            self.singular_values.last().copied().unwrap_or(0.0)
        };
        self.sigma_min = smin;
        // Beyond 1 / (n eps) the condition number is rounding noise: report it as infinite.
        self.condition = if smin > smax * f64::EPSILON * n as f64 {
            smax / smin
        } else {
            f64::INFINITY
        };
        self.manipulability = if n < m {
            0.0
        } else {
            self.singular_values.iter().product()
        };
        self.rank = svd.rank(rank_tol);
    }
}
