//! `mammoth bench soak`: `mammoth serve` in its own process against the controller at its full
//! rate over UDP, for a long stretch of simulated time at a high speed factor, with packet loss
//! and reordering injected on the server's side. It samples the server's resident memory as it
//! goes and passes (exit 0) when the memory stays flat, the managers' watchdog never had to stop
//! the rover while the client was sending, and the server kept up with the speed asked of it.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use mammoth::scenario::{LinkSpec, RunOptions, Scenario, run};

use super::list_arg::within;

/// Arguments of `mammoth bench soak`.
#[derive(Debug, clap::Args)]
pub struct SoakArgs {
    /// Simulated time to run (s), at most a day: 7200 is the two hours of the full soak.
    #[arg(long, value_name = "S", default_value_t = 7200.0, value_parser = sim_seconds)]
    pub sim_s: f64,
    /// The server's speed factor (its `--speed`): the highest it keeps up with beside the client.
    #[arg(long, value_name = "X", default_value_t = 8.0, value_parser = super::serve::speed)]
    pub speed: f64,
    /// Probability that a packet is lost, either way.
    #[arg(long, value_name = "P", default_value_t = 0.2, value_parser = probability)]
    pub loss: f64,
    /// Largest delay of a packet (s), which reorders them.
    #[arg(long, value_name = "S", default_value_t = 0.05, value_parser = jitter)]
    pub jitter_s: f64,
    /// Write the memory samples here as CSV (wall s, simulated s, RSS kB).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

fn sim_seconds(text: &str) -> Result<f64, String> {
    within(text, 1.0, 86_400.0, " s")
}

fn probability(text: &str) -> Result<f64, String> {
    within(text, 0.0, 0.5, "")
}

fn jitter(text: &str) -> Result<f64, String> {
    within(text, 0.0, 0.2, " s")
}

/// The resident memory of process `pid` (kB), from /proc.
fn rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
}

/// The soak's scenario: the rover turning on the spot at the Table 7.1 start for the whole run
/// (every actuator busy, the rover staying put), the link lossy and jittery throughout.
fn scenario_text(args: &SoakArgs) -> String {
    format!(
        r#"name = "soak"
description = "mammoth bench soak: a spot turn for {sim} s over a lossy link."
duration_s = {sim}
[start]
position = [4.5, 4.0]
height_m = 0.7
[task]
kind = "teleop"
timeline = [{{ at_s = 0.0, yaw_rate_dps = 5.0 }}]
[[faults]]
kind = "packet_loss"
at_s = 0.0
probability = {loss}
jitter_s = {jitter}
"#,
        sim = args.sim_s,
        loss = args.loss,
        jitter = args.jitter_s
    )
}

/// Run `mammoth bench soak`.
pub fn run_soak(args: &SoakArgs) -> Result<ExitCode> {
    let dir = std::env::temp_dir().join(format!("mammoth-soak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let file = dir.join("soak.toml");
    std::fs::write(&file, scenario_text(args))?;
    let scenario = Scenario::load(&file)?;
    let exe = std::env::current_exe().context("cannot find the mammoth binary")?;
    let mut server = Command::new(exe)
        .args(["serve", "--bind", "127.0.0.1:0", "--speed"])
        .arg(args.speed.to_string())
        .args(["--idle-exit", "1", "--scenario"])
        .arg(&file)
        .stderr(Stdio::piped())
        .spawn()
        .context("cannot start mammoth serve")?;
    let pid = server.id();
    let mut stderr = BufReader::new(server.stderr.take().expect("piped"));
    let mut line = String::new();
    stderr.read_line(&mut line)?;
    let Some(addr) = line
        .split("rotary manager on ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|a| a.parse().ok())
    else {
        let _ = server.kill();
        bail!("mammoth serve did not start: {line}");
    };
    let options = RunOptions {
        link: Some(LinkSpec::Udp(addr)),
        speed: Some(args.speed),
        ..RunOptions::default()
    };
    eprintln!(
        "soak: {} s simulated at {}x, {} % loss, {} ms jitter; server pid {pid}",
        args.sim_s,
        args.speed,
        100.0 * args.loss,
        1e3 * args.jitter_s
    );
    let started = Instant::now();
    let mut samples: Vec<(f64, f64, u64)> = Vec::new();
    let result = std::thread::scope(|scope| {
        let client = scope.spawn(|| run(&scenario, &options, &mut []));
        let every = Duration::from_secs_f64((args.sim_s / args.speed / 200.0).clamp(0.2, 10.0));
        while !client.is_finished() {
            std::thread::sleep(every);
            if let Some(kb) = rss_kb(pid) {
                let wall = started.elapsed().as_secs_f64();
                samples.push((wall, wall * args.speed, kb));
            }
        }
        client.join()
    });
    let result = match result {
        Ok(r) => r?,
        Err(_) => bail!("the client panicked"),
    };
    // The server exits a second after the client goes quiet and reports.
    let mut report = String::new();
    for l in stderr.lines() {
        let l = l?;
        if l.contains("packets sent") {
            report = l;
        }
    }
    let _ = server.wait();
    let number_before = |label: &str| -> Option<f64> {
        let i = report.find(label)?;
        report[..i].split_whitespace().last()?.parse().ok()
    };
    let watchdog = number_before(" watchdog stops").unwrap_or(f64::NAN);
    let (sim, wall) = (
        report
            .split(" s simulated in ")
            .next()
            .and_then(|h| h.split_whitespace().last())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN),
        number_before(" s;").unwrap_or(f64::NAN),
    );
    if let Some(path) = &args.csv {
        let mut text = String::from("wall_s,sim_s,rss_kb\n");
        for (w, s, kb) in &samples {
            text += &format!("{w:.2},{s:.1},{kb}\n");
        }
        super::write_file(path, &text)?;
    }
    std::fs::remove_dir_all(&dir).ok();
    // Memory after the first tenth of the run (warm-up) against the end.
    let warm = samples.get(samples.len() / 10).map_or(0, |s| s.2);
    let end = samples.last().map_or(0, |s| s.2);
    let peak = samples.iter().map(|s| s.2).max().unwrap_or(0);
    let growth = end as i64 - warm as i64;
    let achieved = sim / wall;
    let m = &result.metrics;
    println!(
        "soak: {sim:.0} s simulated in {wall:.0} s ({achieved:.1}x of {}x asked)",
        args.speed
    );
    println!(
        "  server memory  {warm} kB after warm-up, {end} kB at the end ({growth:+} kB), peak {peak} kB; {} samples",
        samples.len()
    );
    println!("  watchdog stops {watchdog} (the one after the client stops excepted)");
    println!(
        "  client link    {:?}; {} timeout cycles of {:.0} s",
        m.link, m.link_timeouts, result.sim_time_s
    );
    println!("  server link    {report}");
    // Pass: memory flat (within 2 MB or 2 %), no stop while the client was sending (the watchdog
    // may stop the rover once, after the client's last command), and the speed kept.
    let flat = (growth as f64) <= (2048.0f64).max(0.02 * warm as f64);
    let watched = watchdog <= 1.0;
    let kept = achieved >= 0.9 * args.speed;
    println!(
        "  [{}] memory flat  [{}] no missed watchdog  [{}] speed kept",
        if flat { "ok" } else { "FAIL" },
        if watched { "ok" } else { "FAIL" },
        if kept { "ok" } else { "FAIL" }
    );
    Ok(if flat && watched && kept {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
