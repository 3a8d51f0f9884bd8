//! Figures of merit against closed forms, invariants and the seed's design claim.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use redarm::collision::Scene;
use redarm::fom::{self, EvalOptions, Evaluation};
use redarm::model::{Robot, Space};
use redarm::spec::load_robot;
use redarm::spec::scene::SceneDesc;

fn planar_design(dir: &Path, lengths: &[f64]) -> Robot {
    let joints: String = lengths
        .iter()
        .enumerate()
        .map(|(i, l)| format!("    - {{ name: j{i}, length: {l} }}\n"))
        .collect();
    let path = dir.join("arm.yaml");
    std::fs::write(&path, format!("name: arm\nplanar:\n  joints:\n{joints}")).unwrap();
    load_robot(&path, None).unwrap()
}

fn scene(robot: &Robot, files: &[&str]) -> Scene {
    let descs: Vec<SceneDesc> = files
        .iter()
        .map(|f| SceneDesc::read(&common::repo(f)).unwrap())
        .collect();
    redarm::spec::scene::scene(&descs, robot.space).unwrap()
}

fn scene_text(robot: &Robot, dir: &Path, text: &str) -> Scene {
    let p = dir.join("scene.yaml");
    std::fs::write(&p, text).unwrap();
    redarm::spec::scene::scene(&[SceneDesc::read(&p).unwrap()], robot.space).unwrap()
}

fn eval(robot: &Robot, scene: &Scene, resolution: usize) -> Evaluation {
    let opts = EvalOptions {
        resolution,
        ..EvalOptions::default()
    };
    fom::evaluate(robot, scene, &opts, &|_, _| {}).unwrap()
}

/// Without limits a planar arm reaches the annulus between max(0, 2 l_max - sum l) and
/// sum l: the measured W0 lies within its error estimate of the closed form, for link
/// sets with and without a central hole.
#[test]
fn reachable_area_is_the_annulus() {
    let d = tempfile::tempdir().unwrap();
    for lengths in [
        vec![1.0, 1.0, 1.0],
        vec![2.0, 0.5],
        vec![1.0, 0.3, 0.2],
        vec![0.6, 0.5, 0.4, 0.3],
    ] {
        let robot = planar_design(d.path(), &lengths);
        let sum: f64 = lengths.iter().sum();
        let max = lengths.iter().copied().fold(0.0, f64::max);
        let inner = (2.0 * max - sum).max(0.0);
        let exact = PI * (sum * sum - inner * inner);
        let e = eval(&robot, &Scene::empty(Space::Planar), 64);
        let w0 = e.figures.w0;
        assert!(
            (w0.value - exact).abs() <= w0.error,
            "{lengths:?}: W0 {} +- {} vs {exact}",
            w0.value,
            w0.error
        );
        // No obstacles: everything reachable is free, nothing excluded or occupied.
        assert_eq!(e.figures.w_free, w0);
        assert_eq!(e.figures.excluded.value, 0.0);
    }
}

/// Every measure converges as the resolution doubles: successive values agree within
/// their error estimates, and the estimates shrink.
#[test]
fn measures_converge_with_resolution() {
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let s = scene(&robot, &["obstacles/wall.yaml"]);
    let runs: Vec<Evaluation> = [24, 48, 96].iter().map(|&n| eval(&robot, &s, n)).collect();
    let pick = |e: &Evaluation| {
        let f = &e.figures;
        let o = &f.obstacles[0];
        vec![
            ("W0", f.w0),
            ("W_free", f.w_free),
            ("excluded", f.excluded),
            ("occupied", f.occupied),
            ("reach_behind_area", o.reach_behind_area),
            ("reach_behind_depth", o.reach_behind_depth),
        ]
    };
    for w in runs.windows(2) {
        for ((name, a), (_, b)) in pick(&w[0]).into_iter().zip(pick(&w[1])) {
            assert!(
                (a.value - b.value).abs() <= a.error + b.error,
                "{name}: {} +- {} then {} +- {}",
                a.value,
                a.error,
                b.value,
                b.error
            );
            // An exact measure (the wall's area, from its geometry) carries only its
            // rounding floor, which need not shrink.
            assert!(
                b.error <= 0.75 * a.error || a.error <= 1e-9 * a.value.abs(),
                "{name}: error {} then {}",
                a.error,
                b.error
            );
        }
    }
}

