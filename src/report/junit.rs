//! JUnit XML of `redarm check` (quick-junit): one test suite per file, one test case per
//! requirement (or one for a file that does not load). A requirement whose margin is
//! within its error estimate is skipped with the message "uncertain" (a failure under
//! `--strict`).

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};

use crate::check::{CheckError, FileCheck};
use crate::fom::Verdict;

/// The report as XML text.
pub fn report(
    files: &[(String, Result<FileCheck, CheckError>)],
    strict: bool,
) -> Result<String, String> {
    let mut report = Report::new("redarm check");
    for (name, result) in files {
        let mut suite = TestSuite::new(name.as_str());
        match result {
            Err(e) => {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Error);
                status.set_message(e.to_string());
                suite.add_test_case(TestCase::new("load", status));
            }
            Ok(check) => {
                if check.outcomes.is_empty() {
                    suite.add_test_case(TestCase::new("load", TestCaseStatus::success()));
                }
                for c in &check.outcomes {
                    let (o, r) = (&c.outcome, &c.outcome.requirement);
                    let value = format!("{:.6} ± {:.6} {}", o.value, o.error, o.unit);
                    let message = format!(
                        "requirement {} {} {}: measured {value}",
                        r.label(),
                        r.bound(),
                        match o.verdict {
                            Verdict::Pass => "met",
                            Verdict::Fail => "not met",
                            Verdict::Uncertain =>
                                "uncertain (the margin is within the error estimate)",
                        }
                    );
                    let status = match (o.verdict, strict) {
                        (Verdict::Pass, _) => TestCaseStatus::success(),
                        (Verdict::Uncertain, false) => {
                            let mut s = TestCaseStatus::skipped();
                            s.set_message(message.as_str());
                            s
                        }
                        _ => {
                            let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
                            s.set_message(message.as_str());
                            s.set_description(value.as_str());
                            s
                        }
                    };
                    let mut case = TestCase::new(format!("{} {}", r.label(), r.bound()), status);
                    case.set_classname(name.as_str());
                    suite.add_test_case(case);
                }
            }
        }
        report.add_test_suite(suite);
    }
    report.to_string().map_err(|e| e.to_string())
}
