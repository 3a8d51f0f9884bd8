//! Triangle meshes, validated once: [`Mesh::new`] welds repeated vertices (an STL file
//! repeats each vertex per triangle), drops triangles without area, and refuses an empty,
//! non-finite, non-manifold or oversized mesh. A mesh that exists knows whether it is
//! closed (every edge shared by exactly two triangles: it has an inside) and its
//! connected pieces.
//!
//! Frames and units: the mesh's own frame, metres (a file adapter applies the file's
//! `scale` before building it).

use std::collections::HashMap;

use nalgebra::Point3;

/// Triangles a mesh may have at most: a collision mesh is thousands; a CAD export of a
/// million triangles should be simplified (or given as its hull) before a study.
pub const MAX_MESH_TRIANGLES: usize = 1_000_000;

/// Why triangles do not make a mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    #[error("the mesh has no triangles with area: expected at least one")]
    Empty,
    #[error("vertex {vertex} has a coordinate that is not a finite number")]
    NotFinite { vertex: usize },
    #[error(
        "{triangles} triangles, more than the {MAX_MESH_TRIANGLES} a mesh may have: simplify it (or give its convex hull)"
    )]
    TooLarge { triangles: usize },
    #[error("triangle {triangle} refers to vertex {index}, but the mesh has {vertices} vertices")]
    BadIndex {
        triangle: usize,
        index: usize,
        vertices: usize,
    },
    #[error(
        "not a manifold: the edge from ({:.6}, {:.6}, {:.6}) to ({:.6}, {:.6}, {:.6}) is shared by {count} triangles (at most 2 may share an edge)",
        from[0], from[1], from[2], to[0], to[1], to[2]
    )]
    NonManifold {
        from: [f64; 3],
        to: [f64; 3],
        count: usize,
    },
}

/// How a mesh is turned into collision shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshMode {
    /// One convex hull of the whole mesh: the fastest, and conservative (it contains the
    /// mesh, so a posture it calls free is free), but it fills every concavity.
    Hull,
    /// The convex hull of each connected piece (the default): exact for meshes made of
    /// convex pieces (a CAD cell of boards and posts, most link meshes), conservative
    /// otherwise. A mesh with an open piece is used as its triangles (a surface).
    #[default]
    Parts,
    /// A convex decomposition (parry's VHACD) of the whole mesh: follows concavities
    /// within its tolerance, neither inside nor outside the mesh everywhere.
    Decomposition,
    /// The triangles themselves: exact; a closed mesh has its inside (a link inside it
    /// collides), an open mesh is a surface.
    Exact,
}

impl MeshMode {
    pub fn name(self) -> &'static str {
        match self {
            MeshMode::Hull => "hull",
            MeshMode::Parts => "parts",
            MeshMode::Decomposition => "decomposition",
            MeshMode::Exact => "exact",
        }
    }
}

/// A validated triangle mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    name: String,
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
    /// Triangle indices of each connected piece.
    pieces: Vec<Vec<usize>>,
    /// Whether each piece is closed.
    closed: Vec<bool>,
}

