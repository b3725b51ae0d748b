//! `mammoth plan` and `mammoth bench planners` end to end: the JSON, the OMPL log, the plots,
//! and exit status 2 with a message naming the file or flag for bad input.

use std::process::{Command, Output};

use crate::common;

/// `mammoth ARGS...` run from the repository's root.
pub(crate) fn mammoth(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the mammoth binary runs")
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn plan_writes_every_field_of_the_issue_and_twelve_values_per_waypoint() {
    let dir = std::env::temp_dir().join(format!("mammoth-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json_path = dir.join("plan.json");
    let out = mammoth(&[
        "plan",
        "--world",
        "worlds/mars_lab_boxes.toml",
        "--planner",
        "hbfmt",
        "--samples",
        "3000",
        "--sub-samples",
        "2000",
        "--beta-min-deg",
        "20",
        "--fix",
        "q_h1=0,q_h4=0",
        "--seed",
        "2",
        "--json",
        json_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(
        summary.contains("HBFMT* in Mars Lab Boxes") && summary.contains("kJ"),
        "{summary}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(v["success"], true);
    for key in ["cost_kj", "time_s", "samples", "collision_checks"] {
        assert!(v[key].is_number(), "{key}");
    }
    let split = v["cost_by_subspace_kj"].as_object().unwrap();
    let total: f64 = split.values().map(|x| x.as_f64().unwrap()).sum();
    assert!((total - v["cost_kj"].as_f64().unwrap()).abs() < 1e-9);
    let path = v["path"].as_array().unwrap();
    let first = &path[0];
    assert_eq!(
        (first["x"].as_f64(), first["y"].as_f64()),
        (Some(4.5), Some(4.0))
    );
    for w in path {
        assert_eq!(w["hips_deg"].as_array().unwrap().len(), 4);
        assert_eq!(w["thighs_deg"].as_array().unwrap().len(), 4);
        assert!(w["yaw_deg"].is_number() && w["z"].is_number());
        assert!(w["raised_leg"].is_null() || (1..=4).contains(&w["raised_leg"].as_u64().unwrap()));
        assert!(w["hips_deg"][0].as_f64().unwrap().abs() <= 0.1 + 1e-9);
        assert!(w["hips_deg"][3].as_f64().unwrap().abs() <= 0.1 + 1e-9);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_refused_with_status_2_naming_what_is_wrong() {
    let cases: [(&[&str], &str); 5] = [
        (&["plan", "--world", "worlds/nope.toml"], "nope.toml"),
        (
            &["plan", "--world", "worlds/mars_lab.toml"],
            "no [planning] section",
        ),
        (
            &["plan", "--world", "worlds/gauntlet.toml", "--fix", "q_h9=0"],
            "--fix",
        ),
        (
            &["plan", "--world", "worlds/gauntlet.toml", "--ell", "1.5"],
            "--ell",
        ),
        (
            &[
                "bench",
                "planners",
                "--world",
                "worlds/gauntlet.toml",
                "--shard",
                "3/2",
                "--out",
                "x",
            ],
            "--shard",
        ),
    ];
    for (args, needle) in cases {
        let out = mammoth(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{args:?}: {}", stderr(&out));
    }
}

#[test]
fn bench_planners_writes_an_ompl_log_a_csv_and_two_plots() {
    let dir = std::env::temp_dir().join(format!("mammoth-bench-{}", std::process::id()));
    let out = mammoth(&[
        "bench",
        "planners",
        "--world",
        "worlds/gauntlet.toml",
        "--planners",
        "fmt,rrtstar",
        "--trials",
        "2",
        "--samples",
        "400:400:800",
        // RRT* runs to the limit; its first path comes at 2.0-2.7 s here, so 2 s (as this was)
        // left no progress lines to check whenever the machine was busy. 8 s allows it 3x.
        "--time-limit",
        "8",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let log = std::fs::read_to_string(dir.join("benchmark.log")).unwrap();
    assert!(log.contains("Experiment Gauntlet\n"));
    assert!(log.contains("2 runs per planner\n"));
    // FMT* at 400 and 800 samples, and RRT* once.
    assert!(log.contains("3 planners\n"));
    assert!(log.contains("geometric_FMT*_n800\n"));
    assert!(log.contains("2 progress properties for each run\n"));
    assert_eq!(log.matches("\n.\n").count(), 3);
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
    // The runs-as-they-finish file goes once the CSV is whole.
    assert!(!dir.join("runs.partial.csv").exists());
    // Without a terminal, progress comes as lines on standard error, the last at 6 of 6.
    assert!(
        stderr(&out).contains("6/6 runs (100 %)"),
        "{}",
        stderr(&out)
    );
    ompl_reads_every_run_and_progress_value(&dir, &log, 6);
    for png in ["cost_vs_time.png", "success_vs_time.png"] {
        let bytes = std::fs::read(dir.join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}");
    }
    // A shard runs its slice only.
    let shard = mammoth(&[
        "bench",
        "planners",
        "--world",
        "worlds/gauntlet.toml",
        "--planners",
        "fmt",
        "--trials",
        "3",
        "--samples",
        "300",
        "--shard",
        "2/3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(shard.status.success(), "{}", stderr(&shard));
    let csv = std::fs::read_to_string(dir.join("runs-shard-2-of-3.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 1);
    assert!(csv.lines().nth(1).unwrap().starts_with("fmt,300,1,"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interrupted_bench_keeps_every_run_it_finished() {
    let dir = std::env::temp_dir().join(format!("mammoth-bench-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let partial = dir.join("runs.partial.csv");
    // 2,000 runs of about 10 ms: far more than the few this test waits for.
    let mut child = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args([
            "bench",
            "planners",
            "--world",
            "worlds/gauntlet.toml",
            "--planners",
            "fmt",
            "--trials",
            "2000",
            "--samples",
            "200",
            "--jobs",
            "1",
            "--out",
            dir.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the mammoth binary runs");
    let rows = |text: &str| text.lines().count().saturating_sub(1);
    let waited = std::time::Instant::now();
    while rows(&std::fs::read_to_string(&partial).unwrap_or_default()) < 3 {
        assert!(
            waited.elapsed().as_secs() < 120,
            "no runs written to {}",
            partial.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let text = std::fs::read_to_string(&partial).unwrap();
    assert!(
        !dir.join("runs.csv").exists(),
        "the sweep was not meant to finish"
    );
    assert!(text.starts_with("planner,samples,seed,success,"));
    assert!(text.ends_with('\n'), "a row was cut: {text:?}");
    let n = rows(&text);
    assert!(n >= 3);
    // Whole rows, one per finished run (seeds in order with one job).
    for (i, line) in text.lines().skip(1).enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), 11, "{line}");
        assert_eq!(&fields[..3], ["fmt", "200", &i.to_string()], "{line}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Load `log` into a database with OMPL's own `ompl_benchmark_statistics.py` and check that it
/// holds `runs` runs and every progress value the log carries.
fn ompl_reads_every_run_and_progress_value(dir: &std::path::Path, log: &str, runs: usize) {
    let path = common::python_path_for("ompl.ompl_benchmark_statistics", "ompl==2.0.1");
    let db = dir.join("results.db");
    let mut c = Command::new("python3");
    c.args(["-m", "ompl.ompl_benchmark_statistics"])
        .arg(dir.join("benchmark.log"))
        .arg("-d")
        .arg(&db);
    if let Some(p) = &path {
        c.env("PYTHONPATH", p);
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "ompl_benchmark_statistics: {}",
        stderr(&out)
    );
    let query = "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); \
        print(c.execute('select count(*) from runs').fetchone()[0], \
              c.execute('select count(*) from progress').fetchone()[0])";
    let out = Command::new("python3")
        .args(["-c", query])
        .arg(&db)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let counts: Vec<usize> = String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    // Every "t,c," of the progress lines (a line of them per anytime run, without spaces).
    let progress = log
        .lines()
        .filter(|l| !l.contains(' ') && l.contains(','))
        .map(|l| l.split(';').filter(|p| !p.is_empty()).count())
        .sum::<usize>();
    assert!(progress > 0, "the log has progress lines");
    assert_eq!(
        counts,
        [runs, progress],
        "runs and progress rows in {}",
        db.display()
    );
}
