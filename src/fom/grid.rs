//! The evaluation lattice over task-position space: `resolution` nodes per axis, a square
//! (planar) or cube (spatial) centred on joint 1's origin. Its half-width is a little
//! more than the arm's reach, so that the two outermost layers of nodes lie beyond
//! reach: every reachable point lies strictly inside the lattice, at both refinement
//! levels (every node, and every other node).
//!
//! Each node is drawn (and indexed) as the centre of a square or cube "cell" of edge
//! `cell`; measures are not cell counts but integrals over the lattice's squares or
//! cubes between nodes, with sub-cell boundary positions (`march`).

use nalgebra::Vector3;

use super::FomError;
use crate::model::{Robot, Space};

/// Postures kept per lattice node, as warm starts for its neighbours and for the
/// bisections of the edges through it.
pub const MAX_POSTURES: usize = 8;

/// A regular grid of cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub space: Space,
    /// Nodes per axis.
    pub resolution: usize,
    /// Lower corner of node 0's cell (half a spacing below node 0), base frame, m.
    pub lower: Vector3<f64>,
    /// Node spacing (the edge of a node's cell), m.
    pub cell: f64,
}

impl Grid {
    /// Bytes of result a node needs besides its stored postures (the figure the memory
    /// check uses).
    pub const BYTES_PER_CELL: usize = 96;

    /// Fewest nodes per axis (two layers beyond reach on each side, one inside).
    pub const MIN_RESOLUTION: usize = 5;

    /// The nodes per axis a lattice of at least `n` has: the next 4k + 1. The error
    /// estimate measures again from every other and every fourth node, and the set can
    /// reach node n - 2 (just beyond reach): the sub-lattice of every fourth node from
    /// node 0 ends at node 4 floor((n - 1) / 4), short of n - 2 where n - 1 is 2 or 3
    /// modulo 4 (the strip between would be missing from its measure, and the estimate
    /// a thousand times too large). With 4k + 1 nodes every sub-lattice spans the
    /// lattice, and so do the refined levels (2n - 1 = 8k + 1).
    /// Below [`Grid::MIN_RESOLUTION`], `n` itself (which [`Grid::new`] refuses).
    pub fn nested_resolution(n: usize) -> usize {
        if n < Self::MIN_RESOLUTION {
            return n;
        }
        (n - 1).div_ceil(4) * 4 + 1
    }

    /// The lattice for `robot` at `resolution` nodes per axis, refusing (before
    /// allocating anything) one whose results would exceed `memory_limit` bytes.
    pub fn new(
        robot: &Robot,
        resolution: usize,
        obstacles: usize,
        memory_limit: u64,
    ) -> Result<Self, FomError> {
        if resolution < Self::MIN_RESOLUTION {
            return Err(FomError::Resolution {
                resolution,
                min: Self::MIN_RESOLUTION,
            });
        }
        let space = robot.space;
        let dims = match space {
            Space::Planar => 2u32,
            Space::Spatial => 3,
        };
        let cells = (resolution as u128).checked_pow(dims).unwrap_or(u128::MAX);
        // Each node keeps up to MAX_POSTURES postures as warm starts for the bisections.
        let per_cell =
            (Self::BYTES_PER_CELL + obstacles + 8 * MAX_POSTURES * robot.dof().max(1)) as u128;
        let bytes = cells.saturating_mul(per_cell);
        if bytes > memory_limit as u128 {
            return Err(FomError::TooLarge {
                cells,
                bytes,
                limit: memory_limit,
            });
        }
        let reach = robot.chain.reach().ok_or(FomError::Unbounded)?;
        if !(reach > 0.0) {
            return Err(FomError::NoReach);
        }
        let base = robot.chain.base_point();
        // Nodes 1 and n - 2 lie at (n - 3) / (n - 1) of the half-width: just beyond reach.
        let n = resolution as f64;
        let half = reach * (1.0 + 1e-6) * (n - 1.0) / (n - 3.0);
        let cell = 2.0 * half / (n - 1.0);
        let corner = half + 0.5 * cell;
        let lower = match space {
            Space::Planar => Vector3::new(base.x - corner, base.y - corner, base.z),
            Space::Spatial => base - Vector3::repeat(corner),
        };
        Ok(Self {
            space,
            resolution,
            lower,
            cell,
        })
    }

    pub fn dims(&self) -> usize {
        match self.space {
            Space::Planar => 2,
            Space::Spatial => 3,
        }
    }