impl Mesh {
    /// The mesh of `triangles` (indices into `vertices`), named `name` (its file, for
    /// messages). Repeated vertices are welded and triangles without area dropped.
    pub fn new(
        name: &str,
        vertices: &[[f64; 3]],
        triangles: &[[u32; 3]],
    ) -> Result<Self, MeshError> {
        if triangles.len() > MAX_MESH_TRIANGLES {
            return Err(MeshError::TooLarge {
                triangles: triangles.len(),
            });
        }
        if let Some(v) = vertices
            .iter()
            .position(|v| v.iter().any(|c| !c.is_finite()))
        {
            return Err(MeshError::NotFinite { vertex: v });
        }
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::BadIndex {
                    triangle: t,
                    index: i as usize,
                    vertices: vertices.len(),
                });
            }
        }
        // Weld vertices at the same position (bit for bit, -0 as 0).
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        let mut welded: Vec<Point3<f64>> = Vec::new();
        let remap: Vec<u32> = vertices
            .iter()
            .map(|v| {
                let key = v.map(|c| (c + 0.0).to_bits());
                *index.entry(key).or_insert_with(|| {
                    welded.push(Point3::new(v[0], v[1], v[2]));
                    (welded.len() - 1) as u32
                })
            })
            .collect();
        let tris: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .filter(|&[a, b, c]| {
                let (a, b, c) = (welded[a as usize], welded[b as usize], welded[c as usize]);
                (b - a).cross(&(c - a)).norm_squared() > 0.0
            })
            .collect();
        if tris.is_empty() {
            return Err(MeshError::Empty);
        }
        // Edge use counts, and the pieces through shared edges (union-find on triangles).
        let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (t, tri) in tris.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tri[e], tri[(e + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        let mut keys: Vec<_> = edges.keys().copied().collect();
        keys.sort_unstable();
        let mut parent: Vec<usize> = (0..tris.len()).collect();
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for key in &keys {
            let users = &edges[key];
            if users.len() > 2 {
                let (a, b) = (welded[key.0 as usize], welded[key.1 as usize]);
                return Err(MeshError::NonManifold {
                    from: [a.x, a.y, a.z],
                    to: [b.x, b.y, b.z],
                    count: users.len(),
                });
            }
            if let [s, t] = users[..] {
                let (rs, rt) = (root(&mut parent, s), root(&mut parent, t));
                parent[rs.max(rt)] = rs.min(rt);
            }
        }
        let mut piece_of: HashMap<usize, usize> = HashMap::new();
        let mut pieces: Vec<Vec<usize>> = Vec::new();
        for t in 0..tris.len() {
            let r = root(&mut parent, t);
            let k = *piece_of.entry(r).or_insert_with(|| {
                pieces.push(Vec::new());
                pieces.len() - 1
            });
            pieces[k].push(t);
        }
        let mut open = vec![false; pieces.len()];
        for key in &keys {
            let users = &edges[key];
            if users.len() == 1 {
                open[piece_of[&root(&mut parent, users[0])]] = true;
            }
        }
        Ok(Self {
            name: name.to_string(),
            vertices: welded,
            triangles: tris,
            pieces,
            closed: open.iter().map(|o| !o).collect(),
        })
    }

    /// The file (or name) the mesh came from.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The welded vertices, m.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }
    /// Triangles (counter-clockwise seen from outside for a well-made closed mesh).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Triangle indices of each connected piece.
    pub fn pieces(&self) -> &[Vec<usize>] {
        &self.pieces
    }
    /// Whether piece `k` is closed (has an inside).
    pub fn piece_closed(&self, k: usize) -> bool {
        self.closed[k]
    }
    /// Whether every piece is closed.
    pub fn is_closed(&self) -> bool {
        self.closed.iter().all(|&c| c)
    }
    /// The vertices of piece `k`.
    pub fn piece_vertices(&self, k: usize) -> Vec<Point3<f64>> {
        let mut idx: Vec<u32> = self.pieces[k]
            .iter()
            .flat_map(|&t| self.triangles[t])
            .collect();
        idx.sort_unstable();
        idx.dedup();
        idx.iter().map(|&i| self.vertices[i as usize]).collect()
    }
    /// Axis-aligned bounds (min, max), m.
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = self.vertices[0];
        let mut hi = lo;
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }
    /// The largest side of the bounding box, m.
    pub fn size(&self) -> f64 {
        let (lo, hi) = self.bounds();
        (hi - lo).amax()
    }
    /// The enclosed volume of the closed pieces (divergence theorem; positive for
    /// outward-facing triangles), m^3.
    pub fn volume(&self) -> f64 {
        (0..self.pieces.len())
            .filter(|&k| self.closed[k])
            .map(|k| {
                self.pieces[k]
                    .iter()
                    .map(|&t| {
                        let [a, b, c] = self.triangles[t].map(|i| self.vertices[i as usize].coords);
                        a.dot(&b.cross(&c)) / 6.0
                    })
                    .sum::<f64>()
                    .abs()
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(at: [f64; 3], h: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let v: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                let s = |b: usize| if i & b == 0 { -h } else { h };
                [at[0] + s(1), at[1] + s(2), at[2] + s(4)]
            })
            .collect();
        let t = vec![
            [0, 2, 3],
            [0, 3, 1],
            [4, 5, 7],
            [4, 7, 6],
            [0, 1, 5],
            [0, 5, 4],
            [2, 6, 7],
            [2, 7, 3],
            [0, 4, 6],
            [0, 6, 2],
            [1, 3, 7],
            [1, 7, 5],
        ];
        (v, t)
    }

    #[test]
    fn a_cube_is_one_closed_piece_with_its_volume() {
        let (v, t) = cube([0.0; 3], 0.5);
        let m = Mesh::new("cube", &v, &t).unwrap();
        assert_eq!((m.pieces().len(), m.is_closed()), (1, true));
        assert!((m.volume() - 1.0).abs() < 1e-15);
        assert_eq!(m.size(), 1.0);
    }

    #[test]
    fn repeated_vertices_are_welded_into_pieces() {
        let (v1, t1) = cube([0.0; 3], 0.5);
        let (v2, t2) = cube([3.0, 0.0, 0.0], 0.5);
        // Every triangle with its own three vertices, as STL writes them.
        let mut v = Vec::new();
        let mut t = Vec::new();
        for (vs, ts) in [(&v1, &t1), (&v2, &t2)] {
            for tri in ts.iter() {
                let base = v.len() as u32;
                v.extend(tri.iter().map(|&i| vs[i as usize]));
                t.push([base, base + 1, base + 2]);
            }
        }
        let m = Mesh::new("two cubes", &v, &t).unwrap();
        assert_eq!(m.vertices().len(), 16);
        assert_eq!(m.pieces().len(), 2);
        assert!((m.volume() - 2.0).abs() < 1e-14);
    }

    #[test]
    fn bad_meshes_are_refused_and_open_ones_known() {
        let (v, mut t) = cube([0.0; 3], 0.5);
        assert_eq!(Mesh::new("none", &v, &[]), Err(MeshError::Empty));
        assert_eq!(Mesh::new("flat", &v, &[[0, 0, 1]]), Err(MeshError::Empty));
        let mut bad = v.clone();
        bad[3][1] = f64::NAN;
        assert_eq!(
            Mesh::new("nan", &bad, &t),
            Err(MeshError::NotFinite { vertex: 3 })
        );
        assert!(matches!(
            Mesh::new("idx", &v, &[[0, 1, 9]]),
            Err(MeshError::BadIndex { index: 9, .. })
        ));
        let open = Mesh::new("open", &v, &t[..11]).unwrap();
        assert!(!open.is_closed());
        t.push([0, 3, 4]);
        t.push([0, 3, 5]);
        assert!(matches!(
            Mesh::new("fan", &v, &t),
            Err(MeshError::NonManifold { count: 4, .. })
        ));
    }
}
