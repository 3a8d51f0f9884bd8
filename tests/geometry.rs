//! Real geometry: self-collision against a brute-force count, mesh obstacles against
//! their primitives, and the Panda's mesh clearances against distances computed
//! independently with parry on the triangle meshes read by a reader of this test's own.

mod common;

use std::path::Path;

use common::mesh::{binary_stl, box_triangles};
use common::repo;
use rand::{Rng, SeedableRng};
use redarm::collision::{self, Scene};
use redarm::fom::{EvalOptions, Tolerance, evaluate};
use redarm::kinematics::Data;
use redarm::model::{LinkGeometry, MeshMode, RobotBuilder, SelfCollision, Space, SpatialShape};

fn eval(robot: &redarm::model::Robot, scene: &Scene, resolution: usize) -> redarm::fom::Figures {
    let opts = EvalOptions {
        resolution,
        tolerance: Some(Tolerance::Relative(0.002)),
        ..EvalOptions::default()
    };
    evaluate(robot, scene, &opts, &|_, _| {}).unwrap().figures
}

/// Distance between 2D segments a-b and c-d: zero when they cross, else the least
/// endpoint-to-segment distance (exact, and unlike the library's closed form).
fn segment_gap(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    if orient(a, b, c) * orient(a, b, d) < 0.0 && orient(c, d, a) * orient(c, d, b) < 0.0 {
        return 0.0;
    }
    let to_seg = |p: [f64; 2], s: [f64; 2], e: [f64; 2]| {
        let v = [e[0] - s[0], e[1] - s[1]];
        let t = (((p[0] - s[0]) * v[0] + (p[1] - s[1]) * v[1]) / (v[0] * v[0] + v[1] * v[1]))
            .clamp(0.0, 1.0);
        ((p[0] - s[0] - v[0] * t).powi(2) + (p[1] - s[1] - v[1] * t).powi(2)).sqrt()
    };
    to_seg(a, c, d)
        .min(to_seg(b, c, d))
        .min(to_seg(c, a, b))
        .min(to_seg(d, a, b))
}

/// Whether the unit 3R reaches (r, 0) with links 1 and 3 more than `gap` apart, over a
/// fine scan of link 3's direction and both elbows.
fn fold_free(r: f64, gap: f64) -> bool {
    let n = 4000;
    (0..n).any(|k| {
        let phi = std::f64::consts::TAU * k as f64 / n as f64;
        let w = [r - phi.cos(), -phi.sin()];
        let dw = (w[0] * w[0] + w[1] * w[1]).sqrt();
        if dw > 2.0 {
            return false;
        }
        let (base, a) = (w[1].atan2(w[0]), (dw / 2.0).acos());
        [1.0, -1.0].iter().any(|s: &f64| {
            let e = [(base + s * a).cos(), (base + s * a).sin()];
            segment_gap([0.0, 0.0], e, w, [r, 0.0]) > gap
        })
    })
}

#[test]
fn a_folding_3r_loses_free_workspace_near_its_base_as_a_brute_force_count_says() {
    let build = |sc: SelfCollision| {
        let mut b = RobotBuilder::planar(&[1.0, 1.0, 1.0]);
        for j in 0..3 {
            b = b.radius(j, 0.1);
        }
        b.self_collision = sc;
        b.build().unwrap()
    };
    let scene = Scene::empty(Space::Planar);
    let with = eval(&build(SelfCollision::default()), &scene, 65);
    let without = eval(&build(SelfCollision::off()), &scene, 65);
    // Only links 1 and 3 are checked (1-2 and 2-3 are adjacent).
    let arm = collision::arm(&build(SelfCollision::default()));
    assert_eq!(
        arm.checked_pairs(),
        vec![["j1".to_string(), "j3".to_string()]]
    );
    let w0 = 9.0 * std::f64::consts::PI;
    assert!((with.w0.value - w0).abs() < 1e-3 && (without.w_free.value - w0).abs() < 1e-3);
    // The arm is symmetric about its base: a radius is excluded whole or not at all.
    let dr = 1e-3;
    let excluded: f64 = (0..3000)
        .map(|i| (i as f64 + 0.5) * dr)
        .filter(|&r| !fold_free(r, 0.2))
        .map(|r| std::f64::consts::TAU * r * dr)
        .sum();
    let measured = without.w_free.value - with.w_free.value;
    eprintln!(
        "W_free {:.5} +- {:.5} with self-collision, {:.5} without; excluded {measured:.5}, brute force {excluded:.5}",
        with.w_free.value, with.w_free.error, without.w_free.value
    );
    assert!(with.w_free.value < without.w_free.value - 0.01);
    assert!(
        (measured - excluded).abs() <= with.w_free.error + without.w_free.error + 2e-3,
        "excluded {measured} vs brute force {excluded}"
    );
}

