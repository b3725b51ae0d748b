//! `mammoth`: the command line of the MAMMOTH digital twin.

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // clap itself exits with status 2 on a bad flag or value, naming it.
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Kin(args) => cli::kin::run(&args),
        cli::Command::Urdf(args) => cli::urdf(&args),
        cli::Command::Serve(args) => cli::serve::run(&args),
        cli::Command::Run(args) => cli::run::run_command(&args),
        cli::Command::Scenarios(args) => cli::scenarios::run(&args),
        cli::Command::Plan(args) => cli::plan::run(&args),
        cli::Command::Bench(args) => cli::planner_bench::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
