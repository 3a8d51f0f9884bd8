//! Self-motion: the tracer and the component search against the planar 3R closed form,
//! and invariants on the Panda-like arm.

mod common;

use nalgebra::Vector3;
use redarm::kinematics::tool_pose;
use redarm::model::Robot;
use redarm::model::joint_space::wrap_angle;
use redarm::selfmotion::{self, SearchOptions, SearchScratch, SelfMotion, planar3r};
use redarm::spec::load_robot;
use redarm::task::Goal;

fn robot(name: &str) -> Robot {
    load_robot(&common::repo(&format!("designs/{name}.yaml")), None).unwrap()
}

fn curves(robot: &Robot, x: Vector3<f64>) -> Vec<selfmotion::Trace> {
    let goal = Goal::for_task(robot, x, None);
    let mut s = SearchScratch::new(robot, &goal);
    match selfmotion::find_components(
        robot,
        &goal,
        &[&robot.home],
        &SearchOptions::default(),
        &mut s,
    ) {
        SelfMotion::Curves(c) => c,
        other => panic!("expected curves, got {other:?}"),
    }
}

/// Over a sweep of radii the number of components found equals the closed form, every
/// traced point reaches x, and lies on the closed-form curve of its last-link angle.
#[test]
fn planar_3r_components_match_the_closed_form() {
    let robot = robot("planar-3r");
    let l = planar3r::lengths(&robot).expect("unit 3R without offsets");
    for k in 0..15 {
        let rho = 0.1 + 0.2 * k as f64 + 0.013;
        let x = Vector3::new(rho * 0.6, rho * 0.8, 0.0);
        let found = curves(&robot, x);
        assert_eq!(
            found.len(),
            planar3r::component_count(l, rho),
            "rho = {rho}"
        );
        for c in &found {
            assert!(c.closed(), "rho = {rho}: unlimited arm, curves close");
            for p in &c.points {
                assert!((tool_pose(&robot.chain, &p.q).pos - x).norm() < 1e-9);
                let phi = p.q.iter().sum::<f64>();
                let on_curve = planar3r::configurations(l, [x.x, x.y], phi)
                    .iter()
                    .any(|cf| {
                        cf.iter()
                            .zip(&p.q)
                            .all(|(a, b)| wrap_angle(a - b).abs() < 1e-7)
                    });
                assert!(on_curve, "rho = {rho}: {:?} off the closed form", p.q);
            }
        }
    }
}

