//! Inverse kinematics of a general six-revolute chain, with no special geometry: every
//! solution (at most 16), by the elimination of Raghavan and Roth (1993) in the form of
//! Manocha and Canny (1994).
//!
//! The chain and its goal close a loop of six joints and one fixed link. Cut it at one
//! joint `f` (the "free" joint): the point `o_f` and the direction `h_f` of its axis are
//! left where they are by `f`'s own turn, so the three joints after the cut and the two
//! before it must carry them to the same place. Of the point p and direction l, the 14
//! quantities p, l, p.p, p.l, p x l and (p.p) l - 2 (p.l) p are each of degree one in the
//! cosine and sine of every joint angle (rotations preserve dot and cross products), so
//! the loop reads `A(q_c) X(q_d, q_e) = B Y(q_a, q_b)`: A is 14 x 9, linear in cos and
//! sin of `q_c`, B is 14 x 8 and constant, and X, Y are the products of the cosines and
//! sines. Six combinations of the rows free of Y (the left null space of B, from its QR
//! decomposition) leave six equations in q_c, q_d, q_e. With tangent half-angles (each
//! angle measured from a fixed offset, so that no solution sits at infinity) and the
//! rows multiplied once more by x_d, they form a 12 x 12 matrix polynomial
//! `M(x_c) = M0 + x_c M1 + x_c^2 M2` whose determinant has degree 24 (eight of its roots
//! are the spurious ones at x_c = +-i). Its real roots come from the eigenvalues of the
//! 24 x 24 companion matrix; the null vector of M at each root gives x_d and x_e, the
//! least-squares Y gives q_a and q_b, and the free joint follows from the orientation.
//!
//! The coefficients are not derived by hand: each quantity is sampled at three angles
//! per joint and its Fourier coefficients read off exactly. This makes the elimination
//! work on the chain as given (axes anywhere, in the base frame at q = 0), with no
//! Denavit-Hartenberg conversion.
//!
//! Conditioning: an elimination fails (B rank-deficient, M2 singular, or two solutions
//! sharing the hidden angle) on special geometry, such as intersecting or parallel axes
//! next to the cut. Every one of the twelve cuts (six free joints, two directions round
//! the loop) is tried in turn until one is well conditioned; the caller polishes every
//! candidate by Newton, so a marginal one is refined or dropped there.
//!
//! Frames: base frame at q = 0, lengths scaled by the arm's characteristic length inside
//! (so that the quantities are of order one); angles returned in (-pi, pi].

use std::f64::consts::TAU;

use nalgebra::{DMatrix, Matrix3, SMatrix, SVector, Vector3};

use super::subproblems::{Degenerate, rot};
use crate::model::Frame;
use crate::model::joint_space::wrap_angle;

/// Offsets of the half-angle tangents of the hidden angle and the two eliminated ones
/// (arbitrary values, far from any special angle, so that no solution lies at x = inf).
const OFFSETS: [f64; 3] = [0.613_f64, -1.137, 2.281];

/// A value of the hidden variable at which a regular pencil is far from singular.
const PROBE: f64 = 0.5417;

/// A link of the closed loop.
#[derive(Debug, Clone, Copy)]
enum Link {
    /// Joint `j` of the chain: a turn about the line through `o` along unit `h` (the
    /// joint's own axis, or its reverse in the reversed loop).
    Joint {
        j: usize,
        h: Vector3<f64>,
        o: Vector3<f64>,
    },
    /// The fixed link that closes the loop (holds the goal).
    Fixed(Frame),
}

impl Link {
    fn at(&self, angle: f64) -> Frame {
        match self {
            Link::Joint { h, o, .. } => {
                let r = rot(h, angle);
                Frame {
                    rot: r,
                    pos: o - r * o,
                }
            }
            Link::Fixed(f) => *f,
        }
    }
}

/// Where the loop is cut: the free joint, and the direction round the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cut {
    pub free: usize,
    pub reversed: bool,
    /// Which of the three joints after the cut is hidden (0 = the one next to the cut).
    pub hide: usize,
}

