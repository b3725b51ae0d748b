//! `mammoth scenarios`: the scenario files of a directory, one line each.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use mammoth::scenario::Scenario;

/// Arguments of `mammoth scenarios`.
#[derive(Debug, Args)]
pub struct ScenariosArgs {
    /// The directory to list.
    #[arg(long, value_name = "DIR", default_value = "scenarios")]
    pub dir: PathBuf,
}

/// Run `mammoth scenarios`: `file  name: description`, and the error of any file that does not
/// load (exit status 2 if there is one).
pub fn run(args: &ScenariosArgs) -> Result<ExitCode> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.dir)
        .with_context(|| format!("cannot list {}", args.dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut bad = false;
    for path in &files {
        match Scenario::load(path) {
            Ok(s) => println!(
                "{:<45} {:>5.0} s  {}",
                path.display(),
                s.duration,
                s.description
            ),
            Err(e) => {
                bad = true;
                println!("{:<45} error: {e}", path.display());
            }
        }
    }
    Ok(if bad {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}
