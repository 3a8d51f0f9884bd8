//! glTF 2.0 export: a [`View3d`] as one binary `.glb` (the gltf crate's document types
//! and container; the only user of that crate). Metres; the base frame turned so that
//! its z axis is glTF's up (+y): the root node `redarm` carries that quarter turn about
//! x, and under it the groups `arm`, `obstacles` and `sets` hold one node per mesh,
//! named as [`ViewMesh::name`] (`link/panda_link3`, `obstacle/shelf`, `W_free`). Each
//! mesh is one indexed triangle primitive (positions as f32, indices as u32) with a
//! double-sided material of its colour, blended where it is translucent; normals are
//! left to the viewer (glTF's flat shading).

use std::borrow::Cow;
use std::collections::BTreeMap;

use gltf::json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use super::view3d::{Group, View3d, ViewMesh};

/// Why a view cannot be written as glTF.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GltfError {
    #[error("the glTF binary would be {0} bytes; the format holds at most 4 GiB")]
    TooLarge(u64),
    #[error("mesh `{name}` has a vertex index {index} beyond its {count} vertices")]
    Index {
        name: String,
        index: u32,
        count: usize,
    },
    #[error("cannot serialise the glTF document: {0}")]
    Json(String),
}

/// The binary glTF (`.glb`) of `view`. Meshes without triangles are left out.
pub fn to_glb(view: &View3d) -> Result<Vec<u8>, GltfError> {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("redarm {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bin: Vec<u8> = Vec::new();
    let mut groups: BTreeMap<&'static str, Vec<json::Index<json::Node>>> = BTreeMap::new();
    for m in view.meshes.iter().filter(|m| !m.triangles.is_empty()) {
        let node = push_mesh(&mut root, &mut bin, m)?;
        groups.entry(group_name(m.group)).or_default().push(node);
    }
    let children: Vec<json::Index<json::Node>> = ["arm", "obstacles", "sets"]
        .into_iter()
        .filter_map(|g| {
            let nodes = groups.remove(g)?;
            Some(root.push(json::Node {
                name: Some(g.into()),
                children: Some(nodes),
                ..Default::default()
            }))
        })
        .collect();
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let top = root.push(json::Node {
        name: Some("redarm".into()),
        // The base frame's z up as glTF's +y: a quarter turn about x (x, y, z, w).
        rotation: Some(json::scene::UnitQuaternion([-h, 0.0, 0.0, h])),
        children: if children.is_empty() {
            None
        } else {
            Some(children)
        },
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        extensions: Default::default(),
        extras: Default::default(),
        name: Some("redarm".into()),
        nodes: vec![top],
    });
    root.scene = Some(scene);
    if !bin.is_empty() {
        root.push(json::Buffer {
            byte_length: USize64::from(bin.len()),
            extensions: Default::default(),
            extras: Default::default(),
            name: None,
            uri: None,
        });
    }
    let text = json::serialize::to_string(&root).map_err(|e| GltfError::Json(e.to_string()))?;
    let total = 12 + 8 + text.len().div_ceil(4) * 4 + 8 + bin.len().div_ceil(4) * 4;
    if total as u64 > u32::MAX as u64 {
        return Err(GltfError::TooLarge(total as u64));
    }
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: total as u32,
        },
        json: Cow::Owned(text.into_bytes()),
        bin: if bin.is_empty() {
            None
        } else {
            Some(Cow::Owned(bin))
        },
    };
    glb.to_vec().map_err(|e| GltfError::Json(e.to_string()))
}

fn group_name(g: Group) -> &'static str {
    match g {
        Group::Arm => "arm",
        Group::Obstacles => "obstacles",
        Group::Sets => "sets",
    }
}

/// Append `bytes` to the binary chunk (aligned to 4) as a buffer view of `target`.
fn push_view(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    bytes: &[u8],
    target: json::buffer::Target,
) -> json::Index<json::buffer::View> {
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let offset = bin.len();
    bin.extend_from_slice(bytes);
    root.push(json::buffer::View {
        buffer: json::Index::new(0),
        byte_length: USize64::from(bytes.len()),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        extensions: Default::default(),
        extras: Default::default(),
        name: None,
        target: Some(Valid(target)),
    })
}

