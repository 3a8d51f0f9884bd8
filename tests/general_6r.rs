//! Inverse kinematics of general six-revolute chains (no spherical wrist or shoulder, no
//! three parallel axes): the algebraic elimination against exhaustive multi-start, on
//! random chains and on ten real arms built from their published DH tables
//! (`tests/data/general-6r`). The full 20000-start sweep is
//! `cargo run --release --example general_6r_check`; here a budget that fits CI.

mod common;
#[path = "common/general6r.rs"]
mod general6r;

use general6r::{REAL_ARMS, Tally, compare, random_chain};
use redarm::spec::load_robot;

fn assert_clean(what: &str, t: &Tally) {
    eprintln!("{what}: {t:?}");
    assert_eq!(
        t.missed, 0,
        "{what}: the multi-start found a posture the solver lacks"
    );
    assert_eq!(t.lost, 0, "{what}: the generating configuration is missing");
    assert_eq!(t.degenerate, 0, "{what}: no cut was well conditioned");
    assert_eq!(t.odd_or_many, 0, "{what}: an odd count, or more than 16");
}

/// 200 random chains, one pose each, against 2000 random starts.
#[test]
fn random_general_chains_miss_nothing_a_multistart_finds() {
    let dir = tempfile::tempdir().unwrap();
    let mut total = Tally::default();
    for seed in 0..200 {
        total.add(&compare(&random_chain(seed, 6, dir.path()), 1, 2000, seed));
    }
    assert_clean("random chains", &total);
    // Some pose of some chain has more than 8 postures (beyond any Pieper arm).
    assert!(total.counts[10..].iter().sum::<usize>() > 0, "{total:?}");
}

/// The ten real arms: 100 poses each for the counts and the generating configuration,
/// 10 of them against 2000 random starts.
#[test]
fn real_non_pieper_arms_get_every_posture() {
    for name in REAL_ARMS {
        let robot = load_robot(&common::data(&format!("general-6r/{name}.urdf")), None).unwrap();
        let mut t = compare(&robot, 90, 0, 1);
        t.add(&compare(&robot, 10, 2000, 2));
        assert_eq!(t.poses, 100);
        assert_clean(name, &t);
    }
}
