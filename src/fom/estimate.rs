//! The error estimate of a measure from its level differences (docs/figures-of-merit.md):
//! the lattice against each sub-lattice of every other node and against every fourth.

/// An error estimate is this times the level difference of [`Levels::difference`]
/// (module docs). Where the boundary is smooth (error O(h^2)) the fine level's error is
/// a third of the first difference: 0.55 leaves a margin for corners and sub-cell
/// features. Calibrated on closed-form annuli (tests/fom.rs) and on 66 designs of the
/// shipped study against a 0.1 % reference (README, "Held rates"); 0.6 with one 2h
/// sub-lattice before FIGURES_VERSION 11.
pub(super) const ERROR_FACTOR: f64 = 0.55;

/// A measure at the three levels of its error estimate (m^2 or m^3).
pub(super) struct Levels {
    /// On the lattice.
    pub fine: f64,
    /// On each sub-lattice of every other node (`march::Field::measure_from`); the
    /// first is the one nested in `quarter`'s.
    pub halves: Vec<f64>,
    /// On the sub-lattice of every fourth node.
    pub quarter: f64,
}

impl Levels {
    /// The level difference the error estimate scales (module docs): the mean, over the
    /// sub-lattices of every other node, of their difference from the lattice, or a
    /// quarter of the nested pair's difference where that is larger (the coarse levels
    /// are not yet converging as h^2). Where the levels have not resolved the set (the
    /// coarsest is off the lattice's value by more than half of it) and the differences
    /// grow as the lattice refines, the last difference is taken to grow once more in
    /// the same ratio, at most four times.
    pub fn difference(&self) -> f64 {
        let k = self.halves.len() as f64;
        let mean = self.halves.iter().sum::<f64>() / k;
        let spread = self
            .halves
            .iter()
            .map(|h| (self.fine - h).abs())
            .sum::<f64>()
            / k;
        let mut d = spread.max(0.25 * (self.halves[0] - self.quarter).abs());
        let (d1, d2) = ((self.fine - mean).abs(), (mean - self.quarter).abs());
        if d1 > d2 && (self.fine - self.quarter).abs() > 0.5 * self.fine.abs() {
            let growth = if d2 > 0.0 { (d1 / d2).min(4.0) } else { 4.0 };
            d = d.max(growth * d1);
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::Levels;

    fn levels(fine: f64, halves: &[f64], quarter: f64) -> f64 {
        Levels {
            fine,
            halves: halves.to_vec(),
            quarter,
        }
        .difference()
    }

    /// Converging as h^2: the level difference; the nested pair's quarter where the
    /// coarse levels converge more slowly.
    #[test]
    fn a_converging_measure_takes_its_level_difference() {
        assert!((levels(1.0, &[1.03; 4], 1.12) - 0.03).abs() < 1e-12);
        assert!((levels(1.0, &[1.03; 4], 1.43) - 0.1).abs() < 1e-12);
    }

    /// The sub-lattices' differences from the lattice are averaged in magnitude: ones
    /// that straddle the lattice's value do not cancel.
    #[test]
    fn sub_lattices_on_both_sides_of_the_lattice_do_not_cancel() {
        let d = levels(1.0, &[1.05, 0.95, 1.02, 0.98], 1.05);
        assert!((d - 0.035).abs() < 1e-12, "{d}");
    }

    /// A small set the coarse levels have not resolved, and whose differences grow as
    /// the lattice refines: the last difference grown once more, at most four times.
    #[test]
    fn an_unresolved_growing_set_takes_the_next_difference() {
        // d1 = 0.075, d2 = 0.015: growth 5, capped at 4.
        assert!((levels(0.09, &[0.015; 4], 0.0) - 0.3).abs() < 1e-12);
        // d1 = 0.04, d2 = 0.02: growth 2.
        assert!((levels(0.1, &[0.06; 4], 0.04) - 0.08).abs() < 1e-12);
        // Nothing at the coarse levels: the cap.
        assert!((levels(0.01, &[0.0; 4], 0.0) - 0.04).abs() < 1e-12);
        // Resolved (the coarsest within half of the value): no growth.
        assert!((levels(1.0, &[0.99; 4], 0.985) - 0.01).abs() < 1e-12);
    }
}