/// The boxes (centre, half sizes) as one binary STL.
fn box_stl(boxes: &[([f64; 3], [f64; 3])]) -> Vec<u8> {
    let triangles: Vec<_> = boxes
        .iter()
        .flat_map(|(c, h)| box_triangles(*c, *h))
        .collect();
    binary_stl(&triangles)
}

#[test]
fn the_shelf_as_stl_boxes_has_the_figures_of_the_primitive_shelf() {
    let d = tempfile::tempdir().unwrap();
    // The shelf's boxes, one STL each (same names, so every per-obstacle figure pairs up),
    // and the post as the primitive it is. Centres and half sizes as obstacles/shelf.yaml.
    let boxes = [
        ("lower-board", [0.575, 0.0, 0.30], [0.175, 0.4, 0.015]),
        ("upper-board", [0.575, 0.0, 0.65], [0.175, 0.4, 0.015]),
        ("back-panel", [0.765, 0.0, 0.45], [0.015, 0.4, 0.45]),
    ];
    let mut yaml = String::from("name: shelf-mesh\nspatial:\n");
    for (name, c, h) in boxes {
        std::fs::write(d.path().join(format!("{name}.stl")), box_stl(&[(c, h)])).unwrap();
        yaml += &format!("  - {{ name: {name}, shape: {{ type: mesh, file: {name}.stl }} }}\n");
    }
    yaml += "  - name: post\n    shape: { type: cylinder, radius: 0.04, length: 1.0 }\n    pose: { xyz: [0.3, -0.55, 0.5] }\n    margin: 0.01\n";
    let scene_file = d.path().join("shelf-mesh.yaml");
    std::fs::write(&scene_file, yaml).unwrap();
    let robot = redarm::spec::load_robot(&repo("designs/spatial-4r.yaml"), None).unwrap();
    let read = |p: &Path| {
        redarm::spec::scene::read_for(&robot, &[p.to_path_buf()])
            .unwrap()
            .1
    };
    let opts = EvalOptions {
        resolution: 13,
        tolerance: Some(Tolerance::Relative(0.05)),
        ..EvalOptions::default()
    };
    let run = |s: &Scene| evaluate(&robot, s, &opts, &|_, _| {}).unwrap().figures;
    let (a, b) = (
        run(&read(&repo("obstacles/shelf.yaml"))),
        run(&read(&scene_file)),
    );
    let pairs = |f: &redarm::fom::Figures| {
        let mut v = vec![
            ("w0", f.w0),
            ("w_free", f.w_free),
            ("excluded", f.excluded),
            ("occupied", f.occupied),
            ("singular_interior", f.singular_interior),
        ];
        for o in &f.obstacles {
            v.push(("reach_behind_area", o.reach_behind_area));
            v.push(("reach_behind_depth", o.reach_behind_depth));
            v.push(("shadow", o.shadow));
        }
        v
    };
    for ((name, x), (_, y)) in pairs(&a).into_iter().zip(pairs(&b)) {
        assert!(
            (x.value - y.value).abs() <= x.error + y.error + 1e-9,
            "{name}: primitive {} +- {} vs mesh {} +- {}",
            x.value,
            x.error,
            y.value,
            y.error
        );
    }
}