/// More obstacles, or larger margins, never make a cell free: W_free only shrinks, cell
/// by cell.
#[test]
fn obstacles_and_margins_never_grow_w_free() {
    let d = tempfile::tempdir().unwrap();
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let wall = eval(&robot, &scene(&robot, &["obstacles/wall.yaml"]), 48);
    let more = eval(
        &robot,
        &scene(&robot, &["obstacles/wall.yaml", "obstacles/pillars.yaml"]),
        48,
    );
    let wide = eval(
        &robot,
        &scene_text(
            &robot,
            d.path(),
            "planar:\n  - name: wall\n    shape: { type: box, size: [0.2, 2.0] }\n    pose: { xy: [1.6, 0.0] }\n    margin: 0.1\n",
        ),
        48,
    );
    for shrunk in [&more, &wide] {
        assert!(shrunk.figures.w_free.value < wall.figures.w_free.value);
        for (a, b) in wall.cells.iter().zip(&shrunk.cells) {
            assert!(a.free || !b.free, "a cell became free");
        }
    }
}

/// W0 ignores the obstacles, so its measure and its error are the same with and without
/// them, also for a 4-joint arm behind the wall, where the second search (`spread`)
/// finds free nodes the first missed: those misses are W_free's, not W0's.
#[test]
fn w0_and_its_error_do_not_depend_on_the_obstacles() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.097, 0.742, 0.701, 1.0]);
    let none = eval_fixed(
        &robot,
        &redarm::spec::scene::scene(&[], robot.space).unwrap(),
        25,
    );
    let wall = eval_fixed(&robot, &scene(&robot, &["obstacles/wall.yaml"]), 25);
    let (a, b) = (&none.figures.w0, &wall.figures.w0);
    assert_eq!((a.value, a.error), (b.value, b.error));
    assert!(wall.figures.w_free.value < a.value);
}

/// Turning the whole scene about the base changes no measure beyond grid error (the 3R
/// has no joint limits, so its workspace is symmetric about the base).
#[test]
fn rotating_the_scene_about_the_base_changes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let wall = |angle_deg: f64| {
        let t = angle_deg.to_radians();
        let (x, y) = (1.6 * t.cos(), 1.6 * t.sin());
        scene_text(
            &robot,
            d.path(),
            &format!(
                "planar:\n  - name: wall\n    shape: {{ type: box, size: [0.2, 2.0] }}\n    pose: {{ xy: [{x}, {y}], angle_deg: {angle_deg} }}\n"
            ),
        )
    };
    let a = eval(&robot, &wall(0.0), 64);
    for angle in [30.0, 135.0] {
        let b = eval(&robot, &wall(angle), 64);
        let (fa, fb) = (&a.figures, &b.figures);
        for (name, x, y) in [
            ("W_free", fa.w_free, fb.w_free),
            ("excluded", fa.excluded, fb.excluded),
            ("occupied", fa.occupied, fb.occupied),
            (
                "reach_behind_area",
                fa.obstacles[0].reach_behind_area,
                fb.obstacles[0].reach_behind_area,
            ),
            (
                "reach_behind_depth",
                fa.obstacles[0].reach_behind_depth,
                fb.obstacles[0].reach_behind_depth,
            ),
        ] {
            assert!(
                (x.value - y.value).abs() <= x.error + y.error,
                "{name} at {angle} deg: {} +- {} vs {} +- {}",
                x.value,
                x.error,
                y.value,
                y.error
            );
        }
    }
}

/// Reach behind a wall: the depth cannot exceed what the links can wrap around it, and
/// the shadow is the part of the disc behind the wall as seen from the base.
#[test]
fn reach_behind_a_wall_is_bounded_by_the_geometry() {
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let e = eval(&robot, &scene(&robot, &["obstacles/wall.yaml"]), 64);
    let o = &e.figures.obstacles[0];
    assert!(o.reach_behind_area.value > 0.0);
    assert!(o.reach_behind_area.value <= o.shadow.value + o.shadow.error);
    // The far face is 1.7 m from the base and the reach 3 m.
    assert!(
        o.reach_behind_depth.value > 0.5
            && o.reach_behind_depth.value <= 1.3 + o.reach_behind_depth.error
    );
}