fn push_mesh(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    m: &ViewMesh,
) -> Result<json::Index<json::Node>, GltfError> {
    let count = m.vertices.len();
    if let Some(&index) = m.triangles.iter().flatten().find(|&&i| i as usize >= count) {
        return Err(GltfError::Index {
            name: m.name.clone(),
            index,
            count,
        });
    }
    let positions: Vec<[f32; 3]> = m.vertices.iter().map(|v| v.map(|x| x as f32)).collect();
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &positions {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let bytes: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let view = push_view(root, bin, &bytes, json::buffer::Target::ArrayBuffer);
    let accessor = |view, count: usize, component, type_, min, max| json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: Default::default(),
        extras: Default::default(),
        type_: Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    };
    let position = root.push(accessor(
        view,
        count,
        json::accessor::ComponentType::F32,
        json::accessor::Type::Vec3,
        Some(json::Value::from(Vec::from(lo))),
        Some(json::Value::from(Vec::from(hi))),
    ));
    let bytes: Vec<u8> = m
        .triangles
        .iter()
        .flatten()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let view = push_view(root, bin, &bytes, json::buffer::Target::ElementArrayBuffer);
    let indices = root.push(accessor(
        view,
        3 * m.triangles.len(),
        json::accessor::ComponentType::U32,
        json::accessor::Type::Scalar,
        None,
        None,
    ));
    let [r, g, b, a] = m.colour;
    let material = root.push(json::Material {
        name: Some(m.name.clone()),
        alpha_mode: Valid(if a < 1.0 {
            json::material::AlphaMode::Blend
        } else {
            json::material::AlphaMode::Opaque
        }),
        double_sided: true,
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([r, g, b, a]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.8),
            ..Default::default()
        },
        ..Default::default()
    });
    let mesh = root.push(json::Mesh {
        extensions: Default::default(),
        extras: Default::default(),
        name: Some(m.name.clone()),
        primitives: vec![json::mesh::Primitive {
            attributes: BTreeMap::from([(Valid(json::mesh::Semantic::Positions), position)]),
            extensions: Default::default(),
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    });
    Ok(root.push(json::Node {
        name: Some(m.name.clone()),
        mesh: Some(mesh),
        ..Default::default()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron(name: &str, group: Group) -> ViewMesh {
        ViewMesh {
            name: name.into(),
            group,
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            colour: [0.2, 0.6, 0.25, 0.5],
            values: Vec::new(),
        }
    }

    /// The container reads back: its header, the JSON chunk's names and counts, and the
    /// positions and indices in the binary chunk as written.
    #[test]
    fn a_view_reads_back_from_its_glb() {
        let view = View3d {
            meshes: vec![
                tetrahedron("link/a", Group::Arm),
                tetrahedron("W_free", Group::Sets),
                ViewMesh {
                    triangles: Vec::new(),
                    ..tetrahedron("empty", Group::Sets)
                },
            ],
        };
        let bytes = to_glb(&view).unwrap();
        assert_eq!(&bytes[..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
            bytes.len()
        );
        let glb = gltf::binary::Glb::from_slice(&bytes).unwrap();
        let doc: json::Root = json::deserialize::from_slice(&glb.json).unwrap();
        let names: Vec<String> = doc.nodes.iter().filter_map(|n| n.name.clone()).collect();
        assert_eq!(names, ["link/a", "W_free", "arm", "sets", "redarm"]);
        assert_eq!(doc.meshes.len(), 2);
        assert_eq!(
            doc.materials[1].alpha_mode,
            Valid(json::material::AlphaMode::Blend)
        );
        let bin = glb.bin.unwrap();
        let view_of = |a: usize| {
            let v = &doc.buffer_views[doc.accessors[a].buffer_view.unwrap().value()];
            let o = v.byte_offset.unwrap().0 as usize;
            &bin[o..o + v.byte_length.0 as usize]
        };
        let floats: Vec<f32> = view_of(2)
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(
            floats,
            [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        );
        let ints: Vec<u32> = view_of(3)
            .chunks(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(ints, [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
    }

    #[test]
    fn an_index_beyond_the_vertices_is_refused() {
        let mut m = tetrahedron("bad", Group::Arm);
        m.triangles[0] = [0, 1, 4];
        let err = to_glb(&View3d { meshes: vec![m] }).unwrap_err();
        assert!(
            matches!(
                err,
                GltfError::Index {
                    index: 4,
                    count: 4,
                    ..
                }
            ),
            "{err}"
        );
    }
}
