//! The `stoch-operator` binary; everything is in the library (`stoch_operator::cli`).

fn main() -> std::process::ExitCode {
    stoch_operator::cli::main()
}
