//! Obstacle volume the lattice cannot see: a board thinner than the node spacing can
//! pass through a cell whose corners are all outside every obstacle. Marching then
//! counts that volume as whatever the corners are (W_free, excluded), and `occupied`
//! misses it.
//!
//! For every cell whose corners are all outside the obstacles but whose box meets an
//! obstacle's bounds, the fraction of the cell inside some obstacle is measured along
//! lines across the cell, in the axis where the obstacles are thinnest: each line's part
//! inside is exact (where the ray enters and leaves each convex obstacle), and the lines
//! pass through the centres of 8 (8 x 8 in space) sub-cells of the cell's face, then of
//! 4 (4 x 4); the difference is the fraction's error estimate. Each stretch inside
//! counts as in W0 where the trilinear interpolation of the corners' W0 membership is
//! at least a half. `figures` moves that part into `occupied`, out of each set within
//! W0 \ O in proportion to its share of the cell's W0 part, so the partition
//! W0 = W_free + excluded + occupied still holds; how far that part differs from the
//! obstacle fraction times the cell's W0 fraction is added to the error.

use nalgebra::Vector3;

use super::edges::Lattice;

/// Lines per axis of the cell's face in the fine count (the coarse one has half as many).
const SUB: usize = 8;

/// A cell with obstacle volume inside but none at its corners.
pub(super) struct HiddenCell {
    /// Lower corner node of the cell.
    pub corner: usize,
    /// Fraction of the cell inside some obstacle.
    pub fraction: f64,
    /// Fraction of the cell inside some obstacle and in W0, W0 taken within the cell
    /// as where the trilinear interpolation of its corners' W0 membership (1 or 0) is
    /// at least a half.
    pub in_w0: f64,
    /// Estimated error of `fraction`.
    pub error: f64,
}

/// The cells of `lat` holding obstacle volume that no corner is in.
pub(super) fn cells(lat: &Lattice) -> Vec<HiddenCell> {
    let grid = lat.grid;
    let scene = lat.scene;
    if scene.is_empty() {
        return Vec::new();
    }
    let dims = grid.dims();
    let h = grid.cell;
    let mut out = Vec::new();
    for a in 0..grid.len() {
        let Some((corners, count)) = grid.corners_of(a) else {
            continue;
        };
        let corners = &corners[..count];
        let mut any_reach = false;
        let mut any_inside = false;
        for &i in corners {
            any_reach |= lat.cells[i].reachable;
            any_inside |= lat.cells[i].occupied;
        }
        // Cells with a corner inside are marched; cells wholly beyond reach hold no W0.
        if any_inside || !any_reach {
            continue;
        }
        let lo = grid.centre(a);
        let mut hi = lo + Vector3::repeat(h);
        if dims == 2 {
            hi.z = lo.z;
        }
        let near: Vec<usize> = (0..scene.len())
            .filter(|&k| {
                let o = &scene.obstacles()[k];
                (0..dims).all(|d| o.upper[d] >= lo[d] && o.lower[d] <= hi[d])
            })
            .collect();
        if near.is_empty() {
            continue;
        }
        // Lines along the axis in which the obstacles' bounds, clipped to the cell, are
        // thinnest: a board across that axis is then measured exactly along each line.
        let extent = |d: usize| {
            near.iter()
                .map(|&k| {
                    let o = &scene.obstacles()[k];
                    o.upper[d].min(hi[d]) - o.lower[d].max(lo[d])
                })
                .fold(0.0f64, f64::max)
        };
        let axis = (0..dims)
            .min_by(|&a, &b| extent(a).total_cmp(&extent(b)))
            .unwrap_or(0);
        let corner_reach: Vec<f64> = corners
            .iter()
            .map(|&i| f64::from(u8::from(lat.cells[i].reachable)))
            .collect();
        let (fine, in_w0) = covered_fraction(lat, &near, &lo, h, axis, SUB, dims, &corner_reach);
        if fine == 0.0 {
            continue;
        }
        let (coarse, _) = covered_fraction(lat, &near, &lo, h, axis, SUB / 2, dims, &corner_reach);
        out.push(HiddenCell {
            corner: a,
            fraction: fine,
            in_w0,
            error: (fine - coarse).abs(),
        });
    }
    out
}

/// Fraction of the cell with lower corner `lo` and edge `h` inside the obstacles
/// `near`: the mean, over `m` (m^2 in space) lines along `axis` through the centres of
/// a sub-lattice of the cell's face, of the part of each line inside their union (from
/// where each ray enters and leaves an obstacle, exact along the line).
#[allow(clippy::too_many_arguments)]
fn covered_fraction(
    lat: &Lattice,
    near: &[usize],
    lo: &Vector3<f64>,
    h: f64,
    axis: usize,
    m: usize,
    dims: usize,
    corner_reach: &[f64],
) -> (f64, f64) {
    // Trilinear interpolation of the corners' W0 membership at x (in the cell).
    let reach_at = |x: &Vector3<f64>| -> bool {
        let mut u = [0.0; 3];
        for (d, ud) in u.iter_mut().enumerate().take(dims) {
            *ud = ((x[d] - lo[d]) / h).clamp(0.0, 1.0);
        }
        let v: f64 = corner_reach
            .iter()
            .enumerate()
            .map(|(b, r)| {
                (0..dims)
                    .map(|d| if b >> d & 1 == 1 { u[d] } else { 1.0 - u[d] })
                    .product::<f64>()
                    * r
            })
            .sum();
        v >= 0.5
    };
    let mut total_w0 = 0.0;
    let others: Vec<usize> = (0..dims).filter(|&d| d != axis).collect();
    let mut dir = Vector3::zeros();
    dir[axis] = 1.0;
    let lines = m.pow(others.len() as u32);
    let mut stretches: Vec<(f64, f64)> = Vec::with_capacity(near.len());
    let mut total = 0.0;
    for l in 0..lines {
        let mut origin = *lo;
        let mut rest = l;
        for &d in &others {
            origin[d] += ((rest % m) as f64 + 0.5) * h / m as f64;
            rest /= m;
        }
        stretches.clear();
        for &k in near {
            if let Some((a, b)) = lat.scene.ray_interval(k, &origin, &dir) {
                let (a, b) = (a.clamp(0.0, h), b.clamp(0.0, h));
                if b > a {
                    stretches.push((a, b));
                }
            }
        }
        // The union's length (obstacles may overlap).
        stretches.sort_by(|x, y| x.0.total_cmp(&y.0));
        let (mut covered, mut covered_w0, mut end) = (0.0, 0.0, 0.0f64);
        for &(a, b) in &stretches {
            let a = a.max(end);
            if b > a {
                covered += b - a;
                if reach_at(&(origin + dir * (0.5 * (a + b)))) {
                    covered_w0 += b - a;
                }
                end = b;
            }
        }
        total += covered / h;
        total_w0 += covered_w0 / h;
    }
    (total / lines as f64, total_w0 / lines as f64)
}
