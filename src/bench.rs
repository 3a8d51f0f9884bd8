//! Timing the kernels: nanoseconds per call of forward kinematics, the Jacobian, RNEA,
//! CRBA and one inverse-kinematics solve of the robot's task; every posture of a pose in
//! closed form where the arm has one; one step of each local resolver; and a whole
//! torque-resolved motion of each local torque method and the QP. Every figure is the
//! median over batches of about 5 ms, and is also comparable across machines as a ratio
//! to the naive forward kinematics of [`crate::kinematics::baseline`] timed in the same
//! run (the first row).

use std::hint::black_box;
use std::time::{Duration, Instant};

use nalgebra::{DMatrix, Matrix6xX};

use crate::dynamics::{CrbaScratch, RneaScratch, inertia_matrix, rnea};
use crate::ik::closed_form::ClosedForm;
use crate::ik::{self, IkOptions, IkScratch};
use crate::kinematics::baseline::tool_pose_naive;
use crate::kinematics::{jacobian, tool_pose};
use crate::model::joint_space::rng;
use crate::model::{Frame, Robot, Space};
use crate::resolve::{Constraint, Method, Objectives, Options, Resolver};
use crate::task::Goal;
use crate::task::path::{Law, PathDef, TaskPath};
use crate::torque;

/// The longest a kernel is timed, s.
pub const MAX_SECONDS: f64 = 60.0;

/// Why a bench cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BenchError {
    #[error("{seconds} s per kernel: expected a time in (0, {MAX_SECONDS}] s")]
    Seconds { seconds: f64 },
}

/// The bench's torque path: 0.2 s, quintic, a line of 5 % of the reach along the first
/// base axis from the home tool point (None where the robot cannot have one).
fn bench_path(robot: &Robot) -> Option<TaskPath> {
    let start = tool_pose(&robot.chain, &robot.home);
    let dim = match robot.space {
        Space::Planar => 2,
        Space::Spatial => 3,
    };
    let mut to: Vec<f64> = start.pos.as_slice()[..dim].to_vec();
    to[0] += 0.05 * robot.characteristic_length;
    let def = PathDef::new("bench-line", Law::Quintic, 0.2).line(&to);
    TaskPath::new(&def, robot, &start).ok()
}

