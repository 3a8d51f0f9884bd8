//! The one place every value of a robot description is judged: [`assemble`] turns a
//! [`Description`] into a [`Robot`] or says which rule it breaks.

use nalgebra::{Isometry3, Matrix3, SymmetricEigen, Unit, Vector3};

use super::description::{Description, JointDesc};
use super::error::{ModelError, Part};
use super::range::{self, RangeError};
use super::{
    Chain, Joint, JointKind, Limits, LinkGeometry, MAX_JOINTS, RigidBody, Robot, SelfCollision,
    Space, Task,
};

/// Validate the description and make the robot.
pub(crate) fn assemble(b: Description) -> Result<Robot, ModelError> {
    if b.joints.is_empty() {
        return Err(ModelError::NoJoints);
    }
    if b.joints.len() > MAX_JOINTS {
        return Err(ModelError::TooManyJoints {
            count: b.joints.len(),
            max: MAX_JOINTS,
        });
    }
    let chain = validate_chain(&b.joints, &b.tool)?;
    let space = b.space;
    if space == Space::Planar {
        check_planar(&chain)?;
    }
    let home = match b.home {
        Some(h) => {
            if h.len() != chain.dof() {
                return Err(ModelError::HomeLength {
                    expected: chain.dof(),
                    found: h.len(),
                });
            }
            for (j, (q, joint)) in h.iter().zip(chain.joints()).enumerate() {
                if !q.is_finite() || !joint.limits.contains(*q) {
                    return Err(ModelError::HomeOutsideLimits {
                        joint: j,
                        name: joint.name.clone(),
                        value: *q,
                        lower: joint.limits.lower,
                        upper: joint.limits.upper,
                    });
                }
            }
            h
        }
        None => default_home(&chain),
    };
    let task = b.task;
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
        return Err(ModelError::TaskMismatch {
            task: task.name(),
            space: match space {
                Space::Planar => "planar",
                Space::Spatial => "spatial",
            },
            expected: match space {
                Space::Planar => "position or position_angle",
                Space::Spatial => "position, position_orientation or pose",
            },
        });
    }
    let characteristic_length = match b.characteristic_length {
        Some(l) => range::length(l, "characteristic_length")
            .map_err(ModelError::range(Part::CharacteristicLength))?,
        None => default_length(&chain)?,
    };
    let gravity = match b.gravity {
        Some(g) => {
            for v in g.iter() {
                range::magnitude(
                    *v,
                    range::MAX_GRAVITY,
                    false,
                    "a gravity component",
                    "m/s^2",
                )
                .map_err(ModelError::range(Part::Gravity))?;
            }
            g
        }
        None => match space {
            Space::Planar => Vector3::zeros(),
            Space::Spatial => Vector3::new(0.0, 0.0, -9.81),
        },
    };
    let mut notes = b.notes;
    if space == Space::Spatial
        && let Some((n, o)) = chain.motion_plane()
    {
        notes.push(format!(
            "the whole chain moves in one plane (through [{:.4}, {:.4}, {:.4}], normal [{:.4}, {:.4}, {:.4}]): its workspace in space has no volume, so the volumes `eval` reports are the lattice's, not the arm's; a `planar:` design measures its areas",
            o.x, o.y, o.z, n.x, n.y, n.z
        ));
    }
    check_geometry(&chain, space, &b.geometry, &b.self_collision)?;
    Ok(Robot {
        geometry: b.geometry,
        self_collision: b.self_collision,
        cache: Default::default(),
        name: b.name,
        chain,
        space,
        task,
        home,
        gravity,
        characteristic_length,
        notes,
    })
}

/// The geometry has a body per joint (and the base), and every named pair names links.
fn check_geometry(
    chain: &Chain,
    space: Space,
    geometry: &LinkGeometry,
    self_collision: &SelfCollision,
) -> Result<(), ModelError> {
    let names = body_names(chain, geometry);
    if let LinkGeometry::Bodies(bodies) = geometry {
        if space == Space::Planar {
            return Err(ModelError::PlanarBodies);
        }
        if bodies.len() != chain.dof() + 1 {
            return Err(ModelError::BodyCount {
                expected: chain.dof() + 1,
                found: bodies.len(),
            });
        }
    }
    for [a, b] in self_collision.allow.iter().chain(&self_collision.check) {
        if let Some(unknown) = [a, b].into_iter().find(|n| !names.contains(n)) {
            return Err(ModelError::UnknownPairName {
                a: a.clone(),
                b: b.clone(),
                unknown: unknown.clone(),
                known: names.join(", "),
            });
        }
    }
    Ok(())
}

/// The names of the collision bodies: the base's, then one per joint (for capsule
/// links, `base` and the joint names).
pub fn body_names(chain: &Chain, geometry: &LinkGeometry) -> Vec<String> {
    match geometry {
        LinkGeometry::Bodies(bodies) => bodies.iter().map(|b| b.name.clone()).collect(),
        LinkGeometry::Capsules => std::iter::once("base".to_string())
            .chain(chain.joints().iter().map(|j| j.name.clone()))
            .collect(),
    }
}