/// The twelve cuts, the classical one first (free joint 6, joints 1-2 against 3-5),
/// then its mirror (free joint 1), then the others.
const CUTS: [Cut; 12] = [
    Cut {
        free: 5,
        reversed: false,
        hide: 0,
    },
    Cut {
        free: 0,
        reversed: true,
        hide: 0,
    },
    Cut {
        free: 0,
        reversed: false,
        hide: 0,
    },
    Cut {
        free: 5,
        reversed: true,
        hide: 0,
    },
    Cut {
        free: 4,
        reversed: false,
        hide: 0,
    },
    Cut {
        free: 1,
        reversed: true,
        hide: 0,
    },
    Cut {
        free: 1,
        reversed: false,
        hide: 0,
    },
    Cut {
        free: 4,
        reversed: true,
        hide: 0,
    },
    Cut {
        free: 3,
        reversed: false,
        hide: 0,
    },
    Cut {
        free: 2,
        reversed: true,
        hide: 0,
    },
    Cut {
        free: 2,
        reversed: false,
        hide: 0,
    },
    Cut {
        free: 3,
        reversed: true,
        hide: 0,
    },
];

/// The 14 quantities of point `p` and unit direction `l` that stay of degree one.
fn quantities(p: &Vector3<f64>, l: &Vector3<f64>) -> [f64; 14] {
    let pp = p.dot(p);
    let pl = p.dot(l);
    let c = p.cross(l);
    let v = l * pp - p * (2.0 * pl);
    [
        p.x, p.y, p.z, l.x, l.y, l.z, pp, pl, c.x, c.y, c.z, v.x, v.y, v.z,
    ]
}

/// The three sample angles of a degree-one trigonometric polynomial.
const SAMPLE: [f64; 3] = [0.0, TAU / 3.0, 2.0 * TAU / 3.0];

/// The weights that take three samples at [`SAMPLE`] to the coefficients of
/// (1, cos, sin): row k is the weight of each sample in coefficient k.
fn dft3() -> [[f64; 3]; 3] {
    let mut w = [[0.0; 3]; 3];
    for (j, t) in SAMPLE.iter().enumerate() {
        w[0][j] = 1.0 / 3.0;
        w[1][j] = 2.0 / 3.0 * t.cos();
        w[2][j] = 2.0 / 3.0 * t.sin();
    }
    w
}

/// Coefficients (a, b, c) of `a + b cos(t) + c sin(t)` with t = delta + 2 atan(x), as
/// (p0, p1, p2) with the function equal to (p0 + p1 x + p2 x^2) / (1 + x^2).
fn half_angle(k: [f64; 3], delta: f64) -> [f64; 3] {
    let (s, c) = delta.sin_cos();
    let b = k[1] * c + k[2] * s;
    let cc = k[2] * c - k[1] * s;
    [k[0] + b, 2.0 * cc, k[0] - b]
}

/// Angle from the tangent of its half, measured from `delta`.
fn from_half(x: f64, delta: f64) -> f64 {
    wrap_angle(delta + 2.0 * x.atan())
}

/// The rotation angle of `r` about unit `h` (r assumed a rotation about h).
fn angle_about(r: &Matrix3<f64>, h: &Vector3<f64>) -> f64 {
    let u = h.cross(&if h.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    });
    let u = u.normalize();
    let ru = r * u;
    h.dot(&u.cross(&ru)).atan2(u.dot(&ru))
}

/// A general six-revolute chain (base frame, q = 0), ready to solve.
#[derive(Debug, Clone, PartialEq)]
pub struct General {
    h: [Vector3<f64>; 6],
    /// Points on the axes, scaled by 1 / `length`.
    o: [Vector3<f64>; 6],
    /// Tool pose at q = 0, position scaled.
    m: Frame,
    length: f64,
    /// Every (cut, hidden joint), those that were well conditioned at a probe pose
    /// first (the geometry decides most failures, so most poses take the first).
    order: Vec<Cut>,
}

