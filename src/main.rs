//! The `hopper-fit` command line; all logic lives in the library's `cli` module.

fn main() -> std::process::ExitCode {
    hopper_fit::cli::main()
}
