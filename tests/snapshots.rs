//! Snapshots (insta) of what a user reads: `--help` of the commands and the text tables of
//! `check`. A change to them shows up as a diff in review (`cargo insta review`, or
//! `INSTA_UPDATE=always cargo test --test snapshots` to accept).

mod common;

use common::{redarm_cmd, repo};

fn stdout(args: &[&str]) -> String {
    let out = redarm_cmd()
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn help_texts() {
    insta::assert_snapshot!("help", stdout(&["--help"]));
    for cmd in ["kin", "eval", "study", "check", "track", "plan", "torque"] {
        insta::assert_snapshot!(format!("help-{cmd}"), stdout(&[cmd, "--help"]));
    }
}

/// Every `--help` entry has a description.
#[test]
fn every_help_entry_is_described() {
    for cmd in [
        "kin",
        "dyn",
        "bench",
        "ik",
        "eval",
        "selfmotion",
        "track",
        "plan",
        "torque",
        "study",
        "report",
        "compare",
        "merge",
        "check",
        "schema",
    ] {
        let text = stdout(&[cmd, "--help"]);
        let mut in_list = false;
        for line in text.lines() {
            if line.ends_with(':') && !line.starts_with(' ') {
                in_list = line == "Arguments:" || line == "Options:";
                continue;
            }
            if in_list && line.starts_with("  ") && !line.starts_with("          ") {
                let entry = line.trim();
                // `-x, --flag <V>  Description`: the description follows two spaces.
                assert!(entry.contains("  "), "{cmd}: `{entry}` has no description");
            }
        }
    }
}

#[test]
fn check_tables() {
    let text = stdout(&[
        "check",
        "designs/planar-3r.yaml",
        "designs/planar-2r-long.yaml",
    ]);
    insta::assert_snapshot!(
        "check-planar",
        text.replace(env!("CARGO_MANIFEST_DIR"), ".")
    );
}