/// The depth behind a small box has a closed form: a 2R (1, 1) with thin links reaches
/// behind the box (x in [0.9, 1.1], |y| <= 0.1) right up to where the shadow's
/// boundary ray (through the corner (0.9, 0.1)) meets the reach circle, with the elbow
/// on the far side of the ray; there the distance to the box is that to its corner
/// (1.1, 0.1). At every odd resolution from 11 to 71 the zoomed depth lies within its
/// error estimate of it and the estimate is within a cell; and the estimate does not
/// overstate: the median of true error over estimate is at least 0.3 (0.435 measured).
#[test]
fn reach_behind_depth_matches_the_closed_form_behind_a_box() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.0, 1.0]);
    let scene = scene_text(
        &robot,
        d.path(),
        "name: box\nplanar:\n  - name: box\n    shape: { type: box, size: [0.2, 0.2] }\n    pose: { xy: [1.0, 0.0] }\n",
    );
    let phi = 0.1f64.atan2(0.9);
    let exact = (2.0 * phi.cos() - 1.1).hypot(2.0 * phi.sin() - 0.1);
    let mut ratios = Vec::new();
    for n in (11..=71).step_by(2) {
        let e = eval_fixed(&robot, &scene, n);
        let depth = e.figures.obstacles[0].reach_behind_depth;
        assert!(
            (depth.value - exact).abs() <= depth.error,
            "at {n}: {depth:?}, exact {exact}"
        );
        assert!(depth.error < e.grid.cell, "at {n}: {depth:?}");
        ratios.push((depth.value - exact).abs() / depth.error);
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    assert!(
        median >= 0.3,
        "median true error over estimate {median}: {ratios:?}"
    );
}

/// A board thinner than the node spacing (0.02 m, with nodes about 0.3 m apart) lies
/// between the nodes. `occupied` still counts its area (0.02 x 0.6, all within W0), its
/// shadow is the closed form (the sector between the rays through its near corners,
/// less the polygon from the base to its far side), and W0 = W_free + excluded +
/// occupied within the estimates.
#[test]
fn a_board_thinner_than_a_cell_is_occupied_and_casts_its_shadow() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.0, 1.0]);
    let (x0, x1, y0, y1) = (1.003f64, 1.023f64, -0.25f64, 0.35f64);
    let scene = scene_text(
        &robot,
        d.path(),
        &format!(
            "name: board\nplanar:\n  - name: board\n    shape: {{ type: box, size: [{}, {}] }}\n    pose: {{ xy: [{}, {}] }}\n",
            x1 - x0,
            y1 - y0,
            0.5 * (x0 + x1),
            0.5 * (y0 + y1)
        ),
    );
    let e = eval_fixed(&robot, &scene, 17);
    assert!(e.grid.cell > 10.0 * (x1 - x0), "cell {}", e.grid.cell);
    let f = &e.figures;
    let area = (x1 - x0) * (y1 - y0);
    assert!(
        (f.occupied.value - area).abs() <= f.occupied.error && f.occupied.error < 0.5 * area,
        "{:?} against {area}",
        f.occupied
    );
    let polygon = [(0.0, 0.0), (x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let twice: f64 = (0..5)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % 5]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum();
    let r = 2.0f64;
    let shadow = 0.5 * r * r * (y1.atan2(x0) - y0.atan2(x0)) - 0.5 * twice;
    let s = f.obstacles[0].shadow;
    assert!(
        (s.value - shadow).abs() <= s.error.max(1e-9) && s.error < 1e-5,
        "{s:?} against {shadow}"
    );
    let parts = f.w_free.value + f.excluded.value + f.occupied.value;
    let slack = f.w0.error + f.w_free.error + f.excluded.error + f.occupied.error;
    assert!(
        (f.w0.value - parts).abs() <= slack,
        "{} against {parts}",
        f.w0.value
    );
}

/// The seed's claim: a redundant arm escapes the interior singularities that trap a
/// non-redundant one of the same reach.
#[test]
fn redundancy_shrinks_the_singular_interior() {
    let empty = Scene::empty(Space::Planar);
    let opts = |eps| EvalOptions {
        resolution: 96,
        eps,
        ..EvalOptions::default()
    };
    let two = load_robot(&common::repo("designs/planar-2r-long.yaml"), None).unwrap();
    let three = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    for eps in [0.02, 0.05] {
        let a = fom::evaluate(&two, &empty, &opts(eps), &|_, _| {})
            .unwrap()
            .figures
            .singular_interior;
        let b = fom::evaluate(&three, &empty, &opts(eps), &|_, _| {})
            .unwrap()
            .figures
            .singular_interior;
        assert!(a.value > 0.0, "the 2R is singular folded at its base");
        assert!(
            b.value <= 0.1 * a.value,
            "eps {eps}: 3R {} vs 2R {}",
            b.value,
            a.value
        );
    }
}