impl General {
    pub fn new(h: &[Vector3<f64>; 6], o: &[Vector3<f64>; 6], m: &Frame, length: f64) -> Self {
        let length = length.max(1e-9);
        let mut general = Self {
            h: *h,
            o: o.map(|v| v / length),
            m: Frame {
                rot: m.rot,
                pos: m.pos / length,
            },
            length,
            order: Vec::new(),
        };
        let all: Vec<Cut> = (0..3)
            .flat_map(|hide| CUTS.iter().map(move |c| Cut { hide, ..*c }))
            .collect();
        // The probe pose: a configuration with no special angle.
        const PROBE_Q: [f64; 6] = [0.31, -0.73, 1.13, 0.41, -1.29, 0.87];
        let mut g = Frame::IDENTITY;
        for (j, q) in PROBE_Q.iter().enumerate() {
            g = g.compose(&general.joint(j).at(*q));
        }
        let mut out = Vec::with_capacity(16);
        let (mut good, mut bad): (Vec<Cut>, Vec<Cut>) = all
            .into_iter()
            .partition(|&c| general.solve_cut(c, &g, &mut out).is_ok());
        good.append(&mut bad);
        general.order = good;
        general
    }

    /// Joint `j` as a link of the forward loop.
    fn joint(&self, j: usize) -> Link {
        Link::Joint {
            j,
            h: self.h[j],
            o: self.o[j],
        }
    }

    /// Every solution for the tool pose (`rot_goal`, `pos_goal`), each joint in
    /// (-pi, pi], unpolished; the cut that was used. Err when no cut is well
    /// conditioned at this pose.
    pub fn solve(
        &self,
        rot_goal: &Matrix3<f64>,
        pos_goal: &Vector3<f64>,
        out: &mut Vec<[f64; 6]>,
    ) -> Result<Cut, Degenerate> {
        let goal = Frame {
            rot: *rot_goal,
            pos: pos_goal / self.length,
        };
        // e1 ... e6 = G = T M^-1.
        let g = goal.compose(&self.m.inverse());
        for &cut in &self.order {
            out.clear();
            if self.solve_cut(cut, &g, out).is_ok() {
                return Ok(cut);
            }
        }
        out.clear();
        Err(Degenerate)
    }

    /// The loop with joint `free` last, as the six links before it, and the free link.
    fn loop_for(&self, cut: Cut, g: &Frame) -> ([Link; 6], Link) {
        let joint = |j: usize, sign: f64| Link::Joint {
            j,
            h: self.h[j] * sign,
            o: self.o[j],
        };
        // Forward: e1 ... e6 G^-1 = I; reversed: G e6^-1 ... e1^-1 = I, where e^-1(q)
        // turns by q about the reversed axis.
        let ring: [Link; 7] = if cut.reversed {
            std::array::from_fn(|k| {
                if k == 0 {
                    Link::Fixed(*g)
                } else {
                    joint(6 - k, -1.0)
                }
            })
        } else {
            std::array::from_fn(|k| {
                if k == 6 {
                    Link::Fixed(g.inverse())
                } else {
                    joint(k, 1.0)
                }
            })
        };
        let at = ring
            .iter()
            .position(|l| matches!(l, Link::Joint { j, .. } if *j == cut.free))
            .expect("the free joint is in the loop");
        (std::array::from_fn(|k| ring[(at + 1 + k) % 7]), ring[at])
    }

    /// The candidates from one cut; Err when it is ill-conditioned at this pose.
    fn solve_cut(&self, cut: Cut, g: &Frame, out: &mut Vec<[f64; 6]>) -> Result<(), Degenerate> {
        let (seq, free) = self.loop_for(cut, g);
        let Link::Joint {
            h: hf,
            o: of,
            j: jf,
            ..
        } = free
        else {
            unreachable!("the free link is a joint")
        };
        let joints: Vec<usize> = (0..6)
            .filter(|&k| matches!(seq[k], Link::Joint { .. }))
            .collect();
        debug_assert_eq!(joints.len(), 5);
        let split = joints[2];
        let index = |k: usize| match seq[k] {
            Link::Joint { j, .. } => j,
            Link::Fixed(_) => unreachable!(),
        };
        let (ka, kb) = (joints[0], joints[1]);
        let rhs = prefix_coefficients(&seq[..split], (ka, kb), &of, &hf);
        let (kc, kd, ke) = (joints[2] - split, joints[3] - split, joints[4] - split);
        let mut lhs = suffix_coefficients(&seq[split..], (kc, kd, ke), &of, &hf);
        // The hidden joint first.
        let (kc, kd, ke) = match cut.hide {
            0 => (kc, kd, ke),
            1 => (kd, kc, ke),
            _ => (ke, kc, kd),
        };
        hide_first(&mut lhs, cut.hide);
        let (r8, qa) = eliminate_prefix(&rhs, &lhs)?;
        let m = pencil(&qa)?;
        let mut pairs = Vec::with_capacity(4);
        for xc in hidden_roots(&m)? {
            let mut mx = m[0] + m[1] * xc + m[2] * (xc * xc);
            // The null space: every pivot near zero (several where solutions share
            // the hidden angle, as in the FANUC CRX).
            let null = null_space(&mut mx);
            monomial_points(&null, &mut pairs);
            for &(xd, xe) in &pairs {
                let (tc, td, te) = (
                    from_half(xc, OFFSETS[0]),
                    from_half(xd, OFFSETS[1]),
                    from_half(xe, OFFSETS[2]),
                );
                let (ta, tb) = prefix_angles(&r8, &qa, tc, td, te)?;
                let mut q = [0.0; 6];
                q[index(ka)] = ta;
                q[index(kb)] = tb;
                q[index(split + kc)] = tc;
                q[index(split + kd)] = td;
                q[index(split + ke)] = te;
                q[jf] = self.free_angle(jf, &q, g);
                out.push(q.map(wrap_angle));
            }
        }
        Ok(())
    }