/// Total joint-space length of the traced curves equals that of the closed-form curves
/// (integrated finely over the last-link angle).
#[test]
fn planar_3r_curve_length_matches_the_closed_form() {
    let robot = robot("planar-3r");
    let l = [1.0, 1.0, 1.0];
    for &rho in &[0.55, 1.7, 2.6] {
        let x = [rho, 0.0];
        let traced: f64 = curves(&robot, Vector3::new(x[0], x[1], 0.0))
            .iter()
            .map(|c| c.length)
            .sum();
        let steps = 200_000;
        let mut closed_form = 0.0;
        let mut prev = planar3r::configurations(l, x, 0.0);
        for i in 1..=steps {
            let phi = std::f64::consts::TAU * i as f64 / steps as f64;
            let now = planar3r::configurations(l, x, phi);
            let dist = |a: &[f64; 3], b: &[f64; 3]| {
                a.iter()
                    .zip(b)
                    .map(|(u, v)| wrap_angle(u - v).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            if now.len() == prev.len() {
                for (a, b) in now.iter().zip(&prev) {
                    closed_form += dist(a, b);
                }
            } else {
                // An arc end: the two elbow branches join between these angles.
                let ends = if now.len() == 2 { &now } else { &prev };
                closed_form += dist(&ends[0], &ends[1]);
            }
            prev = now;
        }
        let rel = (traced - closed_form).abs() / closed_form;
        assert!(
            rel < 2e-3,
            "rho = {rho}: traced {traced}, closed form {closed_form}"
        );
    }
}

/// On the Panda-like arm with its fixed tool orientation (r = 1), traced points reach
/// the goal, stay within limits, and the tangent spans the null space.
#[test]
fn panda_self_motion_stays_on_the_goal() {
    let robot = robot("panda-like-7r");
    let x = Vector3::new(0.45, 0.1, 0.35);
    let found = curves(&robot, x);
    assert!(!found.is_empty());
    let goal = Goal::for_task(&robot, x, None);
    let mut task = redarm::task::TaskScratch::new(&robot, &goal);
    for c in &found {
        assert!(c.points.len() > 10);
        // The curve's secants run along the null vector: J s is second order in the
        // step, and s is parallel to the null vector at the step's start.
        for w in c.points.windows(2) {
            let s: Vec<f64> = w[1].q.iter().zip(&w[0].q).map(|(a, b)| a - b).collect();
            let h = s.iter().map(|v| v * v).sum::<f64>().sqrt();
            task.linearise(&robot, &goal, &w[0].q);
            task.decompose(false);
            let js = &task.scaled * nalgebra::DVector::from_column_slice(&s);
            assert!(
                js.norm() <= 2.0 * h * h,
                "|J s| = {} for a step of {h}",
                js.norm()
            );
            let along = task
                .null_vector()
                .iter()
                .zip(&s)
                .map(|(n, v)| n * v)
                .sum::<f64>()
                .abs()
                / h;
            assert!(
                along > 1.0 - h,
                "secant off the null vector: cos {along}, step {h}"
            );
        }
        for p in &c.points {
            let t = tool_pose(&robot.chain, &p.q);
            assert!((t.pos - x).norm() < 1e-9);
            assert!(
                (t.rot - goal.rotation).norm() < 1e-9,
                "{}",
                (t.rot - goal.rotation).norm()
            );
            assert!(
                robot
                    .chain
                    .joints()
                    .iter()
                    .zip(&p.q)
                    .all(|(j, v)| j.limits.contains(*v))
            );
        }
    }
}

/// For r > 1 the output lists exactly the components it counts: one random walk per
/// component, each from its own IK solution, with the later solutions that landed on
/// it, in text and JSON.
#[test]
fn sampled_components_are_listed_as_counted() {
    let out = common::redarm_cmd()
        .args([
            "selfmotion",
            "designs/planar-4r.yaml",
            "--point",
            "1.0,0.5",
            "--json",
        ])
        .current_dir(common::repo(""))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["redundancy"], 2);
    let listed = v["self_motion"].as_array().unwrap();
    assert!(!listed.is_empty());
    assert_eq!(v["components"].as_u64().unwrap() as usize, listed.len());
    let mut joined = 0;
    for c in listed {
        assert_eq!(c["sampled"], true);
        assert!(
            c["walk_length"].as_f64().unwrap() > 0.0,
            "each walk moves along its component"
        );
        // The samples are the walk's and the later starts' that landed on it.
        let points = c["points"].as_u64().unwrap() as usize;
        assert_eq!(c["q"].as_array().unwrap().len(), points);
        let j = c["joined"].as_u64().unwrap() as usize;
        assert!(points > j, "a walk has samples of its own");
        joined += j;
    }
    assert!(
        joined > 0,
        "the default starts land on components found before"
    );
}

/// For r > 1 every converged start is kept: a solution that lands on a component found
/// before is one more sample of it (`joined`), on the task to the IK tolerance, and the
/// component's points are its walk and those. More starts never lose a sample the
/// fewer found (the starts are drawn in the same order).
#[test]
fn later_solutions_on_a_known_component_are_kept_as_its_samples() {
    use redarm::ik::IkOptions;
    use redarm::task::TaskScratch;
    let robot = load_robot(&common::repo("designs/planar-4r.yaml"), None).unwrap();
    let goal = Goal::for_task(&robot, Vector3::new(1.0, 0.5, 0.0), None);
    let mut s = SearchScratch::new(&robot, &goal);
    let run = |starts: usize, s: &mut SearchScratch| {
        let opts = SearchOptions {
            ik: IkOptions {
                starts,
                seed: 3,
                ..IkOptions::default()
            },
            ..SearchOptions::default()
        };
        selfmotion::find_components(&robot, &goal, &[], &opts, s)
    };
    let (few, many) = (run(4, &mut s), run(40, &mut s));
    let SelfMotion::Sampled { walks, joined, .. } = &many else {
        panic!("r = 2 is sampled")
    };
    assert_eq!(walks.len(), joined.len());
    let kept: usize = joined.iter().map(Vec::len).sum();
    assert!(kept > 0, "40 starts land on components found before");
    assert_eq!(
        many.points().count(),
        walks.iter().map(Vec::len).sum::<usize>() + kept
    );
    let mut t = TaskScratch::new(&robot, &goal);
    for p in joined.iter().flatten() {
        t.data.forward(&robot.chain, &p.q);
        let tip = t.data.points.last().unwrap();
        assert!(
            (tip - goal.position).norm() < 1e-7,
            "a joined sample is on the task"
        );
        assert!(p.sigma_min.is_finite() && p.sigma_min >= 0.0);
    }
    for p in few.points() {
        assert!(
            many.points().any(|m| m.q == p.q),
            "a sample of the shorter search is lost"
        );
    }
}

/// Random reachable poses of the reference Panda (r = 1 under a full pose): the
/// complete search (joint 7 held at a sweep of values, the other six in closed form as
/// a spherical shoulder) finds every component that the tracer finds from an exhaustive
/// multi-start, and the tracer run from each swept component gives its length to
/// 0.5 %. The sweep also finds the tiny arcs (a curve grazing a joint limit) that no
/// random start lands on.
#[test]
fn panda_sweep_and_tracer_agree_on_components_and_lengths() {
    use redarm::ik::Adaptive;
    use redarm::ik::closed_form::HeldJoint;
    use redarm::model::joint_space::{random_configuration, rng};
    use redarm::selfmotion::sweep::{SweepOptions, sweep};
    let robot = load_robot(&common::data("robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
    let held = HeldJoint::detect(&robot).expect("the Panda holds a joint into a closed form");
    let mut g = rng(21);
    let mut q = vec![0.0; 7];
    let mut opts = SearchOptions::default();
    opts.ik.starts = 3000;
    opts.ik.adaptive = Some(Adaptive { patience: 300 });
    opts.trace.max_step = 0.02;
    opts.trace.step = 0.01;
    let (mut worst, mut tiny, mut total) = (0.0f64, 0, 0);
    for case in 0..12 {
        random_configuration(&robot, &mut g, &mut q);
        let t = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(redarm::model::Space::Spatial, t.pos, t.rot);
        let mut s = SearchScratch::new(&robot, &goal);
        let swept = sweep(&robot, &goal, &held, &SweepOptions::default(), &mut s);
        let SelfMotion::Curves(curves) =
            selfmotion::find_components(&robot, &goal, &[&q], &opts, &mut s)
        else {
            panic!("r = 1 gives curves");
        };
        // Every traced component is a swept one.
        for c in &curves {
            let d = swept
                .iter()
                .map(|sc| {
                    sc.points
                        .iter()
                        .map(|p| c.distance_to(&robot, p))
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 0.02,
                "case {case}: a traced component is off every swept one by {d}"
            );
        }
        assert!(swept.len() >= curves.len(), "case {case}");
        // Each swept component, traced from its middle, has the swept length.
        for c in &swept {
            let mid = &c.points[c.points.len() / 2];
            let tr = selfmotion::trace(&robot, &goal, mid, &opts.trace, &mut s.trace);
            let rel = (c.length - tr.length).abs() / tr.length;
            worst = worst.max(rel);
            assert!(
                rel < 0.005,
                "case {case}: swept length {} vs traced {} ({} points)",
                c.length,
                tr.length,
                c.points.len()
            );
            assert_eq!(c.closed, tr.closed(), "case {case}");
        }
        tiny += swept.len() - curves.len();
        total += swept.len();
    }
    eprintln!(
        "{total} components, {tiny} found by the sweep only; worst relative length difference {worst:.2e}"
    );
}

/// The self-motion components of a planar 4R under a position task, inside its joint
/// box, by brute force: a grid over (q1, q2) with `n` nodes per axis, the 2R closed form
/// for (q3, q4) on both elbow sheets, every lift of q3 and q4 by 2 pi that the limits
/// admit, neighbours joined where their lifted angles continue each other, and the two
/// sheets joined on the cells next to the fold (where the outer 2R is stretched or
/// folded). Returns each component's node count and a function that names the
/// component a configuration on the set lies on.
struct FloodFill {
    n: usize,
    lo: [f64; 4],
    hi: [f64; 4],
    h: [f64; 2],
    /// Per grid node and sheet, the outer angles wrapped to [-pi, pi), if reachable.
    outer: Vec<Option<[f64; 2]>>,
    k_min: [i64; 2],
    k_len: [usize; 2],
    parent: Vec<u32>,
}

impl FloodFill {
    fn new(l: [f64; 4], lo: [f64; 4], hi: [f64; 4], x: [f64; 2], n: usize) -> Self {
        use std::f64::consts::{PI, TAU};
        let h = [
            (hi[0] - lo[0]) / (n - 1) as f64,
            (hi[1] - lo[1]) / (n - 1) as f64,
        ];
        let mut outer = vec![None; n * n * 2];
        for i in 0..n {
            for j in 0..n {
                let (q1, q2) = (lo[0] + i as f64 * h[0], lo[1] + j as f64 * h[1]);
                let p2 = [
                    l[0] * q1.cos() + l[1] * (q1 + q2).cos(),
                    l[0] * q1.sin() + l[1] * (q1 + q2).sin(),
                ];
                let d = [x[0] - p2[0], x[1] - p2[1]];
                let r = d[0].hypot(d[1]);
                let c = (l[2] * l[2] + r * r - l[3] * l[3]) / (2.0 * l[2] * r);
                if c.is_nan() || c.abs() >= 1.0 {
                    continue;
                }
                for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
                    let t3 = d[1].atan2(d[0]) + sign * c.acos();
                    let p3 = [p2[0] + l[2] * t3.cos(), p2[1] + l[2] * t3.sin()];
                    let t4 = (x[1] - p3[1]).atan2(x[0] - p3[0]);
                    let wrap = |a: f64| a - TAU * ((a + PI) / TAU).floor();
                    outer[(i * n + j) * 2 + s] = Some([wrap(t3 - q1 - q2), wrap(t4 - t3)]);
                }
            }
        }
        let k_min = [2, 3].map(|a| ((lo[a] - PI) / TAU).floor() as i64);
        let k_max = [2, 3].map(|a| ((hi[a] + PI) / TAU).ceil() as i64);
        let k_len = [0, 1].map(|a| (k_max[a] - k_min[a] + 1) as usize);
        let nodes = n * n * 2 * k_len[0] * k_len[1];
        let mut f = FloodFill {
            n,
            lo,
            hi,
            h,
            outer,
            k_min,
            k_len,
            parent: (0..nodes as u32).collect(),
        };
        // Neighbours on a sheet, and the sheets next to the fold.
        for i in 0..n {
            for j in 0..n {
                for s in 0..2 {
                    let cell = (i * n + j) * 2 + s;
                    let Some(_) = f.outer[cell] else { continue };
                    let mut fold = false;
                    for (di, dj) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
                        let (a, b) = (i as isize + di, j as isize + dj);
                        if a < 0 || b < 0 || a >= n as isize || b >= n as isize {
                            continue;
                        }
                        let other = (a as usize * n + b as usize) * 2 + s;
                        if f.outer[other].is_none() {
                            fold = true;
                        } else if di + dj > 0 {
                            f.join_cells(cell, other);
                        }
                    }
                    if fold && s == 0 {
                        f.join_cells(cell, cell + 1);
                    }
                }
            }
        }
        f
    }

    /// Joins every lift at `a` to the lift at `b` that continues it, where both are
    /// within the limits.
    fn join_cells(&mut self, a: usize, b: usize) {
        use std::f64::consts::TAU;
        let (Some(oa), Some(ob)) = (self.outer[a], self.outer[b]) else {
            return;
        };
        for k3 in 0..self.k_len[0] {
            for k4 in 0..self.k_len[1] {
                let va = [
                    oa[0] + TAU * (k3 as i64 + self.k_min[0]) as f64,
                    oa[1] + TAU * (k4 as i64 + self.k_min[1]) as f64,
                ];
                if !self.inside(va) {
                    continue;
                }
                let kb = [0, 1].map(|m| ((va[m] - ob[m]) / TAU).round() as i64);
                let vb = [ob[0] + TAU * kb[0] as f64, ob[1] + TAU * kb[1] as f64];
                if !self.inside(vb) {
                    continue;
                }
                let na = self.node(a, [k3 as i64 + self.k_min[0], k4 as i64 + self.k_min[1]]);
                let nb = self.node(b, kb);
                let (ra, rb) = (self.root(na), self.root(nb));
                if ra != rb {
                    self.parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
    }

    fn inside(&self, v: [f64; 2]) -> bool {
        (self.lo[2]..=self.hi[2]).contains(&v[0]) && (self.lo[3]..=self.hi[3]).contains(&v[1])
    }

    fn node(&self, cell: usize, k: [i64; 2]) -> u32 {
        let a = (k[0] - self.k_min[0]) as usize;
        let b = (k[1] - self.k_min[1]) as usize;
        ((cell * self.k_len[0] + a) * self.k_len[1] + b) as u32
    }

    fn root(&mut self, mut v: u32) -> u32 {
        while self.parent[v as usize] != v {
            let p = self.parent[v as usize];
            self.parent[v as usize] = self.parent[p as usize];
            v = p;
        }
        v
    }

    /// Node count of each component (nodes within the limits only), largest first.
    fn sizes(&mut self) -> Vec<usize> {
        use std::collections::HashMap;
        let mut count: HashMap<u32, usize> = HashMap::new();
        for cell in 0..self.outer.len() {
            let Some(o) = self.outer[cell] else { continue };
            for k3 in 0..self.k_len[0] as i64 {
                for k4 in 0..self.k_len[1] as i64 {
                    let k = [k3 + self.k_min[0], k4 + self.k_min[1]];
                    let v = [
                        o[0] + std::f64::consts::TAU * k[0] as f64,
                        o[1] + std::f64::consts::TAU * k[1] as f64,
                    ];
                    if self.inside(v) {
                        let r = self.root(self.node(cell, k));
                        *count.entry(r).or_default() += 1;
                    }
                }
            }
        }
        let mut sizes: Vec<usize> = count.into_values().collect();
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        sizes
    }

    /// The component of the node nearest (joint space) to q, among the lifts at the
    /// four grid nodes round (q1, q2).
    fn component_of(&mut self, q: &[f64]) -> Option<u32> {
        use std::f64::consts::TAU;
        let fi = ((q[0] - self.lo[0]) / self.h[0]).floor() as isize;
        let fj = ((q[1] - self.lo[1]) / self.h[1]).floor() as isize;
        let mut best: Option<(f64, u32)> = None;
        for i in fi - 1..=fi + 2 {
            for j in fj - 1..=fj + 2 {
                if i < 0 || j < 0 || i >= self.n as isize || j >= self.n as isize {
                    continue;
                }
                for s in 0..2 {
                    let cell = (i as usize * self.n + j as usize) * 2 + s;
                    let Some(o) = self.outer[cell] else { continue };
                    let k = [0, 1].map(|m| ((q[m + 2] - o[m]) / TAU).round() as i64);
                    let v = [o[0] + TAU * k[0] as f64, o[1] + TAU * k[1] as f64];
                    if !self.inside(v) {
                        continue;
                    }
                    let g = [
                        self.lo[0] + i as f64 * self.h[0],
                        self.lo[1] + j as f64 * self.h[1],
                    ];
                    let d = (g[0] - q[0]).powi(2)
                        + (g[1] - q[1]).powi(2)
                        + (v[0] - q[2]).powi(2)
                        + (v[1] - q[3]).powi(2);
                    if best.is_none_or(|(b, _)| d < b) {
                        best = Some((d, self.node(cell, k)));
                    }
                }
            }
        }
        best.map(|(_, node)| self.root(node))
    }
}

/// r = 2 on joints of more than two turns: a planar 4R whose joints span 2.2 to 2.5
/// turns has 54 self-motion components at (-2.53, -0.42) inside its joint box (the
/// brute-force flood fill, the same at 300 and 600 grid nodes per axis, every component
/// thousands of nodes large). `redarm ik` with its default starts lists exactly one
/// solution on each: every component found, none twice. (The former rule, still the
/// figures of merit's as `SearchOptions::keep_apart`, lists 209 from the same starts.)
#[test]
fn components_on_joints_of_several_turns_match_a_flood_fill() {
    let l = [0.42, 0.634, 1.198, 0.697];
    let lo = [-400.0_f64, -420.0, -380.0, -450.0].map(f64::to_radians);
    let hi = [400.0_f64, 380.0, 420.0, 450.0].map(f64::to_radians);
    let x = [-2.53, -0.42];
    let mut coarse = FloodFill::new(l, lo, hi, x, 300);
    let mut fine = FloodFill::new(l, lo, hi, x, 600);
    let (sizes, fine_sizes) = (coarse.sizes(), fine.sizes());
    assert_eq!(sizes.len(), 54);
    assert_eq!(
        fine_sizes.len(),
        sizes.len(),
        "the flood fill has converged"
    );
    assert!(
        *fine_sizes.last().unwrap() > 5000,
        "no component is a grid artefact"
    );

    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("wide-4r.yaml");
    let joints: String = (0..4)
        .map(|k| {
            format!(
                "    - {{ name: j{k}, length: {}, limits: {{ lower: {}, upper: {} }} }}\n",
                l[k], lo[k], hi[k]
            )
        })
        .collect();
    std::fs::write(
        &design,
        format!("name: wide-4r\nplanar:\n  joints:\n{joints}task: {{ type: position }}\n"),
    )
    .unwrap();
    let out = common::redarm_cmd()
        .args([
            "ik",
            design.to_str().unwrap(),
            "--point",
            "-2.53,-0.42",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["redundancy"], 2);
    let solutions = v["solutions"].as_array().unwrap();
    assert_eq!(v["components"].as_u64().unwrap() as usize, solutions.len());
    let mut on = std::collections::BTreeMap::new();
    for (k, sol) in solutions.iter().enumerate() {
        let q: Vec<f64> = sol["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(sol["position_error"].as_f64().unwrap() < 1e-8);
        let c = fine.component_of(&q).expect("a solution lies on the set");
        on.entry(c).or_insert_with(Vec::new).push(k);
    }
    let twice: Vec<_> = on.values().filter(|v| v.len() > 1).collect();
    assert!(twice.is_empty(), "solutions on one component: {twice:?}");
    assert_eq!(on.len(), sizes.len(), "every component is found");
}