/// Results do not depend on the number of threads.
#[test]
fn results_are_identical_for_any_thread_count() {
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let s = scene(&robot, &["obstacles/window.yaml"]);
    let run = |threads| {
        let opts = EvalOptions {
            resolution: 40,
            threads: Some(threads),
            ..EvalOptions::default()
        };
        fom::evaluate(&robot, &s, &opts, &|_, _| {}).unwrap()
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.figures, b.figures);
    assert!(
        a.cells
            .iter()
            .zip(&b.cells)
            .all(|(x, y)| format!("{x:?}") == format!("{y:?}"))
    );
}

fn eval_fixed(robot: &Robot, scene: &Scene, resolution: usize) -> Evaluation {
    let opts = EvalOptions {
        resolution,
        tolerance: None,
        ..EvalOptions::default()
    };
    fom::evaluate(robot, scene, &opts, &|_, _| {}).unwrap()
}

/// The error estimate of W0 (from three refinement levels) holds against the annulus's
/// closed form in at least 95 % of cases and does not overstate: the median of true
/// error over estimate is at least 0.3 (SPEC "Accuracy").
#[test]
fn error_estimates_hold_and_do_not_overstate() {
    let d = tempfile::tempdir().unwrap();
    let sets: [&[f64]; 8] = [
        &[1.011, 0.457],
        &[1.051, 0.379, 0.316],
        &[0.611, 0.581, 1.495],
        &[0.949, 0.96, 0.777],
        &[0.578, 0.482],
        &[1.19, 1.106, 0.377],
        &[0.867, 1.163, 1.355],
        &[1.355, 0.417],
    ];
    let mut ratios = Vec::new();
    for lengths in sets {
        let robot = planar_design(d.path(), lengths);
        let sum: f64 = lengths.iter().sum();
        let max = lengths.iter().copied().fold(0.0, f64::max);
        let inner = (2.0 * max - sum).max(0.0);
        let exact = PI * (sum * sum - inner * inner);
        for n in [17, 25, 33, 49] {
            let w0 = eval_fixed(&robot, &Scene::empty(Space::Planar), n)
                .figures
                .w0;
            assert!(w0.error > 0.0, "{lengths:?} at {n}: a zero estimate");
            ratios.push((w0.value - exact).abs() / w0.error);
        }
    }
    ratios.sort_by(f64::total_cmp);
    let held = ratios.iter().filter(|&&r| r <= 1.0).count() as f64 / ratios.len() as f64;
    let median = ratios[ratios.len() / 2];
    assert!(held >= 0.95, "held in {held} of cases: {ratios:?}");
    assert!(median >= 0.3, "median true/estimate {median}: {ratios:?}");
}

/// Sub-cell boundaries with the arcs over W0's chords: the unit 3R's W0 (a disc of
/// radius 3) is off 9 pi by its crossings' rounding alone, under 1e-4 m^2 at 17 nodes
/// already (marching's chords alone lose 0.09 there, falling as h^2), and its
/// estimate covers it.
#[test]
fn w0_is_exact_but_for_its_crossings_rounding() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.0, 1.0, 1.0]);
    let exact = 9.0 * PI;
    for n in [17, 33, 65] {
        let w0 = eval_fixed(&robot, &Scene::empty(Space::Planar), n)
            .figures
            .w0;
        let err = (w0.value - exact).abs();
        assert!(err < 1e-4, "W0 at {n} nodes off by {err}");
        assert!(
            err <= w0.error,
            "W0 at {n} nodes off by {err}, estimate {}",
            w0.error
        );
    }
}

/// Two lattices that used to trip W0 up. At 13 nodes the reach is 5 node spacings, so
/// nodes such as (3, 4) lie on the boundary: the chords beside them are a bisection
/// bracket long, and the arcs next to them must take their curvature from further along
/// (FIGURES_VERSION 14 lost 0.069 m^2 there). A lattice of 48 nodes is taken as 49
/// (4k + 1), whose sub-lattice of every fourth node reaches node n - 2: with 48 the
/// strip beyond it was missing from that level, and the estimate was 0.12 m^2 for an
/// error of 2e-5.
#[test]
fn w0_holds_on_lattices_through_its_boundary_and_of_any_size() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.0, 1.0, 1.0]);
    let exact = 9.0 * PI;
    let empty = Scene::empty(Space::Planar);
    let w0 = eval_fixed(&robot, &empty, 13).figures.w0;
    let err = (w0.value - exact).abs();
    assert!(err < 1e-3, "W0 at 13 nodes off by {err}");
    let e = eval_fixed(&robot, &empty, 48);
    assert_eq!(e.grid.resolution, 49);
    let w0 = e.figures.w0;
    let err = (w0.value - exact).abs();
    assert!(
        err <= w0.error && w0.error < 1e-4,
        "W0 at 49 nodes off by {err}, estimate {}",
        w0.error
    );
    for n in [5, 9, 13, 17, 49, 97] {
        assert_eq!(fom::Grid::nested_resolution(n), n);
        assert_eq!(fom::Grid::nested_resolution(n + 1), n + 4);
        assert_eq!(fom::Grid::nested_resolution(n + 3), n + 4);
    }
}

