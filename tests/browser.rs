//! The pages in a real browser (headless Chromium): the HTML study report (one
//! self-contained file, every plot inline, nothing from the network, no console errors,
//! the ranking and the Pareto front sort, it fits a laptop screen), the 3D page of a
//! spatial evaluation and of a spatial study's report and a motion page (WebGL on the software renderer: not blank,
//! turning, toggling, slicing, the time slider moving the arm and the plots' markers).
//! Screenshots are kept in `target/` (`report-`, `view3d-`, `study3d-` and
//! `motion-screenshot.png`).

mod common;

use std::process::Command;

use common::{redarm_cmd, repo};

fn chromium(args: &[&str]) -> std::process::Output {
    Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .args(args)
        .output()
        .expect("chromium runs")
}

#[test]
#[ignore = "needs headless Chromium (Debian `chromium`): .ci/run installs it and runs this with --include-ignored"]
fn html_report_renders_sorts_and_is_self_contained() {
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("report.html");
    let out = redarm_cmd()
        .args([
            "report",
            repo("reports/study-planar-wall").to_str().unwrap(),
            "--out",
        ])
        .arg(&html)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(!text.contains("<img"), "every plot inline");
    assert!(
        !text.contains("src=\"http") && !text.contains("href=\"http"),
        "nothing from the network"
    );
    let plots = text.matches("<svg").count();
    assert!(plots >= 10, "{plots} plots");

    let url = format!("file://{}", html.display());
    let shot = repo("target/report-screenshot.png");
    let _ = std::fs::remove_file(&shot);
    let r = chromium(&[
        &format!("--screenshot={}", shot.display()),
        "--window-size=1366,900",
        &url,
    ]);
    let log = String::from_utf8_lossy(&r.stderr);
    assert!(
        shot.metadata().is_ok_and(|m| m.len() > 10_000),
        "a screenshot: {log}"
    );
    assert!(
        !log.contains("Uncaught") && !log.contains("CONSOLE"),
        "console errors: {log}"
    );

    // Sorting (column 2 is l1, ascending) and the page width, read back from the DOM
    // after the scripts ran.
    let r = chromium(&[
        "--dump-dom",
        "--window-size=1366,900",
        &format!("{url}#sort=2-asc"),
    ]);
    let dom = String::from_utf8_lossy(&r.stdout);
    let l1: Vec<f64> = dom
        .split("<tr>")
        .skip(1)
        .filter_map(|row| {
            row.split("data-v=\"")
                .nth(3)?
                .split('"')
                .next()?
                .parse()
                .ok()
        })
        .take(85)
        .collect();
    assert!(l1.len() >= 20, "{} rows read", l1.len());
    assert!(
        l1.windows(2).all(|w| w[0] <= w[1]),
        "sorted by l1: {:?}",
        &l1[..10]
    );
    assert!(
        dom.contains("data-dir=\"asc\""),
        "the header shows the order"
    );
    assert!(
        text.contains("max-width:1320px") && text.contains("overflow-x:auto"),
        "wide tables scroll inside the page"
    );

    // The Pareto front sorts like the ranking: by l1 (column 2), descending.
    let r = chromium(&[
        "--dump-dom",
        "--window-size=1366,900",
        &format!("{url}#frontsort=2-desc"),
    ]);
    let dom = String::from_utf8_lossy(&r.stdout);
    let front = &dom[dom.find("id=\"front0\"").expect("a sortable Pareto table")..];
    let front = &front[..front.find("</table>").unwrap()];
    let l1: Vec<f64> = front
        .split("<tr>")
        .skip(2)
        .filter_map(|row| {
            row.split("data-v=\"")
                .nth(3)?
                .split('"')
                .next()?
                .parse()
                .ok()
        })
        .collect();
    assert!(l1.len() >= 2, "{} front rows read", l1.len());
    assert!(
        l1.windows(2).all(|w| w[0] >= w[1]),
        "the front sorted by l1, descending: {l1:?}"
    );
}

/// The 3D page of a spatial evaluation (`eval --html`) in headless Chromium, WebGL on its
/// software renderer: one self-contained file, no network request (every host name
/// resolves nowhere, and nothing fails), no console errors, and the page's self-test
/// (`#selftest`) sees a picture that is not blank and changes when the view is dragged,
/// when a set is toggled, when the slice plane is switched on and when the sets are
/// coloured by sigma_min. The screenshot is kept
/// as `target/view3d-screenshot.png`.
#[test]
#[ignore = "needs headless Chromium (Debian `chromium`): .ci/run installs it and runs this with --include-ignored"]
fn the_3d_page_renders_turns_toggles_and_slices_offline() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("arm.yaml"), common::SPATIAL_3R).unwrap();
    std::fs::write(dir.path().join("block.yaml"), common::BLOCK).unwrap();
    let html = dir.path().join("view.html");
    let out = redarm_cmd()
        .current_dir(dir.path())
        .args([
            "eval",
            "arm.yaml",
            "--obstacles",
            "block.yaml",
            "--resolution",
            "9",
        ])
        .args(["--tolerance", "none", "--html"])
        .arg(&html)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let size = std::fs::metadata(&html).unwrap().len();
    assert!(size < 2 << 20, "the page is {size} bytes");

    view_works(&html);
    screenshot(&html, "target/view3d-screenshot.png");
}

