//! `mammoth sweep SWEEP.toml --out DIR`: a sweep's cases (or one shard's) run in parallel, one
//! JSON per case; `mammoth sweep merge DIR`: every shard's cases gathered into `cases.csv`,
//! `summary.md` and plots.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow};
use clap::{Args, Subcommand};
use mammoth::sweep::merge::{Manifest, manifest_file};
use mammoth::sweep::{Case, Merged, Sweep, finished, merge, run_case, shard};

use crate::report::parallel::{in_parallel, jobs_or_cores};
use crate::report::sweep_plots;

/// Arguments of `mammoth sweep`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    /// `merge DIR`: gather a sweep's cases.
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// The sweep file (`sweeps/*.toml`).
    #[arg(value_name = "SWEEP")]
    pub sweep: Option<PathBuf>,
    /// Directory for the cases' JSON (created; cases already in it are skipped).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Cases run at once (default: every core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Run only slice K of N (case i with i mod N = K - 1), e.g. `--shard
    /// $SLURM_ARRAY_TASK_ID/N`.
    #[arg(long, value_name = "K/N", value_parser = super::planner_bench::shard)]
    pub shard: Option<(usize, usize)>,
}

/// `mammoth sweep merge`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Gather every case in DIR into DIR/cases.csv, DIR/summary.md and DIR/*.png.
    Merge {
        /// The sweep's directory (its `--out`).
        #[arg(value_name = "DIR")]
        dir: PathBuf,
    },
}

/// Run `mammoth sweep`.
pub fn run(args: &SweepArgs) -> Result<ExitCode> {
    if let Some(SweepCommand::Merge { dir }) = &args.merge {
        return merge_command(dir);
    }
    let path = args.sweep.as_ref().ok_or_else(|| {
        anyhow!("give a sweep file (`mammoth sweep SWEEP.toml --out DIR`) or `merge DIR`")
    })?;
    let out = args
        .out
        .as_ref()
        .ok_or_else(|| anyhow!("--out DIR: where the cases' JSON go"))?;
    let sweep = Sweep::load(path)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let manifest = Manifest::of(&sweep);
    let mpath = manifest_file(out);
    if let Ok(text) = std::fs::read_to_string(&mpath) {
        let there: Manifest = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a sweep manifest", mpath.display()))?;
        if there.cases != manifest.cases || there.fields != manifest.fields {
            return Err(anyhow!(
                "{} holds another sweep ({}, {} cases): use another --out",
                out.display(),
                there.sweep,
                there.cases
            ));
        }
    } else {
        // Shards starting at once may each write it: each write replaces it whole.
        mammoth::output_file::write(&mpath, &serde_json::to_vec_pretty(&manifest)?)
            .with_context(|| format!("cannot write {}", mpath.display()))?;
    }
    let (k, n) = args.shard.unwrap_or((1, 1));
    let mine = shard(&sweep.cases, k, n);
    let todo: Vec<&Case> = mine
        .iter()
        .copied()
        .filter(|c| finished(out, c).is_none())
        .collect();
    let cases = |n: usize| format!("{n} case{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "mammoth sweep: {}{}, {} already done, {} to run",
        cases(mine.len()),
        args.shard.map_or(String::new(), |(k, n)| format!(
            " in shard {k}/{n} of {}",
            sweep.cases.len()
        )),
        mine.len() - todo.len(),
        todo.len()
    );
    let jobs = jobs_or_cores(args.jobs).min(todo.len().max(1));
    let results = in_parallel(todo, jobs, |case| run_case(out, case, &sweep.summary));
    let passed = results.iter().flatten().filter(|r| r.pass).count();
    let failures: Vec<String> = results.into_iter().filter_map(Result::err).collect();
    if !failures.is_empty() {
        return Err(anyhow!(
            "{} cases could not be run; the first: {}",
            failures.len(),
            failures[0]
        ));
    }
    eprintln!(
        "mammoth sweep: done; {} of the cases run now passed. `mammoth sweep merge {}` gathers them",
        passed,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn merge_command(dir: &Path) -> Result<ExitCode> {
    let merged: Merged = merge(dir).map_err(|e| anyhow!(e))?;
    let csv = dir.join("cases.csv");
    mammoth::output_file::write(&csv, merged.csv().as_bytes())
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let md = dir.join("summary.md");
    mammoth::output_file::write(&md, merged.summary_markdown().as_bytes())
        .with_context(|| format!("cannot write {}", md.display()))?;
    let plots = sweep_plots::draw(dir, &merged)?;
    println!(
        "{} cases at {} points: {}, {}{}",
        merged.records.len(),
        merged.points.len(),
        csv.display(),
        md.display(),
        plots
            .iter()
            .map(|p| format!(", {}", p.display()))
            .collect::<String>()
    );
    Ok(ExitCode::SUCCESS)
}
