//! The `pipov` binary: parse the command line, run, map the outcome to POV-Ray's exit codes.

fn main() {
    let args = std::env::args_os().collect();
    #[cfg(feature = "mpi")]
    if pipov::run::mpi::launched() {
        std::process::exit(pipov::cli::main_mpi(args));
    }
    let code = pipov::cli::main_with_args(args);
    std::process::exit(code);
}
