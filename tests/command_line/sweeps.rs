//! `mammoth sweep`: a sweep's cases each equal their lone `mammoth run`; a re-run skips finished
//! cases; shards merged equal the whole sweep run with one job; bad sweeps are refused naming the
//! field, and a merge with missing cases names them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn mammoth(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(args)
        .output()
        .expect("mammoth runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A scratch directory holding a short standing scenario and a sweep of it: 2 durations x 2
/// seeds.
fn scratch(name: &str, sweep_extra: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mammoth-sweeps-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("stand.toml"),
        "name = \"stand_short\"\nduration_s = 1.0\ncriteria = [\"body_drift_xy_m < 0.005\"]\n\
         [start]\nposition = [4.5, 4.0]\nheight_m = 0.7\n[task]\nkind = \"hold\"\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        format!(
            "description = \"test\"\nscenarios = [\"stand.toml\"]\nseeds = [1, 2]\n\
             summary = [\"body_drift_m\"]\n\
             [[grid]]\nfield = \"duration_s\"\nvalues = [0.5, 0.8]\n{sweep_extra}"
        ),
    )
    .unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `mammoth sweep DIR/sweep.toml --out OUT FLAGS...`.
fn sweep(dir: &Path, out: &Path, flags: &[&str]) -> Output {
    let sweep = dir.join("sweep.toml");
    let mut args = vec!["sweep", s(&sweep), "--out", s(out)];
    args.extend_from_slice(flags);
    mammoth(&args)
}

#[test]
fn each_case_is_its_lone_run_and_a_rerun_skips_what_is_done() {
    let dir = scratch("lone", "");
    let out = dir.join("out");
    let o = sweep(&dir, &out, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("4 cases, 0 already done, 4 to run"),
        "{}",
        text(&o)
    );
    // Case 3 is duration 0.8 at seed 2 (grid value, then seed): the same as that scenario run
    // alone with `mammoth run --seed 2`.
    std::fs::write(
        dir.join("lone.toml"),
        std::fs::read_to_string(dir.join("stand.toml"))
            .unwrap()
            .replace("duration_s = 1.0", "duration_s = 0.8"),
    )
    .unwrap();
    let json = dir.join("lone.json");
    let lone = mammoth(&[
        "run",
        s(&dir.join("lone.toml")),
        "--seed",
        "2",
        "--json",
        s(&json),
        "--quiet",
    ]);
    assert!(lone.status.success(), "{}", text(&lone));
    let lone: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let case: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("case-000003.json")).unwrap())
            .unwrap();
    assert_eq!(case["seed"], 2);
    assert_eq!(case["overrides"]["duration_s"], 0.8);
    assert_eq!(case["metrics"], lone["metrics"]);
    assert_eq!(case["pass"], lone["pass"]);
    // Again: nothing to run.
    let again = sweep(&dir, &out, &[]);
    assert!(again.status.success(), "{}", text(&again));
    assert!(
        text(&again).contains("4 already done, 0 to run"),
        "{}",
        text(&again)
    );
    // Merged: a row per case, a row per point with its Wilson interval, and the plots.
    let m = mammoth(&["sweep", "merge", s(&out)]);
    assert!(m.status.success(), "{}", text(&m));
    let csv = std::fs::read_to_string(out.join("cases.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.starts_with("index,point,scenario,seed,duration_s,pass,sim_time_s,"));
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        md.contains("| stand | 0.5 | 2 | 1.00 | 0.34-1.00 |"),
        "{md}"
    );
    assert!(out.join("pass_rate_vs_duration_s.png").exists());
    assert!(out.join("body_drift_m_vs_duration_s.png").exists());
}

