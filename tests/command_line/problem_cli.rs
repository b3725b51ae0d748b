//! Abstract planning problems end to end: `mammoth problem` writes the shipped files to the
//! bit, `plan --problem` and `bench planners --problem` read them, bad files exit 2 naming the
//! field, and OMPL's planners solve the same problems to the same costs
//! (benches/peers/ompl_peer.py, which `.ci/run` lets build against Debian's OMPL).

use std::process::Command;

use crate::common::{self, repo, temp_dir};
use crate::plan_cli::{mammoth, stderr};

#[test]
fn the_shipped_problems_are_their_generator_s_output_to_the_bit() {
    for name in ["maze-2d", "cluttered-8d", "cluttered-16d"] {
        let path = format!("benches/problems/{name}.json");
        let text = std::fs::read_to_string(repo(&path)).unwrap();
        let file = mammoth_planner::BoxProblemFile::parse(&text).unwrap();
        let command = file
            .generator
            .clone()
            .expect("a generated file names its command");
        let args: Vec<&str> = command.split_whitespace().skip(1).collect();
        let out = mammoth(&args);
        assert!(out.status.success(), "{command}: {}", stderr(&out));
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            text,
            "{path} is not `{command}`"
        );
    }
}

#[test]
fn plan_and_bench_read_a_problem_file() {
    let dir = temp_dir("problem", "plan");
    let json = dir.join("plan.json");
    let out = mammoth(&[
        "plan",
        "--problem",
        "benches/problems/cluttered-8d.json",
        "--planner",
        "bfmt",
        "--samples",
        "1500",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("BFMT* in cluttered-8d-seed1 (8-D, 40 obstacles)"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let path = v["path"].as_array().unwrap();
    assert!(path.len() >= 3, "the straight line is blocked");
    assert!(path.iter().all(|s| s.as_array().unwrap().len() == 8));
    // The cost is the path's Euclidean length, and beats nothing shorter than the straight line.
    let points: Vec<Vec<f64>> = path
        .iter()
        .map(|s| {
            s.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    let length: f64 = points
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (b - a).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    let cost = v["cost"].as_f64().unwrap();
    assert!((length - cost).abs() < 1e-9 * cost, "{length} vs {cost}");
    assert!(cost > 0.8 * 8f64.sqrt());

    let out = mammoth(&[
        "bench",
        "planners",
        "--problem",
        "benches/problems/maze-2d.json",
        "--planners",
        "fmt,bitstar",
        "--samples",
        "500",
        "--trials",
        "2",
        "--first-seed",
        "5",
        "--time-limit",
        "0.3",
        "--jobs",
        "1",
        "--threads",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("planner,samples,seed,success,cost,time_s,first_solution_s,")
    );
    let seeds: Vec<&str> = lines.map(|l| l.split(',').nth(2).unwrap()).collect();
    assert_eq!(seeds, ["5", "6", "5", "6"]);
    let log = std::fs::read_to_string(dir.join("benchmark.log")).unwrap();
    assert!(log.contains("Experiment maze-8x8-seed1\n"), "{log}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_problem_file_exits_2_naming_the_file_and_the_field() {
    let dir = temp_dir("problem", "bad");
    let good = std::fs::read_to_string(repo("benches/problems/maze-2d.json")).unwrap();
    let cases = [
        (
            good.replacen("\"resolution\": 0.01", "\"resolution\": -1", 1),
            "resolution",
        ),
        (
            good.replacen("\"start\": [0.5,0.5]", "\"start\": [0.5]", 1),
            "start: 1 values",
        ),
        (
            good.replacen("\"goal\": [7.5,7.5]", "\"goal\": [7.5,9.5]", 1),
            "goal: outside the bounds",
        ),
        (
            good.replacen("{\"min\":[", "{\"min\":[1,", 1),
            "obstacles[0].min: 3 values",
        ),
        (
            good.replacen("\"format\"", "\"fromat\"", 1),
            "unknown field `fromat`",
        ),
        (good[..good.len() / 2].to_string(), "line "),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad-{i}.json"));
        std::fs::write(&path, text).unwrap();
        let out = mammoth(&["plan", "--problem", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{needle}: {}", stderr(&out));
        let e = stderr(&out);
        assert!(
            e.contains(path.to_str().unwrap()) && e.contains(needle),
            "{needle}: {e}"
        );
    }
    let out = mammoth(&[
        "plan",
        "--problem",
        "benches/problems/maze-2d.json",
        "--fix",
        "x=1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--fix applies to a world"),
        "{}",
        stderr(&out)
    );
    let out = mammoth(&[
        "plan",
        "--world",
        "worlds/gauntlet.toml",
        "--problem",
        "x.json",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = mammoth(&["problem", "cluttered", "--dim", "17"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

/// The head-to-head, shortened: the 2-D maze, FMT* and BFMT* at 1,000 samples, BIT* and
/// Informed RRT* for 0.5 s, 5 trials a side in each of 2 rounds. At equal samples our costs
/// must be OMPL's within the runs' spread, at equal time no higher; every log goes into one
/// database with OMPL's own ompl_benchmark_statistics.
#[test]
fn our_planners_find_ompl_s_costs_on_the_same_problem() {
    let dir = temp_dir("problem", "ompl");
    let json = dir.join("peer.json");
    let ompl_python = common::python_path_for("ompl.ompl_benchmark_statistics", "ompl==2.0.1");
    let mut c = Command::new("python3");
    c.arg(repo("benches/peers/ompl_peer.py"))
        .args(["--problems", "benches/problems/maze-2d.json"])
        .args(["--samples", "1000", "--anytime", "bitstar,informed-rrtstar"])
        .args(["--time-limit", "0.5", "--trials", "5", "--rounds", "2"])
        .arg("--mammoth")
        .arg(env!("CARGO_BIN_EXE_mammoth"))
        .arg("--out")
        .arg(&dir)
        .arg("--json")
        .arg(&json)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    if let Some(p) = &ompl_python {
        c.env("PYTHONPATH", p);
    }
    let out = c.output().expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{stdout}\n{}", stderr(&out));
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        assert_eq!(r["ours"]["success"], 1.0, "{r}");
        assert_eq!(r["ompl"]["success"], 1.0, "{r}");
        assert_eq!(r["as_expected"], true, "{r}");
        assert_eq!(r["ours"]["runs"], 10, "{r}");
    }
    // One database, both sides: 4 planners x 2 sides x 10 runs.
    let query = "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); \
        print(c.execute(\"select count(*) from runs r join plannerConfigs p on r.plannerid = p.id where p.name like '%OMPL%'\").fetchone()[0], \
              c.execute('select count(*) from runs').fetchone()[0])";
    let out = Command::new("python3")
        .args(["-c", query])
        .arg(dir.join("benchmark.db"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "40 80");
    std::fs::remove_dir_all(&dir).ok();
}