    /// Joint `f`'s angle from the others: e_f = (e_1 ... e_{f-1})^-1 G (e_{f+1} ... e_6)^-1.
    fn free_angle(&self, f: usize, q: &[f64; 6], g: &Frame) -> f64 {
        let e = |j: usize| self.joint(j).at(q[j]);
        let mut before = Frame::IDENTITY;
        for j in 0..f {
            before = before.compose(&e(j));
        }
        let mut after = Frame::IDENTITY;
        for j in f + 1..6 {
            after = after.compose(&e(j));
        }
        let ef = before.inverse().compose(g).compose(&after.inverse());
        angle_about(&ef.rot, &self.h[f])
    }
}

/// The product of `links`, joint k at its angle in `angles` (0 otherwise).
fn product(links: &[Link], angles: &[(usize, f64)]) -> Frame {
    let mut f = Frame::IDENTITY;
    for (k, l) in links.iter().enumerate() {
        let a = angles
            .iter()
            .find(|(i, _)| *i == k)
            .map_or(0.0, |(_, v)| *v);
        f = f.compose(&l.at(a));
    }
    f
}

/// The right side: the 14 quantities of the free axis carried back through the prefix
/// inverted, as Fourier coefficients in its two angles (joints `ka`, `kb` of it).
fn prefix_coefficients(
    prefix: &[Link],
    (ka, kb): (usize, usize),
    of: &Vector3<f64>,
    hf: &Vector3<f64>,
) -> [[[f64; 3]; 3]; 14] {
    let w = dft3();
    let mut rhs = [[[0.0; 3]; 3]; 14];
    for (ia, ta) in SAMPLE.iter().enumerate() {
        for (ib, tb) in SAMPLE.iter().enumerate() {
            let inv = product(prefix, &[(ka, *ta), (kb, *tb)]).inverse();
            let q = quantities(&inv.point(of), &(inv.rot * hf));
            for (r, v) in rhs.iter_mut().zip(q) {
                for (x, wa) in w.iter().enumerate() {
                    for (y, wb) in w.iter().enumerate() {
                        r[x][y] += wa[ia] * wb[ib] * v;
                    }
                }
            }
        }
    }
    rhs
}

/// The left side: the 14 quantities of the free axis carried through the suffix, as
/// Fourier coefficients in its three angles (joints `kc`, `kd`, `ke` of it).
fn suffix_coefficients(
    suffix: &[Link],
    (kc, kd, ke): (usize, usize, usize),
    of: &Vector3<f64>,
    hf: &Vector3<f64>,
) -> [[[[f64; 3]; 3]; 3]; 14] {
    let w = dft3();
    let mut lhs = [[[[0.0; 3]; 3]; 3]; 14];
    for (ic, tc) in SAMPLE.iter().enumerate() {
        for (id, td) in SAMPLE.iter().enumerate() {
            for (ie, te) in SAMPLE.iter().enumerate() {
                let f = product(suffix, &[(kc, *tc), (kd, *td), (ke, *te)]);
                let q = quantities(&f.point(of), &(f.rot * hf));
                for (l, v) in lhs.iter_mut().zip(q) {
                    for (x, wc) in w.iter().enumerate() {
                        for (y, wd) in w.iter().enumerate() {
                            let wcd = wc[ic] * wd[id] * v;
                            for (z, we) in w.iter().enumerate() {
                                l[x][y][z] += wcd * we[ie];
                            }
                        }
                    }
                }
            }
        }
    }
    lhs
}