/// Binary STL triangles, read here (not by the library's reader).
fn read_stl(path: &Path, scale: f64) -> (Vec<parry3d_f64::math::Vector>, Vec<[u32; 3]>) {
    let b = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as usize;
    let mut v = Vec::new();
    let mut t = Vec::new();
    for i in 0..n {
        let at = 84 + 50 * i + 12;
        for k in 0..3 {
            let f = |j: usize| {
                let o = at + 12 * k + 4 * j;
                f32::from_le_bytes(b[o..o + 4].try_into().unwrap()) as f64 * scale
            };
            v.push(parry3d_f64::math::Vector::new(f(0), f(1), f(2)));
        }
        let s = 3 * i as u32;
        t.push([s, s + 1, s + 2]);
    }
    (v, t)
}

/// Random Panda configurations compared per mesh mode (each a brute-force parry query
/// over every part; 1000 took 93 s of the suite's run, 300 say the same).
const CONFIGURATIONS: usize = 300;

#[test]
fn panda_mesh_clearances_agree_with_parry_on_the_meshes_themselves() {
    use parry3d_f64::math::{Pose, Rot3, Vector};
    use parry3d_f64::shape::SharedShape;
    let d = tempfile::tempdir().unwrap();
    let shelf = d.path().join("shelf.stl");
    let boxes = [
        ([0.575, 0.0, 0.30], [0.175, 0.4, 0.015]),
        ([0.575, 0.0, 0.65], [0.175, 0.4, 0.015]),
        ([0.765, 0.0, 0.45], [0.015, 0.4, 0.45]),
    ];
    std::fs::write(&shelf, box_stl(&boxes)).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for mode in [MeshMode::Hull, MeshMode::Decomposition, MeshMode::Exact] {
        let scene_file = d.path().join(format!("shelf-{}.yaml", mode.name()));
        std::fs::write(
            &scene_file,
            format!("name: s\nspatial:\n  - {{ name: shelf, shape: {{ type: mesh, file: shelf.stl, mode: {} }} }}\n", mode.name()),
        )
        .unwrap();
        let design = d.path().join(format!("panda-{}.yaml", mode.name()));
        std::fs::write(
            &design,
            format!(
                "name: panda\nurdf: {{ file: {}, tip: panda_hand_tcp }}\ncollision: urdf\nmesh_mode: {}\n",
                repo("tests/data/robots/panda.urdf").display(),
                mode.name()
            ),
        )
        .unwrap();
        let robot = redarm::spec::load_robot(&design, None).unwrap();
        let scene = redarm::spec::scene::read_for(&robot, &[scene_file])
            .unwrap()
            .1;
        let LinkGeometry::Bodies(bodies) = &robot.geometry else {
            panic!("the Panda has collision meshes");
        };
        // The same shapes, built here from this test's STL reader.
        let shape = |v: Vec<Vector>, t: Vec<[u32; 3]>| match mode {
            MeshMode::Hull => SharedShape::convex_hull(&v).unwrap(),
            MeshMode::Decomposition => SharedShape::convex_decomposition(&v, &t),
            _ => SharedShape::trimesh_with_flags(
                v,
                t,
                parry3d_f64::shape::TriMeshFlags::MERGE_DUPLICATE_VERTICES,
            )
            .unwrap(),
        };
        let (sv, st) = read_stl(&shelf, 1.0);
        let obstacle = shape(sv, st);
        let parts: Vec<Vec<(Pose, SharedShape)>> = bodies
            .iter()
            .map(|b| {
                b.parts
                    .iter()
                    .map(|p| {
                        let s = match &p.shape {
                            SpatialShape::Mesh { mesh, .. } => {
                                let (v, t) = read_stl(Path::new(mesh.name()), 1.0);
                                shape(v, t)
                            }
                            // The fingers' pads.
                            SpatialShape::Box {
                                half_extents: [x, y, z],
                            } => SharedShape::cuboid(*x, *y, *z),
                            other => panic!("a Panda part of another shape: {other:?}"),
                        };
                        let o = p.origin;
                        let q = o.rotation.into_inner().coords;
                        let pose = Pose::from_parts(
                            Vector::new(o.translation.x, o.translation.y, o.translation.z),
                            Rot3::from_xyzw(q.x, q.y, q.z, q.w),
                        );
                        (pose, s)
                    })
                    .collect()
            })
            .collect();
        let checked = collision::arm(&robot).checked_pairs();
        let names = robot.body_names();
        let index = |n: &str| names.iter().position(|m| m == n).unwrap();
        let mut data = Data::new(&robot.chain);
        let (mut compared, mut agreed) = (0, 0);
        for _ in 0..CONFIGURATIONS {
            let q: Vec<f64> = robot
                .chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.limits.lower..j.limits.upper))
                .collect();
            data.forward(&robot.chain, &q);
            let world = |b: usize, local: &Pose| {
                if b == 0 {
                    return *local;
                }
                let f = &data.frames[b - 1];
                let r = f.rot * robot.chain.aligned()[b - 1].align.transpose();
                let rq = nalgebra::UnitQuaternion::from_matrix(&r)
                    .into_inner()
                    .coords;
                Pose::from_parts(
                    Vector::new(f.pos.x, f.pos.y, f.pos.z),
                    Rot3::from_xyzw(rq.x, rq.y, rq.z, rq.w),
                ) * *local
            };
            // The scene: the least distance of the moving links' parts to the shelf.
            let mut least = f64::INFINITY;
            for (b, ps) in parts.iter().enumerate().skip(1) {
                for (local, s) in ps {
                    let dist = parry3d_f64::query::distance(
                        &world(b, local),
                        s.as_ref(),
                        &Pose::IDENTITY,
                        obstacle.as_ref(),
                    )
                    .unwrap();
                    least = least.min(dist.distance);
                }
            }
            let ours = collision::scene_clearance(&robot, &scene, &data, 10.0);
            if least > 1e-6 {
                assert!(
                    (ours.value - least).abs() < 1e-6,
                    "{mode:?} at {q:?}: {} vs parry {least}",
                    ours.value
                );
                compared += 1;
            } else {
                assert!(
                    ours.value < 1e-6,
                    "{mode:?}: touching by parry, {} by redarm",
                    ours.value
                );
            }
            // Self-collision: the verdict on every checked pair.
            let touching = checked.iter().any(|[a, b]| {
                let (a, b) = (index(a), index(b));
                parts[a].iter().any(|(la, sa)| {
                    parts[b].iter().any(|(lb, sb)| {
                        parry3d_f64::query::intersection_test(
                            &world(a, la),
                            sa.as_ref(),
                            &world(b, lb),
                            sb.as_ref(),
                        )
                        .unwrap()
                        .intersecting
                    })
                })
            });
            let own = collision::self_clearance(&robot, &data, 1.0);
            assert_eq!(
                touching,
                !own.is_free(),
                "{mode:?} at {q:?}: self distance {}",
                own.value
            );
            agreed += 1;
        }
        eprintln!(
            "{mode:?}: {compared} clearances compared to 1e-6 m, {agreed} self verdicts agree, {} pairs checked",
            checked.len()
        );
        assert!(compared > CONFIGURATIONS * 3 / 10);
    }
}

