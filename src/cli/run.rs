//! `mammoth run SCENARIO`: a headless closed-loop run, as fast as the machine goes, with a
//! summary, JSON metrics, a rerun recording and an exit status of 0 (every criterion holds),
//! 1 (one fails) or 2 (bad input or a crash of the run). `mammoth run A B ... [--jobs N]` runs
//! several scenarios side by side on the cores, each exactly as it runs alone, with one summary.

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
    /// The scenario file (see `mammoth scenarios`); several run in parallel (`--jobs`).
    #[arg(value_name = "SCENARIO", required = true, num_args = 1..)]
    pub scenarios: Vec<PathBuf>,
    /// With several scenarios: how many run at once (default: every core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Write the result as JSON to this file (`-`: standard output); with several scenarios, a
    /// JSON array of their results in the order given.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write a rerun recording to this file (open it with `rerun FILE`; `-`: standard output).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Write the controller's terrain map at the end of the run as a point cloud: `.ply` (ASCII
    /// PLY) or `.pcd` (ASCII PCD); the scenario must fit the RGB-D camera.
    #[arg(long, value_name = "FILE")]
    pub map_out: Option<PathBuf>,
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
    if let Some(flag) = recording_flag(args) {
        anyhow::bail!("{flag}: built without the rerun feature: rebuild with --features rerun");
    }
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
    if let [one] = args.scenarios.as_slice() {
        return run_one(args, &options, one);
    }
    run_several(args, &options)
}

/// Several scenarios on `--jobs` threads: every file is checked before anything runs, the
/// summaries come in the order given, and the status is the worst of the runs'.
fn run_several(args: &RunArgs, options: &RunOptions) -> Result<ExitCode> {
    if let Some(flag) = recording_flag(args) {
        anyhow::bail!("{flag} records one scenario: give one, or leave {flag} out");
    }
    if args.map_out.is_some() {
        anyhow::bail!("--map-out writes one scenario's map: give one, or leave --map-out out");
    }
    let scenarios = args
        .scenarios
        .iter()
        .map(|p| Scenario::load(p).map(|s| options.apply(&s)))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some((path, _)) = args
        .scenarios
        .iter()
        .zip(&scenarios)
        .find(|(_, s)| s.link != LinkSpec::InProcess)
    {
        anyhow::bail!(
            "{}: a link other than in-process (--link or the file's): several scenarios run \
             in-process only, as a server serves one run at a time",
            path.display()
        );
    }
    let jobs = crate::report::parallel::jobs_or_cores(args.jobs).min(scenarios.len());
    let results = crate::report::parallel::in_parallel(scenarios, jobs, |scenario| {
        run(&scenario, options, &mut []).map_err(|e| format!("{}: {e:#}", scenario.name))
    });
    let mut done = Vec::with_capacity(results.len());
    let mut failed = Vec::new();
    for r in results {
        match r {
            Ok(r) => done.push(r),
            Err(e) => failed.push(e),
        }
    }
    if let Some(path) = &args.json {
        super::write_results(path, &done)?;
    }
    if !args.quiet {
        let mut text: String = done.iter().map(summary).collect();
        let passed = done.iter().filter(|r| r.pass).count();
        text += &format!(
            "{} scenarios on {jobs} threads: {passed} pass, {} fail{}\n",
            args.scenarios.len(),
            done.len() - passed,
            if failed.is_empty() {
                String::new()
            } else {
                format!(", {} could not run", failed.len())
            }
        );
        if dash(&args.json) {
            eprint!("{text}");
        } else {
            print!("{text}");
        }
    }
    if !failed.is_empty() {
        anyhow::bail!("{}", failed.join("\n"));
    }
    Ok(if done.iter().all(|r| r.pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The first recording flag given (`--rrd`, `--connect`), if any.
fn recording_flag(args: &RunArgs) -> Option<&'static str> {
    [
        (args.rrd.is_some(), "--rrd"),
        (args.connect.is_some(), "--connect"),
    ]
    .into_iter()
    .find_map(|(given, flag)| given.then_some(flag))
}

fn dash(p: &Option<PathBuf>) -> bool {
    p.as_ref().is_some_and(|p| p.as_os_str() == "-")
}

/// One scenario, with its progress bar, recording and summary.
fn run_one(args: &RunArgs, options: &RunOptions, path: &std::path::Path) -> Result<ExitCode> {
    // The scenario as run: the recording and the summary show the seed and link in force.
    let scenario = options.apply(&Scenario::load(path)?);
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
    let mut map = match &args.map_out {
        None => None,
        Some(path) => {
            let format = super::map_out::CloudFormat::of(path).map_err(anyhow::Error::msg)?;
            if scenario.camera.is_none() {
                anyhow::bail!(
                    "--map-out: {} fits no RGB-D camera, so its controller builds no map",
                    scenario.source.display()
                );
            }
            Some((
                path,
                format,
                super::map_out::MapSnapshot::new(scenario.duration),
            ))
        }
    };
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if let Some((_, _, snapshot)) = map.as_mut() {
        observers.push(snapshot);
    }
    let mut bar = bar;
    if let Some(b) = bar.as_mut() {
        observers.push(b);
    }
    #[cfg(feature = "rerun")]
    if let Some(r) = recorder.as_mut() {
        observers.push(r);
    }
    let result = run(&scenario, options, &mut observers)?;
    if let Some(b) = bar {
        b.0.finish_and_clear();
    }
    // The metrics first: a failed recording loses nothing else of the run.
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&result)? + "\n";
        super::write_file(path, &text)?;
    }
    if let Some((path, format, snapshot)) = &map {
        let comment = format!(
            "mammoth terrain map of {} (seed {}) at {:.2} s: voxel means in the map's frame (m)",
            scenario.name, scenario.seed, result.sim_time_s
        );
        super::write_file(path, &format.encode(&snapshot.points, &comment))?;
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
    match m.bus_energy_j_total {
        Some(bus) => {
            let _ = writeln!(
                t,
                "  energy         {:.0} J (eq. 5.1, reported currents); {bus:.0} J from the bus",
                m.energy_j_total
            );
        }
        None => {
            let _ = writeln!(t, "  energy         {:.0} J (eq. 5.1)", m.energy_j_total);
        }
    }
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