/// Reorder the left side's angles so that the hidden one (`hide`: 0, 1 or 2 of the
/// suffix's three) comes first.
fn hide_first(lhs: &mut [[[[f64; 3]; 3]; 3]; 14], hide: usize) {
    if hide == 0 {
        return;
    }
    let old = *lhs;
    for (l, o) in lhs.iter_mut().zip(&old) {
        for x in 0..3 {
            for y in 0..3 {
                for z in 0..3 {
                    l[x][y][z] = match hide {
                        1 => o[y][x][z],
                        _ => o[y][z][x],
                    };
                }
            }
        }
    }
}

/// `A(q_c) X = B Y` with the right side's constant moved left: B's QR decomposition
/// (refused when B is rank-deficient), its R's leading 8 x 8 block and Q^T A_c for the
/// three Fourier terms of q_c (rows past the eighth are free of Y).
#[allow(clippy::type_complexity)]
fn eliminate_prefix(
    rhs: &[[[f64; 3]; 3]; 14],
    lhs: &[[[[f64; 3]; 3]; 3]; 14],
) -> Result<(SMatrix<f64, 8, 8>, [SMatrix<f64, 14, 9>; 3]), Degenerate> {
    let mut b = SMatrix::<f64, 14, 8>::zeros();
    let mut a = [SMatrix::<f64, 14, 9>::zeros(); 3];
    for k in 0..14 {
        for y in 1..9 {
            b[(k, y - 1)] = rhs[k][y / 3][y % 3];
        }
        for (c, ac) in a.iter_mut().enumerate() {
            for x in 0..9 {
                ac[(k, x)] = lhs[k][c][x / 3][x % 3];
            }
        }
        a[0][(k, 0)] -= rhs[k][0][0];
    }
    let qr = b.qr();
    let r = qr.r();
    let rdiag: Vec<f64> = (0..8).map(|i| r[(i, i)].abs()).collect();
    let rmax = rdiag.iter().cloned().fold(0.0, f64::max);
    let rmin = rdiag.iter().cloned().fold(f64::INFINITY, f64::min);
    if !(rmin > 1e-7 * rmax) {
        return Err(Degenerate);
    }
    // Sigma_c = the rows of Q^T A_c past the eighth.
    let mut qa = a;
    for m in qa.iter_mut() {
        qr.q_tr_mul(m);
    }
    Ok((r.fixed_view::<8, 8>(0, 0).into_owned(), qa))
}

/// The 12 x 12 matrix polynomial M(x_c) = M0 + x_c M1 + x_c^2 M2 of the six equations
/// free of Y, in half-angle tangents, rows repeated once times x_d.
fn pencil(qa: &[SMatrix<f64, 14, 9>; 3]) -> Result<[SMatrix<f64, 12, 12>; 3], Degenerate> {
    // Polynomial coefficients poly[i][dc][dd][de] of the six equations.
    let mut poly = [[[[0.0; 3]; 3]; 3]; 6];
    for (i, p) in poly.iter_mut().enumerate() {
        // Along e, then d, then c.
        let mut t = [[[0.0; 3]; 3]; 3]; // [c basis][d basis][e poly]
        for (c, tc) in t.iter_mut().enumerate() {
            for (d, td) in tc.iter_mut().enumerate() {
                let k = [0, 1, 2].map(|e| qa[c][(8 + i, d * 3 + e)]);
                *td = half_angle(k, OFFSETS[2]);
            }
        }
        let mut u = [[[0.0; 3]; 3]; 3]; // [c basis][d poly][e poly]
        for c in 0..3 {
            for e in 0..3 {
                let k = [0, 1, 2].map(|d| t[c][d][e]);
                let hk = half_angle(k, OFFSETS[1]);
                for d in 0..3 {
                    u[c][d][e] = hk[d];
                }
            }
        }
        for d in 0..3 {
            for e in 0..3 {
                let k = [0, 1, 2].map(|c| u[c][d][e]);
                let hk = half_angle(k, OFFSETS[0]);
                for c in 0..3 {
                    p[c][d][e] = hk[c];
                }
            }
        }
    }
    // M(x_c): rows = the six equations and x_d times them; columns x_d^i x_e^j.
    let mut m = [SMatrix::<f64, 12, 12>::zeros(); 3];
    for (c, mc) in m.iter_mut().enumerate() {
        for (i, p) in poly.iter().enumerate() {
            for d in 0..3 {
                for e in 0..3 {
                    mc[(i, d * 3 + e)] = p[c][d][e];
                    mc[(6 + i, (d + 1) * 3 + e)] = p[c][d][e];
                }
            }
        }
    }
    let scale = m.iter().map(|x| x.amax()).fold(0.0, f64::max);
    if !(scale > 0.0) {
        return Err(Degenerate);
    }
    Ok(m)
}