#[test]
fn link_and_obstacle_clearance_gradients_match_finite_differences() {
    let mut b = RobotBuilder::planar(&[1.0, 1.0, 1.0]);
    for j in 0..3 {
        b = b.radius(j, 0.1);
    }
    let robot = b.build().unwrap();
    let scene = Scene::empty(Space::Planar);
    let mut data = Data::new(&robot.chain);
    let q = [0.3, 2.2, 2.0];
    data.forward(&robot.chain, &q);
    let c = collision::clearance(&robot, &scene, &data, 10.0);
    assert!(c.other.is_some(), "a self-contact is the closest: {c:?}");
    let mut grad = [0.0; 3];
    collision::clearance_gradient(&robot, &c, &data, &mut grad);
    let h = 1e-6;
    for j in 0..3 {
        let mut qp = q;
        qp[j] += h;
        data.forward(&robot.chain, &qp);
        let up = collision::clearance(&robot, &scene, &data, 10.0).value;
        qp[j] -= 2.0 * h;
        data.forward(&robot.chain, &qp);
        let down = collision::clearance(&robot, &scene, &data, 10.0).value;
        let fd = (up - down) / (2.0 * h);
        assert!(
            (fd - grad[j]).abs() < 1e-6,
            "joint {j}: {} vs fd {fd}",
            grad[j]
        );
    }
}
