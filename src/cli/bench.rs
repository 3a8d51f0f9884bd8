pub fn run(_: &std::path::Path, _: Option<&str>, _: bool, _: f64) -> Result<std::process::ExitCode, super::CliError> { Ok(std::process::ExitCode::SUCCESS) }
