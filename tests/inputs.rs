//! Arbitrary numbers in every numeric field of the shipped inputs (designs, scenes,
//! studies, sample files): each mutated file is refused with a location, or loads into a
//! model whose numbers are all finite. Never a panic, never a NaN let through.

mod common;

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use redarm::kinematics::tool_pose;
use redarm::spec::load_robot;
use redarm::spec::samples::read_samples;
use redarm::spec::scene::SceneDesc;
use redarm::study::Study;

/// Byte spans of the number literals of a YAML text (from the YAML parser) or a JSON
/// one (every number token).
fn number_spans(text: &str, json: bool) -> Vec<(usize, usize)> {
    if !json {
        return redarm::spec::yaml::number_literals(text);
    }
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || b[i] == b'-' {
            let mut j = i + 1;
            while j < b.len()
                && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'+' | b'-'))
            {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Design,
    Scene,
    Study,
    Samples,
}

/// The shipped inputs, copied into one temporary tree so that relative references
/// (design -> scene, study -> base design) resolve next to a mutated copy.
struct Tree {
    _dir: tempfile::TempDir,
    files: Vec<(Kind, PathBuf, String)>,
}

fn tree() -> &'static Tree {
    static TREE: std::sync::OnceLock<Tree> = std::sync::OnceLock::new();
    TREE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for (sub, kind) in [
            ("designs", None),
            ("obstacles", Some(Kind::Scene)),
            ("designs/samples", Some(Kind::Samples)),
        ] {
            std::fs::create_dir_all(dir.path().join(sub)).unwrap();
            for e in std::fs::read_dir(common::repo(sub)).unwrap() {
                let p = e.unwrap().path();
                if !p.is_file() {
                    continue;
                }
                let to = dir.path().join(sub).join(p.file_name().unwrap());
                std::fs::copy(&p, &to).unwrap();
                // Mesh files (a scene's STL) come along, but only text inputs mutate.
                let Ok(text) = std::fs::read_to_string(&p) else {
                    continue;
                };
                let kind = kind.unwrap_or(if text.contains("\nparameters:") {
                    Kind::Study
                } else {
                    Kind::Design
                });
                if matches!(
                    p.extension().and_then(|e| e.to_str()),
                    Some("yaml" | "json")
                ) {
                    files.push((kind, to, text));
                }
            }
        }
        // The URDF a design names.
        std::fs::create_dir_all(dir.path().join("tests/data/robots")).unwrap();
        for f in ["panda.urdf", "ur5.urdf"] {
            let _ = std::fs::copy(
                common::data(&format!("robots/{f}")),
                dir.path().join("tests/data/robots").join(f),
            );
        }
        files.sort_by(|a, b| a.1.cmp(&b.1));
        Tree { _dir: dir, files }
    })
}

fn literal(x: f64, json: bool) -> String {
    match (x.is_nan(), x.is_infinite(), json) {
        (true, _, false) => ".nan".into(),
        (_, true, false) => {
            if x > 0.0 {
                ".inf".into()
            } else {
                "-.inf".into()
            }
        }
        (true, _, true) | (_, true, true) => "1e400".into(),
        _ => format!("{x:e}"),
    }
}

