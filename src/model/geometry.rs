//! The arm's collision geometry, as a model (no collision library here): either the
//! link capsules of the joint radii, or bodies of shapes (a URDF's `<collision>`
//! elements), and which pairs of links are checked against each other.
//!
//! Frames: body 0 is the fixed base, in the base frame; body i + 1 rides on joint i and
//! is given in joint i's frame ([`super::Joint`]: the frame that turns with q_i, as a
//! URDF child link's frame does). A part's `origin` places its shape in its body's
//! frame. Units: m.

use nalgebra::Isometry3;

use super::shape::SpatialShape;

/// One shape of a body, placed in the body's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPart {
    pub origin: Isometry3<f64>,
    pub shape: SpatialShape,
}

/// A rigid body's collision shapes, with the name pairs refer to it by (the URDF link's
/// name; for capsule links, the joint's name, and `base`).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub parts: Vec<BodyPart>,
}

/// The shapes that collide.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum LinkGeometry {
    /// Link i is the capsule around the segment from joint i's origin to joint i+1's
    /// (the last to the tool point) with joint i's radius; the base has no shape. A link
    /// of radius 0 is a line: it meets obstacles, but takes no part in self-collision.
    #[default]
    Capsules,
    /// `bodies[0]` the base, `bodies[i + 1]` the body joint i carries (one per joint).
    Bodies(Vec<Body>),
}

/// Which pairs of links are checked against each other (names as in [`Body`]; for
/// capsule links the joint names, and `base`). Pairs of adjacent bodies are never
/// checked; of the others, the pairs that never touch or always touch over a sample of
/// the joint space are allowed (as MoveIt's setup assistant computes them) unless
/// `check` names them, and `allow` adds pairs of its own.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfCollision {
    pub enabled: bool,
    /// Pairs never checked, besides the computed ones.
    pub allow: Vec<[String; 2]>,
    /// Pairs always checked (unless adjacent), even if the sample calls them allowed.
    pub check: Vec<[String; 2]>,
    /// Joint-space samples the allowed pairs are computed from.
    pub samples: usize,
}

impl Default for SelfCollision {
    fn default() -> Self {
        Self {
            enabled: true,
            allow: Vec::new(),
            check: Vec::new(),
            samples: 2000,
        }
    }
}

impl SelfCollision {
    /// No self-collision check.
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }
}
