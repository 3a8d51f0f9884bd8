//! `redarm check FILES...`: validate design files. Every file is checked (one bad file
//! does not hide the others); each gets one line `PASS file` or a located error.
//! Exit code 2 when any file is invalid.

use std::path::PathBuf;
use std::process::ExitCode;

use super::CliError;
use crate::model::load_robot;

pub fn run(files: &[PathBuf]) -> Result<ExitCode, CliError> {
    let mut invalid = 0;
    for file in files {
        match load_robot(file, None) {
            Ok(robot) => println!(
                "PASS {}: {} ({} joints, task {}, r = {})",
                file.display(),
                robot.name,
                robot.dof(),
                robot.task.name(),
                robot.redundancy()
            ),
            Err(e) => {
                invalid += 1;
                println!("FAIL {}", file.display());
                CliError::from(e).report();
            }
        }
    }
    println!("{} passed, {} failed", files.len() - invalid, invalid);
    if invalid > 0 {
        Ok(ExitCode::from(2))
    } else {
        Ok(ExitCode::SUCCESS)
    }
}
