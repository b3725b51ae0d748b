//! Every flag of every command, given extreme values (0, negative, NaN, infinities, huge, too big
//! for its integer type, empty, not a number), exits 0, 1 or 2 — never 101 (a panic) — within
//! its time limit. And the last line of defence: a panic anywhere is an internal error, exit 2.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const EXTREMES: [&str; 11] = [
    "0",
    "-1",
    "-0",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e20",
    "18446744073709551616",
    "",
    "abc",
];

fn repo(path: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .to_string_lossy()
        .into_owned()
}

/// Run `mammoth ARGS` in `dir` (where files an extreme value names, `--out=nan`, land); its exit
/// status, or a failure message if it panicked or overran `limit`.
fn status(args: &[String], dir: &std::path::Path, limit: Duration) -> Result<i32, String> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            let mut err = String::new();
            use std::io::Read;
            let _ = child.stderr.take().unwrap().read_to_string(&mut err);
            return match s.code() {
                // A panic is caught and reported as an internal error: that is a failure here.
                Some(c @ 0..=2) if !err.contains("panicked") && !err.contains("internal error") => {
                    Ok(c)
                }
                other => Err(format!("{args:?}: exit {other:?}: {err}")),
            };
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("{args:?}: still running after {limit:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Every (base command, flag) pair and how long a run with a valid extreme may take.
fn cases(scratch: &std::path::Path) -> Vec<(Vec<String>, &'static str, Duration)> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<String>>();
    let short = scratch.join("short.toml");
    std::fs::write(
        &short,
        "name = \"short\"\nduration_s = 0.3\n[start]\nposition = [4.5, 4.0]\n[task]\nkind = \"hold\"\n",
    )
    .unwrap();
    let short = short.to_string_lossy().into_owned();
    let out = scratch.join("out").to_string_lossy().into_owned();
    let gauntlet = repo("worlds/gauntlet.toml");
    let quick = Duration::from_secs(20);
    let mut c: Vec<(Vec<String>, &'static str, Duration)> = Vec::new();
    for flag in [
        "--seed",
        "--speed",
        "--json",
        "--rrd",
        "--link",
        "--connect",
    ] {
        c.push((s(&["run", &short, "--quiet"]), flag, quick));
    }
    for flag in [
        "--speed",
        "--duration",
        "--idle-exit",
        "--seed",
        "--bind",
        "--world",
    ] {
        // Every valid value runs at most the 0.2 s given (or, for --duration, 1e-300 s).
        let base = if flag == "--duration" {
            s(&["serve", "--bind", "127.0.0.1:0"])
        } else {
            s(&["serve", "--bind", "127.0.0.1:0", "--duration", "0.2"])
        };
        if flag != "--bind" {
            c.push((base, flag, quick));
        } else {
            c.push((s(&["serve", "--duration", "0.2"]), flag, quick));
        }
    }
    for flag in ["--domain-id", "--speed", "--idle-exit", "--duration"] {
        // The ROS 2 face likewise (a build without it refuses --ros2 with exit 2).
        let base = if flag == "--duration" {
            s(&["serve", "--ros2"])
        } else {
            s(&["serve", "--ros2", "--duration", "0.2"])
        };
        c.push((base, flag, quick));
    }
    for flag in ["--pose", "--hips", "--thighs", "--steer", "--contacts"] {
        c.push((s(&["kin", "fk"]), flag, quick));
    }
    for flag in ["--leg", "--frame", "--pose"] {
        c.push((s(&["kin", "jacobian", "--leg", "1"]), flag, quick));
    }
    for flag in ["--thigh-deg", "--stroke-mm"] {
        c.push((s(&["kin", "stroke"]), flag, quick));
    }
    c.push((s(&["kin", "mobility"]), "--contacts", quick));
    let plan = s(&[
        "plan",
        "--world",
        &gauntlet,
        "--samples",
        "300",
        "--sub-samples",
        "200",
        "--time-limit",
        "0.5",
    ]);
    for flag in [
        "--samples",
        "--sub-samples",
        "--r-singe",
        "--r-tunnel",
        "--ell",
        "--beta-min-deg",
        "--fix",
        "--time-limit",
        "--seed",
        "--planner",
        "--world",
    ] {
        c.push((plan.clone(), flag, quick));
    }
    let bench = s(&[
        "bench",
        "planners",
        "--world",
        &gauntlet,
        "--planners",
        "fmt",
        "--trials",
        "1",
        "--samples",
        "300",
        "--time-limit",
        "0.5",
        "--out",
        &out,
    ]);
    for flag in [
        "--trials",
        "--samples",
        "--time-limit",
        "--jobs",
        "--shard",
        "--fix",
    ] {
        c.push((bench.clone(), flag, Duration::from_secs(60)));
    }
    c.push((s(&["urdf"]), "--out", quick));
    c.push((s(&["scenarios"]), "--dir", quick));
    // A sweep of the short scenario at two seeds.
    let sweep = scratch.join("sweep.toml");
    std::fs::write(
        &sweep,
        "scenarios = [\"short.toml\"]\nseeds = [1, 2]\n[[grid]]\nfield = \"duration_s\"\nvalues = [0.2]\n",
    )
    .unwrap();
    let sweep = sweep.to_string_lossy().into_owned();
    let sweep_out = scratch.join("sweep-out").to_string_lossy().into_owned();
    for flag in ["--jobs", "--shard", "--out"] {
        c.push((s(&["sweep", &sweep, "--out", &sweep_out]), flag, quick));
    }
    c
}

#[test]
fn every_flag_with_extreme_values_exits_0_1_or_2_in_time() {
    let scratch = std::env::temp_dir().join(format!("mammoth-extremes-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let mut runs: Vec<(Vec<String>, Duration)> = Vec::new();
    for (base, flag, limit) in cases(&scratch) {
        for value in EXTREMES {
            let mut args = base.clone();
            // A flag the base already gives is replaced, not repeated.
            if let Some(i) = args.iter().position(|a| a == flag) {
                args.remove(i);
                args.remove(i);
            }
            args.push(format!("{flag}={value}"));
            runs.push((args, limit));
        }
    }
    // Two at a time: CI has two cores.
    let scratch_dir = scratch.as_path();
    let failures: Vec<String> = std::thread::scope(|scope| {
        let halves: Vec<Vec<(Vec<String>, Duration)>> = vec![
            runs.iter().step_by(2).cloned().collect(),
            runs.iter().skip(1).step_by(2).cloned().collect(),
        ];
        let handles: Vec<_> = halves
            .into_iter()
            .map(|half| {
                scope.spawn(move || {
                    half.into_iter()
                        .map(|(args, limit)| status(&args, scratch_dir, limit))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let all: Vec<Result<i32, String>> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        let by_code = |c: i32| {
            all.iter()
                .filter(|r| r.as_ref().is_ok_and(|&x| x == c))
                .count()
        };
        println!(
            "{} invocations: {} exit 0, {} exit 1, {} exit 2",
            all.len(),
            by_code(0),
            by_code(1),
            by_code(2)
        );
        all.into_iter().filter_map(Result::err).collect()
    });
    std::fs::remove_dir_all(&scratch).ok();
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_panic_is_reported_as_an_internal_error_with_exit_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["kin", "mobility", "--contacts", "1,2,3"])
        .env("MAMMOTH_PANIC_FOR_TEST", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("error: internal error"), "{err}");
    assert!(!err.contains("panicked at"), "{err}");
}
