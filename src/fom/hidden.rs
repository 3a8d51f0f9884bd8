//! Obstacle volume measured from the geometry, cell by cell. Marching takes an obstacle's
//! boundary as piecewise linear through the crossings on the lattice's edges: a box's
//! corner inside a cell is cut off along a diagonal, and a board thinner than the node
//! spacing can pass through a cell whose corners are all outside every obstacle, where
//! marching counts it as whatever the corners are (W_free, excluded) and `occupied`
//! misses it.
//!
//! For every cell whose box meets an obstacle's bounds, some corner within reach and not
//! every corner inside, the fraction of the cell inside some obstacle is measured along
//! lines across the cell, in the axis where the obstacles are thinnest: each line's part
//! inside is exact (where the ray enters and leaves each convex obstacle), and the lines
//! pass through the centres of 8 (8 x 8 in space) sub-cells of the cell's face, then of
//! 4 (4 x 4); the difference is the fraction's error estimate. Each stretch inside
//! counts as in W0 where the trilinear interpolation of the corners' W0 membership is
//! at least a half. `figures` replaces the marched obstacle part of the cell's W0 with
//! this one, moving the difference between `occupied` and each set within W0 \ O in
//! proportion to its share of the cell's other W0 part, so the partition W0 = W_free +
//! excluded + occupied still holds; how far the obstacle's part in W0 differs from the
//! obstacle fraction times the cell's W0 fraction is added to the error. Cells are
//! those of the lattice, or of its every-other and every-fourth-node sub-lattices for
//! the error estimate.

use nalgebra::Vector3;

use super::edges::Lattice;

/// Lines per axis of the cell's face in the fine count (the coarse one has half as many).
const SUB: usize = 8;

/// A cell whose obstacle part is measured from the geometry.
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

/// The cells of `lat`'s sub-lattice of every `stride`-th node (cells `stride` node
/// spacings wide, as `march` measures at that stride) whose obstacle part is measured
/// from the geometry (module docs).
pub(super) fn cells(lat: &Lattice, stride: usize) -> Vec<HiddenCell> {
    cells_from(lat, stride, 0)
}

/// As [`cells`], on the sub-lattice starting at node `origin` (a bit per axis, as
/// `march::Field::measure_from`).
pub(super) fn cells_from(lat: &Lattice, stride: usize, origin: usize) -> Vec<HiddenCell> {
    let grid = lat.grid;
    let scene = lat.scene;
    if scene.is_empty() {
        return Vec::new();
    }
    let dims = grid.dims();
    let h = grid.cell * stride as f64;
    // The first and last node index used per axis (as in `march`).
    let first = |d: usize| grid.sub_lattice_span(stride, origin, d).0;
    let last = |d: usize| grid.sub_lattice_span(stride, origin, d).1;
    let mut out = Vec::new();
    for a in 0..grid.len() {
        let c = grid.coords(a);
        if (0..dims).any(|d| {
            c[d] < first(d) || !(c[d] - first(d)).is_multiple_of(stride) || c[d] >= last(d)
        }) {
            continue;
        }
        let Some((corners, count)) = grid.corners_at_stride(a, stride) else {
            continue;
        };
        let corners = &corners[..count];
        let mut any_reach = false;
        let mut all_inside = true;
        for &i in corners {
            any_reach |= lat.cells[i].reachable;
            all_inside &= lat.cells[i].occupied;
        }
        // A cell with every corner inside a convex obstacle is inside it (marching has it
        // whole); a cell wholly beyond reach holds no W0.
        if all_inside || !any_reach {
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
/// a sub-lattice of the part of the cell's face within the obstacles' bounds, of the
/// part of each line inside their union (from where each ray enters and leaves an
/// obstacle, exact along the line), times that part's share of the face.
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
    // Across the line axis, the lines cover only the part of the cell within the
    // obstacles' bounds (outside it no line meets them): exact for a box, and
    // continuous as a bound moves through the cell. `scale` is that part's share.
    let mut span = [(0.0, h); 3];
    let mut scale = 1.0;
    for &d in &others {
        let (a, b) = near
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &k| {
                let o = &lat.scene.obstacles()[k];
                (a.min(o.lower[d]), b.max(o.upper[d]))
            });
        let (a, b) = ((a - lo[d]).clamp(0.0, h), (b - lo[d]).clamp(0.0, h));
        span[d] = (a, b);
        scale *= (b - a) / h;
    }
    let mut stretches: Vec<(f64, f64)> = Vec::with_capacity(near.len());
    let mut total = 0.0;
    for l in 0..lines {
        let mut origin = *lo;
        let mut rest = l;
        for &d in &others {
            let (a, b) = span[d];
            origin[d] += a + ((rest % m) as f64 + 0.5) * (b - a) / m as f64;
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
    (
        scale * total / lines as f64,
        scale * total_w0 / lines as f64,
    )
}