/// A link length swept over +-1 % in 21 steps moves w_free and reach_behind_area
/// smoothly: no value leaves the least-squares line through them by more than its
/// own error estimate, and w_free by at most 0.3 % of its value.
#[test]
fn measures_are_continuous_in_a_link_length() {
    let d = tempfile::tempdir().unwrap();
    let wall = scene(
        &planar_design(d.path(), &[1.0, 1.0, 1.0]),
        &["obstacles/wall.yaml"],
    );
    let mut rows = Vec::new();
    for i in -10..=10 {
        let l = 1.0 + 0.001 * i as f64;
        let robot = planar_design(d.path(), &[1.0, l, 1.0]);
        let f = eval_fixed(&robot, &wall, 33).figures;
        rows.push((l, f.w_free, f.obstacles[0].reach_behind_area));
    }
    let line = |ys: &[f64]| {
        let xs: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let n = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
        let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
        let b = sxy / sxx;
        xs.iter()
            .zip(ys)
            .map(|(x, y)| (y - (my + b * (x - mx))).abs())
            .collect::<Vec<f64>>()
    };
    let free: Vec<f64> = rows.iter().map(|r| r.1.value).collect();
    let behind: Vec<f64> = rows.iter().map(|r| r.2.value).collect();
    for (k, (dev_f, dev_b)) in line(&free).iter().zip(line(&behind)).enumerate() {
        assert!(
            *dev_f <= rows[k].1.error && *dev_f <= 0.003 * free[k],
            "w_free at l2 = {}: {dev_f} off the line",
            rows[k].0
        );
        assert!(
            dev_b <= rows[k].2.error,
            "reach_behind_area at l2 = {}: {dev_b} off the line (+- {})",
            rows[k].0,
            rows[k].2.error
        );
    }
}

/// singular_trap (SPEC): the non-redundant 2R of 3 m reach has a disc around its
/// interior singular point (the folded elbow over the base) that neither posture
/// escapes; the redundant 3R of the same reach, none.
#[test]
fn singular_trap_is_larger_for_the_non_redundant_arm() {
    let d = tempfile::tempdir().unwrap();
    let empty = Scene::empty(Space::Planar);
    let two = eval_fixed(&planar_design(d.path(), &[1.5, 1.5]), &empty, 49).figures;
    let three = eval_fixed(&planar_design(d.path(), &[1.0, 1.0, 1.0]), &empty, 49).figures;
    assert!(
        two.singular_trap.value > 0.002
            && three.singular_trap.value < 0.1 * two.singular_trap.value,
        "2R {:?} vs 3R {:?}",
        two.singular_trap,
        three.singular_trap
    );
    // Every trapped point is a singular-interior point of some posture.
    assert!(two.singular_trap.value >= two.singular_interior.value - two.singular_interior.error);
}

/// Every node of the unit 3R's grid has the closed form's number of self-motion
/// components (2 inside radius 1, 1 outside, up to nodes within a hair of radius 1 or
/// 3): none has 3. The tracer once jumped between the two branches where they pass close
/// at near-singular points by radius 1.
#[test]
fn unit_3r_component_counts_match_the_closed_form_at_every_node() {
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let e = eval(&robot, &Scene::empty(Space::Planar), 300);
    let g = &e.grid;
    let (mut one, mut two) = (0i64, 0i64);
    for j in 0..g.resolution {
        for i in 0..g.resolution {
            let x = g.lower.x + (i as f64 + 0.5) * g.cell;
            let y = g.lower.y + (j as f64 + 0.5) * g.cell;
            let r = x.hypot(y);
            if r <= 3.0 {
                if r < 1.0 {
                    two += 1;
                } else {
                    one += 1;
                }
            }
        }
    }
    let h = &e.figures.self_motion.components_histogram;
    assert!(h.len() <= 3, "a node with more than 2 components: {h:?}");
    assert!(
        (h[1] as i64 - one).abs() <= 8 && (h[2] as i64 - two).abs() <= 8,
        "{h:?} against the closed form's [0, {one}, {two}]"
    );
}

