//! `mammoth run SCENARIO`: a headless closed-loop run, as fast as the machine goes, with a
//! summary, JSON metrics, a rerun recording and an exit status of 0 (every criterion holds),
//! 1 (one fails) or 2 (bad input or a crash of the run).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[cfg(feature = "rerun")]
use anyhow::Context;
use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use mammoth::scenario::{CycleView, Observer, RunOptions, RunResult, run};
use mammoth::scenario::{LinkSpec, Scenario};

/// Arguments of `mammoth run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (see `mammoth scenarios`).
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// Write the result as JSON to this file (`-`: standard output).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write a rerun recording to this file (open it with `rerun FILE`; `-`: standard output).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Stream the recording to a running rerun viewer at this address
    /// (default rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    pub connect: Option<String>,
    /// Replace the scenario's seed.
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Replace the scenario's link: `in-process` or `udp://HOST:PORT` (a `mammoth serve`).
    #[arg(long, value_name = "URL", value_parser = parse_link)]
    pub link: Option<LinkSpec>,
    /// Over UDP: the server's speed factor (its `--speed`), in (0, 100].
    #[arg(long, value_name = "X", default_value_t = 1.0, value_parser = super::serve::speed)]
    pub speed: f64,
    /// Run the controller against the kinematic model alone (ideal actuators, wheels rolling
    /// without slip, eq. 4.20) instead of the twin: the thesis's kinematic simulation. The JSON's
    /// `source` says `kinematic`; there is no energy.
    #[arg(long)]
    pub kinematic: bool,
    /// No progress bar and no summary table.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_link(text: &str) -> Result<LinkSpec, String> {
    text.parse()
}

/// A progress bar over simulated time.
struct Progress(ProgressBar);

impl Observer for Progress {
    fn cycle(&mut self, view: &CycleView) {
        self.0.set_position((view.time * 10.0) as u64);
    }
}

/// Run `mammoth run`.
pub fn run_command(args: &RunArgs) -> Result<ExitCode> {
    #[cfg(not(feature = "rerun"))]
    if let Some(flag) = [
        (args.rrd.is_some(), "--rrd"),
        (args.connect.is_some(), "--connect"),
    ]
    .into_iter()
    .find_map(|(given, flag)| given.then_some(flag))
    {
        anyhow::bail!("{flag}: built without the rerun feature: rebuild with --features rerun");
    }
    let dash = |p: &Option<PathBuf>| p.as_ref().is_some_and(|p| p.as_os_str() == "-");
    if dash(&args.json) && dash(&args.rrd) {
        anyhow::bail!("--json and --rrd cannot both be `-` (standard output)");
    }
    let options = RunOptions {
        seed: args.seed,
        link: args.link.clone(),
        speed: Some(args.speed),
        kinematic: args.kinematic,
        ..RunOptions::default()
    };
    // The scenario as run: the recording and the summary show the seed and link in force.
    let scenario = options.apply(&Scenario::load(&args.scenario)?);
    let show_progress = !args.quiet && std::io::stderr().is_terminal();
    let bar = if show_progress {
        let bar = ProgressBar::new((scenario.duration * 10.0) as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} ds simulated, {elapsed} ({eta} left)",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        bar.set_message(scenario.name.clone());
        Some(Progress(bar))
    } else {
        None
    };
    #[cfg(feature = "rerun")]
    let mut recorder = match (&args.rrd, &args.connect) {
        (None, None) => None,
        (file, url) => Some(
            mammoth::recording::Recorder::new(&scenario, file.as_deref(), url.as_deref())
                .context("cannot start the recording")?,
        ),
    };
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    let mut bar = bar;
    if let Some(b) = bar.as_mut() {
        observers.push(b);
    }
    #[cfg(feature = "rerun")]
    if let Some(r) = recorder.as_mut() {
        observers.push(r);
    }
    let result = run(&scenario, &options, &mut observers)?;
    if let Some(b) = bar {
        b.0.finish_and_clear();
    }
    // The metrics first: a failed recording loses nothing else of the run.
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&result)? + "\n";
        super::write_file(path, &text)?;
    }
    if !args.quiet {
        // Standard output may be carrying the JSON or the recording.
        if dash(&args.json) || dash(&args.rrd) {
            eprint!("{}", summary(&result));
        } else {
            print!("{}", summary(&result));
        }
    }
    #[cfg(feature = "rerun")]
    if let Some(r) = recorder {
        r.finish(&result).context("cannot finish the recording")?;
    }
    Ok(if result.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The summary table.
pub fn summary(r: &RunResult) -> String {
    use std::fmt::Write as _;
    let m = &r.metrics;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{}: {} ({:.1} s simulated in {:.1} s, {:.1}x real time, seed {})",
        r.scenario,
        if r.pass { "PASS" } else { "FAIL" },
        r.sim_time_s,
        r.wall_time_s,
        r.real_time_factor,
        r.seed
    );
    let p = &m.final_pose;
    let _ = writeln!(
        t,
        "  final pose     x {:.3} m  y {:.3} m  z {:.3} m  roll {:.2}  pitch {:.2}  yaw {:.2} deg ({})",
        p.x, p.y, p.z, p.roll, p.pitch, p.yaw, m.source
    );
    let _ = writeln!(
        t,
        "  distance       {:.3} m at {:.4} m/s mean; drift {:.4} m; beta min {:.1} deg",
        m.distance_m, m.body_speed_mean_mps, m.body_drift_m, m.beta_min_deg
    );
    if let Some(e) = m.final_position_error_m {
        let _ = writeln!(
            t,
            "  goal error     {e:.3} m, yaw {:.2} deg",
            m.final_yaw_error_deg.unwrap_or(0.0)
        );
    }
    let _ = writeln!(t, "  energy         {:.0} J (eq. 5.1)", m.energy_j_total);
    let counts: Vec<String> = m
        .link
        .named()
        .iter()
        .map(|(name, v)| format!("{} {v}", name.replace('_', " ")))
        .collect();
    let _ = writeln!(
        t,
        "  link           {}; {} timeout cycles",
        counts.join(", "),
        m.link_timeouts
    );
    for c in &r.criteria {
        let value = c.value.map_or("none".to_string(), |v| format!("{v:.4}"));
        let _ = writeln!(
            t,
            "  [{}] {} (value {value})",
            if c.ok { "ok" } else { "FAIL" },
            c.name
        );
    }
    t
}
