pub fn run(_: &[std::path::PathBuf], _: Option<&std::path::Path>) -> Result<std::process::ExitCode, super::CliError> { Ok(std::process::ExitCode::SUCCESS) }