/// Narrow free windows (issue 10): behind a wall with a 5 mm slot the last link must
/// thread the slot, a free stretch of the self-motion curve far shorter than the
/// lattice's 0.3 rad trace step. The window search between samples finds it: every
/// node's W_free bit is the one the same lattice traced every 0.005 rad gives, and W_free
/// and the reach behind each half of the wall (area and depth) agree with it within
/// their error estimates. Without the search 9 nodes differ and the depth is 1.029 m
/// against 1.106 m, with an estimate of 1e-4.
#[test]
fn narrow_free_windows_along_a_curve_are_found() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.0, 1.0, 1.0]);
    let slot = scene_text(
        &robot,
        d.path(),
        "name: slot\nplanar:\n  - name: upper\n    shape: { type: box, size: [0.2, 0.9975] }\n    \
         pose: { xy: [1.6, 0.50125] }\n  - name: lower\n    shape: { type: box, size: [0.2, 0.9975] }\n    \
         pose: { xy: [1.6, -0.50125] }\n",
    );
    let coarse = eval_fixed(&robot, &slot, 33);
    let mut opts = EvalOptions {
        resolution: 33,
        tolerance: None,
        ..EvalOptions::default()
    };
    opts.search.trace.max_step = 0.005;
    opts.search.trace.step = 0.005;
    opts.search.trace.same_component = 0.05;
    let fine = fom::evaluate(&robot, &slot, &opts, &|_, _| {}).unwrap();
    // Node by node: the free bit is the fine trace's wherever the slot decides it.
    let differ = coarse
        .cells
        .iter()
        .zip(&fine.cells)
        .filter(|(a, b)| a.free != b.free)
        .count();
    assert!(
        differ <= 2,
        "{differ} nodes differ in W_free from the fine trace's"
    );
    let (c, f) = (&coarse.figures, &fine.figures);
    let close = |a: fom::Measure, b: fom::Measure, what: &str| {
        assert!(
            (a.value - b.value).abs() <= a.error.max(b.error),
            "{what}: {a:?} against the fine trace's {b:?}"
        );
    };
    close(c.w_free, f.w_free, "w_free");
    for k in 0..2 {
        assert!(f.obstacles[k].reach_behind_area.value > 0.05);
        close(
            c.obstacles[k].reach_behind_area,
            f.obstacles[k].reach_behind_area,
            "reach_behind_area",
        );
        close(
            c.obstacles[k].reach_behind_depth,
            f.obstacles[k].reach_behind_depth,
            "reach_behind_depth",
        );
    }
}

/// singular_trap on spatial arms (issue 10): at a fixed downward tool orientation the
/// UR5-like arm (r = 0) has postures that fold into each other inside its workspace
/// (where its posture count changes between 4 and 8) and that pass near its shoulder
/// singularity, while its eight postures cover for each other in singular_interior; the
/// Panda-like arm (r = 1) leaves them by self-motion. At eps 0.1 and 17 nodes per axis
/// the UR5 shows 0.127 +- 0.069 m^3 against the Panda's 0.0044. At the default eps 0.02
/// the UR5's bands are thinner than a cell (a fold's is about (eps / c)^2 thick), found
/// between the nodes (`fom::dip`): 0.0081 +- 0.0022 m^3 at 25 nodes, the Panda's 0.
#[test]
fn singular_trap_is_larger_for_the_ur5_than_for_the_panda() {
    let trap = |design: &str, resolution: usize, eps: f64| {
        let robot = load_robot(&common::repo(design), None).unwrap();
        let opts = EvalOptions {
            resolution,
            tolerance: None,
            eps,
            ..EvalOptions::default()
        };
        let scene = Scene::empty(robot.space);
        fom::evaluate(&robot, &scene, &opts, &|_, _| {})
            .unwrap()
            .figures
    };
    let ur5 = trap("designs/ur5-like-6r.yaml", 17, 0.1);
    let panda = trap("designs/panda-like-7r.yaml", 17, 0.1);
    assert!(
        ur5.singular_trap.value > 0.02
            && panda.singular_trap.value < 0.25 * ur5.singular_trap.value,
        "UR5 {:?}, Panda {:?}",
        ur5.singular_trap,
        panda.singular_trap
    );
    // At the default eps: clearly above its own error estimate, the Panda's far below.
    let eps = fom::DEFAULT_EPS;
    let thin = trap("designs/ur5-like-6r.yaml", 25, eps).singular_trap;
    assert!(thin.value > 2.0 * thin.error, "UR5 at eps {eps}: {thin:?}");
    assert!(
        trap("designs/panda-like-7r.yaml", 17, eps)
            .singular_trap
            .value
            < 0.1 * thin.value
    );
    // The best of the UR5's postures escapes: singular_interior alone would miss the trap.
    assert!(ur5.singular_interior.value < 0.1 * ur5.singular_trap.value);
}

