//! Spatial (6D) vector algebra, in one frame about one point (the kernels use the base
//! frame about the base origin, Featherstone's Plücker convention):
//!
//! - a [`Motion`] is (w, v_O): the angular velocity and the velocity of the body point
//!   that passes through the origin O;
//! - a [`Force`] is (n_O, f): the moment about O and the resultant force;
//! - a body's [`Inertia`] is (mass M, first moment h = M c, rotational inertia J about
//!   O); its momentum for a motion is (J w + h x v_O, M v_O - h x w).
//!
//! Units: rad/s and m/s for motions, N m and N for forces, kg, kg m and kg m^2.

use nalgebra::{Matrix3, Vector3};

/// A spatial motion vector (w, v_O).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        w: Vector3::new(0.0, 0.0, 0.0),
        v: Vector3::new(0.0, 0.0, 0.0),
    };

    /// The motion cross product self x o (the derivative of o carried by self).
    #[inline(always)]
    pub fn cross(&self, o: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&o.w),
            v: self.w.cross(&o.v) + self.v.cross(&o.w),
        }
    }

    /// The force cross product self x* f.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The power pairing self . f (W).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            w: self.w * s,
            v: self.v * s,
        }
    }

    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

/// A spatial force vector (n_O, f).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Force {
    pub n: Vector3<f64>,
    pub f: Vector3<f64>,
}

impl Force {
    pub const ZERO: Force = Force {
        n: Vector3::new(0.0, 0.0, 0.0),
        f: Vector3::new(0.0, 0.0, 0.0),
    };

    pub fn add(&self, o: &Force) -> Force {
        Force {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
}

/// A rigid body's spatial inertia about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub m: f64,
    /// First moment M c, kg m.
    pub h: Vector3<f64>,
    /// Rotational inertia about the origin, kg m^2.
    pub j: Matrix3<f64>,
}

impl Inertia {
    pub const ZERO: Inertia = Inertia {
        m: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        j: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A body of mass `m` with centre of mass `c` and rotational inertia `ic` about its
    /// centre of mass (all in this frame's axes).
    pub fn from_com(m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Inertia {
        Inertia {
            m,
            h: c * m,
            j: ic + parallel_axis(c, m),
        }
    }

    /// The momentum of the body for motion `s`.
    #[inline(always)]
    pub fn apply(&self, s: &Motion) -> Force {
        Force {
            n: self.j * s.w + self.h.cross(&s.v),
            f: s.v * self.m - self.h.cross(&s.w),
        }
    }

    /// The inertia of two bodies rigidly joined.
    pub fn add(&self, o: &Inertia) -> Inertia {
        Inertia {
            m: self.m + o.m,
            h: self.h + o.h,
            j: self.j + o.j,
        }
    }

    /// Kinetic energy 1/2 s . (I s) for motion s, J.
    pub fn kinetic_energy(&self, s: &Motion) -> f64 {
        0.5 * s.dot(&self.apply(s))
    }
}

/// R I R^T for a symmetric I, computing only the six independent entries.
#[inline(always)]
pub fn rotate_symmetric(r: &Matrix3<f64>, i: &Matrix3<f64>) -> Matrix3<f64> {
    let a = r * i;
    let e = |row: usize, col: usize| {
        a[(row, 0)] * r[(col, 0)] + a[(row, 1)] * r[(col, 1)] + a[(row, 2)] * r[(col, 2)]
    };
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// m (|c|^2 E - c c^T): the inertia of a point mass m at c about the origin.
#[inline(always)]
pub fn parallel_axis(c: &Vector3<f64>, m: f64) -> Matrix3<f64> {
    let (x, y, z) = (c.x, c.y, c.z);
    let (xy, xz, yz) = (-m * x * y, -m * x * z, -m * y * z);
    Matrix3::new(
        m * (y * y + z * z),
        xy,
        xz,
        xy,
        m * (x * x + z * z),
        yz,
        xz,
        yz,
        m * (x * x + y * y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_products_are_dual() {
        // (a x b) . f = -b . (a x* f): the motion and force cross products are adjoint.
        let a = Motion {
            w: Vector3::new(0.1, -0.4, 0.9),
            v: Vector3::new(1.0, 0.2, -0.3),
        };
        let b = Motion {
            w: Vector3::new(-0.7, 0.5, 0.2),
            v: Vector3::new(0.3, -1.1, 0.4),
        };
        let f = Force {
            n: Vector3::new(0.6, 0.1, -0.2),
            f: Vector3::new(-0.5, 0.8, 0.3),
        };
        let lhs = a.cross(&b).dot(&f);
        let rhs = -b.dot(&a.cross_force(&f));
        assert!((lhs - rhs).abs() < 1e-14);
        // Kinetic energy of a point mass moving at v: 1/2 m v^2.
        let i = Inertia::from_com(2.0, &Vector3::new(1.0, 0.0, 0.0), &Matrix3::zeros());
        let s = Motion {
            w: Vector3::zeros(),
            v: Vector3::new(0.0, 3.0, 0.0),
        };
        assert!((i.kinetic_energy(&s) - 9.0).abs() < 1e-14);
    }
}
