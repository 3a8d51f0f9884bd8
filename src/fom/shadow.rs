//! The shadow's measure, from the geometry alone, by quadrature over the directions
//! seen from joint 1's origin b (base frame; m^2 in the plane, m^3 in space).
//!
//! The shadow of obstacle k is the set of points x within the reach R of b, outside the
//! obstacle, whose segment to b meets it. Along a unit direction w whose ray leaves the
//! (convex) obstacle at distance t_out, those points are the stretch (t_out, R], so
//!
//! - in the plane, |shadow| = integral over the angle of (R^2 - min(t_out, R)^2) / 2,
//! - in space, |shadow| = integral over the unit sphere of (R^3 - min(t_out, R)^3) / 3,
//!
//! over the directions that hit the obstacle. Those form an arc (a convex cone in
//! space) around the direction to an interior point c, narrower than a half turn, and
//! found by bisection on where rays stop hitting: in space along each meridian of a
//! frame whose pole points at c. Adaptive Simpson quadrature then integrates inside
//! it (nested in space), and its error estimate (the sum of |S2 - S1| / 15 over the
//! accepted intervals) is the measure's. When b is inside the obstacle every direction
//! hits.
//!
//! Unlike a lattice, this sees an obstacle thinner than a cell (a shelf board): its
//! shadow is measured to about 1e-7 of the reach disc (ball).

use nalgebra::Vector3;

use super::Measure;
use crate::collision::Scene;

/// Relative tolerance of the quadrature, against R^2 (R^3).
const TOLERANCE: f64 = 1e-7;
/// Halvings of the bisection for the edge of the hit directions (rad).
const EDGE_HALVINGS: usize = 52;
/// Deepest recursion of the adaptive Simpson rule.
const MAX_DEPTH: usize = 24;

/// The measure of obstacle k's shadow within `reach` of `base`, in `dims` (2 or 3)
/// dimensions; None when the reach is not finite.
pub(super) fn measure(
    scene: &Scene,
    k: usize,
    base: &Vector3<f64>,
    reach: f64,
    dims: usize,
) -> Option<Measure> {
    if !reach.is_finite() {
        return None;
    }
    let inside = scene.contains(k, base);
    let mut c = scene.interior_point(k) - base;
    if dims == 2 {
        c.z = 0.0;
    }
    // b at the interior point itself: any pole will do (every direction hits).
    let pole = c.try_normalize(1e-12).unwrap_or_else(Vector3::x);
    // Points beyond t along w: (R^d - min(t, R)^d) / d.
    let beyond = |w: &Vector3<f64>| -> f64 {
        match scene.ray_interval(k, base, w) {
            Some((_, exit)) => {
                let t = exit.min(reach);
                (reach.powi(dims as i32) - t.powi(dims as i32)) / dims as f64
            }
            None => 0.0,
        }
    };
    let hits = |w: &Vector3<f64>| inside || scene.ray_interval(k, base, w).is_some();
    // The last angle from the pole, along the unit tangent `side`, whose ray hits.
    let edge = |side: &Vector3<f64>| -> f64 {
        if inside {
            return std::f64::consts::PI;
        }
        let (mut lo, mut hi) = (0.0, std::f64::consts::PI);
        for _ in 0..EDGE_HALVINGS {
            let mid = 0.5 * (lo + hi);
            if hits(&(pole * mid.cos() + side * mid.sin())) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    };
    let scale = reach.powi(dims as i32);
    let (value, error) = if dims == 2 {
        let side = Vector3::new(-pole.y, pole.x, 0.0);
        let (a, b) = (-edge(&-side), edge(&side));
        let f = |theta: f64| beyond(&(pole * theta.cos() + side * theta.sin()));
        simpson(&f, a, b, TOLERANCE * scale)
    } else {
        // An orthonormal frame (u, v) around the pole.
        let helper = if pole.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let u = pole.cross(&helper).normalize();
        let v = pole.cross(&u);
        let tau = std::f64::consts::TAU;
        // Each meridian's integral over the polar angle rho, weighted by sin rho.
        let inner_tol = TOLERANCE * scale / tau;
        let meridian = |phi: f64| -> (f64, f64) {
            let side = u * phi.cos() + v * phi.sin();
            let top = edge(&side);
            let f = |rho: f64| beyond(&(pole * rho.cos() + side * rho.sin())) * rho.sin();
            simpson(&f, 0.0, top, inner_tol)
        };
        // The outer rule integrates each meridian's value; the meridians' own errors
        // integrate to at most the turn times the largest of them.
        let inner_error = std::cell::Cell::new(0.0f64);
        let outer = |phi: f64| {
            let (s, e) = meridian(phi);
            inner_error.set(inner_error.get().max(e));
            s
        };
        let (s, e) = simpson(&outer, 0.0, tau, TOLERANCE * scale);
        (s, e + tau * inner_error.get())
    };
    Some(Measure {
        value: value.max(0.0),
        error,
    })
}

/// Adaptive Simpson quadrature of f over [a, b] to absolute tolerance `tol`: (integral,
/// error estimate).
fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    if !(b > a) {
        return (0.0, 0.0);
    }
    let (fa, fm, fb) = (f(a), f(0.5 * (a + b)), f(b));
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    let mut error = 0.0;
    let value = step(f, a, b, fa, fm, fb, whole, tol, MAX_DEPTH, &mut error);
    (value, error)
}