/// The real roots x_c of det M(x_c), ascending: the real eigenvalues of the 24 x 24
/// companion matrix. Refused when the pencil is singular everywhere (special geometry;
/// another cut or hidden joint avoids it) or M2 is ill-conditioned.
fn hidden_roots(m: &[SMatrix<f64, 12, 12>; 3]) -> Result<Vec<f64>, Degenerate> {
    // A regular pencil: M(x) has full rank away from its roots.
    let mut probe = m[0] + m[1] * PROBE + m[2] * (PROBE * PROBE);
    if eliminate(&mut probe, 1e-10).1 < 12 {
        return Err(Degenerate);
    }
    let lu = m[2].lu();
    let (Some(x0), Some(x1)) = (lu.solve(&m[0]), lu.solve(&m[1])) else {
        return Err(Degenerate);
    };
    if x0.amax() * 1e-12 > 1.0 || x1.amax() * 1e-12 > 1.0 {
        return Err(Degenerate);
    }
    let mut comp = SMatrix::<f64, 24, 24>::zeros();
    for i in 0..12 {
        comp[(i, 12 + i)] = 1.0;
        for j in 0..12 {
            comp[(12 + i, j)] = -x0[(i, j)];
            comp[(12 + i, 12 + j)] = -x1[(i, j)];
        }
    }
    let schur = nalgebra::linalg::Schur::try_new(comp, 1e-14, 10_000).ok_or(Degenerate)?;
    let eig = schur.complex_eigenvalues();
    let mut xs: Vec<f64> = eig
        .iter()
        .filter(|z| z.im.abs() <= 1e-5 * (1.0 + z.re.abs()))
        .map(|z| z.re)
        .collect();
    xs.sort_by(f64::total_cmp);
    Ok(xs)
}

/// The prefix's two angles (q_a, q_b) from the other three: Y by least squares,
/// R Y = (Q^T A(q_c) X)[..8].
fn prefix_angles(
    r8: &SMatrix<f64, 8, 8>,
    qa: &[SMatrix<f64, 14, 9>; 3],
    tc: f64,
    td: f64,
    te: f64,
) -> Result<(f64, f64), Degenerate> {
    let basis = |t: f64| [1.0, t.cos(), t.sin()];
    let (bc, bd, be) = (basis(tc), basis(td), basis(te));
    let mut x = SVector::<f64, 9>::zeros();
    for d in 0..3 {
        for e in 0..3 {
            x[d * 3 + e] = bd[d] * be[e];
        }
    }
    let ax = qa[0] * x * bc[0] + qa[1] * x * bc[1] + qa[2] * x * bc[2];
    let rhs8: SVector<f64, 8> = ax.fixed_rows::<8>(0).into_owned();
    let y = r8.solve_upper_triangular(&rhs8).ok_or(Degenerate)?;
    // Y index (a, b) -> 3 a + b - 1: (1, 0) cos a, (2, 0) sin a, (0, 1) cos b, (0, 2) sin b.
    Ok((y[5].atan2(y[2]), y[1].atan2(y[0])))
}

