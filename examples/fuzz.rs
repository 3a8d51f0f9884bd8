//! A stable mutation fuzzer of every input format, run through the release binary (the
//! way a user meets it): designs, scenes, paths, studies, URDFs and sample files, seeded
//! from the shipped files. Each mutant is run by the command that reads that format, and
//! must end in exit 0, 1 or 2 with no panic, no abort and no null, NaN or infinity on
//! stdout. Findings are written to `fuzz/findings/` (input and command).
//!
//!     cargo build --release && cargo run --release --example fuzz -- [SECONDS_PER_TARGET] [TARGET...]
//!
//! `fuzz/run` does both. Deterministic for a given seed (`FUZZ_SEED`, default 1);
//! `FUZZ_BIN` runs another binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use redarm::model::joint_space::rng;

/// One input format and the command that reads it (`{}` is the mutant's path).
struct Target {
    name: &'static str,
    ext: &'static str,
    seeds: Vec<PathBuf>,
    command: fn(&Path) -> Vec<String>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|e| e == ext));
    v.sort();
    v
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn targets() -> Vec<Target> {
    let designs: Vec<PathBuf> = files("designs", "yaml")
        .into_iter()
        .filter(|p| !s(p).contains("study-"))
        .collect();
    let studies: Vec<PathBuf> = files("designs", "yaml")
        .into_iter()
        .filter(|p| s(p).contains("study-"))
        .collect();
    let mut urdfs = files("tests/data/robots", "urdf");
    urdfs.extend(files("tests/data/chains", "urdf"));
    let samples = vec![root().join("designs/samples/planar-3r.json")];
    vec![
        Target {
            name: "design",
            ext: "yaml",
            seeds: designs,
            command: |p| vec!["check".into(), s(p)],
        },
        Target {
            name: "scene",
            ext: "yaml",
            seeds: files("obstacles", "yaml"),
            command: |p| {
                let text = std::fs::read_to_string(p).unwrap_or_default();
                let design = if text.contains("spatial") {
                    "designs/spatial-4r.yaml"
                } else {
                    "designs/planar-3r.yaml"
                };
                vec![
                    "eval".into(),
                    s(&root().join(design)),
                    "--obstacles".into(),
                    s(p),
                    "--resolution".into(),
                    "6".into(),
                    "--json".into(),
                ]
            },
        },
        Target {
            name: "path",
            ext: "yaml",
            seeds: files("designs/paths", "yaml"),
            command: |p| {
                let text = std::fs::read_to_string(p).unwrap_or_default();
                let design = if text.contains("panda") || text.contains("pose") {
                    "designs/panda-like-7r.yaml"
                } else {
                    "designs/planar-3r.yaml"
                };
                vec![
                    "track".into(),
                    s(&root().join(design)),
                    "--path".into(),
                    s(p),
                    "--method".into(),
                    "pinv".into(),
                    "--json".into(),
                ]
            },
        },
        Target {
            name: "study",
            ext: "yaml",
            seeds: studies,
            command: |p| vec!["check".into(), s(p)],
        },
        Target {
            name: "urdf",
            ext: "urdf",
            seeds: urdfs,
            command: |p| vec!["check".into(), s(p)],
        },
        Target {
            name: "mesh",
            ext: "stl",
            seeds: vec![
                root().join("obstacles/shelf.stl"),
                root().join("tests/data/meshes/tetra-ascii.stl"),
            ],
            command: |p| {
                // A scene beside the mutant that names it, measured at two postures.
                let scene = p.with_extension("yaml");
                let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
                let text = format!(
                    "name: m\nspatial:\n  - {{ name: m, shape: {{ type: mesh, file: \"{}\" }} }}\n",
                    name.unwrap_or_default()
                );
                let _ = std::fs::write(&scene, text);
                vec![
                    "clearance".into(),
                    s(&root().join("designs/spatial-4r.yaml")),
                    "--obstacles".into(),
                    s(&scene),
                    "--at".into(),
                    s(&root().join("tests/data/meshes/spatial-4r-samples.json")),
                    "--json".into(),
                ]
            },
        },
        Target {
            name: "samples",
            ext: "json",
            seeds: samples,
            command: |p| {
                vec![
                    "dyn".into(),
                    s(&root().join("designs/planar-3r.yaml")),
                    "--at".into(),
                    s(p),
                ]
            },
        },
    ]
}

