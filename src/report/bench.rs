//! `bench`: nanoseconds per call of each kernel, and the ratio to the naive forward
//! kinematics timed in the same run (comparable across machines).

use std::collections::BTreeMap;

use serde::Serialize;

/// One kernel's time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KernelTime {
    /// Median ns per call.
    pub ns: f64,
    pub ratio_to_baseline: f64,
}

/// `redarm bench`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    pub robot: String,
    pub dof: usize,
    /// By kernel name; `baseline_naive_fk` is the baseline.
    pub kernels: BTreeMap<String, KernelTime>,
    /// The kernels in the order they were timed (for the text table).
    #[serde(skip)]
    pub order: Vec<String>,
}

impl BenchReport {
    /// The report of `(kernel, ns)` rows, the first of which is the baseline.
    pub fn new(robot: &str, dof: usize, rows: &[(String, f64)]) -> Self {
        let baseline = rows.first().map_or(f64::NAN, |r| r.1);
        Self {
            robot: robot.to_string(),
            dof,
            kernels: rows
                .iter()
                .map(|(k, ns)| {
                    (
                        k.clone(),
                        KernelTime {
                            ns: *ns,
                            ratio_to_baseline: ns / baseline,
                        },
                    )
                })
                .collect(),
            order: rows.iter().map(|(k, _)| k.clone()).collect(),
        }
    }
}
