//! Denavit-Hartenberg rows as joint placements: the frames of [`super::Joint`] for an
//! arm given by DH parameters, so that a DH arm is built like any other (every joint
//! turns about, or slides along, its frame's z axis).
//!
//! - Standard: row i is `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)`; the constant
//!   `Tx(a) Rx(alpha)` of row i is carried into joint i + 1's placement (the last one's
//!   into the tool frame).
//! - Modified (Craig): row i is `Rx(alpha) Tx(a) Rz(theta + q) Tz(d)`, with a and alpha
//!   of the previous link.
//!
//! Lengths m, angles rad.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Which DH convention the rows follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhConvention {
    Standard,
    Modified,
}

/// One DH row: link length `a` and offset `d` (m), twist `alpha` and joint offset
/// `theta` (rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DhRow {
    pub a: f64,
    pub d: f64,
    pub alpha: f64,
    pub theta: f64,
}

fn rot(axis: nalgebra::Unit<Vector3<f64>>, angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&axis, angle),
    )
}

/// Each row's joint placement (in the previous joint frame), and the constant frame
/// that the tool frame is given in, relative to the last joint frame (identity for the
/// modified convention).
pub fn placements(
    convention: DhConvention,
    rows: &[DhRow],
) -> (Vec<Isometry3<f64>>, Isometry3<f64>) {
    let mut carried = Isometry3::identity();
    let mut out = Vec::with_capacity(rows.len());
    for r in rows {
        let joint = rot(Vector3::z_axis(), r.theta) * Isometry3::translation(0.0, 0.0, r.d);
        match convention {
            DhConvention::Standard => {
                out.push(carried * joint);
                carried = Isometry3::translation(r.a, 0.0, 0.0) * rot(Vector3::x_axis(), r.alpha);
            }
            DhConvention::Modified => {
                let front = rot(Vector3::x_axis(), r.alpha) * Isometry3::translation(r.a, 0.0, 0.0);
                out.push(front * joint);
            }
        }
    }
    (out, carried)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar 2R as standard DH rows: the tool at (a1 + a2, 0, 0) at q = 0, and the
    /// second joint placed a1 along x.
    #[test]
    fn standard_rows_carry_each_link_into_the_next_placement() {
        let rows = [
            DhRow {
                a: 0.5,
                ..DhRow::default()
            },
            DhRow {
                a: 0.3,
                ..DhRow::default()
            },
        ];
        let (p, tool) = placements(DhConvention::Standard, &rows);
        assert_eq!(p[0], Isometry3::identity());
        assert!((p[1].translation.vector - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        assert!((tool.translation.vector - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
        let (m, tool) = placements(DhConvention::Modified, &rows);
        assert!((m[0].translation.vector - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        assert_eq!(tool, Isometry3::identity());
    }
}