/// Gaussian elimination of `a` in place with full pivoting: `a` becomes upper
/// triangular in the permuted order; returns the column order and the numerical rank
/// (the pivots above `tol` times the largest entry).
fn eliminate(a: &mut SMatrix<f64, 12, 12>, tol: f64) -> ([usize; 12], usize) {
    let mut cols: [usize; 12] = std::array::from_fn(|i| i);
    let scale = a.amax();
    let mut rank = 12;
    for k in 0..12 {
        let (mut pi, mut pj, mut best) = (k, k, -1.0);
        for i in k..12 {
            for j in k..12 {
                let v = a[(i, cols[j])].abs();
                if v > best {
                    (pi, pj, best) = (i, j, v);
                }
            }
        }
        if !(best > tol * scale) {
            rank = k;
            break;
        }
        a.swap_rows(k, pi);
        cols.swap(k, pj);
        let p = a[(k, cols[k])];
        for i in k + 1..12 {
            let f = a[(i, cols[k])] / p;
            if f != 0.0 {
                for &c in &cols[k..] {
                    a[(i, c)] -= f * a[(k, c)];
                }
            }
        }
    }
    (cols, rank)
}

/// A basis of the numerical null space of `a` (destroyed), at least one vector (the
/// last pivot's direction when `a` is of full rank), at most four.
fn null_space(a: &mut SMatrix<f64, 12, 12>) -> Vec<SVector<f64, 12>> {
    let (cols, rank) = eliminate(a, 1e-7);
    let rank = rank.clamp(8, 11);
    (rank..12)
        .map(|free| {
            // x[cols[free]] = 1, the other free ones 0, back-substitute the pivots.
            let mut x = SVector::<f64, 12>::zeros();
            x[cols[free]] = 1.0;
            for k in (0..rank).rev() {
                let mut s = 0.0;
                for j in k + 1..12 {
                    s += a[(k, cols[j])] * x[cols[j]];
                }
                x[cols[k]] = -s / a[(k, cols[k])];
            }
            x.normalize()
        })
        .collect()
}

/// The points (x_d, x_e) whose monomial vectors m[3 i + j] = x_d^i x_e^j (i < 4,
/// j < 3) span the null space `null` (one point per dimension). With one vector, its
/// ratios; with more, the shift operators S0 T = S1 (a power of x_d, or of x_e, one
/// higher) restricted to the null space share their eigenvectors, which a random
/// combination of the two separates.
fn monomial_points(null: &[SVector<f64, 12>], out: &mut Vec<(f64, f64)>) {
    out.clear();
    let point = |v: &SVector<f64, 12>| {
        (
            ratio(|i, j| v[i * 3 + j], 4, 3, true),
            ratio(|i, j| v[i * 3 + j], 4, 3, false),
        )
    };
    let k = null.len();
    if k == 1 {
        out.push(point(&null[0]));
        return;
    }
    let n = DMatrix::from_fn(12, k, |r, c| null[c][r]);
    let shift = |lower: &[usize], upper: &[usize]| {
        let s0 = DMatrix::from_fn(lower.len(), k, |r, c| n[(lower[r], c)]);
        let s1 = DMatrix::from_fn(upper.len(), k, |r, c| n[(upper[r], c)]);
        s0.svd(true, true).solve(&s1, 1e-12).ok()
    };
    let (mut d0, mut d1, mut e0, mut e1) = (vec![], vec![], vec![], vec![]);
    for i in 0..4 {
        for j in 0..3 {
            if i < 3 {
                d0.push(i * 3 + j);
                d1.push((i + 1) * 3 + j);
            }
            if j < 2 {
                e0.push(i * 3 + j);
                e1.push(i * 3 + j + 1);
            }
        }
    }
    let (Some(td), Some(te)) = (shift(&d0, &d1), shift(&e0, &e1)) else {
        return;
    };
    let t = &td + &te * 0.618_034;
    for z in t.complex_eigenvalues().iter() {
        if z.im.abs() > 1e-6 * (1.0 + z.re.abs()) {
            continue;
        }
        let shifted = &t - DMatrix::identity(k, k) * z.re;
        let svd = shifted.svd(false, true);
        let Some(vt) = svd.v_t else { continue };
        let i = svd.singular_values.imin();
        let w = vt.row(i).transpose();
        out.push(point(&SVector::<f64, 12>::from_iterator(
            (&n * w).iter().copied(),
        )));
    }
}

