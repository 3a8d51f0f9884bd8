//! JUnit XML of `redarm check` (quick-junit): one test suite per design file, one test
//! case per requirement (or one for a file that does not load).

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};

/// What happened to one design file.
pub enum FileResult {
    /// The file is invalid: the located message.
    Invalid(String),
    /// (requirement label and bound, value line, passed, failure message).
    Checked(Vec<(String, String, bool, String)>),
}

/// The report as XML text.
pub fn report(files: &[(String, FileResult)]) -> Result<String, String> {
    let mut report = Report::new("redarm check");
    for (name, result) in files {
        let mut suite = TestSuite::new(name.as_str());
        match result {
            FileResult::Invalid(message) => {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Error);
                status.set_message(message.as_str());
                suite.add_test_case(TestCase::new("load", status));
            }
            FileResult::Checked(items) => {
                if items.is_empty() {
                    suite.add_test_case(TestCase::new("load", TestCaseStatus::success()));
                }
                for (label, value, pass, message) in items {
                    let status = if *pass {
                        TestCaseStatus::success()
                    } else {
                        let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
                        s.set_message(message.as_str());
                        s.set_description(value.as_str());
                        s
                    };
                    let mut case = TestCase::new(label.as_str(), status);
                    case.set_classname(name.as_str());
                    suite.add_test_case(case);
                }
            }
        }
        report.add_test_suite(suite);
    }
    report.to_string().map_err(|e| e.to_string())
}
