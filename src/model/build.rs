//! Building a [`Robot`] from a design file or a URDF: every value is checked here once.

use std::path::Path;

use nalgebra::{SymmetricEigen, Unit, Vector3};

use super::{Chain, Joint, JointKind, Limits, RigidBody, Robot, Space, Task};
use crate::spec::chain::{ChainDesc, JointKindDesc};
use crate::spec::design::{LoadedDesign, TaskSpec};
use crate::spec::{Location, SpecError, is_urdf, range, urdf};

/// A file that does not describe a usable robot.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    #[error(transparent)]
    Spec(#[from] SpecError),
}

impl ModelError {
    /// The message without its location.
    pub fn message(&self) -> String {
        match self {
            ModelError::Spec(e) => e.message(),
        }
    }

    /// Where the problem is written, if known.
    pub fn location(&self) -> Option<&Location> {
        match self {
            ModelError::Spec(e) => e.location(),
        }
    }

    fn at(location: Location, message: impl Into<String>) -> Self {
        ModelError::Spec(SpecError::invalid(location, message))
    }
}

/// Load a robot from a design YAML or a URDF. `tip` selects the URDF tool link (for a
/// design file that names a URDF, its `urdf.tip` is used unless `tip` is given).
pub fn load_robot(path: &Path, tip: Option<&str>) -> Result<Robot, ModelError> {
    if is_urdf(path) {
        let (desc, mut notes) = urdf::read_chain_with_notes(path, tip)?;
        // A bare URDF cannot state L; a chain with no length gets 1 m, said on stderr.
        let length: f64 = chain_length(&desc);
        let characteristic_length = if length > 1e-12 {
            None
        } else {
            notes.push("the chain has no link length: singularity measures use L = 1 m".into());
            Some((1.0, desc.location.clone()))
        };
        let name = path
            .file_stem()
            .map_or("robot".into(), |s| s.to_string_lossy().into_owned());
        let location = desc.location.clone();
        return assemble(Parts {
            name,
            desc,
            space: Space::Spatial,
            home: None,
            task: (Task::Position, location),
            characteristic_length,
            gravity: None,
            notes,
        });
    }
    build_robot(&LoadedDesign::read(path)?, tip)
}

/// A robot from a design already read (or made in memory, as a study does: locations
/// then point into the base design's file).
pub fn build_robot(design: &LoadedDesign, tip: Option<&str>) -> Result<Robot, ModelError> {
    let path = design.path.as_path();
    let (desc, notes) = design.chain(tip)?;
    let space = if desc.planar {
        Space::Planar
    } else {
        Space::Spatial
    };
    let kinds: Vec<JointKindDesc> = desc.joints.iter().map(|j| j.kind).collect();
    let home = design.home(&kinds)?.map(|h| {
        let loc = design
            .file
            .home
            .as_ref()
            .or(design.file.home_deg.as_ref())
            .map_or_else(
                || Location::start(path),
                |s| design.location_of(&s.referenced),
            );
        (h, loc)
    });
    let task = match &design.file.task {
        None => (Task::Position, Location::start(path)),
        Some(t) => {
            let loc = design.location_of(&t.referenced);
            let task = match &t.value {
                TaskSpec::Position => Task::Position,
                TaskSpec::PositionAngle { .. } => Task::PositionAngle {
                    angle: t.value.planar_angle(&loc)?,
                },
                TaskSpec::PositionOrientation { .. } => Task::PositionOrientation {
                    orientation: t.value.orientation(&loc)?,
                },
                TaskSpec::Pose => Task::Pose,
            };
            (task, loc)
        }
    };
    let characteristic_length = design
        .file
        .characteristic_length
        .as_ref()
        .map(|l| (l.value, design.location_of(&l.referenced)));
    let gravity = design
        .file
        .gravity
        .as_ref()
        .map(|g| (Vector3::from(g.value), design.location_of(&g.referenced)));
    let name = design.file.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map_or("design".into(), |s| s.to_string_lossy().into_owned())
    });
    assemble(Parts {
        name,
        desc,
        space,
        home,
        task,
        characteristic_length,
        gravity,
        notes,
    })
}

/// Everything a robot is made of, as described, with where each piece was written.
pub(crate) struct Parts {
    pub name: String,
    pub desc: ChainDesc,
    pub space: Space,
    pub home: Option<(Vec<f64>, Location)>,
    pub task: (Task, Location),
    pub characteristic_length: Option<(f64, Location)>,
    pub gravity: Option<(Vector3<f64>, Location)>,
    pub notes: Vec<String>,
}