/// Tokens worth splicing in: extreme and degenerate numbers, YAML and XML specials.
const TOKENS: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-320",
    "1e400",
    ".nan",
    ".inf",
    "-.inf",
    "NaN",
    "9223372036854775807",
    "18446744073709551616",
    "-1",
    "4294967296",
    "1e-12",
    "1e12",
    "null",
    "~",
    "[]",
    "{}",
    "&a",
    "*a",
    "<<: *a",
    "!!str",
    "\"\"",
    "'",
    "\t",
    "\u{feff}",
    "<a>",
    "</a>",
    "&amp;",
    "<!--",
    "]]>",
    "<!DOCTYPE r [<!ENTITY e \"x\">]>",
    "&e;",
];

fn mutate(rng: &mut ChaCha8Rng, text: &[u8]) -> Vec<u8> {
    let mut t = text.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        if t.is_empty() {
            t.extend_from_slice(b"x");
        }
        let at = rng.random_range(0..t.len());
        match rng.random_range(0..8) {
            0 => t[at] = rng.random(),
            1 => {
                t.remove(at);
            }
            2 => {
                let tok = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                t.splice(at..at, tok.iter().copied());
            }
            3 => {
                // Replace a number literal by a token.
                let start = (0..=at)
                    .rev()
                    .find(|&i| !t[i].is_ascii_digit() && t[i] != b'.')
                    .map_or(0, |i| i + 1);
                let end = (at..t.len())
                    .find(|&i| !t[i].is_ascii_digit() && t[i] != b'.')
                    .unwrap_or(t.len());
                if start < end {
                    let tok = TOKENS[rng.random_range(0..16)].as_bytes();
                    t.splice(start..end, tok.iter().copied());
                }
            }
            4 => {
                // Duplicate a line.
                let (ls, le) = line_span(&t, at);
                let line = t[ls..le].to_vec();
                t.splice(le..le, line);
            }
            5 => {
                // Delete a line.
                let (ls, le) = line_span(&t, at);
                t.drain(ls..le);
            }
            6 => {
                // A long run of one byte.
                let n = rng.random_range(1..70_000);
                let b = *b"a0 [{<-".get(rng.random_range(0..7)).unwrap();
                t.splice(at..at, std::iter::repeat_n(b, n));
            }
            _ => {
                // Change a digit.
                if let Some(i) = (at..t.len()).find(|&i| t[i].is_ascii_digit()) {
                    t[i] = b'0' + rng.random_range(0..10);
                }
            }
        }
    }
    t
}

