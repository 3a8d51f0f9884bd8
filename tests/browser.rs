//! The HTML report in a real browser (headless Chromium): one self-contained file (every
//! plot inline, nothing from the network), no console errors, the ranking sorts, and it
//! fits a laptop screen. The screenshot is kept as `target/report-screenshot.png`.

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
}