fn placed(iso: &Isometry3<f64>, what: &str, part: Part) -> Result<(), ModelError> {
    range::point(iso.translation.vector.as_slice(), what).map_err(ModelError::range(part))?;
    if iso.rotation.coords.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::RotationNotFinite {
            part,
            what: what.to_string(),
        });
    }
    Ok(())
}

/// Check the values of each described joint and build the model chain.
fn validate_chain(descs: &[JointDesc], tool: &Isometry3<f64>) -> Result<Chain, ModelError> {
    let mut joints = Vec::with_capacity(descs.len());
    let mut names = std::collections::HashSet::new();
    for (i, j) in descs.iter().enumerate() {
        let part = Part::Joint(i);
        let out = |e: RangeError| ModelError::OutOfRange { part, source: e };
        placed(&j.placement, &format!("joint `{}`: origin", j.name), part)?;
        range::thickness(j.radius, &format!("joint `{}`: link radius", j.name)).map_err(out)?;
        if !names.insert(j.name.as_str()) {
            return Err(ModelError::DuplicateName {
                joint: i,
                name: j.name.clone(),
            });
        }
        let n = j.axis.norm();
        if !(n > 1e-9 && n.is_finite()) {
            return Err(ModelError::ZeroAxis {
                joint: i,
                name: j.name.clone(),
            });
        }
        let l = j.limits;
        if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
            return Err(ModelError::LimitOrder {
                joint: i,
                name: j.name.clone(),
                lower: l.lower,
                upper: l.upper,
            });
        }
        for (v, what) in [(l.lower, "lower"), (l.upper, "upper")] {
            range::magnitude(
                v,
                range::MAX_POSITION_LIMIT,
                true,
                &format!("joint `{}`: {what} limit", j.name),
                "(rad or m)",
            )
            .map_err(out)?;
        }
        range::magnitude(
            l.velocity,
            range::MAX_SPEED,
            true,
            &format!("joint `{}`: velocity limit", j.name),
            "rad/s or m/s",
        )
        .map_err(out)?;
        range::magnitude(
            l.effort,
            range::MAX_EFFORT,
            true,
            &format!("joint `{}`: effort limit", j.name),
            "N m or N",
        )
        .map_err(out)?;
        if !(l.velocity > 0.0) || !(l.effort > 0.0) {
            return Err(ModelError::Rates {
                joint: i,
                name: j.name.clone(),
                velocity: l.velocity,
                effort: l.effort,
            });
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
                )
                .map_err(out)?;
                range::point(
                    b.com.as_slice(),
                    &format!("joint `{}`: centre of mass", j.name),
                )
                .map_err(out)?;
                for v in b.inertia.iter() {
                    range::magnitude(
                        *v,
                        range::MAX_INERTIA,
                        false,
                        &format!("joint `{}`: inertia entry", j.name),
                        "kg m^2",
                    )
                    .map_err(out)?;
                }
                check_inertia(b.mass, &b.inertia).map_err(|why| ModelError::Inertia {
                    joint: i,
                    name: j.name.clone(),
                    why,
                })?;
                *b
            }
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind: j.kind,
            placement: j.placement,
            axis: Unit::new_normalize(j.axis),
            limits: Limits { ..l },
            radius: j.radius,
            body,
        });
    }
    placed(tool, "the tool frame", Part::Tool)?;
    Ok(Chain::new(joints, *tool))
}

fn check_inertia(mass: f64, inertia: &Matrix3<f64>) -> Result<(), String> {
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

/// Sum of link segment lengths plus the largest extension of each prismatic joint.
fn default_length(chain: &Chain) -> Result<f64, ModelError> {
    let mut l: f64 = chain.segment_lengths().iter().sum();
    for j in chain.joints() {
        if j.kind == JointKind::Prismatic && j.limits.is_bounded() {
            l += j.limits.lower.abs().max(j.limits.upper.abs());
        }
    }
    if l > 1e-12 {
        Ok(l)
    } else {
        Err(ModelError::NoLength)
    }
}

/// A planar arm must keep every axis along base z and every origin in the xy-plane.
fn check_planar(chain: &Chain) -> Result<(), ModelError> {
    let tol = 1e-12;
    for (i, j) in chain.joints().iter().enumerate() {
        let r = j.placement.rotation * Vector3::z();
        let ok_axis = match j.kind {
            JointKind::Revolute => j.axis.z.abs() > 1.0 - tol,
            JointKind::Prismatic => j.axis.z.abs() < tol,
        };
        if (r.z.abs() < 1.0 - tol) || j.placement.translation.z.abs() > tol || !ok_axis {
            return Err(ModelError::LeavesPlane {
                joint: i,
                name: j.name.clone(),
            });
        }
    }
    if chain.tool().translation.z.abs() > tol {
        return Err(ModelError::ToolLeavesPlane);
    }
    Ok(())
}