/// Load a mutated file as its kind: Ok(()) when it loads with every number finite,
/// Err(message) when it is refused with a location.
fn load(kind: Kind, path: &Path) -> Result<(), String> {
    let located = |e: &dyn std::fmt::Display| {
        let m = e.to_string();
        assert!(
            m.contains(&path.display().to_string()) || m.contains(".yaml:") || m.contains(".urdf:"),
            "refused without a location: {m}"
        );
        m
    };
    match kind {
        Kind::Design => {
            let r = load_robot(path, None).map_err(|e| located(&e))?;
            let t = tool_pose(&r.chain, &r.home);
            assert!(
                t.pos.iter().chain(t.rot.iter()).all(|v| v.is_finite()),
                "tool pose {t:?}"
            );
            assert!(r.gravity.iter().all(|v| v.is_finite()) && r.characteristic_length.is_finite());
            for j in r.chain.joints() {
                assert!(
                    !j.limits.lower.is_nan() && !j.limits.upper.is_nan() && j.radius.is_finite()
                );
                assert!(j.body.mass.is_finite() && j.body.inertia.iter().all(|v| v.is_finite()));
            }
            Ok(())
        }
        Kind::Scene => {
            let s = SceneDesc::read(path).map_err(|e| located(&e))?;
            let space = match &s.obstacles {
                redarm::collision::Obstacles::Planar(_) => redarm::model::Space::Planar,
                redarm::collision::Obstacles::Spatial(_) => redarm::model::Space::Spatial,
            };
            let scene = redarm::spec::scene::scene(&[s], space).map_err(|e| located(&e))?;
            for o in scene.obstacles() {
                assert!(
                    o.margin.is_finite()
                        && !o.lower.iter().chain(o.upper.iter()).any(|v| v.is_nan())
                );
            }
            Ok(())
        }
        Kind::Study => {
            let s = Study::load(path).map_err(|e| located(&e))?;
            assert!(s.points.iter().flatten().all(|u| u.is_finite()));
            Ok(())
        }
        Kind::Samples => {
            let samples = read_samples(path, if path.ends_with("panda.json") { 7 } else { 3 })
                .map_err(|e| located(&e))?;
            assert!(samples.iter().all(|s| s.q.iter().all(|v| v.is_finite())));
            Ok(())
        }
    }
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e308),
        Just(-1e308),
        Just(0.0),
        Just(-0.0),
        Just(1e-300),
        any::<f64>(),
        -10.0..10.0f64,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn any_number_anywhere_is_refused_with_a_location_or_loads_finite(
        file in any::<prop::sample::Index>(),
        field in any::<prop::sample::Index>(),
        x in value(),
    ) {
        let t = tree();
        let (kind, path, text) = &t.files[file.index(t.files.len())];
        let json = path.extension().is_some_and(|e| e == "json");
        let spans = number_spans(text, json);
        prop_assume!(!spans.is_empty());
        let (a, b) = spans[field.index(spans.len())];
        let mutated = format!("{}{}{}", &text[..a], literal(x, json), &text[b..]);
        let copy = path.with_file_name(format!("mutated-{}", path.file_name().unwrap().to_string_lossy()));
        std::fs::write(&copy, &mutated).unwrap();
        let outcome = load(*kind, &copy);
        if !x.is_finite() {
            prop_assert!(outcome.is_err(), "{}: {} accepted at byte {a}", path.display(), literal(x, json));
        }
    }
}

#[test]
fn every_shipped_input_has_numbers_to_mutate() {
    for (_, path, text) in &tree().files {
        let json = path.extension().is_some_and(|e| e == "json");
        assert!(!number_spans(text, json).is_empty(), "{}", path.display());
    }
}

/// A URDF whose joints all turn about parallel axes through one plane (the reference's
/// planar chains) is recognised as moving in that plane, and loading it says so: its
/// workspace in space has no volume. A spatial chain, and a Panda, has no such plane.
#[test]
fn a_chain_that_moves_in_one_plane_is_noticed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in ["chain0000-planar", "chain0004-planar", "chain0008-planar"] {
        let robot = load_robot(&root.join(format!("tests/data/chains/{name}.urdf")), None).unwrap();
        let (n, _) = robot.chain.motion_plane().expect(name);
        assert!((n.z.abs() - 1.0).abs() < 1e-12, "{name}: normal {n}");
        assert!(
            robot.notes.iter().any(|s| s.contains("moves in one plane")),
            "{name}: {:?}",
            robot.notes
        );
    }
    for path in [
        "tests/data/chains/chain0001.urdf",
        "designs/panda-like-7r.yaml",
    ] {
        let robot = load_robot(&root.join(path), None).unwrap();
        assert!(robot.chain.motion_plane().is_none(), "{path}");
        assert!(
            !robot.notes.iter().any(|s| s.contains("one plane")),
            "{path}"
        );
    }
}