#[allow(clippy::too_many_arguments)]
fn step(
    f: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fm: f64,
    fb: f64,
    whole: f64,
    tol: f64,
    depth: usize,
    error: &mut f64,
) -> f64 {
    let m = 0.5 * (a + b);
    let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
    let (flm, frm) = (f(lm), f(rm));
    let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    let diff = left + right - whole;
    // At least four levels, so that a narrow feature between the first nodes is seen.
    if depth + 4 <= MAX_DEPTH && (diff.abs() <= 15.0 * tol || depth == 0) {
        *error += diff.abs() / 15.0;
        return left + right + diff / 15.0;
    }
    step(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1, error)
        + step(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1, error)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::{Obstacle, Obstacles, PlanarShape, SpatialShape, planar_pose};
    use crate::model::Space;

    fn planar(shape: PlanarShape, x: f64, y: f64) -> Scene {
        let o = Obstacle::new("o", shape, planar_pose(x, y, 0.0)).unwrap();
        Scene::new(Space::Planar, Obstacles::Planar(vec![o])).unwrap()
    }

    /// A disc of radius a at distance d (R >= d + a): the directions that hit span
    /// 2 asin(a/d); the region from b to the disc's far side is the kite through the
    /// tangent points, a sqrt(d^2 - a^2), plus the far sector, a^2 (pi - acos(a/d)).
    #[test]
    fn disc_shadow_matches_the_closed_form() {
        let (a, d, r) = (0.3f64, 1.2f64, 2.5f64);
        let s = planar(
            PlanarShape::circle(0.3).unwrap(),
            0.8485281374238571,
            0.8485281374238571,
        );
        let m = measure(&s, 0, &Vector3::zeros(), r, 2).unwrap();
        let exact = r * r * (a / d).asin()
            - (a * (d * d - a * a).sqrt() + a * a * (std::f64::consts::PI - (a / d).acos()));
        assert!((m.value - exact).abs() < 1e-6, "{} vs {exact}", m.value);
        assert!(m.error < 1e-5 && (m.value - exact).abs() <= m.error.max(1e-9) * 10.0);
    }

    /// A ball of radius a at distance d: R^3 / 3 times the solid angle 2 pi (1 - cos
    /// alpha), sin alpha = a / d, less the tangent cone and the far cap of height
    /// a + a^2 / d.
    #[test]
    fn ball_shadow_matches_the_closed_form() {
        let (a, d, r) = (0.25f64, 1.0f64, 1.8f64);
        let ball = SpatialShape::sphere(0.25).unwrap();
        let o = Obstacle::new(
            "ball",
            ball,
            nalgebra::Isometry3::translation(0.6, 0.0, 0.8),
        );
        let s = Scene::new(Space::Spatial, Obstacles::Spatial(vec![o.unwrap()])).unwrap();
        let m = measure(&s, 0, &Vector3::zeros(), r, 3).unwrap();
        let pi = std::f64::consts::PI;
        let l = (d * d - a * a).sqrt();
        let cone = pi * (a * l / d).powi(2) * (l * l / d) / 3.0;
        let h = a + a * a / d;
        let cap = pi * h * h * (3.0 * a - h) / 3.0;
        let exact = r.powi(3) / 3.0 * 2.0 * pi * (1.0 - l / d) - cone - cap;
        assert!(
            (m.value - exact).abs() < 1e-5 * r.powi(3),
            "{} vs {exact}",
            m.value
        );
    }

    /// From inside a box every direction hits: the shadow is the reach disc less the
    /// box's part within it.
    #[test]
    fn from_inside_the_shadow_is_the_rest_of_the_disc() {
        let s = planar(PlanarShape::rectangle([0.4, 0.2]).unwrap(), 0.1, 0.0);
        let m = measure(&s, 0, &Vector3::zeros(), 1.0, 2).unwrap();
        let exact = std::f64::consts::PI - 0.4 * 0.2;
        assert!((m.value - exact).abs() < 1e-6, "{} vs {exact}", m.value);
    }
}
