//! SARIF 2.1.0 of `redarm check` (serde-sarif), for code-scanning views: each failed or
//! uncertain requirement, and each file that does not load, is a result located at the
//! file, line and column where it is written, so that the design file itself is
//! annotated. Rules: `redarm/requirement-failed` (error), `redarm/requirement-uncertain`
//! (warning; error under `--strict`), `redarm/invalid-file` (error).

use serde_sarif::sarif::{
    ArtifactLocation, Location as SarifLocation, Message, PhysicalLocation, Region, Result,
    ResultLevel, Run, SCHEMA_URL, Sarif, Tool, ToolComponent, Version,
};

use crate::check::{CheckError, FileCheck};
use crate::fom::Verdict;
use crate::spec::Location;

fn located(
    file: &str,
    loc: Option<&Location>,
    rule: &str,
    level: ResultLevel,
    text: String,
) -> Result {
    let mut region = Region::builder().build();
    if let Some(l) = loc.filter(|l| l.line > 0) {
        region = Region::builder()
            .start_line(l.line as i64)
            .start_column(l.column.max(1) as i64)
            .build();
    }
    let uri = loc.map_or_else(|| file.to_string(), |l| l.file.display().to_string());
    let physical = PhysicalLocation::builder()
        .artifact_location(ArtifactLocation::builder().uri(uri).build())
        .region(region)
        .build();
    Result::builder()
        .rule_id(rule)
        .level(level)
        .message(Message::builder().text(text).build())
        .locations(vec![
            SarifLocation::builder().physical_location(physical).build(),
        ])
        .build()
}

/// The SARIF log as JSON text.
pub fn report(
    files: &[(String, std::result::Result<FileCheck, CheckError>)],
    strict: bool,
) -> String {
    let mut results = Vec::new();
    for (name, outcome) in files {
        match outcome {
            Err(e) => results.push(located(
                name,
                e.location(),
                "redarm/invalid-file",
                ResultLevel::Error,
                e.message(),
            )),
            Ok(check) => {
                for c in &check.outcomes {
                    let (o, r) = (&c.outcome, &c.outcome.requirement);
                    let measured = format!("measured {:.6} ± {:.6} {}", o.value, o.error, o.unit);
                    let (rule, level, what) = match o.verdict {
                        Verdict::Pass => continue,
                        Verdict::Fail => {
                            ("redarm/requirement-failed", ResultLevel::Error, "not met")
                        }
                        Verdict::Uncertain => (
                            "redarm/requirement-uncertain",
                            if strict {
                                ResultLevel::Error
                            } else {
                                ResultLevel::Warning
                            },
                            "uncertain: the margin is within the error estimate",
                        ),
                    };
                    results.push(located(
                        name,
                        Some(&c.location),
                        rule,
                        level,
                        format!("requirement {} {} {what}: {measured}", r.label(), r.bound()),
                    ));
                }
            }
        }
    }
    let tool = Tool::builder()
        .driver(
            ToolComponent::builder()
                .name("redarm")
                .version(env!("CARGO_PKG_VERSION"))
                .build(),
        )
        .build();
    let run = Run::builder().tool(tool).results(results).build();
    let log = Sarif::builder()
        .version(Version::V2_1_0.to_string())
        .schema(SCHEMA_URL)
        .runs(vec![run])
        .build();
    let mut text = serde_json::to_string_pretty(&log).expect("SARIF serialises");
    text.push('\n');
    text
}
