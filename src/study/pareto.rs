//! Pareto fronts by non-dominated sorting: rank 0 is the set no other point dominates,
//! rank 1 the set that only rank-0 points dominate, and so on.

/// `points[i][j]` is objective j of point i, oriented so that larger is better. Returns
/// each point's rank (0: on the front). NaN objectives are treated as the worst value.
pub fn ranks(points: &[Vec<f64>]) -> Vec<usize> {
    let n = points.len();
    let val = |v: f64| if v.is_nan() { f64::NEG_INFINITY } else { v };
    let dominates = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).all(|(x, y)| val(*x) >= val(*y))
            && a.iter().zip(b).any(|(x, y)| val(*x) > val(*y))
    };
    let mut dominated_by = vec![0usize; n];
    let mut dominating: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in 0..n {
            if i != j && dominates(&points[i], &points[j]) {
                dominating[i].push(j);
                dominated_by[j] += 1;
            }
        }
    }
    let mut rank = vec![usize::MAX; n];
    let mut front: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    let mut r = 0;
    while !front.is_empty() {
        let mut next = Vec::new();
        for &i in &front {
            rank[i] = r;
            for &j in &dominating[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        front = next;
        r += 1;
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::ranks;

    #[test]
    fn sorts_into_fronts() {
        let p = vec![
            vec![1.0, 5.0],
            vec![2.0, 4.0],
            vec![1.5, 3.0],
            vec![0.5, 0.5],
            vec![3.0, 1.0],
        ];
        assert_eq!(ranks(&p), vec![0, 0, 1, 2, 0]);
        assert_eq!(ranks(&[vec![1.0, f64::NAN], vec![0.0, 0.0]]), vec![0, 0]);
    }
}
