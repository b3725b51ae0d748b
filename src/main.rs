//! `mammoth`: the command line of the MAMMOTH digital twin.

mod cli;
mod report;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // clap itself exits with status 2 on a bad flag or value, naming it.
    let cli = cli::Cli::parse();
    // The last line of defence: a panic is a bug, reported as an internal error with status 2
    // (bad input is refused before it can reach one), not Rust's 101.
    std::panic::set_hook(Box::new(|info| {
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        eprintln!("error: internal error{at}: {what} (please report it, with the command)");
    }));
    let result = std::panic::catch_unwind(|| {
        if std::env::var_os("MAMMOTH_PANIC_FOR_TEST").is_some() {
            panic!("MAMMOTH_PANIC_FOR_TEST is set");
        }
        dispatch(cli)
    });
    match result {
        Ok(Ok(code)) => code,
        Ok(Err(err)) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
        Err(_) => ExitCode::from(2),
    }
}

/// Run the subcommand.
fn dispatch(cli: cli::Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        cli::Command::Kin(args) => cli::kin::run(&args),
        cli::Command::Urdf(args) => cli::urdf(&args),
        cli::Command::Serve(args) => cli::serve::run(&args),
        cli::Command::Run(args) => cli::run::run_command(&args),
        cli::Command::Scenarios(args) => cli::scenarios::run(&args),
        cli::Command::Plan(args) => cli::plan::run(&args),
        cli::Command::Problem(args) => cli::problem::run(&args),
        cli::Command::Bench(args) => cli::planner_bench::run(&args),
        cli::Command::Sweep(args) => cli::sweep::run(&args),
        cli::Command::Rig(args) => cli::rig::run(&args),
        cli::Command::Report(args) => match &args.what {
            cli::ReportWhat::PlanFollowing(a) => report::plan_following::run_report(a),
            cli::ReportWhat::MobilityModes(a) => report::mobility_modes::run_report(a),
            cli::ReportWhat::SoftSoil(a) => report::soft_soil::run_report(a),
        },
    }
}