/// Validate the parts and make the robot: the one place every value is judged.
pub(crate) fn assemble(p: Parts) -> Result<Robot, ModelError> {
    let chain = validate_chain(&p.desc)?;
    let space = p.space;
    if space == Space::Planar {
        check_planar(&chain, &p.desc)?;
    }
    let home = match p.home {
        Some((h, loc)) => {
            if h.len() != chain.dof() {
                return Err(ModelError::at(
                    loc,
                    format!(
                        "expected {} home values (one per joint), found {}",
                        chain.dof(),
                        h.len()
                    ),
                ));
            }
            for (j, (q, joint)) in h.iter().zip(chain.joints()).enumerate() {
                if !q.is_finite() || !joint.limits.contains(*q) {
                    return Err(ModelError::at(
                        loc,
                        format!(
                            "home value {} of joint {} (`{}`) is outside its limits [{}, {}]",
                            q,
                            j + 1,
                            joint.name,
                            joint.limits.lower,
                            joint.limits.upper
                        ),
                    ));
                }
            }
            h
        }
        None => default_home(&chain),
    };
    let (task, task_loc) = p.task;
    let fits = matches!(
        (space, &task),
        (_, Task::Position)
            | (Space::Planar, Task::PositionAngle { .. })
            | (
                Space::Spatial,
                Task::PositionOrientation { .. } | Task::Pose
            )
    );
    if !fits {
        return Err(ModelError::at(
            task_loc,
            format!(
                "task `{}` does not apply to a {} arm: expected {}",
                task.name(),
                if space == Space::Planar {
                    "planar"
                } else {
                    "spatial"
                },
                if space == Space::Planar {
                    "position or position_angle"
                } else {
                    "position, position_orientation or pose"
                }
            ),
        ));
    }
    let characteristic_length = match p.characteristic_length {
        Some((l, loc)) => range::length(l, "characteristic_length", &loc)?,
        None => default_length(&chain, &p.desc.location)?,
    };
    let gravity = match p.gravity {
        Some((g, loc)) => {
            for v in g.iter() {
                range::magnitude(
                    *v,
                    range::MAX_GRAVITY,
                    false,
                    "a gravity component",
                    "m/s^2",
                    &loc,
                )?;
            }
            g
        }
        None => match space {
            Space::Planar => Vector3::zeros(),
            Space::Spatial => Vector3::new(0.0, 0.0, -9.81),
        },
    };
    let mut notes = p.notes;
    if space == Space::Spatial
        && let Some((n, o)) = chain.motion_plane()
    {
        notes.push(format!(
            "the whole chain moves in one plane (through [{:.4}, {:.4}, {:.4}], normal [{:.4}, {:.4}, {:.4}]): its workspace in space has no volume, so the volumes `eval` reports are the lattice's, not the arm's; a `planar:` design measures its areas",
            o.x, o.y, o.z, n.x, n.y, n.z
        ));
    }
    Ok(Robot {
        name: p.name,
        chain,
        space,
        task,
        home,
        gravity,
        characteristic_length,
        notes,
    })
}

/// Check the values of a described chain and build the model chain.
pub(crate) fn validate_chain(desc: &ChainDesc) -> Result<Chain, ModelError> {
    let mut joints = Vec::with_capacity(desc.joints.len());
    let mut names = std::collections::HashSet::new();
    let placed =
        |iso: &nalgebra::Isometry3<f64>, what: &str, loc: &Location| -> Result<(), ModelError> {
            range::point(iso.translation.vector.as_slice(), what, loc)?;
            if iso.rotation.coords.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::at(
                    loc.clone(),
                    format!("{what}: the rotation is not finite"),
                ));
            }
            Ok(())
        };
    for j in &desc.joints {
        let loc = || j.location.clone();
        placed(
            &j.placement,
            &format!("joint `{}`: origin", j.name),
            &j.location,
        )?;
        range::thickness(
            j.radius,
            &format!("joint `{}`: link radius", j.name),
            &j.location,
        )?;
        if !names.insert(j.name.as_str()) {
            return Err(ModelError::at(
                loc(),
                format!("duplicate joint name `{}`", j.name),
            ));
        }
        let n = j.axis.norm();
        if !(n > 1e-9 && n.is_finite()) {
            return Err(ModelError::at(
                loc(),
                format!("joint `{}`: axis must be a non-zero vector", j.name),
            ));
        }
        let l = j.limits;
        if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
            return Err(ModelError::at(
                loc(),
                format!(
                    "joint `{}`: expected lower <= upper limit, found [{}, {}]",
                    j.name, l.lower, l.upper
                ),
            ));
        }
        for (v, what) in [(l.lower, "lower"), (l.upper, "upper")] {
            range::magnitude(
                v,
                range::MAX_POSITION_LIMIT,
                true,
                &format!("joint `{}`: {what} limit", j.name),
                "(rad or m)",
                &j.location,
            )?;
        }
        range::magnitude(
            l.velocity,
            range::MAX_SPEED,
            true,
            &format!("joint `{}`: velocity limit", j.name),
            "rad/s or m/s",
            &j.location,
        )?;
        range::magnitude(
            l.effort,
            range::MAX_EFFORT,
            true,
            &format!("joint `{}`: effort limit", j.name),
            "N m or N",
            &j.location,
        )?;
        if !(l.velocity > 0.0) || !(l.effort > 0.0) {
            return Err(ModelError::at(
                loc(),
                format!(
                    "joint `{}`: velocity and effort limits must be > 0, found {} and {}",
                    j.name, l.velocity, l.effort
                ),
            ));
        }
        let body = match &j.body {
            None => RigidBody::MASSLESS,
            Some(b) => {
                range::magnitude(
                    b.mass,
                    range::MAX_MASS,
                    false,
                    &format!("joint `{}`: link mass", j.name),
                    "kg",
                    &j.location,
                )?;
                range::point(
                    b.com.as_slice(),
                    &format!("joint `{}`: centre of mass", j.name),
                    &j.location,
                )?;
                for v in b.inertia.iter() {
                    range::magnitude(
                        *v,
                        range::MAX_INERTIA,
                        false,
                        &format!("joint `{}`: inertia entry", j.name),
                        "kg m^2",
                        &j.location,
                    )?;
                }
                check_inertia(b.mass, &b.inertia).map_err(|why| {
                    ModelError::at(loc(), format!("joint `{}`: link inertia {why}", j.name))
                })?;
                RigidBody {
                    mass: b.mass,
                    com: b.com,
                    inertia: b.inertia,
                }
            }
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind: match j.kind {
                JointKindDesc::Revolute => JointKind::Revolute,
                JointKindDesc::Prismatic => JointKind::Prismatic,
            },
            placement: j.placement,
            axis: Unit::new_normalize(j.axis),
            limits: Limits {
                lower: l.lower,
                upper: l.upper,
                velocity: l.velocity,
                effort: l.effort,
            },
            radius: j.radius,
            body,
        });
    }
    placed(&desc.tool, "the tool frame", &desc.location)?;
    Ok(Chain::new(joints, desc.tool))
}