/// A strip of W_free narrower than a cell between an inner hole of W0 and an obstacle's
/// near face, with no node in it: the arm of design 121 of the shipped study at 200
/// designs (l1 0.645, l2 1.204 and a prismatic third joint of 0.775 m stroke) behind the
/// shipped wall, whose hole ends about 0.17 m before the wall at the lattice's 0.31 m
/// spacing. Probing the edges from the hole to the wall finds it: at 25 nodes W_free is
/// within 0.05 m^2 of the 97-node value (it was 0.247 below it, counted excluded), and
/// W_free's and excluded's estimates hold.
#[test]
fn a_free_strip_between_a_hole_and_an_obstacle_is_found() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("arm.yaml");
    std::fs::write(
        &path,
        "name: rrp\nplanar:\n  joints:\n    - { name: j1, length: 0.644523811340332 }\n    - { name: j2, length: 1.2039892196655273 }\n    - { name: j3, type: prismatic, length: 0.7750901222229003, limits: { lower: 0.0, upper: 0.7750901222229003 } }\n",
    )
    .unwrap();
    let robot = load_robot(&path, None).unwrap();
    let wall = scene(&robot, &["obstacles/wall.yaml"]);
    let coarse = eval_fixed(&robot, &wall, 25);
    let fine = eval_fixed(&robot, &wall, 97);
    let (c, f) = (&coarse.figures, &fine.figures);
    assert!(
        (c.w_free.value - f.w_free.value).abs() <= 0.05,
        "W_free {} at 25 nodes, {} at 97",
        c.w_free.value,
        f.w_free.value
    );
    for (name, a, b) in [
        ("W_free", c.w_free, f.w_free),
        ("excluded", c.excluded, f.excluded),
    ] {
        assert!(
            (a.value - b.value).abs() + b.error <= a.error,
            "{name}: {} +- {} at 25 nodes, {} +- {} at 97",
            a.value,
            a.error,
            b.value,
            b.error
        );
    }
}

/// A stop requested while the lattice is being searched ends the evaluation with
/// `FomError::Stopped` (at the next line of nodes), and an untouched stop changes
/// nothing.
#[test]
fn a_requested_stop_ends_the_evaluation() {
    let dir = tempfile::tempdir().unwrap();
    let robot = planar_design(dir.path(), &[1.0, 1.0, 1.0]);
    let wall = scene(&robot, &["obstacles/wall.yaml"]);
    let stop = redarm::model::Stop::new();
    let opts = EvalOptions {
        resolution: 33,
        tolerance: Some(fom::Tolerance::Relative(0.001)),
        stop: Some(stop.clone()),
        ..EvalOptions::default()
    };
    let e = fom::evaluate(&robot, &wall, &opts, &|done, _| {
        if done >= 3 {
            stop.request()
        }
    });
    assert!(matches!(e, Err(fom::FomError::Stopped)), "{:?}", e.err());
    let unstopped = EvalOptions {
        resolution: 9,
        stop: Some(redarm::model::Stop::new()),
        ..EvalOptions::default()
    };
    let a = fom::evaluate(&robot, &wall, &unstopped, &|_, _| {}).unwrap();
    let b = eval(&robot, &wall, 9);
    assert_eq!(a.figures, b.figures);
}

/// The spatial 3R of the common helpers, loaded from `dir`.
fn spatial_3r(dir: &Path) -> Robot {
    let path = dir.join("spatial-3r.yaml");
    std::fs::write(&path, common::SPATIAL_3R).unwrap();
    load_robot(&path, None).unwrap()
}