/// Exit 0, 1 or 2, no panic, and no null/NaN/inf where a number goes on stdout.
fn verdict(status: Option<i32>, stdout: &str, stderr: &str) -> Option<String> {
    match status {
        Some(0..=2) => {}
        Some(c) => return Some(format!("exit {c}")),
        None => return Some("killed by a signal (abort or overflow)".into()),
    }
    if stderr.contains("panicked") {
        return Some("panic".into());
    }
    // JSON output (one document or one per line): no null where a number goes (only
    // `unstable_at` is documented as "time or null"). Other output: no NaN or inf token.
    let docs: Vec<serde_json::Value> = match serde_json::from_str(stdout) {
        Ok(v) => vec![v],
        Err(_) => stdout
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect(),
    };
    if !docs.is_empty() {
        fn nulls(v: &serde_json::Value, key: &str) -> bool {
            match v {
                serde_json::Value::Null => key != "unstable_at",
                serde_json::Value::Array(a) => a.iter().any(|x| nulls(x, key)),
                serde_json::Value::Object(o) => o.iter().any(|(k, x)| nulls(x, k)),
                _ => false,
            }
        }
        if docs.iter().any(|d| nulls(d, "")) {
            return Some("null on stdout".into());
        }
        return None;
    }
    // A NaN or inf standing where a number stands (names echo the input and may hold any
    // text, so only a token between separators counts).
    let bytes = stdout.as_bytes();
    let opens = |c: u8| matches!(c, b' ' | b'\t' | b'\n' | b'[' | b'(' | b',' | b'=' | b'+');
    let closes = |c: u8| matches!(c, b' ' | b'\t' | b'\n' | b']' | b')' | b',');
    for bad in ["NaN", "nan", "inf"] {
        for (i, _) in stdout.match_indices(bad) {
            let before = i.checked_sub(1).map(|j| bytes[j]);
            let after = bytes.get(i + bad.len()).copied();
            let signed = before == Some(b'-') && (i < 2 || opens(bytes[i - 2]));
            if (before.is_none_or(opens) || signed) && after.is_none_or(closes) {
                return Some(format!("`{bad}` on stdout"));
            }
        }
    }
    None
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(60.0);
    let only: Vec<&String> = args.iter().skip(1).collect();
    let bin = std::env::var_os("FUZZ_BIN")
        .map_or_else(|| root().join("target/release/redarm"), PathBuf::from);
    if !bin.exists() {
        eprintln!("build the release binary first: cargo build --release");
        std::process::exit(2);
    }
    let seed: u64 = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let work = std::env::temp_dir().join(format!("redarm-fuzz-{}", std::process::id()));
    // Mutants sit in a copy of the tree so that relative references still resolve.
    for dir in ["designs", "designs/paths", "designs/samples", "obstacles"] {
        std::fs::create_dir_all(work.join(dir)).unwrap();
        for f in std::fs::read_dir(root().join(dir)).unwrap().flatten() {
            if f.path().is_file() {
                std::fs::copy(f.path(), work.join(dir).join(f.file_name())).unwrap();
            }
        }
    }
    let findings = root().join("fuzz/findings");
    println!("target    execs   s      execs/s  findings  slow (over 20 s, not a failure)");
    let mut total_findings = 0;
    for t in targets() {
        if !only.is_empty() && !only.iter().any(|o| *o == t.name) {
            continue;
        }
        let mut rng = rng(seed ^ (t.name.len() as u64).wrapping_mul(0x9E37_79B9));
        let seeds: Vec<(PathBuf, Vec<u8>)> = t
            .seeds
            .iter()
            .map(|p| (p.clone(), std::fs::read(p).unwrap()))
            .collect();
        if seeds.is_empty() {
            continue;
        }
        let (start, mut execs, mut found, mut slow) = (Instant::now(), 0u64, 0u64, 0u64);
        while start.elapsed().as_secs_f64() < seconds {
            let (origin, text) = &seeds[rng.random_range(0..seeds.len())];
            let mutant = mutate(&mut rng, text);
            // Beside its origin's copy, so that `../obstacles/...` still resolves.
            let rel = origin.strip_prefix(root()).unwrap_or(origin);
            let dir = work.join(rel.parent().unwrap_or(Path::new("")));
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join(format!("mutant-{}.{}", t.name, t.ext));
            std::fs::write(&file, &mutant).unwrap();
            let cmd = (t.command)(&file);
            // Output to files: a pipe that nobody reads would block a talkative child.
            let (out_path, err_path) = (work.join("stdout"), work.join("stderr"));
            let mut child = Command::new(&bin)
                .args(&cmd)
                .current_dir(&work)
                .stdout(std::fs::File::create(&out_path).unwrap())
                .stderr(std::fs::File::create(&err_path).unwrap())
                .stdin(Stdio::null())
                .spawn()
                .unwrap();
            let deadline = Instant::now() + Duration::from_secs(20);
            let status = loop {
                if let Some(s) = child.try_wait().unwrap() {
                    break Some(s);
                }
                if Instant::now() > deadline {
                    let _ = child.kill();
                    let _ = child.wait();
                    break None;
                }
                std::thread::sleep(Duration::from_millis(1));
            };
            let stdout =
                String::from_utf8_lossy(&std::fs::read(&out_path).unwrap_or_default()).into_owned();
            let stderr =
                String::from_utf8_lossy(&std::fs::read(&err_path).unwrap_or_default()).into_owned();
            execs += 1;
            let problem = match status {
                // A mutant can ask for legitimately long work (a finer grid): counted apart.
                None => {
                    slow += 1;
                    continue;
                }
                Some(s) => verdict(s.code(), &stdout, &stderr),
            };
            if let Some(p) = problem {
                found += 1;
                std::fs::create_dir_all(&findings).unwrap();
                let name = format!("{}-{seed}-{execs}.{}", t.name, t.ext);
                std::fs::write(findings.join(&name), &mutant).unwrap();
                std::fs::write(
                    findings.join(format!("{name}.txt")),
                    format!("{p}\nredarm {}\n", cmd.join(" ")),
                )
                .unwrap();
                eprintln!("finding: {} ({p}): fuzz/findings/{name}", t.name);
            }
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{:<8} {:>7} {:>5.0} {:>10.1} {:>9} {:>5}",
            t.name,
            execs,
            secs,
            execs as f64 / secs,
            found,
            slow
        );
        total_findings += found;
    }
    let _ = std::fs::remove_dir_all(&work);
    std::process::exit(if total_findings > 0 { 1 } else { 0 });
}

/// The byte range of the line of `t` holding offset `at`, its newline included.
fn line_span(t: &[u8], at: usize) -> (usize, usize) {
    let start = t[..at]
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let end = t[at..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(t.len(), |i| at + i + 1);
    (start, end)
}
