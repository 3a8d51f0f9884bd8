//! Settings of an evaluation, and the defaults of each kind of evaluation (one design,
//! a study's designs).

use super::Tolerance;
use crate::selfmotion::SearchOptions;

/// Version of the figures an evaluation produces: raised by every change that moves a
/// figure or its error estimate, so that a study journal written by an earlier build is
/// refused instead of mixed with new rows (it is part of a study's fingerprint).
pub const FIGURES_VERSION: u32 = 17;

/// Default threshold of `singular_interior` on sigma_min (unit-free).
pub const DEFAULT_EPS: f64 = crate::kinematics::DEFAULT_SINGULAR_EPS;

/// Default nodes per axis of the coarsest level of a single evaluation (`eval`,
/// `check`, `compare`). In space 25, not 17: the error estimate compares the lattice
/// with its every-other and every-fourth nodes, and 5 nodes per axis (17's fourth) are
/// too few to say anything, so 17 nearly always refined to 33^3 (the Panda at the
/// shelf: 61 to 88 s), where 25 is within 2 % of W0 in about 17 s.
pub fn default_resolution(space: crate::model::Space) -> usize {
    match space {
        crate::model::Space::Planar => 33,
        crate::model::Space::Spatial => 25,
    }
}

/// Default tolerance of a single evaluation (`eval`, `check`, `compare`): 0.2 % of W0
/// for planar arms, 5 % for spatial ones (and of the reach, for depths).
pub fn default_tolerance(space: crate::model::Space) -> Tolerance {
    match space {
        crate::model::Space::Planar => Tolerance::Relative(0.002),
        crate::model::Space::Spatial => Tolerance::Relative(0.05),
    }
}

/// Default nodes per axis of each design of a study (many designs: coarser).
pub fn study_resolution(space: crate::model::Space) -> usize {
    match space {
        crate::model::Space::Planar => 25,
        crate::model::Space::Spatial => 13,
    }
}

/// Default tolerance of a study's designs: 2 % of W0 (and of the reach, for depths).
pub const STUDY_TOLERANCE: Tolerance = Tolerance::Relative(0.02);

/// Default cap on the nodes of the finest level.
pub const DEFAULT_MAX_NODES: usize = 300_000;

/// Settings of an evaluation.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// Nodes per axis of the coarsest level (raised to the next 4k + 1,
    /// [`super::Grid::nested_resolution`]).
    pub resolution: usize,
    /// Refine (n -> 2n - 1 nodes per axis) until every error estimate is within this;
    /// None: evaluate at `resolution` only.
    pub tolerance: Option<Tolerance>,
    /// Never refine beyond this many nodes.
    pub max_nodes: usize,
    /// Halvings of each edge bisection that needs the self-motion search (None: 8 in
    /// the plane, 5 in space).
    pub bisection: Option<usize>,
    /// Threshold of `singular_interior` on sigma_min (unit-free).
    pub eps: f64,
    /// Seed of the random IK starts (combined with each cell's index).
    pub seed: u64,
    /// The self-motion search at each cell; `search.ik.starts` random starts per cell.
    pub search: SearchOptions,
    /// Refuse grids whose results would need more bytes than this.
    pub memory_limit: u64,
    /// Worker threads (None: rayon's default, one per core).
    pub threads: Option<usize>,
    /// Stop early when this is requested: the evaluation returns [`FomError::Stopped`]
    /// (checked between lines of lattice nodes and between levels).
    ///
    /// [`FomError::Stopped`]: super::FomError::Stopped
    pub stop: Option<crate::model::Stop>,
    /// Strides at which the finest level's sets are marched into boundary surfaces
    /// ([`Evaluation::surfaces`](super::Evaluation::surfaces); spatial designs only):
    /// 1 the lattice itself, 2 and 4 coarser views of it. Empty: none.
    pub surfaces: Vec<usize>,
}

impl EvalOptions {
    /// The settings of a single evaluation of a design in `space` (`eval`, `check`,
    /// `compare`): [`default_resolution`], [`default_tolerance`], and the memory
    /// [`available`](super::available_memory) as the limit.
    pub fn single(space: crate::model::Space) -> Self {
        Self {
            resolution: default_resolution(space),
            tolerance: Some(default_tolerance(space)),
            memory_limit: super::available_memory(),
            ..Self::default()
        }
    }
}

/// A byte count, from text: a number with an optional K, M, G or T suffix (powers of
/// 1024), e.g. `512M`, `4G`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ByteSize(pub u64);

/// Text that is not a byte count.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a byte count such as 512M or 4G, found `{0}`")]
pub struct ByteSizeError(pub String);

impl std::str::FromStr for ByteSize {
    type Err = ByteSizeError;
    fn from_str(text: &str) -> Result<Self, ByteSizeError> {
        let t = text.trim();
        let shift = match t.chars().last().map(|c| c.to_ascii_uppercase()) {
            Some('K') => 10,
            Some('M') => 20,
            Some('G') => 30,
            Some('T') => 40,
            _ => 0,
        };
        let digits = if shift > 0 { &t[..t.len() - 1] } else { t };
        digits
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0 && *v * ((1u64 << shift) as f64) < 1.8e19)
            .map(|v| ByteSize((v * (1u64 << shift) as f64) as u64))
            .ok_or_else(|| ByteSizeError(text.to_string()))
    }
}

impl Default for EvalOptions {
    fn default() -> Self {
        let mut search = SearchOptions::default();
        search.ik.starts = 3;
        // Coarser curves than a single self-motion analysis: the best sigma_min over a
        // curve sampled every 0.3 rad is within a few per mille of the finely traced one.
        search.trace.max_step = 0.3;
        search.trace.step = 0.1;
        search.trace.tolerance = 1e-9;
        search.trace.same_component = 0.3;
        search.sample.samples = 60;
        // r > 1: each cell's search is a sampler of free configurations, and every
        // component it keeps apart is one more warm start for the next cell.
        search.keep_apart = true;
        Self {
            resolution: 33,
            tolerance: None,
            max_nodes: DEFAULT_MAX_NODES,
            bisection: None,
            eps: DEFAULT_EPS,
            seed: 0,
            search,
            memory_limit: 4 << 30,
            threads: None,
            stop: None,
            surfaces: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ByteSize;

    #[test]
    fn byte_sizes_parse_with_binary_suffixes() {
        assert_eq!("512M".parse(), Ok(ByteSize(512 << 20)));
        assert_eq!("4g".parse(), Ok(ByteSize(4 << 30)));
        assert_eq!("1.5K".parse(), Ok(ByteSize(1536)));
        assert_eq!("100".parse(), Ok(ByteSize(100)));
        for bad in ["", "G", "-1G", "4Q", "nan", "1e30T"] {
            assert!(bad.parse::<ByteSize>().is_err(), "{bad}");
        }
    }
}