/// Every set's marched surface on a spatial design is closed (each edge in two
/// triangles, once each way: crossings are placed at the same bits by every triangle
/// that meets them), encloses W0 and W_free within their error estimates (what the
/// tetrahedra measure, before the figures' corrections), and asking for surfaces
/// changes no figure. A stride other than 1, 2 or 4 is refused.
#[test]
fn spatial_surfaces_are_closed_and_enclose_the_figures() {
    let d = tempfile::tempdir().unwrap();
    let robot = spatial_3r(d.path());
    let scene = scene_text(&robot, d.path(), common::BLOCK);
    let opts = EvalOptions {
        resolution: 13,
        ..EvalOptions::default()
    };
    let plain = fom::evaluate(&robot, &scene, &opts, &|_, _| {}).unwrap();
    let with = EvalOptions {
        surfaces: vec![1, 4],
        ..opts.clone()
    };
    let e = fom::evaluate(&robot, &scene, &with, &|_, _| {}).unwrap();
    assert!(plain.surfaces.is_empty());
    assert_eq!(plain.figures, e.figures);
    // Every drawn set at both strides: W0, W_free, excluded, singular_interior,
    // singular_trap, reach_behind/block.
    assert_eq!(e.surfaces.len(), 2 * 6);
    for s in &e.surfaces {
        let key = |p: &nalgebra::Vector3<f64>| [p.x, p.y, p.z].map(f64::to_bits);
        let mut edges = std::collections::HashMap::new();
        for t in &s.triangles {
            for k in 0..3 {
                *edges.entry((key(&t[k]), key(&t[(k + 1) % 3]))).or_insert(0) += 1;
            }
        }
        for (&(p, q), &n) in &edges {
            assert_eq!(
                n, 1,
                "{:?} at stride {}: an edge taken {n} times",
                s.set, s.stride
            );
            assert_eq!(edges.get(&(q, p)), Some(&1), "{:?}: an open edge", s.set);
        }
    }
    let surface = |set, stride| {
        e.surfaces
            .iter()
            .find(|s| s.set == set && s.stride == stride)
            .unwrap()
    };
    for (set, figure) in [
        (fom::Set::W0, e.figures.w0),
        (fom::Set::Free, e.figures.w_free),
    ] {
        let v = surface(set, 1).enclosed_volume();
        assert!(figure.value > 0.01, "{set:?}: {figure:?}");
        assert!(
            (v - figure.value).abs() <= figure.error,
            "{set:?} encloses {v} m^3, measured {} +- {}",
            figure.value,
            figure.error
        );
        assert!(
            surface(set, 1).area() > 0.0
                && surface(set, 4).triangles.len() < surface(set, 1).triangles.len()
        );
    }
    let bad = EvalOptions {
        surfaces: vec![3],
        ..opts
    };
    assert!(matches!(
        fom::evaluate(&robot, &scene, &bad, &|_, _| {}),
        Err(fom::FomError::SurfaceStride(3))
    ));
}

/// A planar map draws the sets as the figures measure them (`Evaluation::regions`): for
/// the unit 3R behind the wall, the area of what is drawn as W_free and as `excluded`
/// (whole squares and marching squares' polygons with their arcs) is the figure within
/// its error estimate, the painting order is shadows, excluded, W_free, reach behind,
/// singular interior, and no region is drawn in space.
#[test]
fn planar_regions_draw_the_measured_sets() {
    let d = tempfile::tempdir().unwrap();
    let robot = planar_design(d.path(), &[1.0, 1.0, 1.0]);
    let e = eval(&robot, &scene(&robot, &["obstacles/wall.yaml"]), 33);
    let order: Vec<fom::Set> = e.regions.iter().map(|r| r.set).collect();
    assert_eq!(
        order,
        [
            fom::Set::Shadow(0),
            fom::Set::Excluded,
            fom::Set::Free,
            fom::Set::Behind(0),
            fom::Set::Singular
        ]
    );
    let area = |set: fom::Set| {
        let r = e.regions.iter().find(|r| r.set == set).unwrap();
        r.area(e.grid.cell)
    };
    for (set, figure) in [
        (fom::Set::Free, e.figures.w_free),
        (fom::Set::Excluded, e.figures.excluded),
    ] {
        let drawn = area(set);
        assert!(figure.value > 0.1, "{set:?}: {figure:?}");
        assert!(
            (drawn - figure.value).abs() <= figure.error,
            "{set:?} drawn {drawn} m^2, measured {} +- {}",
            figure.value,
            figure.error
        );
    }
    let robot = spatial_3r(d.path());
    let scene = scene_text(&robot, d.path(), common::BLOCK);
    assert!(eval(&robot, &scene, 9).regions.is_empty());
}
