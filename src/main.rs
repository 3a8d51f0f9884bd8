fn main() -> std::process::ExitCode {
    redarm::cli::main()
}
