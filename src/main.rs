//! The `vismatch` command; everything is in `vismatch-cli`.

fn main() -> std::process::ExitCode {
    vismatch_cli::main()
}
