//! URDF input: the serial chain from the root link to a tip link.
//!
//! urdf-rs reads the values; roxmltree reads the same text once more for what urdf-rs
//! does not keep: the line and column of each element (for error messages) and whether an
//! element was written at all. Rules:
//! - fixed joints are merged into the placement of the next movable joint (or the tool);
//! - movable joints off the base-to-tip chain are locked at zero and their bodies ride on
//!   the chain link they hang from (reported in the notes);
//! - bodies before the first movable joint belong to the fixed base and are dropped;
//! - continuous joints are revolute without position limits;
//! - floating and planar joints are refused;
//! - `<collision>` elements (boxes, cylinders, spheres, capsules, meshes; several per
//!   link, each with its origin and a mesh's scale) become the collision bodies: the
//!   base's (every link before the first movable joint) and one per movable joint (its
//!   child link and everything rigidly attached), in that joint's frame; mesh files are
//!   found as [`super::mesh`] says; `<visual>` is ignored.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::error::{Located, Location, SpecError, read_text};
use super::robot::ChainDesc;
use crate::model::frame::pose_xyz_rpy;
use crate::model::{
    Body, BodyPart, JointDesc, JointKind, Limits, MAX_JOINTS, MeshMode, RigidBody, SpatialShape,
};

/// What reading a URDF chain noticed that a user should hear about (printed on stderr).
pub type Notes = Vec<String>;

/// Read `path` and reduce it to the chain from its root to `tip`, with notes about
/// locked joints.
pub fn read_chain_with_notes(
    path: &Path,
    tip: Option<&str>,
) -> Result<(ChainDesc, Notes), SpecError> {
    let text = read_text(path)?;
    parse_chain(path, &text, tip)
}

struct Positions<'a> {
    path: &'a Path,
    text: &'a str,
    joints: BTreeMap<String, roxmltree::Node<'a, 'a>>,
    links: BTreeMap<String, roxmltree::Node<'a, 'a>>,
}

impl Positions<'_> {
    fn at(&self, node: roxmltree::Node) -> Location {
        Location::from_offset(self.path, self.text, node.range().start)
    }
    fn joint(&self, name: &str) -> Location {
        self.joints
            .get(name)
            .map_or_else(|| Location::start(self.path), |n| self.at(*n))
    }
    fn child<'b>(
        &self,
        node: roxmltree::Node<'b, 'b>,
        tag: &str,
    ) -> Option<roxmltree::Node<'b, 'b>> {
        node.children().find(|c| c.has_tag_name(tag))
    }
}