    pub fn len(&self) -> usize {
        self.resolution.pow(self.dims() as u32)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Area (planar, m^2) or volume (spatial, m^3) of one cell (a lattice square or
    /// cube).
    pub fn cell_measure(&self) -> f64 {
        self.cell.powi(self.dims() as i32)
    }

    /// Lines of cells along x (one per y, or per (y, z)).
    pub fn lines(&self) -> usize {
        self.len() / self.resolution
    }

    /// Cell index from integer coordinates.
    pub fn index(&self, ix: usize, iy: usize, iz: usize) -> usize {
        ix + self.resolution * (iy + self.resolution * iz)
    }

    /// Integer coordinates of a cell.
    pub fn coords(&self, i: usize) -> [usize; 3] {
        let n = self.resolution;
        [i % n, (i / n) % n, i / (n * n)]
    }

    /// Position of a node (the centre of its cell), base frame.
    pub fn centre(&self, i: usize) -> Vector3<f64> {
        let [ix, iy, iz] = self.coords(i);
        let h = self.cell;
        let z = match self.space {
            Space::Planar => self.lower.z,
            Space::Spatial => self.lower.z + (iz as f64 + 0.5) * h,
        };
        Vector3::new(
            self.lower.x + (ix as f64 + 0.5) * h,
            self.lower.y + (iy as f64 + 0.5) * h,
            z,
        )
    }

    /// Indices of the nodes at the corners of the lattice cell that holds x (4 in the
    /// plane, 8 in space: the first `count`), or None when x is outside the span of
    /// nodes.
    pub fn cell_corners(&self, x: &Vector3<f64>) -> Option<([usize; 8], usize)> {
        let n = self.resolution;
        let dims = self.dims();
        let mut lo = [0usize; 3];
        for (a, l) in lo.iter_mut().enumerate().take(dims) {
            let u = (x[a] - self.lower[a]) / self.cell - 0.5;
            if !(u >= 0.0) || u >= (n - 1) as f64 {
                return None;
            }
            *l = u.floor() as usize;
        }
        self.corners_of(self.index(lo[0], lo[1], lo[2]))
    }

    /// Indices of the corners of the lattice cell whose lowest corner is node `a` (4 in
    /// the plane, 8 in space: the first `count`; bit d of a corner's position in the
    /// list is its step along axis d), or None when `a` is on some axis's last layer.
    pub fn corners_of(&self, a: usize) -> Option<([usize; 8], usize)> {
        self.corners_at_stride(a, 1)
    }

    /// The first and last node index on `axis` of the sub-lattice of every `stride`-th
    /// node that starts at node `origin >> axis & 1` (`origin` holds a bit per axis):
    /// its cells span them. At stride 2 the 2^dims origins are the lattice's
    /// sub-lattices of every other node; one starting at node 1 ends at node n - 2 or
    /// n - 1, and the two outer layers beyond reach leave each covering W0 whole.
    pub fn sub_lattice_span(&self, stride: usize, origin: usize, axis: usize) -> (usize, usize) {
        let first = (origin >> axis) & 1;
        (
            first,
            first + (self.resolution - 1 - first) / stride * stride,
        )
    }

    /// [`Grid::corners_of`] for the cell of the sub-lattice of every `stride`-th node
    /// whose lowest node is `a` (its corners `stride` nodes apart).
    pub fn corners_at_stride(&self, a: usize, stride: usize) -> Option<([usize; 8], usize)> {
        let dims = self.dims();
        let lo = self.coords(a);
        if lo[..dims].iter().any(|&v| v + stride >= self.resolution) {
            return None;
        }
        let mut out = [0usize; 8];
        let count = 1usize << dims;
        for (c, o) in out.iter_mut().enumerate().take(count) {
            let [x, y, z] = [c & 1, (c >> 1) & 1, (c >> 2) & 1].map(|v| v * stride);
            *o = self.index(lo[0] + x, lo[1] + y, if dims == 3 { lo[2] + z } else { 0 });
        }
        Some((out, count))
    }

    /// Face neighbours of a cell (4 in the plane, 6 in space); `None` for those outside
    /// the grid.
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = Option<usize>> + '_ {
        let c = self.coords(i);
        let n = self.resolution as isize;
        let dims = self.dims();
        (0..dims).flat_map(move |axis| {
            [-1isize, 1].into_iter().map(move |d| {
                let mut k = [c[0] as isize, c[1] as isize, c[2] as isize];
                k[axis] += d;
                if k[axis] < 0 || k[axis] >= n {
                    None
                } else {
                    Some(
                        k[0] as usize
                            + (n as usize) * (k[1] as usize + (n as usize) * k[2] as usize),
                    )
                }
            })
        })
    }
}

/// Memory available for results: the least of MemAvailable (/proc/meminfo), the
/// process's address-space rlimit and its cgroup's memory limit less its usage; 4 GiB
/// where none can be read.
pub fn available_memory() -> u64 {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let mem_available = read("/proc/meminfo").and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<u64>().ok())
            .map(|kb| kb * 1024)
    });
    // The process's own limits: its address-space rlimit and its cgroup's memory limit
    // (v2, else v1) less what the cgroup already uses.
    let rlimit = read("/proc/self/limits").and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("Max address space"))
            .and_then(|l| l.split_whitespace().nth(3))
            .and_then(|v| v.parse::<u64>().ok())
    });
    let number = |p: &str| read(p).and_then(|t| t.trim().parse::<u64>().ok());
    let cgroup = number("/sys/fs/cgroup/memory.max")
        .map(|max| max.saturating_sub(number("/sys/fs/cgroup/memory.current").unwrap_or(0)))
        .or_else(|| {
            number("/sys/fs/cgroup/memory/memory.limit_in_bytes")
                .filter(|&l| l < 1 << 60)
                .map(|l| {
                    l.saturating_sub(
                        number("/sys/fs/cgroup/memory/memory.usage_in_bytes").unwrap_or(0),
                    )
                })
        });
    [mem_available, rlimit, cgroup]
        .into_iter()
        .flatten()
        .min()
        .unwrap_or(4 << 30)
}