/// The ratio x of consecutive powers in a vector u[i][j] proportional to x_d^i x_e^j
/// (along i when `along_first`), by least squares over every consecutive pair, taken
/// the way round that keeps it bounded.
fn ratio(u: impl Fn(usize, usize) -> f64, ni: usize, nj: usize, along_first: bool) -> f64 {
    let (mut lo, mut mid, mut hi) = (0.0, 0.0, 0.0);
    let (n_outer, n_inner) = if along_first { (nj, ni) } else { (ni, nj) };
    for o in 0..n_outer {
        for k in 0..n_inner - 1 {
            let (a, b) = if along_first {
                (u(k, o), u(k + 1, o))
            } else {
                (u(o, k), u(o, k + 1))
            };
            lo += a * a;
            mid += a * b;
            hi += b * b;
        }
    }
    // x = mid / lo, or 1 / x = mid / hi.
    if lo >= hi { mid / lo } else { hi / mid }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;
    use rand::SeedableRng;

    /// A random chain: axes anywhere in a unit ball, random directions.
    fn random_chain(seed: u64) -> General {
        let mut g = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut unit = || {
            Vector3::new(
                g.random::<f64>() - 0.5,
                g.random::<f64>() - 0.5,
                g.random::<f64>() - 0.5,
            )
        };
        let h: [Vector3<f64>; 6] = std::array::from_fn(|_| unit().normalize());
        let o: [Vector3<f64>; 6] = std::array::from_fn(|_| unit() * 2.0);
        let m = Frame {
            rot: rot(&unit().normalize(), 1.0),
            pos: unit() * 2.0,
        };
        General::new(&h, &o, &m, 1.0)
    }

    fn pose(chain: &General, q: &[f64; 6]) -> Frame {
        let mut f = Frame::IDENTITY;
        for (j, qj) in q.iter().enumerate() {
            f = f.compose(&chain.joint(j).at(*qj));
        }
        f.compose(&chain.m)
    }

    #[test]
    fn the_fourteen_quantities_are_of_degree_one_in_every_angle() {
        // Sampled at five angles, the second harmonics of every quantity vanish.
        let chain = random_chain(3);
        let (seq, free) = chain.loop_for(CUTS[0], &Frame::IDENTITY);
        let Link::Joint { h, o, .. } = free else {
            unreachable!()
        };
        for k in 0..6 {
            if !matches!(seq[k], Link::Joint { .. }) {
                continue;
            }
            let mut second = [0.0f64; 14];
            for s in 0..5 {
                let t = TAU * s as f64 / 5.0;
                let mut f = Frame::IDENTITY;
                for (i, l) in seq.iter().enumerate() {
                    f = f.compose(&l.at(if i == k { t } else { 0.4 * i as f64 }));
                }
                let q = quantities(&f.point(&o), &(f.rot * h));
                for (a, v) in second.iter_mut().zip(q) {
                    *a += v * (2.0 * t).cos();
                }
            }
            assert!(second.iter().all(|v| v.abs() < 1e-12), "{second:?}");
        }
    }

    #[test]
    fn general_chains_give_the_configuration_that_made_the_pose() {
        let mut g = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut out = Vec::new();
        let mut counts = Vec::new();
        for seed in 0..50 {
            let chain = random_chain(seed);
            let q: [f64; 6] = std::array::from_fn(|_| (g.random::<f64>() - 0.5) * TAU);
            let t = pose(&chain, &q);
            chain.solve(&t.rot, &t.pos, &mut out).unwrap();
            let best = out
                .iter()
                .map(|s| {
                    s.iter()
                        .zip(&q)
                        .map(|(a, b)| wrap_angle(a - b).abs())
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                best < 1e-5,
                "chain {seed}: {q:?} not among {out:?} (best {best})"
            );
            counts.push(out.len());
            for s in &out {
                let ts = pose(&chain, s);
                let residual = (ts.pos - t.pos).norm() + (ts.rot - t.rot).norm();
                assert!(
                    residual < 1e-5,
                    "chain {seed}: {s:?} misses by {residual:.1e}"
                );
            }
        }
        assert!(counts.iter().all(|&n| n <= 16), "{counts:?}");
    }
}
