//! The general 6R solver against a 20000-start multi-start, at full scale: 200 random
//! chains (one pose each) and 100 random poses of each of the ten real arms in
//! `tests/data/general-6r`. Too long for a test (a few minutes on two cores):
//!
//!     cargo run --release --example general_6r_check [STARTS]
//!
//! Prints one line per set; exits non-zero when the algebraic solver missed a posture
//! the multi-start found, lost the generating configuration, or reported an odd count
//! or more than 16.

#[path = "../tests/common/general6r.rs"]
mod general6r;

use general6r::{REAL_ARMS, Tally, compare, random_chain};
use rayon::prelude::*;
use redarm::spec::load_robot;

fn main() {
    let starts: usize = std::env::args()
        .nth(1)
        .map_or(20_000, |s| s.parse().expect("STARTS is a number"));
    let dir = std::env::temp_dir().join(format!("redarm-general-6r-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let t0 = std::time::Instant::now();
    let chains: Vec<Tally> = (0..200u64)
        .into_par_iter()
        .map(|seed| compare(&random_chain(seed, 6, &dir), 1, starts, seed))
        .collect();
    let mut total = Tally::default();
    let mut random = Tally::default();
    chains.iter().for_each(|t| random.add(t));
    report(
        "200 random chains",
        &random,
        starts,
        t0.elapsed().as_secs_f64(),
    );
    total.add(&random);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/general-6r");
    for name in REAL_ARMS {
        let t1 = std::time::Instant::now();
        let robot = load_robot(&root.join(format!("{name}.urdf")), None).unwrap();
        let parts: Vec<Tally> = (0..10u64)
            .into_par_iter()
            .map(|k| compare(&robot, 10, starts, 100 + k))
            .collect();
        let mut t = Tally::default();
        parts.iter().for_each(|p| t.add(p));
        report(name, &t, starts, t1.elapsed().as_secs_f64());
        total.add(&t);
    }
    std::fs::remove_dir_all(&dir).ok();
    let bad = total.missed + total.lost + total.odd_or_many;
    println!(
        "total: {} poses, missed {}, lost {}, degenerate {}, odd or > 16 {} ({:.0} s)",
        total.poses,
        total.missed,
        total.lost,
        total.degenerate,
        total.odd_or_many,
        t0.elapsed().as_secs_f64()
    );
    std::process::exit(i32::from(bad > 0));
}

fn report(name: &str, t: &Tally, starts: usize, secs: f64) {
    let hist: Vec<String> = t
        .counts
        .iter()
        .enumerate()
        .filter(|(_, n)| **n > 0)
        .map(|(k, n)| format!("{k}:{n}"))
        .collect();
    println!(
        "{name}: {} poses, {} postures within limits ({} found by the algebraic solver only, none \
         by {starts} starts only: {}), lost {}, degenerate {}, odd or > 16 {}, counts over the \
         torus {{{}}} ({secs:.0} s)",
        t.poses,
        t.postures,
        t.algebraic_only,
        t.missed == 0,
        t.lost,
        t.degenerate,
        t.odd_or_many,
        hist.join(" ")
    );
}