const NUMERIC: &[(&str, &[(&str, usize)])] = &[
    ("origin", &[("xyz", 3), ("rpy", 3)]),
    ("axis", &[("xyz", 3)]),
    (
        "limit",
        &[("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1)],
    ),
    ("mass", &[("value", 1)]),
    (
        "inertia",
        &[
            ("ixx", 1),
            ("ixy", 1),
            ("ixz", 1),
            ("iyy", 1),
            ("iyz", 1),
            ("izz", 1),
        ],
    ),
];

/// Check every numeric attribute urdf-rs will read, so that a bad one is reported where
/// it stands.
fn check_numbers(pos: &Positions, doc: &roxmltree::Document) -> Result<(), SpecError> {
    for node in doc.descendants().filter(|n| n.is_element()) {
        let tag = node.tag_name().name();
        let Some((_, attrs)) = NUMERIC.iter().find(|(t, _)| *t == tag) else {
            continue;
        };
        for (attr, count) in *attrs {
            let Some(value) = node.attribute(*attr) else {
                continue;
            };
            let parts: Vec<_> = value.split_whitespace().collect();
            let ok = parts.len() == *count
                && parts
                    .iter()
                    .all(|p| p.parse::<f64>().is_ok_and(f64::is_finite));
            if !ok {
                let range = node
                    .attribute_node(*attr)
                    .map_or(node.range(), |a| a.range());
                return Err(SpecError::invalid(
                    Location::from_offset(pos.path, pos.text, range.start),
                    format!(
                        "<{tag} {attr}=\"{value}\">: expected {count} finite number{}",
                        if *count == 1 {
                            ""
                        } else {
                            "s separated by spaces"
                        }
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Largest URDF read, bytes (a robot's URDF is kilobytes; meshes live in other files).
pub const MAX_URDF_BYTES: usize = 16 << 20;

/// Deepest element nesting read (URDFs nest four or five deep).
pub const MAX_XML_DEPTH: usize = 256;

/// Refuse, before the XML parser sees them, files too large or nested too deep to be a
/// URDF (the parser recurses per level).
fn check_size_and_depth(path: &Path, text: &str) -> Result<(), SpecError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(SpecError::invalid(
            Location::start(path),
            format!(
                "the file has {} bytes, more than the {MAX_URDF_BYTES} a URDF may have",
                text.len()
            ),
        ));
    }
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &bytes[i + 1..];
        let skip_to = |end: &[u8]| {
            rest.windows(end.len())
                .position(|w| w == end)
                .map_or(bytes.len(), |p| i + 1 + p + end.len())
        };
        if rest.starts_with(b"!--") {
            i = skip_to(b"-->");
        } else if rest.starts_with(b"![CDATA[") {
            i = skip_to(b"]]>");
        } else if rest.starts_with(b"?") || rest.starts_with(b"!") {
            i = skip_to(b">");
        } else if rest.starts_with(b"/") {
            depth = depth.saturating_sub(1);
            i = skip_to(b">");
        } else {
            let end = skip_to(b">");
            let self_closing = end >= 2 && bytes[end - 2] == b'/';
            if !self_closing {
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Err(SpecError::invalid(
                        Location::from_offset(path, text, i),
                        format!("elements nest more than {MAX_XML_DEPTH} deep: this is not a URDF"),
                    ));
                }
            }
            i = end;
        }
    }
    Ok(())
}

/// The URDF text reduced to the chain from the root to `tip`.
pub fn parse_chain(
    path: &Path,
    text: &str,
    tip: Option<&str>,
) -> Result<(ChainDesc, Notes), SpecError> {
    check_size_and_depth(path, text)?;
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        SpecError::invalid(
            Location::new(path, u64::from(p.row), u64::from(p.col)),
            format!("not well-formed XML: {e}"),
        )
    })?;
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(SpecError::invalid(
            Location::from_offset(path, text, root.range().start),
            format!(
                "expected a <robot> root element, found <{}>",
                root.tag_name().name()
            ),
        ));
    }
    let mut pos = Positions {
        path,
        text,
        joints: BTreeMap::new(),
        links: BTreeMap::new(),
    };
    for node in root.children().filter(|n| n.is_element()) {
        let map = match node.tag_name().name() {
            "joint" => &mut pos.joints,
            "link" => &mut pos.links,
            _ => continue,
        };
        let Some(name) = node.attribute("name") else {
            return Err(SpecError::invalid(
                pos_at(path, text, node),
                format!("<{}> needs a name attribute", node.tag_name().name()),
            ));
        };
        if map.insert(name.to_string(), node).is_some() {
            return Err(SpecError::invalid(
                pos_at(path, text, node),
                format!("duplicate <{}> name `{name}`", node.tag_name().name()),
            ));
        }
    }
    // In document order, so that the first problem reported is the first in the file.
    let in_order: Vec<(&str, roxmltree::Node)> = root
        .children()
        .filter(|n| n.is_element() && n.has_tag_name("joint"))
        .filter_map(|n| Some((n.attribute("name")?, n)))
        .collect();
    for (name, node) in &in_order {
        let Some(kind) = node.attribute("type") else {
            return Err(SpecError::invalid(
                pos.at(*node),
                format!("joint `{name}` needs a type"),
            ));
        };
        const KNOWN: &[&str] = &[
            "revolute",
            "continuous",
            "prismatic",
            "fixed",
            "floating",
            "planar",
        ];
        if !KNOWN.contains(&kind) {
            return Err(SpecError::invalid(
                pos.at(*node),
                format!(
                    "joint `{name}`: unknown type `{kind}`, expected one of {}",
                    KNOWN.join(", ")
                ),
            ));
        }
        for tag in ["parent", "child"] {
            let Some(el) = pos.child(*node, tag) else {
                return Err(SpecError::invalid(
                    pos.at(*node),
                    format!("joint `{name}` has no <{tag}>"),
                ));
            };
            let link = el.attribute("link").unwrap_or("");
            if !pos.links.contains_key(link) {
                return Err(SpecError::invalid(
                    pos.at(el),
                    format!("joint `{name}`: <{tag} link=\"{link}\"> names no <link> in this file"),
                ));
            }
        }
    }
    check_numbers(&pos, &doc)?;

    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| SpecError::invalid(Location::start(path), format!("cannot read URDF: {e}")))?;
    build_chain(&pos, &robot, tip)
}

fn pos_at(path: &Path, text: &str, node: roxmltree::Node) -> Location {
    Location::from_offset(path, text, node.range().start)
}

fn body_of(link: &urdf_rs::Link) -> RigidBody {
    let i = &link.inertial;
    let it = &i.inertia;
    let local = RigidBody {
        mass: i.mass.value,
        com: Vector3::zeros(),
        inertia: Matrix3::new(
            it.ixx, it.ixy, it.ixz, it.ixy, it.iyy, it.iyz, it.ixz, it.iyz, it.izz,
        ),
    };
    local.transformed(&pose_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0))
}

fn build_chain(
    pos: &Positions,
    robot: &urdf_rs::Robot,
    tip: Option<&str>,
) -> Result<(ChainDesc, Notes), SpecError> {
    let links: BTreeMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_joint: BTreeMap<&str, &urdf_rs::Joint> = BTreeMap::new();
    let mut children: BTreeMap<&str, Vec<&urdf_rs::Joint>> = BTreeMap::new();
    for j in &robot.joints {
        if let Some(other) = parent_joint.insert(j.child.link.as_str(), j) {
            return Err(SpecError::invalid(
                pos.joint(&j.name),
                format!(
                    "link `{}` is the child of two joints (`{}` and `{}`): a URDF must be a tree",
                    j.child.link, other.name, j.name
                ),
            ));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    // Every link must reach a root by walking up; a cycle means a loop.
    for j in &robot.joints {
        let mut seen = BTreeSet::new();
        let mut link = j.child.link.as_str();
        while let Some(pj) = parent_joint.get(link) {
            if !seen.insert(pj.name.as_str()) {
                return Err(SpecError::invalid(
                    pos.joint(&j.name),
                    format!(
                        "joint `{}` is part of a kinematic loop: a URDF must be a tree",
                        j.name
                    ),
                ));
            }
            link = pj.parent.link.as_str();
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_joint.contains_key(n))
        .collect();
    if roots.len() != 1 {
        return Err(SpecError::invalid(
            Location::start(pos.path),
            format!(
                "expected one root link, found {}: {}",
                roots.len(),
                roots.join(", ")
            ),
        ));
    }
    let tip_name = match tip {
        Some(t) => {
            if !links.contains_key(t) {
                let mut names: Vec<_> = links.keys().copied().collect();
                names.sort_unstable();
                return Err(SpecError::invalid(
                    Location::start(pos.path),
                    format!("tip link `{t}` not found; links are: {}", names.join(", ")),
                ));
            }
            t
        }
        None => {
            let mut leaves: Vec<&str> = robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|n| !children.contains_key(n))
                .collect();
            if leaves.len() != 1 {
                leaves.sort_unstable();
                return Err(SpecError::AmbiguousTip {
                    location: Location::start(pos.path),
                    leaves: leaves.iter().map(|l| l.to_string()).collect(),
                });
            }
            leaves[0]
        }
    };
    // Joints from root to tip.
    let mut path_joints = Vec::new();
    let mut link = tip_name;
    while let Some(j) = parent_joint.get(link) {
        path_joints.push(*j);
        link = j.parent.link.as_str();
    }
    path_joints.reverse();
    let on_path: BTreeSet<&str> = path_joints.iter().map(|j| j.name.as_str()).collect();

    let mut notes = Notes::new();
    // (body, link name, link pose in the body's frame): body 0 the base, i + 1 the one
    // movable joint i carries.
    let placed = std::cell::RefCell::new(Vec::<(usize, String, Isometry3<f64>)>::new());
    let mut joints: Vec<JointDesc> = Vec::new();
    let mut locations: Vec<Location> = Vec::new();
    // Pose of the current link in the current segment frame (last movable joint frame).
    let mut t = Isometry3::identity();
    let mut segment_body = RigidBody::MASSLESS;
    let mut have_body = false;
    let visit_link = |name: &str,
                      t: &Isometry3<f64>,
                      joints: &[JointDesc],
                      have: &mut bool,
                      acc: &mut RigidBody,
                      notes: &mut Notes| {
        // The link itself and every off-chain descendant, rigidly, at q = 0.
        let mut stack = vec![(name.to_string(), *t)];
        while let Some((lname, lt)) = stack.pop() {
            placed.borrow_mut().push((joints.len(), lname.clone(), lt));
            if let Some(l) = links.get(lname.as_str()) {
                // Bodies before the first movable joint belong to the fixed base.
                if !joints.is_empty() {
                    *acc = acc.merged(&body_of(l).transformed(&lt));
                    *have = true;
                }
            }
            for cj in children.get(lname.as_str()).into_iter().flatten() {
                if on_path.contains(cj.name.as_str()) {
                    continue;
                }
                if cj.joint_type != urdf_rs::JointType::Fixed {
                    notes.push(format!(
                        "joint `{}` is off the chain to `{tip_name}`: locked at zero, its bodies ride on the chain",
                        cj.name
                    ));
                }
                let ct = lt * pose_xyz_rpy(cj.origin.xyz.0, cj.origin.rpy.0);
                stack.push((cj.child.link.clone(), ct));
            }
        }
    };
    visit_link(
        roots[0],
        &t,
        &joints,
        &mut have_body,
        &mut segment_body,
        &mut notes,
    );
    for j in &path_joints {
        let origin = pose_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
        let node = pos.joints.get(&j.name).copied();
        let location = pos.joint(&j.name);
        use urdf_rs::JointType as U;
        let kind = match j.joint_type {
            U::Fixed => None,
            U::Revolute | U::Continuous => Some(JointKind::Revolute),
            U::Prismatic => Some(JointKind::Prismatic),
            U::Floating | U::Planar | U::Spherical => {
                return Err(SpecError::invalid(
                    location,
                    format!(
                        "joint `{}` is {:?}: only revolute, continuous, prismatic and fixed joints can form a serial arm",
                        j.name, j.joint_type
                    ),
                ));
            }
        };
        match kind {
            None => t *= origin,
            Some(kind) => {
                if let Some(last) = joints.last_mut() {
                    last.body = have_body.then_some(segment_body);
                }
                let axis = Vector3::from(j.axis.xyz.0);
                if !(axis.norm() > 1e-9) {
                    let at = node
                        .and_then(|n| pos.child(n, "axis"))
                        .map_or_else(|| location.clone(), |a| pos.at(a));
                    return Err(SpecError::invalid(
                        at,
                        format!("joint `{}`: axis must be a non-zero vector", j.name),
                    ));
                }
                let has_limit = node.and_then(|n| pos.child(n, "limit")).is_some();
                let mut limits = Limits::UNLIMITED;
                if has_limit {
                    limits.effort = j.limit.effort;
                    limits.velocity = j.limit.velocity;
                    if j.joint_type != U::Continuous {
                        limits.lower = j.limit.lower;
                        limits.upper = j.limit.upper;
                    }
                }
                joints.push(JointDesc {
                    name: j.name.clone(),
                    kind,
                    placement: t * origin,
                    axis,
                    limits,
                    radius: 0.0,
                    body: None,
                });
                locations.push(location);
                t = Isometry3::identity();
                segment_body = RigidBody::MASSLESS;
                have_body = false;
            }
        }
        visit_link(
            &j.child.link,
            &t,
            &joints,
            &mut have_body,
            &mut segment_body,
            &mut notes,
        );
    }
    if joints.is_empty() {
        return Err(SpecError::invalid(
            Location::start(pos.path),
            format!(
                "no movable joint between the root `{}` and the tip `{tip_name}`",
                roots[0]
            ),
        ));
    }
    if joints.len() > MAX_JOINTS {
        return Err(SpecError::invalid(
            Location::start(pos.path),
            format!(
                "{} movable joints between the root and the tip: at most {} are supported",
                joints.len(),
                MAX_JOINTS
            ),
        ));
    }
    if let Some(last) = joints.last_mut() {
        last.body = have_body.then_some(segment_body);
    }
    let bodies = collision_bodies(pos, &links, &placed.into_inner(), &joints, roots[0])
        .map_err(|e| {
            (
                e.location()
                    .cloned()
                    .unwrap_or_else(|| Location::start(pos.path)),
                e.message(),
            )
        })
        .transpose();
    Ok((
        ChainDesc {
            joints,
            locations,
            tool: t,
            planar: false,
            location: Location::start(pos.path),
            bodies,
        },
        notes,
    ))
}

/// The collision bodies of the chain (None when no link has a `<collision>`): the base
/// named after the root link, each movable joint's after its child link.
fn collision_bodies(
    pos: &Positions,
    links: &BTreeMap<&str, &urdf_rs::Link>,
    placed: &[(usize, String, Isometry3<f64>)],
    joints: &[JointDesc],
    root: &str,
) -> Result<Option<Vec<Body>>, SpecError> {
    if !links.values().any(|l| !l.collision.is_empty()) {
        return Ok(None);
    }
    let mut bodies: Vec<Body> = (0..=joints.len())
        .map(|_| Body {
            name: String::new(),
            parts: Vec::new(),
        })
        .collect();
    let near = pos.path.parent().unwrap_or(Path::new("."));
    for (b, name, lt) in placed {
        let body = &mut bodies[*b];
        if body.name.is_empty() {
            body.name = if *b == 0 {
                root.to_string()
            } else {
                name.clone()
            };
        }
        let Some(link) = links.get(name.as_str()) else {
            continue;
        };
        let node = pos.links.get(name).copied();
        let at = node.map_or_else(|| Location::start(pos.path), |n| pos.at(n));
        for (c, col) in link.collision.iter().enumerate() {
            // Where this collision element is written, for its errors.
            let here = node
                .and_then(|n| n.children().filter(|e| e.has_tag_name("collision")).nth(c))
                .map_or_else(|| at.clone(), |e| pos.at(e));
            let origin = lt * pose_xyz_rpy(col.origin.xyz.0, col.origin.rpy.0);
            use urdf_rs::Geometry as G;
            let shape = match &col.geometry {
                G::Box { size } => SpatialShape::cuboid(size.0),
                G::Cylinder { radius, length } => SpatialShape::cylinder(*radius, *length),
                G::Capsule { radius, length } => SpatialShape::capsule(*length, *radius),
                G::Sphere { radius } => SpatialShape::sphere(*radius),
                G::Mesh { filename, scale } => {
                    let file = super::mesh::resolve(filename, near, &here)?;
                    let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
                    let mesh = super::mesh::read_mesh(&file, scale, &here)?;
                    Ok(SpatialShape::mesh(mesh, MeshMode::default()))
                }
            }
            .located(&here)?;
            body.parts.push(BodyPart { origin, shape });
        }
    }
    // Bodies reached by no link (a movable joint whose child is bare) keep a name.
    for (b, body) in bodies.iter_mut().enumerate() {
        if body.name.is_empty() {
            body.name = if b == 0 {
                root.to_string()
            } else {
                joints[b - 1].name.clone()
            };
        }
    }
    Ok(Some(bodies))
}