fn check_inertia(mass: f64, inertia: &nalgebra::Matrix3<f64>) -> Result<(), String> {
    if !(mass >= 0.0 && mass.is_finite()) {
        return Err(format!("mass must be >= 0, found {mass}"));
    }
    if inertia.iter().any(|v| !v.is_finite()) {
        return Err("has a non-finite entry".into());
    }
    let scale = inertia.abs().max().max(1e-300);
    let e = SymmetricEigen::new(*inertia).eigenvalues;
    let tol = 1e-9 * scale;
    if e.iter().any(|&v| v < -tol) {
        return Err(format!(
            "is not positive semi-definite (principal moments {e:?})"
        ));
    }
    let (a, b, c) = (e[0], e[1], e[2]);
    if a + b < c - tol || b + c < a - tol || a + c < b - tol {
        return Err(format!(
            "violates the triangle inequality of principal moments ({a}, {b}, {c})"
        ));
    }
    Ok(())
}

/// Zero, clamped into each joint's limits.
fn default_home(chain: &Chain) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| 0.0_f64.clamp(j.limits.lower, j.limits.upper))
        .collect()
}

/// Sum of the described link segment lengths plus each bounded prismatic stroke, m.
fn chain_length(desc: &ChainDesc) -> f64 {
    let n = desc.joints.len();
    (0..n)
        .map(|i| {
            let seg = if i + 1 < n {
                desc.joints[i + 1].placement.translation.vector.norm()
            } else {
                desc.tool.translation.vector.norm()
            };
            let j = &desc.joints[i];
            let stroke = if j.kind == JointKindDesc::Prismatic
                && j.limits.lower.is_finite()
                && j.limits.upper.is_finite()
            {
                j.limits.lower.abs().max(j.limits.upper.abs())
            } else {
                0.0
            };
            seg + stroke
        })
        .sum()
}

/// Sum of link segment lengths plus the largest extension of each prismatic joint.
fn default_length(chain: &Chain, location: &Location) -> Result<f64, ModelError> {
    let mut l: f64 = chain.segment_lengths().iter().sum();
    for j in chain.joints() {
        if j.kind == JointKind::Prismatic && j.limits.is_bounded() {
            l += j.limits.lower.abs().max(j.limits.upper.abs());
        }
    }
    if l > 1e-12 {
        Ok(l)
    } else {
        Err(ModelError::at(
            location.clone(),
            "the links have no length: set characteristic_length (m) to scale singularity measures",
        ))
    }
}

/// A planar arm must keep every axis along base z and every origin in the xy-plane.
fn check_planar(chain: &Chain, desc: &ChainDesc) -> Result<(), ModelError> {
    let tol = 1e-12;
    for (j, d) in chain.joints().iter().zip(&desc.joints) {
        let r = j.placement.rotation * Vector3::z();
        let ok_axis = match j.kind {
            JointKind::Revolute => j.axis.z.abs() > 1.0 - tol,
            JointKind::Prismatic => j.axis.z.abs() < tol,
        };
        if (r.z.abs() < 1.0 - tol) || j.placement.translation.z.abs() > tol || !ok_axis {
            return Err(ModelError::at(
                d.location.clone(),
                format!(
                    "joint `{}` leaves the plane: a planar arm needs z axes and origins in the xy-plane",
                    j.name
                ),
            ));
        }
    }
    if chain.tool().translation.z.abs() > tol {
        return Err(ModelError::at(
            desc.location.clone(),
            "the tool point leaves the xy-plane",
        ));
    }
    Ok(())
}