/// Four shards started at once, as a job array starts them, into one directory (they all write
/// its manifest), merged, equal the sweep run with one job.
#[test]
fn four_shards_started_at_once_merged_equal_the_sweep_run_with_one_job() {
    let dir = scratch("shards", "");
    let (whole, sharded) = (dir.join("whole"), dir.join("sharded"));
    let o = sweep(&dir, &whole, &["--jobs", "1"]);
    assert!(o.status.success(), "{}", text(&o));
    let sweep_file = dir.join("sweep.toml");
    let shards: Vec<_> = ["1/4", "2/4", "3/4", "4/4"]
        .iter()
        .map(|k| {
            Command::new(env!("CARGO_BIN_EXE_mammoth"))
                .args(["sweep", s(&sweep_file), "--out", s(&sharded), "--shard", k])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("mammoth starts")
        })
        .collect();
    for shard in shards {
        let o = shard.wait_with_output().expect("a shard runs");
        assert!(o.status.success(), "{}", text(&o));
        assert!(text(&o).contains("1 case in shard"), "{}", text(&o));
    }
    for d in [&whole, &sharded] {
        let m = mammoth(&["sweep", "merge", s(d)]);
        assert!(m.status.success(), "{}", text(&m));
    }
    for f in ["cases.csv", "summary.md"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(sharded.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// A sweep with `extra` grid lines is refused with status 2, its message holding `words`.
fn refused(name: &str, extra: &str, words: &[&str]) {
    let dir = scratch(name, extra);
    let o = sweep(&dir, &dir.join("out"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(words.iter().all(|w| text(&o).contains(w)), "{}", text(&o));
}

#[test]
fn bad_sweeps_are_refused_naming_the_field_and_missing_cases_are_named() {
    refused(
        "bad",
        "[[grid]]\nfield = \"task.no_such_field\"\nvalues = [1.0]\n",
        &["no_such_field"],
    );
    refused(
        "range",
        "[[grid]]\nfield = \"task.kind\"\nvalues = [\"fly\"]\n",
        &["sweep.toml", "fly"],
    );
    let dir = scratch("shard", "");
    let o = sweep(&dir, &dir.join("out"), &["--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // One shard of two, then a merge: the missing cases are named.
    let out = dir.join("out");
    let o = sweep(&dir, &out, &["--shard", "1/2"]);
    assert!(o.status.success(), "{}", text(&o));
    let m = mammoth(&["sweep", "merge", s(&out)]);
    assert_eq!(m.status.code(), Some(2), "{}", text(&m));
    assert!(
        text(&m).contains("2 of 4 cases are missing (cases 1, 3)"),
        "{}",
        text(&m)
    );
}

#[test]
fn the_shipped_sweeps_load_with_every_point_checked() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let sweep = mammoth::sweep::Sweep::load(&path).unwrap_or_else(|e| panic!("{e}"));
        names.push((
            path.file_name().unwrap().to_string_lossy().into_owned(),
            sweep.cases.len(),
        ));
    }
    names.sort();
    assert_eq!(
        names,
        [
            ("drive_speed_energy.toml".to_string(), 36),
            ("plan_following_attempts.toml".to_string(), 160),
            ("rover_units.toml".to_string(), 12),
            ("soil_sensitivity.toml".to_string(), 36),
            ("suspension_seeds.toml".to_string(), 30),
            ("trial56_localisation.toml".to_string(), 60)
        ]
    );
    // The localisation sweep's field scales the twin's fixes: 0.15 m a marker at 1.
    let s = mammoth::scenario::Scenario::from_toml(
        "name = \"n\"\nduration_s = 1.0\n[start]\nposition = [4.5, 4.0]\n[task]\nkind = \"hold\"\n\
         [sensors]\nlocalisation_noise_scale = 2.0\n",
        "n.toml",
    )
    .unwrap();
    assert!((s.sensor_noise.localisation.marker - 0.3).abs() < 1e-12);
}

#[test]
fn a_random_sample_draws_the_same_points_for_the_same_seed_within_their_ranges() {
    let extra = "[random]\nsamples = 3\nseed = 9\n\
                 fields = [{ field = \"controller.beta_min_deg\", range = [3.0, 10.0] }]\n";
    let load = || {
        let dir = scratch("random", extra);
        mammoth::sweep::Sweep::load(dir.join("sweep.toml")).unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, b) = (load(), load());
    // 2 grid values x 3 draws x 2 seeds.
    assert_eq!(a.cases.len(), 12);
    assert_eq!(a.fields, ["duration_s", "controller.beta_min_deg"]);
    assert_eq!(a.cases, b.cases);
    let betas: Vec<f64> = a
        .cases
        .iter()
        .map(|c| c.overrides[1].1.as_float().unwrap())
        .collect();
    assert!(betas.iter().all(|b| (3.0..10.0).contains(b)), "{betas:?}");
    // Three distinct draws, each met at both grid values.
    let mut distinct = betas.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    assert_eq!(distinct.len(), 3);
}

/// `sweeps/trial56_localisation.toml` shortened: one seed at the two ends of its noise range.
#[test]
fn the_localisation_sweep_shortened_classifies_every_traverse() {
    let dir = std::env::temp_dir().join(format!("mammoth-sweeps-{}-t56", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/trial56_localisation.toml");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/plan_following_trial56.toml");
    let body = std::fs::read_to_string(shipped)
        .unwrap()
        .replace("{ first = 1, count = 20 }", "[1]")
        .replace("[0.5, 1.0, 2.0]", "[0.5, 2.0]")
        .replace(
            "\"../scenarios/plan_following_trial56.toml\"",
            &format!("{scenario:?}"),
        );
    std::fs::write(dir.join("sweep.toml"), body).unwrap();
    let out = dir.join("out");
    let o = sweep(&dir, &out, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let m = mammoth(&["sweep", "merge", s(&out)]);
    assert!(m.status.success(), "{}", text(&m));
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    println!("{md}");
    // Each point's one traverse is classified as sec. 7.2 does.
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| plan_following_trial56 |"))
        .collect();
    assert_eq!(rows.len(), 2, "{md}");
    for r in rows {
        assert!(
            ["success 1", "partial 1", "stopped 1"]
                .iter()
                .any(|o| r.contains(o)),
            "{r}"
        );
    }
}

/// Part of the localisation's model (docs/localisation.md): glare over a tight gate, where a
/// marker is seen a quarter as often, leaves fewer and worse fixes and makes the same traverse
/// fail more often than under a clean ceiling. `tests/data/gate_glare_sweep.toml`: eight seeds
/// at each of the two.
#[test]
fn a_noisier_localisation_region_makes_a_tight_pass_fail_more_often() {
    let dir = std::env::temp_dir().join(format!("mammoth-sweeps-{}-glare", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gate_glare_sweep.toml");
    let o = mammoth(&["sweep", s(&file), "--out", s(&dir), "--jobs", "2"]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let m = mammoth(&["sweep", "merge", s(&dir)]);
    assert!(m.status.success(), "{}", text(&m));
    let csv = std::fs::read_to_string(dir.join("cases.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (detection, outcome, gap) = (
        column("ceiling.glare.0.detection"),
        column("plan_following.outcome"),
        column("localisation_fix_gap_max_s"),
    );
    // (successes, longest gap between fixes) under the clean ceiling and under the glare.
    let mut arms = [(0, 0.0f64); 2];
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        let arm = usize::from(v[detection] != "1.0");
        arms[arm].0 += usize::from(v[outcome] == "success");
        arms[arm].1 = arms[arm].1.max(v[gap].parse().unwrap());
    }
    println!("clean: {:?}, glare: {:?}", arms[0], arms[1]);
    let ([clean, glare], [clean_gap, glare_gap]) = ([arms[0].0, arms[1].0], [arms[0].1, arms[1].1]);
    assert!(
        glare < clean,
        "{glare} of 8 succeed under glare, {clean} clean"
    );
    assert!(clean >= 6, "the clean gate is passable: {clean} of 8");
    // The mechanism: under the glare too few markers are seen for a fix at times.
    assert!(
        clean_gap < 0.3 && glare_gap > 0.5,
        "{clean_gap} s, {glare_gap} s"
    );
}
