//! `overturn`: the command-line tool. Each subcommand is a thin call into the library.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
