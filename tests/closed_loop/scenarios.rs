//! Every shipped scenario meets its criteria; a scenario and seed give the same metrics and the
//! same recording; bad scenarios are refused with file, line and field; `mammoth run` exits 0, 1
//! or 2 as the criteria hold, fail, or the input is bad.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

use mammoth::scenario::Scenario;
use mammoth::scenario::{RunOptions, run};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

fn mammoth() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mammoth"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mammoth-test-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn every_shipped_scenario_meets_its_criteria() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenarios_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    // The plan-following trials of Table 7.2 and the rowing and inchworming trials of Table
    // 5.1 are minutes each: `mammoth report plan-following` and `mammoth report mobility-modes`
    // run them (their shortened cuts are tests/closed_loop/plan_following.rs and tests/closed_loop/mobility_modes.rs).
    // Here they must load. The suspension trials of sec. 5.3 (2-3 minutes each) do not yet
    // cross the block in the twin (issue 21): they too must load.
    let long = [
        "plan_following_trial",
        "rowing_trial",
        "inchworming_trial",
        "suspension_",
    ];
    let (trials, files): (Vec<PathBuf>, Vec<PathBuf>) = files.into_iter().partition(|p| {
        p.file_name()
            .is_some_and(|n| long.iter().any(|l| n.to_string_lossy().starts_with(l)))
    });
    assert_eq!(
        trials.len(),
        20,
        "Table 7.2's ten trials, Table 5.1's five, sec. 5.3's three and its two ablations: {trials:?}"
    );
    for t in &trials {
        Scenario::load(t).unwrap_or_else(|e| panic!("{e}"));
    }
    assert!(files.len() >= 15, "{files:?}");
    let results: Vec<(PathBuf, mammoth::scenario::runner::RunResult)> =
        common::two_at_a_time(&files, |path| {
            let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
            let r = run(&scenario, &RunOptions::default(), &mut []).unwrap();
            (path.clone(), r)
        });
    let mut failed = Vec::new();
    for (path, r) in &results {
        let m = &r.metrics;
        println!(
            "{}: {} in {:.1} s sim ({:.1}x); beta min {:.1} deg; goal error {:?} m; heading error max {:?} deg",
            path.file_name().unwrap().to_string_lossy(),
            if r.pass { "PASS" } else { "FAIL" },
            r.sim_time_s,
            r.real_time_factor,
            m.beta_min_deg,
            m.final_position_error_m,
            m.heading_error_max_deg
        );
        for c in r.criteria.iter().filter(|c| !c.ok) {
            failed.push(format!("{}: {} (value {:?})", r.scenario, c.name, c.value));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
    // What the trial files state: with the thighs sharing the load, trials 3 and 4 keep all four
    // wheels down (without it they rode on a diagonal pair, beta -9.6 and -5.5 deg, the body
    // tilted by degrees): beta near the four-wheel footprint's and the body level within 1 deg.
    for (name, beta) in [
        ("kinematic_validation_trial3", 52.2),
        ("kinematic_validation_trial4", 41.5),
    ] {
        let (_, r) = results
            .iter()
            .find(|(_, r)| r.scenario == name)
            .expect("shipped");
        let m = &r.metrics;
        assert!(
            (m.beta_min_deg - beta).abs() < 1.0 && m.attitude_max_deg < 1.0,
            "{name}: beta min {:.2} deg, attitude max {:.2} deg",
            m.beta_min_deg,
            m.attitude_max_deg
        );
    }
}

#[test]
#[cfg(feature = "rerun")]
fn the_same_scenario_and_seed_give_the_same_metrics_and_recording() {
    let dir = temp_dir("determinism");
    let stand = scenarios_dir().join("drive_highway.toml");
    let run_once = |k: u32| {
        let (json, rrd) = (dir.join(format!("{k}.json")), dir.join(format!("{k}.rrd")));
        let out = mammoth()
            .args([
                "run",
                stand.to_str().unwrap(),
                "--quiet",
                "--seed",
                "7",
                "--json",
            ])
            .arg(&json)
            .arg("--rrd")
            .arg(&rrd)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("wall_time_s");
        o.remove("real_time_factor");
        assert!(mammoth::recording::read_chunks(&rrd).unwrap().len() > 100);
        (v.to_string(), std::fs::read(&rrd).unwrap())
    };
    let (json_a, rec_a) = run_once(1);
    let (json_b, rec_b) = run_once(2);
    assert_eq!(json_a, json_b, "the metrics differ between runs");
    assert!(rec_a == rec_b, "the recording files differ between runs");
    // The footer written in place of rerun's own is one the reader accepts and finds consistent.
    use rerun::external::re_log_encoding::RawRrdManifest;
    let manifests = RawRrdManifest::from_rrd_bytes(&rec_a).unwrap();
    // The footer indexes the recording's store (the layout's is read from the stream).
    assert_eq!(manifests.len(), 1);
    manifests[0].sanity_check_heavy().unwrap();
    assert!(json_a.contains("\"seed\":7"));
    // The recording names the seed in force, not the file's.
    let rrd = dir.join("1.rrd");
    let ids: Vec<String> = mammoth::recording::read_messages(&rrd)
        .unwrap()
        .into_iter()
        .filter_map(|m| match m {
            rerun::external::re_log_types::LogMsg::SetStoreInfo(i) => {
                Some(i.info.store_id.recording_id().to_string())
            }
            _ => None,
        })
        .collect();
    assert!(ids.iter().any(|id| id == "drive_highway-seed7"), "{ids:?}");
}

#[test]
#[cfg(feature = "rerun")]
fn a_recording_that_cannot_be_written_fails_with_2_after_the_json_is_written() {
    let dir = temp_dir("unwritable");
    let json = dir.join("metrics.json");
    let out = mammoth()
        .arg("run")
        .arg(scenarios_dir().join("estop.toml"))
        .args(["--quiet", "--json"])
        .arg(&json)
        .args(["--rrd", "/nonexistent-mammoth-dir/run.rrd"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot finish the recording") && err.contains("/nonexistent-mammoth-dir"),
        "{err}"
    );
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(metrics["scenario"], "estop");
}

#[test]
#[cfg(feature = "rerun")]
fn every_recording_carries_its_viewer_layout() {
    use mammoth::recording::{read_messages, read_store};
    use rerun::external::re_log_types::{LogMsg, StoreKind};
    let dir = temp_dir("layout");
    let rrd = dir.join("stand.rrd");
    let out = mammoth()
        .arg("run")
        .arg(scenarios_dir().join("stand.toml"))
        .args(["--quiet", "--rrd"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let layout = read_store(&rrd, StoreKind::Blueprint).unwrap();
    let entities: Vec<String> = layout.iter().map(|c| c.entity_path().to_string()).collect();
    let count = |prefix: &str, end: &str| {
        entities
            .iter()
            .filter(|e| e.starts_with(prefix) && e.ends_with(end))
            .count()
    };
    assert!(entities.iter().any(|e| e == "/viewport"), "{entities:?}");
    assert_eq!(count("/container/", ""), 4, "{entities:?}");
    // A hold on sand: the 3D view, three text views, the seven series every run has and the
    // soil's; no panels for plan following, a mobility mode or the suspension.
    assert_eq!(count("/view/", "/ViewContents"), 12, "{entities:?}");
    assert_eq!(count("/view/", "/EyeControls3D"), 1, "{entities:?}");
    // Every time series' legend hidden, off the lines.
    assert_eq!(count("/view/", "/PlotLegend"), 8, "{entities:?}");
    // The 3D view, its eye following the body, and the grouped time series by name.
    let text: String = layout.iter().map(|c| format!("{c}")).collect();
    for needle in [
        "3D",
        "[/rover/body]",
        "TimeSeries",
        "Hips: position",
        "Wheels: velocity",
        "Currents (A) and total energy (J)",
        "Soil: each wheel's sinkage (mm) and slip ratio",
        "Scenario",
        "Result",
    ] {
        assert!(text.contains(needle), "no {needle:?} in the layout");
    }
    for absent in ["Plan following", "Mobility mode", "Suspension"] {
        assert!(!text.contains(absent), "{absent:?} in a hold's layout");
    }
    // The layout is made the application's default and active one.
    let activation = read_messages(&rrd)
        .unwrap()
        .into_iter()
        .find_map(|m| match m {
            LogMsg::BlueprintActivationCommand(c) => Some(c),
            _ => None,
        })
        .expect("an activation command");
    assert!(activation.make_active && activation.make_default);
    assert_eq!(activation.blueprint_id.kind(), StoreKind::Blueprint);
    // On the Mars Lab's sand the recording shows the ruts and each wheel's sinkage and slip.
    let data: Vec<String> = read_store(&rrd, StoreKind::Recording)
        .unwrap()
        .iter()
        .map(|c| c.entity_path().to_string())
        .collect();
    for entity in [
        "/world/ruts",
        "/plots/soil/sinkage_mm/leg1",
        "/plots/soil/slip/leg4",
    ] {
        assert!(
            data.iter().any(|e| e == entity),
            "no {entity} in the recording"
        );
    }
}

fn refused(name: &str, text: &str) -> String {
    let dir = temp_dir("bad");
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path).unwrap_err().to_string()
}

const HEAD: &str = "name = \"t\"\nduration_s = 5.0\n";
const START: &str = "[start]\nposition = [4.5, 4.0]\n";
const TASK: &str = "[task]\nkind = \"hold\"\n";

#[test]
fn bad_scenarios_are_refused_with_file_line_and_field() {
    let unknown = refused("unknown.toml", &format!("{HEAD}speed = 3\n{START}{TASK}"));
    assert!(
        unknown.contains("unknown.toml:3:") && unknown.contains("speed"),
        "{unknown}"
    );

    let wrong_type = refused(
        "type.toml",
        &format!("name = \"t\"\nduration_s = \"long\"\n{START}{TASK}"),
    );
    assert!(wrong_type.contains("type.toml:2:"), "{wrong_type}");

    let no_world = refused(
        "world.toml",
        &format!("{HEAD}world = \"nowhere.toml\"\n{START}{TASK}"),
    );
    assert!(
        no_world.contains("world.toml:3:")
            && no_world.contains("field `world`")
            && no_world.contains("nowhere.toml"),
        "{no_world}"
    );

    let metric = refused(
        "metric.toml",
        &format!("{HEAD}criteria = [\"beta_min_deg > 0\", \"happiness > 1\"]\n{START}{TASK}"),
    );
    assert!(
        metric.contains("metric.toml:3:")
            && metric.contains("criteria[1]")
            && metric.contains("happiness"),
        "{metric}"
    );

    let actuator = refused(
        "actuator.toml",
        &format!(
            "{HEAD}{START}{TASK}[[faults]]\nkind = \"actuator_limp\"\nat_s = 1.0\nactuator = \"leg5_hip\"\n"
        ),
    );
    assert!(
        actuator.contains("faults[0].actuator") && actuator.contains("leg5_hip"),
        "{actuator}"
    );

    let late = refused(
        "late.toml",
        &format!("{HEAD}{START}{TASK}[[faults]]\nkind = \"estop\"\nat_s = 9.0\n"),
    );
    assert!(late.contains("faults[0].at_s"), "{late}");

    let bias = refused(
        "bias.toml",
        &format!(
            "{HEAD}{START}{TASK}[[faults]]\nkind = \"localisation_bias\"\nat_s = 1.0\nx_m = 9.0\ny_m = 0.0\n"
        ),
    );
    assert!(bias.contains("faults[0].x_m"), "{bias}");

    // Numbers out of their range, NaN and infinity included, are refused at load, never reach
    // the controller (a negative or NaN hip rate once panicked in its clamp).
    for (what, body, field) in [
        (
            "negative hip rate",
            "[task]\nkind = \"teleop\"\ntimeline = [{ at_s = 0.0, hips_deg = [10, 0, 0, 0], hip_rate_dps = -6 }]\n",
            "task.timeline[0].hip_rate_dps",
        ),
        (
            "NaN hip rate",
            "[task]\nkind = \"teleop\"\ntimeline = [{ at_s = 0.0, hip_rate_dps = nan }]\n",
            "task.timeline[0].hip_rate_dps",
        ),
        (
            "infinite velocity",
            "[task]\nkind = \"teleop\"\ntimeline = [{ at_s = 0.0, velocity_mps = [inf, 0] }]\n",
            "task.timeline[0].velocity_mps[0]",
        ),
        (
            "NaN waypoint hip",
            "[task]\nkind = \"waypoints\"\nwaypoints = [{ x = 5, y = 4, height_m = 0.7, hips_deg = [nan, 0, 0, 0] }]\n",
            "task.waypoints[0].hips_deg",
        ),
        (
            "zero speed",
            "[task]\nkind = \"waypoints\"\nmax_speed_mps = 0\nwaypoints = [{ x = 5, y = 4, height_m = 0.7 }]\n",
            "task.max_speed_mps",
        ),
        (
            "NaN epsilon",
            "[task]\nkind = \"waypoints\"\nepsilon = nan\nwaypoints = [{ x = 5, y = 4, height_m = 0.7 }]\n",
            "task.epsilon",
        ),
        (
            "a billion-metre square",
            "[task]\nkind = \"trial\"\nnumber = 1\nt1 = [6.0, 4.5]\nside_m = 1e9\n",
            "task.side_m",
        ),
        (
            "a square off the world",
            "[task]\nkind = \"trial\"\nnumber = 1\nt1 = [6.0, 4.5]\nside_m = 5.0\n",
            "task.side_m",
        ),
        (
            "T1 off the world",
            "[task]\nkind = \"trial\"\nnumber = 1\nt1 = [nan, 4.5]\n",
            "task.t1",
        ),
    ] {
        let message = refused("range.toml", &format!("{HEAD}{START}{body}"));
        assert!(
            message.contains(&format!("field `{field}`")) && message.contains("range.toml:"),
            "{what}: {message}"
        );
    }
    let huge = refused(
        "duration.toml",
        &format!("name = \"t\"\nduration_s = 1e20\n{START}{TASK}"),
    );
    assert!(huge.contains("field `duration_s`"), "{huge}");

    let thigh = refused(
        "thigh.toml",
        &format!("{HEAD}[start]\nposition = [4.5, 4.0]\nthighs_deg = [0, 0, 0, 70]\n{TASK}"),
    );
    assert!(
        thigh.contains("start.thighs_deg") && thigh.contains("thigh 4"),
        "{thigh}"
    );

    let link = refused(
        "link.toml",
        &format!("{HEAD}link = \"tcp://x\"\n{START}{TASK}"),
    );
    assert!(link.contains("field `link`"), "{link}");

    let missing = Scenario::load("scenarios/none.toml")
        .unwrap_err()
        .to_string();
    assert!(
        missing.starts_with("scenarios/none.toml: cannot read"),
        "{missing}"
    );
}

#[test]
fn run_exits_0_when_the_criteria_hold_1_when_one_fails_and_2_for_bad_input() {
    let dir = temp_dir("exit");
    let write = |name: &str, criteria: &str| {
        let path = dir.join(name);
        std::fs::write(
            &path,
            format!("{HEAD}criteria = [{criteria}]\n{START}{TASK}"),
        )
        .unwrap();
        path
    };
    let pass = write("pass.toml", "\"beta_min_deg > 50\"");
    let fail = write("fail.toml", "\"beta_min_deg > 80\"");
    let json = dir.join("out.json");
    let out = mammoth()
        .arg("run")
        .arg(&pass)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("PASS") && stdout.contains("[ok] beta_min_deg > 50"),
        "{stdout}"
    );
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("simulated,"),
        "no progress bar off a terminal"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "scenario",
        "seed",
        "sim_time_s",
        "wall_time_s",
        "real_time_factor",
        "pass",
        "criteria",
        "metrics",
    ] {
        assert!(v.get(key).is_some(), "{key} missing from the JSON");
    }
    let m = &v["metrics"];
    for key in [
        "body_drift_m",
        "body_speed_mean_mps",
        "distance_m",
        "beta_min_deg",
        "final_pose",
        "energy_j_total",
        "energy_j",
    ] {
        assert!(m.get(key).is_some(), "metrics.{key} missing");
    }
    assert_eq!(m["energy_j"].as_object().unwrap().len(), 16);
    assert!(m["energy_j"]["leg1_hip"].as_f64().unwrap() > 0.0);
    for key in ["x", "y", "z", "roll", "pitch", "yaw"] {
        assert!(m["final_pose"][key].is_number());
    }

    // `--json -`: the JSON alone on standard output, the summary moved to standard error.
    let out = mammoth()
        .arg("run")
        .arg(&fail)
        .args(["--json", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], false);
    assert!(String::from_utf8_lossy(&out.stderr).contains("[FAIL] beta_min_deg > 80"));
    let out = mammoth()
        .arg("run")
        .arg(&fail)
        .args(["--json", "-", "--rrd", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));

    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = 3\n").unwrap();
    let out = mammoth().arg("run").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.toml:1:"));
    let out = mammoth()
        .args(["run", "scenarios/stand.toml", "--link", "carrier-pigeon"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--link"));
}

/// `mammoth run A B C --jobs 2`: every file checked first, each result exactly its lone run's
/// (but for the wall time), one summary, the worst status.
#[test]
fn several_scenarios_run_in_parallel_each_as_it_runs_alone() {
    let dir = temp_dir("several");
    let write = |name: &str, seed: u64, criteria: &str| {
        let path = dir.join(name);
        let head = HEAD.replace("\"t\"", &format!("\"{}\"", name.trim_end_matches(".toml")));
        std::fs::write(
            &path,
            format!("{head}seed = {seed}\ncriteria = [{criteria}]\n{START}{TASK}"),
        )
        .unwrap();
        path
    };
    let a = write("a.toml", 1, "\"beta_min_deg > 50\"");
    let b = write("b.toml", 2, "\"beta_min_deg > 50\"");
    let c = write("c.toml", 3, "\"beta_min_deg > 80\"");
    let json = dir.join("all.json");
    let out = mammoth()
        .arg("run")
        .args([&a, &b, &c])
        .args(["--jobs", "2", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "c fails: {stdout}");
    assert!(
        stdout.contains("3 scenarios on 2 threads: 2 pass, 1 fail"),
        "{stdout}"
    );
    let all: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let names: Vec<&str> = all
        .iter()
        .map(|r| r["scenario"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["a", "b", "c"], "in the order given");
    for (path, together) in [&a, &b, &c].into_iter().zip(&all) {
        let out = mammoth()
            .arg("run")
            .arg(path)
            .args(["--json", "-", "--quiet"])
            .output()
            .unwrap();
        let alone: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for key in ["seed", "sim_time_s", "pass", "criteria", "metrics"] {
            assert_eq!(together[key], alone[key], "{}: {key}", path.display());
        }
    }

    // A bad file among them: refused, naming it, before anything runs.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = 3\n").unwrap();
    let _ = std::fs::remove_file(&json);
    let out = mammoth()
        .arg("run")
        .args([&a, &bad])
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.toml:1:"));
    assert!(!json.exists(), "nothing ran");
    for flags in [
        &["--rrd", "x.rrd"][..],
        &["--jobs", "0"],
        &["--link", "udp://127.0.0.1:9"],
    ] {
        let out = mammoth()
            .arg("run")
            .args([&a, &b])
            .args(flags)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flags:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flags[0]), "{flags:?}: {err}");
    }
}

#[test]
#[cfg(not(feature = "rerun"))]
fn without_the_rerun_feature_a_recording_is_refused_naming_the_feature() {
    for flag in [&["--rrd", "run.rrd"][..], &["--connect"][..]] {
        let out = mammoth()
            .arg("run")
            .arg(scenarios_dir().join("stand.toml"))
            .args(flag)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(flag[0])
                && err.contains("built without the rerun feature: rebuild with --features rerun"),
            "{err}"
        );
    }
}

#[test]
fn scenarios_lists_every_file_with_its_description() {
    let out = mammoth()
        .args(["scenarios", "--dir"])
        .arg(scenarios_dir())
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in [
        "stand.toml",
        "drive_highway.toml",
        "estop.toml",
        "link_loss.toml",
        "kinematic_validation_trial5.toml",
    ] {
        assert!(
            text.lines().any(|l| l.contains(name)),
            "{name} not listed:\n{text}"
        );
    }
    assert!(text.lines().all(|l| !l.contains("error:")), "{text}");
}

#[test]
fn the_documented_scenario_example_is_a_valid_scenario() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenarios.md"))
            .unwrap();
    let start = readme
        .find("```toml\nname = \"my_run\"")
        .expect("the example")
        + 8;
    let text = &readme[start..start + readme[start..].find("```").unwrap()];
    // As if saved in scenarios/, where its relative world path points.
    let scenario = Scenario::from_toml(text, scenarios_dir().join("my_run.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scenario.criteria.len(), 3);
    assert_eq!(scenario.faults.len(), 1);
}
