//! The one source of both parry backends. [`parry_obstacles!`] expands, inside the
//! planar and the spatial module, to the obstacle set and its [`super::Geometry`] impl on
//! that dimension's parry crate (the two crates share their API but not their types, so
//! the code is written once and compiled twice, as parry itself does). The invoking
//! module provides `to_parry(&Vector3<f64>) -> Vector` and `from_parry(Vector) ->
//! Vector3<f64>`.
//!
//! No query allocates: the link capsule (or, for a zero-length link, a ball) is a stack
//! value passed to parry as `&dyn Shape`.

macro_rules! parry_obstacles {
    ($parry:ident) => {
        /// Obstacles as parry shapes with their poses, base frame.
        pub(super) struct Obstacles {
            shapes: Vec<($parry::math::Pose, $parry::shape::SharedShape)>,
            /// Per obstacle: one convex shape (a ray meets it in one stretch).
            convex: Vec<bool>,
            /// Per obstacle: a closed triangle mesh used exactly, whose inside parry's
            /// shape queries (surface queries) do not see.
            solid_surface: Vec<bool>,
        }

        impl Obstacles {
            /// Obstacles of convex shapes.
            fn from_shapes(shapes: Vec<($parry::math::Pose, $parry::shape::SharedShape)>) -> Self {
                let n = shapes.len();
                Self {
                    shapes,
                    convex: vec![true; n],
                    solid_surface: vec![false; n],
                }
            }

            /// The proximity of a shape of `radius` about `p` to obstacle k when `p` lies
            /// inside k's closed exact mesh and `contact` (parry's, which sees only the
            /// surface) finds no overlap: as deep as `p` is from the surface. Else the
            /// contact's own proximity.
            fn proximity(
                &self,
                k: usize,
                p: &nalgebra::Vector3<f64>,
                radius: f64,
                contact: Option<$parry::query::Contact>,
            ) -> Option<super::Proximity> {
                if self.inside_surface(k, p) && contact.is_none_or(|c| c.dist > 0.0) {
                    let (pose, shape) = &self.shapes[k];
                    let on = from_parry(shape.project_point(pose, to_parry(p), false).point);
                    let normal = (on - p)
                        .try_normalize(1e-15)
                        .unwrap_or_else(nalgebra::Vector3::z);
                    return Some(super::Proximity {
                        distance: -(on - p).norm() - radius,
                        on_link: p - normal * radius,
                        on_obstacle: on,
                        normal,
                    });
                }
                let c = contact?;
                Some(super::Proximity {
                    distance: c.dist,
                    on_link: from_parry(c.point1),
                    on_obstacle: from_parry(c.point2),
                    normal: -from_parry(c.normal1),
                })
            }

            /// Whether `p` is inside the closed exact mesh k (false for other shapes).
            fn inside_surface(&self, k: usize, p: &nalgebra::Vector3<f64>) -> bool {
                self.solid_surface[k] && {
                    let (pose, shape) = &self.shapes[k];
                    shape.contains_point(pose, to_parry(p))
                }
            }
        }

        /// Call `query` with link (a, b, radius) as a parry shape and its pose: the
        /// capsule, or a ball for a zero-length link (a stack value, no allocation).
        fn with_link<R>(
            a: &nalgebra::Vector3<f64>,
            b: &nalgebra::Vector3<f64>,
            radius: f64,
            query: impl FnOnce(&$parry::math::Pose, &dyn $parry::shape::Shape) -> R,
        ) -> R {
            use $parry::math::Pose;
            use $parry::shape::{Ball, Capsule};
            let (pa, pb) = (to_parry(a), to_parry(b));
            if (pb - pa).length() > 1e-12 {
                query(&Pose::IDENTITY, &Capsule::new(pa, pb, radius))
            } else {
                query(&Pose::from_translation(pa), &Ball::new(radius.max(1e-12)))
            }
        }

        impl super::Geometry for Obstacles {
            fn len(&self) -> usize {
                self.shapes.len()
            }

            fn contains(&self, k: usize, p: &nalgebra::Vector3<f64>) -> bool {
                let (pose, shape) = &self.shapes[k];
                if !self.convex[k] && !self.solid_surface[k] && shape.as_trimesh().is_some() {
                    return false; // a surface has no inside
                }
                shape.contains_point(pose, to_parry(p))
            }

            fn point_distance(&self, k: usize, p: &nalgebra::Vector3<f64>) -> f64 {
                let (pose, shape) = &self.shapes[k];
                shape.distance_to_point(pose, to_parry(p), true)
            }

            fn segment_meets(
                &self,
                k: usize,
                a: &nalgebra::Vector3<f64>,
                b: &nalgebra::Vector3<f64>,
            ) -> bool {
                let (pose, shape) = &self.shapes[k];
                let (a, b) = (to_parry(a), to_parry(b));
                shape.contains_point(pose, a)
                    || shape.intersects_ray(pose, &$parry::query::Ray::new(a, b - a), 1.0)
            }

            fn capsule_proximity(
                &self,
                k: usize,
                a: &nalgebra::Vector3<f64>,
                b: &nalgebra::Vector3<f64>,
                radius: f64,
                prediction: f64,
            ) -> Option<super::Proximity> {
                use $parry::shape::Segment;
                let (pose, shape) = &self.shapes[k];
                let (pa, pb) = (to_parry(a), to_parry(b));
                // parry grows bounding boxes by the prediction: never by less than 0.
                let c = if (pb - pa).length() > 1e-12 {
                    // The capsule's signed distance is its axis's less the radius, for
                    // either sign (the capsule is the axis grown by the radius): so the
                    // query runs on the segment, where parry's GJK needs its penetration
                    // fallback (EPA) only when the axis itself enters the obstacle, not
                    // whenever the capsule's skin does. The closest point on the link is
                    // the axis's moved out along the normal by the radius.
                    let axis = Segment::new(pa, pb);
                    let reach = (prediction + radius).max(0.0);
                    $parry::query::contact(
                        &$parry::math::Pose::IDENTITY,
                        &axis,
                        pose,
                        shape.as_ref(),
                        reach,
                    )
                    .map(|c| {
                        c.map(|mut c| {
                            c.dist -= radius;
                            c.point1 += c.normal1 * radius;
                            c
                        })
                    })
                } else {
                    with_link(a, b, radius, |at, link| {
                        $parry::query::contact(at, link, pose, shape.as_ref(), prediction.max(0.0))
                    })
                };
                let c = c.ok().flatten().filter(|c| c.dist <= prediction);
                // Wholly inside a closed mesh's surface: as deep as `a` is from it.
                self.proximity(k, a, radius, c)
            }

            fn ray_interval(
                &self,
                k: usize,
                origin: &nalgebra::Vector3<f64>,
                dir: &nalgebra::Vector3<f64>,
            ) -> Option<(f64, f64)> {
                use $parry::query::Ray;
                let (pose, shape) = &self.shapes[k];
                let (o, d) = (to_parry(origin), to_parry(dir));
                let entry = shape.cast_ray(pose, &Ray::new(o, d), f64::MAX, true)?;
                if !self.convex[k] {
                    // The first stretch inside: from the entry to the next crossing of the
                    // surface (none for a surface without inside).
                    let aabb = shape.compute_aabb(pose);
                    let step = 1e-9 * (aabb.maxs - aabb.mins).length().max(1e-9);
                    let from = o + d * (entry + step);
                    let inside = shape.contains_point(pose, from)
                        || self.inside_surface(k, &from_parry(from));
                    if !inside {
                        return Some((entry, entry));
                    }
                    let exit = shape
                        .cast_ray(pose, &Ray::new(from, d), f64::MAX, false)
                        .map_or(entry, |t| entry + step + t);
                    return Some((entry, exit));
                }
                // The exit is the entry of the reversed ray from beyond the far side.
                let aabb = shape.compute_aabb(pose);
                let far = entry + (aabb.maxs - aabb.mins).length() + 1.0;
                let back = shape.cast_ray(pose, &Ray::new(o + d * far, -d), f64::MAX, true)?;
                Some((entry, (far - back).max(entry)))
            }

            fn interior_point(&self, k: usize) -> nalgebra::Vector3<f64> {
                let (pose, shape) = &self.shapes[k];
                if !self.convex[k] && !self.solid_surface[k] && shape.as_compound().is_none() {
                    // A surface has no mass: the middle of its bounds.
                    let aabb = shape.compute_aabb(pose);
                    return from_parry((aabb.mins + aabb.maxs) / 2.0);
                }
                from_parry(pose * shape.mass_properties(1.0).local_com)
            }

            fn capsule_within(
                &self,
                k: usize,
                a: &nalgebra::Vector3<f64>,
                b: &nalgebra::Vector3<f64>,
                radius: f64,
            ) -> bool {
                let (pose, shape) = &self.shapes[k];
                let hit = with_link(a, b, radius, |at, link| {
                    $parry::query::intersection_test(at, link, pose, shape.as_ref())
                });
                // A pair parry cannot test is taken as touching (never counted free).
                hit.map_or(true, |h| h.intersecting) || self.inside_surface(k, a)
            }

            fn bounds(&self, k: usize) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) {
                let (pose, shape) = &self.shapes[k];
                let aabb = shape.compute_aabb(pose);
                bounds_of(from_parry(aabb.mins), from_parry(aabb.maxs))
            }
        }
    };
}

pub(super) use parry_obstacles;
