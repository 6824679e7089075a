//! The `pipov` binary: parse the command line, run, map the outcome to POV-Ray's exit codes.

fn main() {
    let code = pipov::cli::main_with_args(std::env::args_os().collect());
    std::process::exit(code);
}
