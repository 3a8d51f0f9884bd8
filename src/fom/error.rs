//! Why an evaluation cannot run (the results of one that runs are never an error: a
//! figure the search could not settle is reported with its error estimate).

/// Why an evaluation cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FomError {
    #[error(
        "a grid of {cells} nodes needs about {bytes} bytes of results, more than the {limit} bytes allowed"
    )]
    TooLarge {
        cells: u128,
        bytes: u128,
        limit: u64,
    },
    #[error("resolution must be at least {min} nodes per axis, got {resolution}")]
    Resolution { resolution: usize, min: usize },
    #[error("a prismatic joint has no limits, so the workspace is unbounded: give it limits")]
    Unbounded,
    #[error("the arm has no reach")]
    NoReach,
    #[error("the task prescribes {task} coordinates but the arm has only {joints} joints")]
    TooFewJoints { task: usize, joints: usize },
    #[error("eps must be > 0, got {0}")]
    Eps(f64),
    #[error(
        "surfaces are marched at strides 1, 2 or 4 (the lattice and its coarser views), got {0}"
    )]
    SurfaceStride(usize),
    #[error("cannot start {threads} threads: {message}")]
    Threads { threads: usize, message: String },
    /// The caller asked the evaluation to stop ([`EvalOptions::stop`]).
    ///
    /// [`EvalOptions::stop`]: super::EvalOptions::stop
    #[error("stopped on request")]
    Stopped,
}