/// The HTML report of a spatial study (two link radii of the spatial 3R by the block)
/// holds the best design's 3D view inline, and it works there as on its own page: offline,
/// no console errors, a picture that is not blank and changes when dragged, when W_free
/// is toggled, when sliced and when coloured (the report's `#selftest` drives the view in
/// its frame). The screenshot is kept as `target/study3d-screenshot.png`.
#[test]
#[ignore = "needs headless Chromium (Debian `chromium`): .ci/run installs it and runs this with --include-ignored"]
fn the_spatial_study_report_shows_its_best_design_in_3d() {
    let dir = tempfile::tempdir().unwrap();
    common::write_radii_study(dir.path());
    let out = redarm_cmd()
        .current_dir(dir.path())
        .args(["study", "radii.yaml", "--out", "run", "--report"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = dir.path().join("run/report.html");
    let text = std::fs::read_to_string(&html).unwrap();
    assert_eq!(text.matches("<iframe srcdoc=").count(), 1, "one 3D view");
    assert!(!text.contains("<img"), "every plot inline");
    view_works(&html);
    screenshot(&html, "target/study3d-screenshot.png");
}

/// The 3D view in `html` (a page of its own or inside a report), driven by its
/// self-test: no console errors, a picture that is not blank, and one that changes when
/// dragged, when W_free is toggled, when sliced and when coloured.
fn view_works(html: &std::path::Path) {
    let (v, console) = selftest(html);
    let first = &v["first"];
    assert!(
        first["nonWhite"].as_f64().unwrap() > 0.02 && first["std"].as_f64().unwrap() > 5.0,
        "a blank picture: {v}"
    );
    for what in [
        "dragChanges",
        "toggleChanges",
        "sliceChanges",
        "colourChanges",
    ] {
        assert_eq!(v[what], true, "{what}: {v}");
    }
    assert_eq!(v["toggled"], "W_free");
    assert!(
        console.is_empty(),
        "console errors or requests: {console:?}"
    );
}

/// Chromium with WebGL on SwiftShader, every host name resolving nowhere.
const WEBGL: [&str; 5] = [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--window-size=1200,800",
    "--virtual-time-budget=20000",
];

/// The page's self-test (`#selftest`) as JSON (after checking that the page names
/// nothing to load), and the console lines and failed
/// requests Chromium logged (but the driver's notes that readPixels stalled, which the
/// self-test's pixel statistics cause).
fn selftest(html: &std::path::Path) -> (serde_json::Value, Vec<String>) {
    let text = std::fs::read_to_string(html).unwrap();
    assert!(
        !text.contains("src=\"") && text.split("href=\"").skip(1).all(|l| l.starts_with('#')),
        "nothing loaded from elsewhere (links only within the page)"
    );
    let url = format!("file://{}#selftest", html.display());
    let r = chromium(&[&WEBGL[..], &["--dump-dom", &url]].concat());
    let dom = String::from_utf8_lossy(&r.stdout);
    let log = String::from_utf8_lossy(&r.stderr);
    let start = dom
        .find("<pre id=\"selftest\"")
        .unwrap_or_else(|| panic!("no self-test: {log}"));
    let body = &dom[start..];
    let body = &body[body.find('>').unwrap() + 1..];
    let json = body[..body.find("</pre>").unwrap()].replace("&quot;", "\"");
    let console = log
        .lines()
        .filter(|l| {
            l.contains("CONSOLE") || l.contains("Uncaught") || l.contains("ERR_NAME_NOT_RESOLVED")
        })
        .filter(|l| !l.contains("GPU stall due to ReadPixels"))
        .map(str::to_string)
        .collect();
    (serde_json::from_str(&json).unwrap(), console)
}

/// A screenshot of the page (as it opens) kept at `to` in the repository.
fn screenshot(html: &std::path::Path, to: &str) {
    let shot = repo(to);
    let _ = std::fs::remove_file(&shot);
    let file_url = format!("file://{}", html.display());
    chromium(
        &[
            &WEBGL[..],
            &[&format!("--screenshot={}", shot.display()), &file_url],
        ]
        .concat(),
    );
    assert!(
        shot.metadata().is_ok_and(|m| m.len() > 10_000),
        "a screenshot"
    );
}

/// A motion page (`track --html`: the Panda URDF along the shelf path, among the shelf's
/// boards) in headless Chromium: offline and without console errors, a picture that is
/// not blank and changes when dragged and when an obstacle is hidden, and the time
/// slider, moved to the end, moves the arm and the marker on every plot. The screenshot
/// is kept as `target/motion-screenshot.png`.
#[test]
#[ignore = "needs headless Chromium (Debian `chromium`): .ci/run installs it and runs this with --include-ignored"]
fn the_motion_page_plays_offline() {
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("motion.html");
    let out = redarm_cmd()
        .current_dir(repo(""))
        .args([
            "track",
            "designs/panda-urdf.yaml",
            "--path",
            "designs/paths/panda-shelf.yaml",
        ])
        .args([
            "--method",
            "dls",
            "--obstacles",
            "obstacles/shelf.yaml",
            "--html",
        ])
        .arg(&html)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (v, console) = selftest(&html);
    let first = &v["first"];
    assert!(
        first["nonWhite"].as_f64().unwrap() > 0.02 && first["std"].as_f64().unwrap() > 5.0,
        "a blank picture: {v}"
    );
    assert_eq!(v["dragChanges"], true, "{v}");
    assert_eq!(v["toggleChanges"], true, "{v}");
    let m = &v["motion"];
    // 927 samples, shown at 400 instants; the plots: joint positions, sigma_min, the
    // clearance and the tracking error.
    assert_eq!(m["frames"], 400, "{v}");
    assert_eq!(m["plots"], 4, "{v}");
    assert_eq!(m["sliderChanges"], true, "the slider moves the arm: {v}");
    assert_eq!(
        m["plotsChange"], true,
        "the slider moves every plot's marker: {v}"
    );
    assert_eq!(m["time"], "t = 4.000 s (400 of 400)", "{v}");
    assert!(
        console.is_empty(),
        "console errors or requests: {console:?}"
    );
    screenshot(&html, "target/motion-screenshot.png");
}
