//! What a 3D view of an evaluation shows, as plain meshes: the arm at a posture, the
//! obstacles and the boundary of every measured set, each a named triangle mesh in the
//! base frame (m) with a colour. The glTF export ([`super::gltf`]) writes it; nothing
//! here computes a figure.

use crate::collision::{Scene, tessellate};
use crate::fom::{Cell, Evaluation, Set, Surface};
use crate::kinematics::Data;
use crate::model::Robot;

/// Which part of the picture a mesh belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Arm,
    Obstacles,
    Sets,
}

/// One named mesh: vertices in the base frame (m), triangles counter-clockwise seen
/// from outside, a linear RGBA colour.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewMesh {
    /// The node name a CAD or DCC tool shows: `link/<body>`, `obstacle/<name>`, or the
    /// set's name (`W0`, `W_free`, `excluded`, `singular_interior`, `singular_trap`,
    /// `reach_behind/<obstacle>`).
    pub name: String,
    pub group: Group,
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub colour: [f32; 4],
    /// For a set's surface, per measure of [`MEASURES`] one value per vertex: the
    /// measure at the lattice node on the set's side of the vertex's edge (NaN where
    /// that node has no collision-free posture). Empty for the arm and the obstacles.
    pub values: Vec<Vec<f64>>,
}

/// The measures a set's surface can be coloured by: name, unit, and what it is.
pub const MEASURES: [(&str, &str, &str); 2] = [
    (
        "sigma_min",
        "1",
        "the best smallest singular value of the task Jacobian over the node's collision-free postures",
    ),
    (
        "manipulability",
        "1",
        "the best manipulability over the node's collision-free postures",
    ),
];

/// The meshes of a 3D view, arm first, then obstacles, then sets.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct View3d {
    pub meshes: Vec<ViewMesh>,
}

/// The name a set's surface is shown by.
pub fn set_name(set: Set, scene: &Scene) -> String {
    let obstacle = |k: usize| {
        scene
            .obstacles()
            .get(k)
            .map_or_else(|| k.to_string(), |o| o.name.clone())
    };
    match set {
        Set::W0 => "W0".into(),
        Set::Free => "W_free".into(),
        Set::Excluded => "excluded".into(),
        Set::Occupied => "occupied".into(),
        Set::Singular => "singular_interior".into(),
        Set::Trap => "singular_trap".into(),
        Set::Shadow(k) => format!("shadow/{}", obstacle(k)),
        Set::Behind(k) => format!("reach_behind/{}", obstacle(k)),
    }
}

fn set_colour(set: Set) -> [f32; 4] {
    match set {
        Set::W0 => [0.55, 0.55, 0.6, 0.15],
        Set::Free => [0.2, 0.6, 0.25, 0.45],
        Set::Excluded => [0.85, 0.3, 0.2, 0.45],
        Set::Occupied => [0.4, 0.4, 0.4, 0.45],
        Set::Singular => [0.6, 0.2, 0.8, 0.6],
        Set::Trap => [0.9, 0.7, 0.1, 0.7],
        Set::Shadow(_) => [0.3, 0.3, 0.3, 0.2],
        Set::Behind(_) => [0.15, 0.45, 0.85, 0.55],
    }
}

impl View3d {
    /// The arm at `q`, the scene's obstacles, and the surfaces of `eval` marched at
    /// `stride` (those it holds: [`crate::fom::EvalOptions::surfaces`]).
    pub fn new(robot: &Robot, scene: &Scene, eval: &Evaluation, q: &[f64], stride: usize) -> Self {
        let mut data = Data::new(&robot.chain);
        data.forward(&robot.chain, q);
        let mut meshes: Vec<ViewMesh> = tessellate::links(robot, &data)
            .into_iter()
            .map(|t| from_tessellation(t, "link/", Group::Arm, [0.9, 0.55, 0.15, 1.0]))
            .collect();
        meshes.extend(
            tessellate::obstacles(scene).into_iter().map(|t| {
                from_tessellation(t, "obstacle/", Group::Obstacles, [0.5, 0.5, 0.55, 1.0])
            }),
        );
        meshes.extend(
            eval.surfaces
                .iter()
                .filter(|s| s.stride == stride && !s.triangles.is_empty())
                .map(|s| from_surface(s, &eval.cells, set_name(s.set, scene), set_colour(s.set))),
        );
        Self { meshes }
    }
}

impl View3d {
    /// The same view with the arm also at `q` (when given), as the meshes
    /// `posture/<body>` after the arm's, in a second colour.
    pub fn with_posture(mut self, robot: &Robot, q: Option<&[f64]>) -> Self {
        if let Some(q) = q {
            let mut data = Data::new(&robot.chain);
            data.forward(&robot.chain, q);
            let at = self
                .meshes
                .iter()
                .take_while(|m| m.group == Group::Arm)
                .count();
            let posed: Vec<ViewMesh> = tessellate::links(robot, &data)
                .into_iter()
                .map(|t| from_tessellation(t, "posture/", Group::Arm, [0.2, 0.5, 0.85, 1.0]))
                .collect();
            self.meshes.splice(at..at, posed);
        }
        self
    }
}

fn from_tessellation(
    t: tessellate::Tessellation,
    prefix: &str,
    group: Group,
    colour: [f32; 4],
) -> ViewMesh {
    ViewMesh {
        name: format!("{prefix}{}", t.name),
        group,
        vertices: t.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
        triangles: t.triangles,
        colour,
        values: Vec::new(),
    }
}

/// A surface's triangles with their shared vertices welded (crossings are placed at the
/// same bits by every triangle that meets them).
fn from_surface(s: &Surface, cells: &[Cell], name: String, colour: [f32; 4]) -> ViewMesh {
    let mut index = std::collections::HashMap::new();
    let mut vertices = Vec::new();
    let mut nodes = Vec::new();
    let triangles = s
        .triangles
        .iter()
        .zip(&s.nodes)
        .map(|(t, n)| {
            std::array::from_fn(|k| {
                let v = [t[k].x, t[k].y, t[k].z];
                *index.entry(v.map(f64::to_bits)).or_insert_with(|| {
                    vertices.push(v);
                    nodes.push(n[k]);
                    (vertices.len() - 1) as u32
                })
            })
        })
        .collect();
    let of = |f: fn(&Cell) -> f64| nodes.iter().map(|&i| f(&cells[i])).collect();
    ViewMesh {
        name,
        group: Group::Sets,
        vertices,
        triangles,
        colour,
        values: vec![of(|c| c.best_sigma_min), of(|c| c.best_manipulability)],
    }
}
