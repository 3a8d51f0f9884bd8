//! The hypervolume of a set of points: the measure of the region they dominate and that
//! dominates a reference point. Every objective is oriented so that larger is better, and
//! the region of a point `p` is the box `[r_1, p_1] x ... x [r_d, p_d]`; a point that is
//! not above the reference in every objective adds nothing.
//!
//! Exact, by slicing the last objective (HSO, Zitzler 2001): sort the points by it,
//! and between consecutive values the slice is the (d-1)-dimensional hypervolume of the
//! points above. Two objectives are a single sweep. The cost is O(n^(d-1) log n), which
//! is fine for the fronts of studies (hundreds of points, two to four objectives).

/// The hypervolume of `points` (each of `reference.len()` objectives, larger is better)
/// above `reference`. Points with a NaN objective are left out.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let d = reference.len();
    let above: Vec<&[f64]> = points
        .iter()
        .map(|p| p.as_slice())
        .filter(|p| p.len() == d && p.iter().zip(reference).all(|(x, r)| *x > *r))
        .collect();
    if d == 0 || above.is_empty() {
        return 0.0;
    }
    slice(&above, reference, d)
}

/// The hypervolume over the first `d` objectives of points all above the reference.
fn slice(points: &[&[f64]], reference: &[f64], d: usize) -> f64 {
    match d {
        1 => points.iter().map(|p| p[0]).fold(reference[0], f64::max) - reference[0],
        2 => {
            // Best first objective first; each point adds the strip of its second
            // objective above the best second objective so far.
            let mut sorted: Vec<&[f64]> = points.to_vec();
            sorted.sort_by(|a, b| b[0].total_cmp(&a[0]).then(b[1].total_cmp(&a[1])));
            let mut area = 0.0;
            let mut top = reference[1];
            for p in sorted {
                if p[1] > top {
                    area += (p[0] - reference[0]) * (p[1] - top);
                    top = p[1];
                }
            }
            area
        }
        _ => {
            let k = d - 1;
            let mut sorted: Vec<&[f64]> = points.to_vec();
            sorted.sort_by(|a, b| b[k].total_cmp(&a[k]));
            let mut volume = 0.0;
            let mut i = 0;
            while i < sorted.len() {
                // Every point at this level or above makes the slice below it.
                let z = sorted[i][k];
                while i < sorted.len() && sorted[i][k] == z {
                    i += 1;
                }
                let below = sorted.get(i).map_or(reference[k], |p| p[k]);
                volume += (z - below) * slice(&sorted[..i], reference, k);
            }
            volume
        }
    }
}

#[cfg(test)]
mod tests {
    use super::hypervolume;
    use rand::{Rng, SeedableRng};

    /// The measure of the union of the boxes, counted exactly on the lattice of the
    /// points' coordinates: every cell of the lattice is wholly in or out.
    fn by_cells(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let d = r.len();
        let axes: Vec<Vec<f64>> = (0..d)
            .map(|k| {
                let mut v: Vec<f64> = points.iter().map(|p| p[k].max(r[k])).collect();
                v.push(r[k]);
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            })
            .collect();
        let mut total = 0.0;
        let mut idx = vec![0usize; d];
        loop {
            let mut ok = true;
            for k in 0..d {
                if idx[k] + 1 >= axes[k].len() {
                    ok = false;
                }
            }
            if ok {
                let centre: Vec<f64> = (0..d)
                    .map(|k| 0.5 * (axes[k][idx[k]] + axes[k][idx[k] + 1]))
                    .collect();
                if points
                    .iter()
                    .any(|p| p.iter().zip(&centre).all(|(x, c)| x > c))
                {
                    total += (0..d)
                        .map(|k| axes[k][idx[k] + 1] - axes[k][idx[k]])
                        .product::<f64>();
                }
            }
            // Next cell.
            let mut k = 0;
            loop {
                if k == d {
                    return total;
                }
                idx[k] += 1;
                if idx[k] + 1 < axes[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
        }
    }

    #[test]
    fn known_fronts() {
        // Two points in 2D: 2*1 + 1*(2-1).
        let p = vec![vec![2.0, 1.0], vec![1.0, 2.0]];
        assert_eq!(hypervolume(&p, &[0.0, 0.0]), 3.0);
        // A dominated point and one below the reference add nothing.
        let q = vec![
            vec![2.0, 1.0],
            vec![1.0, 2.0],
            vec![0.5, 0.5],
            vec![3.0, -1.0],
        ];
        assert_eq!(hypervolume(&q, &[0.0, 0.0]), 3.0);
        // The unit cube's corner in 3D, and three unit boxes along the axes.
        assert_eq!(hypervolume(&[vec![1.0, 1.0, 1.0]], &[0.0; 3]), 1.0);
        let axes = vec![
            vec![2.0, 1.0, 1.0],
            vec![1.0, 2.0, 1.0],
            vec![1.0, 1.0, 2.0],
        ];
        assert_eq!(hypervolume(&axes, &[0.0; 3]), 4.0);
        assert_eq!(hypervolume(&[], &[0.0; 3]), 0.0);
    }

    #[test]
    fn agrees_with_counting_cells() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for d in 2..=4 {
            for _ in 0..30 {
                let n = rng.random_range(1..12);
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|_| (0..d).map(|_| rng.random_range(-0.2..1.0)).collect())
                    .collect();
                let r = vec![0.0; d];
                let a = hypervolume(&pts, &r);
                let b = by_cells(&pts, &r);
                assert!((a - b).abs() <= 1e-12 * b.max(1.0), "d {d}: {a} vs {b}");
            }
        }
    }
}