/// Median ns per call of `f` over batches of about 5 ms for `seconds` in total.
fn time_ns(seconds: f64, mut f: impl FnMut(usize)) -> f64 {
    // Calibrate the batch size.
    let mut batch = 1usize;
    loop {
        let t0 = Instant::now();
        for i in 0..batch {
            f(i);
        }
        if t0.elapsed() > Duration::from_millis(5) || batch > 1 << 30 {
            break;
        }
        batch *= 2;
    }
    let deadline = Instant::now() + Duration::from_secs_f64(seconds.max(0.01));
    let mut samples = Vec::new();
    while samples.len() < 5 || Instant::now() < deadline {
        let t0 = Instant::now();
        for i in 0..batch {
            f(i);
        }
        samples.push(t0.elapsed().as_secs_f64() * 1e9 / batch as f64);
        if samples.len() > 10_000 {
            break;
        }
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// A few deterministic configurations within limits (so no branch is constant-folded).
fn configurations(robot: &Robot) -> Vec<Vec<f64>> {
    let n = robot.dof();
    (0..16)
        .map(|k| {
            (0..n)
                .map(|i| {
                    let l = &robot.chain.joints()[i].limits;
                    let x = ((k * 7 + i * 3) % 11) as f64 / 10.0; // in [0, 1]
                    let (lo, hi) = if l.is_bounded() {
                        (l.lower, l.upper)
                    } else {
                        (-3.0, 3.0)
                    };
                    lo + (hi - lo) * x
                })
                .collect()
        })
        .collect()
}

/// Time every kernel for about `seconds` each: `(kernel, ns per call)` rows, the naive
/// baseline first.
///
/// ```no_run
/// let robot = redarm::model::RobotBuilder::planar(&[1.0, 1.0, 1.0]).build()?;
/// let rows = redarm::bench::run(&robot, 0.1)?;
/// assert_eq!(rows[0].0, "baseline_naive_fk");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run(robot: &Robot, seconds: f64) -> Result<Vec<(String, f64)>, BenchError> {
    if !(seconds > 0.0 && seconds <= MAX_SECONDS) {
        return Err(BenchError::Seconds { seconds });
    }
    let chain = &robot.chain;
    let n = robot.dof();
    let qs = configurations(robot);
    let vs: Vec<Vec<f64>> = qs
        .iter()
        .map(|q| q.iter().map(|x| 0.3 * x - 0.1).collect())
        .collect();
    let pick = |i: usize| i % qs.len();

    let baseline = time_ns(seconds, |i| {
        black_box(tool_pose_naive(chain, black_box(&qs[pick(i)])));
    });
    let fk = time_ns(seconds, |i| {
        black_box(tool_pose(chain, black_box(&qs[pick(i)])));
    });
    let mut frames = vec![Frame::IDENTITY; n];
    let mut jac = Matrix6xX::zeros(n);
    let jacobian_ns = time_ns(seconds, |i| {
        black_box(jacobian(
            chain,
            black_box(&qs[pick(i)]),
            &mut frames,
            &mut jac,
        ));
    });
    let mut rs = RneaScratch::new(chain);
    let mut tau = vec![0.0; n];
    let rnea_ns = time_ns(seconds, |i| {
        let k = pick(i);
        rnea(
            chain,
            &robot.gravity,
            black_box(&qs[k]),
            &vs[k],
            &vs[(k + 1) % vs.len()],
            &mut rs,
            &mut tau,
        );
        black_box(&tau);
    });
    let mut cs = CrbaScratch::new(chain);
    let mut h = DMatrix::zeros(n, n);
    let crba_ns = time_ns(seconds, |i| {
        inertia_matrix(chain, black_box(&qs[pick(i)]), &mut cs, &mut h);
        black_box(&h);
    });

    // IK: reach the task coordinates of the tool at each sample configuration (so every
    // target is reachable), from home with seeded random restarts.
    let goals: Vec<Goal> = qs
        .iter()
        .map(|q| {
            let t = tool_pose(chain, q);
            Goal::for_task(robot, t.pos, Some(t.rot))
        })
        .collect();
    let mut ik_scratch = IkScratch::new(robot, &goals[0]);
    let mut rng = rng(1);
    let ik_opts = IkOptions {
        starts: 40,
        ..IkOptions::default()
    };
    let ik_ns = time_ns(seconds, |i| {
        black_box(ik::solve_first(
            robot,
            &goals[pick(i)],
            &[&robot.home],
            &ik_opts,
            &mut rng,
            &mut ik_scratch,
        ));
    });

    // Every posture of a full pose in closed form, where the arm has one.
    let mut closed_rows: Vec<(String, f64)> = Vec::new();
    let poses: Vec<Goal> = qs
        .iter()
        .map(|q| {
            let t = tool_pose(chain, q);
            Goal::pose(Space::Spatial, t.pos, t.rot)
        })
        .collect();
    if let Some(cf) = ClosedForm::detect(robot) {
        let mut ps = IkScratch::with_dim(robot, 6);
        let mut raw = Vec::with_capacity(8);
        let bare = time_ns(seconds, |i| {
            let g = &poses[pick(i)];
            let _ = black_box(cf.solve(&g.rotation, &g.position, &mut raw));
        });
        let polished = time_ns(seconds, |i| {
            black_box(ik::solve_closed_form(
                robot,
                &poses[pick(i)],
                &cf,
                &IkOptions::default(),
                1e-4,
                &mut ps,
            ));
        });
        closed_rows.push(("ik_closed_form_bare".into(), bare));
        closed_rows.push(("ik_closed_form_all".into(), polished));
    }
    // A seven-revolute arm: every posture with the middle joint held at each sample's
    // value (`ik --lock`: the held arm built, its closed form detected and solved, the
    // postures polished), the remaining six's closed form alone (built once per sample),
    // and every posture at each sample's arm angle (`ik --arm-angle`, arms with a
    // spherical shoulder and wrist).
    if n == 7
        && robot
            .chain
            .joints()
            .iter()
            .all(|j| j.kind == crate::model::JointKind::Revolute)
    {
        let held = 3;
        let locked: Vec<Option<(Robot, ClosedForm)>> = qs
            .iter()
            .map(|q| {
                let r = robot.with_joint_locked(held, q[held]).ok()?;
                let cf = ClosedForm::detect(&r)?;
                Some((r, cf))
            })
            .collect();
        if let Some(Some((first, _))) = locked.first()
            && locked.iter().all(Option::is_some)
        {
            // Sized for the held (six-joint) arm.
            let mut ps = IkScratch::with_dim(first, 6);
            let whole = time_ns(seconds, |i| {
                let k = pick(i);
                let Ok(r) = robot.with_joint_locked(held, qs[k][held]) else {
                    return;
                };
                if let Some(cf) = ClosedForm::detect(&r) {
                    black_box(ik::solve_closed_form(
                        &r,
                        &poses[k],
                        &cf,
                        &IkOptions::default(),
                        1e-4,
                        &mut ps,
                    ));
                }
            });
            let mut raw = Vec::with_capacity(16);
            let bare = time_ns(seconds, |i| {
                let k = pick(i);
                if let Some((_, cf)) = &locked[k] {
                    let g = &poses[k];
                    let _ = black_box(cf.solve(&g.rotation, &g.position, &mut raw));
                }
            });
            // The general elimination on the same held arms, for comparison.
            let general: Vec<Option<ClosedForm>> = locked
                .iter()
                .map(|l| l.as_ref().and_then(|(r, _)| ClosedForm::general(r)))
                .collect();
            let general_bare = time_ns(seconds, |i| {
                let k = pick(i);
                if let Some(cf) = &general[k] {
                    let g = &poses[k];
                    let _ = black_box(cf.solve(&g.rotation, &g.position, &mut raw));
                }
            });
            let family = locked[0].as_ref().map_or("", |(_, cf)| cf.family.name());
            // Named by the first sample's family (the held arm's geometry does not
            // change with the held value).
            let tag = if family.contains("general") {
                "general"
            } else {
                "geometric"
            };
            closed_rows.push((format!("ik_lock_all_{tag}"), whole));
            closed_rows.push((format!("ik_lock_bare_{tag}"), bare));
            if tag != "general" {
                closed_rows.push(("ik_lock_bare_general".into(), general_bare));
            }
        }
        if let Some(aa) = crate::ik::arm_angle::ArmAngle::detect(robot) {
            let psis: Vec<f64> = qs.iter().map(|q| aa.angle(q).unwrap_or(0.0)).collect();
            let arm = time_ns(seconds, |i| {
                let k = pick(i);
                let _ = black_box(ik::solve_arm_angle(
                    robot,
                    &poses[k],
                    &aa,
                    psis[k],
                    &IkOptions::default(),
                    1e-4,
                ));
            });
            closed_rows.push(("ik_arm_angle_all".into(), arm));
        }
    }
    // One resolution step of each local method: linearise at q (forward kinematics,
    // Jacobian, task rows) and map a task velocity to joint velocities.
    let mut resolve_rows: Vec<(String, f64)> = Vec::new();
    let v = [0.1, -0.05, 0.08, 0.2, -0.1, 0.05];
    let m = goals[0].dim();
    for method in Method::ALL {
        if method == Method::ExtendedJacobian && robot.redundancy() != 1 {
            continue;
        }
        let opts = Options {
            method,
            objectives: Objectives {
                joint_limits: 1.0,
                ..Objectives::default()
            },
            constraint: Constraint::Optimal {
                weights: vec![1.0; n],
            },
            ..Options::default()
        };
        let Ok(mut r) = Resolver::new(robot, &goals[0], opts, None) else {
            continue;
        };
        let mut qdot = vec![0.0; n];
        let ns = time_ns(seconds, |i| {
            let k = pick(i);
            r.task.linearise(robot, &goals[k], black_box(&qs[k]));
            let _ = black_box(r.velocity(&goals[k], &qs[k], &v[..m], 1e-3, &mut qdot));
        });
        resolve_rows.push((format!("resolve_{}", method.name().replace('-', "_")), ns));
    }
    // A whole torque-resolved motion (local methods and the QP): 0.2 s rest to rest along
    // a straight line of 5 % of the reach from the home tool point.
    let mut torque_rows: Vec<(String, f64)> = Vec::new();
    if let Some(path) = bench_path(robot) {
        let qdot0 = vec![0.0; n];
        for method in torque::TorqueMethod::LOCAL
            .into_iter()
            .chain([torque::TorqueMethod::Qp])
        {
            let opts = torque::TorqueOptions {
                method,
                ..torque::TorqueOptions::default()
            };
            if torque::solve(robot, &path, &robot.home, &qdot0, &opts).is_err() {
                continue;
            }
            let ns = time_ns(seconds, |_| {
                black_box(
                    torque::solve(robot, &path, &robot.home, &qdot0, &opts)
                        .map(|r| r.int_tau2)
                        .ok(),
                );
            });
            torque_rows.push((format!("torque_{}_motion", method.name()), ns));
        }
    }
    let mut rows: Vec<(String, f64)> = [
        ("baseline_naive_fk", baseline),
        ("fk", fk),
        ("jacobian", jacobian_ns),
        ("rnea", rnea_ns),
        ("crba", crba_ns),
        ("ik", ik_ns),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    rows.extend(closed_rows);
    rows.extend(resolve_rows);
    rows.extend(torque_rows);
    Ok(rows)
}
