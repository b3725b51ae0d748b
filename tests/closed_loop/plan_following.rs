//! Plan following in the twin (ch. 7), end to end and cheap enough for CI: HBFMT* plans across
//! one step before the run (a leg lifted over it), the follower drives the plan in the twin, and
//! the run's metrics come from the twin's truth: work by sub-space, eq. 7.1 against the plan,
//! electrical energy, contacts and the outcome. A stuck hip spoils the same run.

use mammoth::plan_following::{GOAL_TRUTH_MARGIN, Outcome};
use mammoth::scenario::{CycleView, Observer, RunOptions, Scenario, prepare, run};
use mammoth::scenario::{Fault, FaultKind};
use mammoth::twin::{ActuatorId, ActuatorRole};

/// Watches which wheels the twin has off the ground while the follower carries a leg.
#[derive(Default)]
struct Lifted {
    /// Per leg: cycles with its wheel off the ground.
    off_ground: [u32; 4],
}

impl Observer for Lifted {
    fn cycle(&mut self, view: &CycleView) {
        for leg in 0..4 {
            if !view.contacts.contains(leg) {
                self.off_ground[leg] += 1;
            }
        }
    }
}

fn scenario() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/plan_one_step.toml");
    prepare(&Scenario::load(path).unwrap()).unwrap()
}

#[test]
fn a_plan_with_a_leg_raise_is_followed_to_the_goal_and_measured_on_the_twin() {
    let scenario = scenario();
    let (_, plan) = scenario.task.prepared_plan().expect("a prepared plan task");
    let raised: Vec<usize> = plan.plan.path.iter().filter_map(|w| w.raised_leg).collect();
    assert!(!raised.is_empty(), "the plan lifts a leg over the step");
    let leg = raised[0] - 1;
    // Each raise adds a lift and each lower a set-down and the final step on four wheels.
    assert!(plan.steps.len() > plan.plan.path.len());
    let mut lifted = Lifted::default();
    #[cfg(feature = "rerun")]
    let rrd = std::env::temp_dir().join(format!("mammoth-plan-{}.rrd", std::process::id()));
    #[cfg(feature = "rerun")]
    let mut recorder = mammoth::recording::Recorder::new(&scenario, Some(&rrd), None).unwrap();
    let result = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut lifted];
        #[cfg(feature = "rerun")]
        observers.push(&mut recorder);
        run(&scenario, &RunOptions::default(), &mut observers).unwrap()
    };
    // The recording shows the plan (path, ghosted poses) and the work of plan and twin over tau.
    #[cfg(feature = "rerun")]
    {
        use rerun::external::re_log_types::StoreKind;
        recorder.finish(&result).unwrap();
        let store = mammoth::recording::read_store(&rrd, StoreKind::Recording).unwrap();
        let entities: Vec<String> = store.iter().map(|c| c.entity_path().to_string()).collect();
        for e in [
            "/world/plan/path",
            "/world/plan/poses",
            "/plots/plan_work/plan/translation",
            "/plots/plan_work/twin/q_u1",
        ] {
            assert!(entities.iter().any(|x| x == e), "no {e} in {entities:?}");
        }
        // Its layout has the plan's panel, and none for the tasks the run does not have.
        let layout: String = mammoth::recording::read_store(&rrd, StoreKind::Blueprint)
            .unwrap()
            .iter()
            .map(|c| format!("{c}"))
            .collect();
        assert!(layout.contains("Plan following: accumulated work"));
        assert!(!layout.contains("Mobility mode") && !layout.contains("Suspension:"));
        std::fs::remove_file(&rrd).ok();
    }
    let m = result.metrics.plan_following.as_ref().unwrap();
    println!("{}", serde_json::to_string_pretty(m).unwrap());
    assert!(result.pass, "{:?}", result.criteria);
    assert_eq!(m.outcome, Outcome::Success, "{:?}", m.obstacle_contacts);
    assert!(!m.tipped_over);
    // The wheel the plan lifts is off the ground in the twin for a while (5 s at least), and no
    // other is.
    assert!(lifted.off_ground[leg] > 100, "{:?}", lifted.off_ground);
    for other in (0..4).filter(|&l| l != leg && !raised.contains(&(l + 1))) {
        assert!(lifted.off_ground[other] < 10, "{:?}", lifted.off_ground);
    }
    // Eq. 6.2 on the twin's trajectory, near the plan's cost; the split covers every sub-space.
    let plan_cost = plan.plan.cost_kj.unwrap();
    assert!((m.plan_cost_kj - plan_cost).abs() < 1e-12);
    let ratio = m.mechanical_work_kj / plan_cost;
    assert!((0.85..1.25).contains(&ratio), "work/plan {ratio}");
    assert_eq!(m.mechanical_work_kj_by_subspace.len(), 11);
    let split: f64 = m.mechanical_work_kj_by_subspace.values().sum();
    assert!((split - m.mechanical_work_kj).abs() < 1e-9);
    // The raised thigh's work is in its own sub-space: up and down again, at least 2 x 20 deg.
    let thigh = m.mechanical_work_kj_by_subspace[&format!("q_u{}", leg + 1)];
    assert!(thigh > 0.034 * 2.0 * 20f64.to_radians(), "{thigh}");
    // Eq. 7.1 is computed for every sub-space; the translation follows the plan closely.
    assert!(m.rmse_by_subspace_j.values().all(|v| v.is_finite()));
    assert!(m.nrmse_by_subspace["translation"].unwrap() < 0.2);
    // Electrical energy far above the mechanical work, and every group spends some.
    assert!(m.electrical_energy_kj > 3.0 * m.mechanical_work_kj);
    let g = m.electrical_energy_kj_by_group;
    assert!(g.hips > 0.0 && g.thighs > 0.0 && g.ankles > 0.0 && g.wheels > 0.0);
    let t = m.traverse_time_s.unwrap();
    assert!(t > 60.0 && t < result.sim_time_s, "{t}");
}

/// The outcome is the truth's. With every localisation fix shifted 0.3 m back along the
/// corridor once the step is behind the rover (a fiducial map surveyed wrong over the yard's far
/// end), the controller drives its estimate to the goal and stops there with the truth about
/// 0.3 m beyond it, and that is no success. The same run without the shift succeeds.
#[test]
fn a_goal_reached_only_by_the_estimate_is_not_a_success() {
    let good = scenario();
    let outcome = |s: &Scenario| {
        let r = run(s, &RunOptions::default(), &mut []).unwrap();
        let m = r.metrics.plan_following.unwrap();
        let end = m.traverse_end_s;
        (m.outcome, m.goal_error_true, m.stopped_because, r.pass, end)
    };
    let (ok, ok_error, _, ok_passed, end) = outcome(&good);
    assert_eq!(ok, Outcome::Success);
    assert!(ok_error.unwrap() <= 0.05 + GOAL_TRUTH_MARGIN);
    assert!(ok_passed);
    let mut biased = good.clone();
    biased.faults = vec![Fault {
        at: end - 60.0,
        kind: FaultKind::LocalisationBias([-0.3, 0.0]),
    }];
    let (bad, bad_error, why, bad_passed, _) = outcome(&biased);
    println!("{ok:?} {ok_error:?} at {end:.1} s / {bad:?} {bad_error:?}: {why:?}");
    assert_eq!(bad, Outcome::Stopped, "{why:?}");
    let error = bad_error.expect("the estimate reached the goal");
    assert!((0.2..0.4).contains(&error), "{error}");
    assert!(why.unwrap().contains("its estimate was at the goal"));
    assert!(!bad_passed, "outcome_success >= 1 fails");
}

#[test]
fn a_stuck_hip_stops_the_follower_and_spoils_the_match_with_the_plan() {
    let good = scenario();
    let mut bad = good.clone();
    // The hip that turns most in the plan seizes after 5 s.
    let (_, plan) = good.task.prepared_plan().expect("a prepared plan task");
    let travel = |leg: usize| {
        plan.plan
            .path
            .windows(2)
            .map(|w| (w[1].hips_deg[leg] - w[0].hips_deg[leg]).abs())
            .sum::<f64>()
    };
    let leg = (0..4)
        .max_by(|&a, &b| travel(a).total_cmp(&travel(b)))
        .unwrap();
    bad.faults = vec![Fault {
        at: 5.0,
        kind: FaultKind::ActuatorStuck(ActuatorId::new(leg, ActuatorRole::Hip)),
    }];
    let rmse = |s: &Scenario| {
        let r = run(s, &RunOptions::default(), &mut []).unwrap();
        let m = r.metrics.plan_following.unwrap();
        (
            m.rmse_by_subspace_j.values().sum::<f64>(),
            m.outcome,
            m.stopped_because,
        )
    };
    let (ok, ok_outcome, _) = rmse(&good);
    let (stuck, outcome, why) = rmse(&bad);
    println!("rmse {ok:.1} J -> {stuck:.1} J, {outcome:?}: {why:?}");
    assert_eq!(ok_outcome, Outcome::Success);
    assert_eq!(outcome, Outcome::Stopped);
    assert!(why.is_some());
    assert!(stuck > 1.5 * ok, "{stuck} vs {ok}");
}

#[test]
fn a_plan_written_by_mammoth_plan_is_read_back_by_a_plan_task_and_bad_ones_are_refused() {
    let dir = std::env::temp_dir().join(format!("mammoth-plan-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args([
            "plan",
            "--world",
            &format!("{data}/one_step.toml"),
            "--seed",
            "1",
        ])
        .arg("--json")
        .arg(dir.join("plan.json"))
        .arg("--path-out")
        .arg(dir.join("plan.path"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    // The path matrix: one 13-value state a line, as OMPL's printAsMatrix prints one.
    let matrix = std::fs::read_to_string(dir.join("plan.path")).unwrap();
    assert!(
        matrix
            .lines()
            .all(|l| l.split_whitespace().count() == 13 && l.ends_with(' '))
    );
    let scenario = |task: &str| {
        format!(
            "name = \"from_file\"\nworld = \"{data}/one_step.toml\"\nduration_s = 10.0\n\
             [start]\nposition = [1.2, 1.05]\nheight_m = 0.6\n[task]\nkind = \"plan\"\n{task}\n"
        )
    };
    let path = dir.join("s.toml");
    let from_file = Scenario::from_toml(&scenario("plan_file = \"plan.json\""), &path).unwrap();
    let planned = prepare(
        &Scenario::from_toml(&scenario("planner = \"hbfmt\"\nplanner_seed = 1"), &path).unwrap(),
    )
    .unwrap();
    let steps = |s: &Scenario| s.task.prepared_plan().expect("planned").1.steps.clone();
    // The file and the planner give the same follower path; so does the path matrix, and the
    // same run to the bit.
    assert_eq!(steps(&from_file), steps(&planned));
    let from_matrix = Scenario::from_toml(&scenario("plan_file = \"plan.path\""), &path).unwrap();
    assert_eq!(steps(&from_matrix), steps(&planned));
    assert_eq!(
        matrix.lines().count(),
        from_matrix.task.prepared_plan().unwrap().1.plan.path.len()
    );
    let end = |s: &Scenario| {
        let r = run(s, &RunOptions::default(), &mut []).unwrap();
        let p = r.metrics.final_pose;
        let pose = [p.x, p.y, p.z, p.roll, p.pitch, p.yaw].map(f64::to_bits);
        (pose, r.metrics.energy_j_total.to_bits())
    };
    assert_eq!(end(&from_matrix), end(&from_file));
    // Bad input: each names the field, and the file and line where it can.
    std::fs::write(dir.join("broken.json"), "{\n  \"world\": 3\n}\n").unwrap();
    let failed = std::fs::read_to_string(dir.join("plan.json"))
        .unwrap()
        .replace("\"success\": true", "\"success\": false");
    std::fs::write(dir.join("failed.json"), failed).unwrap();
    let first = matrix.lines().next().unwrap();
    std::fs::write(dir.join("short.path"), format!("{first}\n1 2 3\n")).unwrap();
    std::fs::write(dir.join("word.path"), first.replacen("1.2", "x", 1)).unwrap();
    let raised = format!("{}7 \n{first}\n", first.trim_end().trim_end_matches("-1"));
    std::fs::write(dir.join("leg.path"), raised).unwrap();
    for (task, wanted) in [
        (
            "plan_file = \"missing.json\"",
            "missing.json: cannot read the plan",
        ),
        ("plan_file = \"broken.json\"", "broken.json:2"),
        ("plan_file = \"short.path\"", "short.path:2: 3 values"),
        (
            "plan_file = \"word.path\"",
            "word.path:1: `x` is not a number",
        ),
        ("plan_file = \"leg.path\"", "leg.path:1: raised leg 7"),
        ("plan_file = \"failed.json\"", "found no path"),
        (
            "plan_file = \"plan.json\"\nsamples = 10",
            "field `task.samples`",
        ),
        (
            "planner = \"hbfmt\"\nfix = { q_h9 = 0.0 }",
            "field `task.fix.q_h9`",
        ),
        ("planner = \"astar\"", "field `task.planner`"),
        ("planner = \"hbfmt\"\nsamples = 1", "field `task.samples`"),
        (
            "planner = \"hbfmt\"\nr_tunnel_kj = nan",
            "field `task.r_tunnel_kj`",
        ),
        ("", "needs plan_file"),
    ] {
        let e = Scenario::from_toml(&scenario(task), &path).unwrap_err();
        assert!(e.to_string().contains(wanted), "{task}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_report_runs_its_trials_and_writes_the_table_the_json_and_the_figures() {
    // The report's machinery on a cheap stand-in for trial 56: the one-step corridor.
    let dir = std::env::temp_dir().join(format!("mammoth-report-{}", std::process::id()));
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
    let text = std::fs::read_to_string(format!("{data}/plan_one_step.toml"))
        .unwrap()
        .replace(
            "world = \"one_step.toml\"",
            &format!("world = \"{data}/one_step.toml\""),
        );
    std::fs::write(scenarios.join("plan_following_trial56.toml"), text).unwrap();
    let out_dir = dir.join("out");
    // `mammoth report plan-following --trials 56 EXTRA... --scenarios DIR --out DIR`.
    let report = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_mammoth"))
            .args(["report", "plan-following", "--trials", "56"])
            .args(extra)
            .arg("--scenarios")
            .arg(&scenarios)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap()
    };
    let out = report(&[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(0));
    assert!(
        stdout.contains("| 56 | One step | success | 0 | no |"),
        "{stdout}"
    );
    for file in [
        "plan_following.md",
        "plan_following.json",
        "fig7_4a_nrmse.png",
        "fig7_4b_rmse.png",
        "fig7_5_work.png",
        "fig7_6_energy.png",
        "fig7_7_trial56.png",
    ] {
        let len = std::fs::metadata(out_dir.join(file)).map_or(0, |m| m.len());
        assert!(len > 500, "{file}: {len} bytes");
    }
    // Attempts: the stand-in twice, planned with seeds 0 and 1, and the outcomes' counts, with
    // recovery on.
    let out = report(&["--attempts", "2", "--replan-on-stop"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let row = stdout
        .lines()
        .find(|l| l.starts_with("| 56 |"))
        .unwrap_or_else(|| panic!("{stdout}"));
    let counts: Vec<u32> = row
        .split('|')
        .skip(2)
        .take(4)
        .map(|c| c.trim().parse().unwrap())
        .collect();
    assert_eq!(counts.iter().sum::<u32>(), 2, "{row}");
    assert!(
        stdout.contains("| rover, 66 attempts (sec. 7.2) | 10 | 7 | 21 | 5 |"),
        "{stdout}"
    );
    // With recovery asked for, the outcomes without and with it: neither attempt stopped.
    let recovery: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| without recovery |") || l.starts_with("| with recovery |"))
        .collect();
    assert_eq!(recovery.len(), 2, "{stdout}");
    assert!(
        recovery[1].ends_with("| 0 |"),
        "no replans: {}",
        recovery[1]
    );
    let runs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("attempts.json")).unwrap())
            .unwrap();
    let seeds: Vec<u64> = runs
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["seed"].as_u64().unwrap())
        .collect();
    assert_eq!(seeds, [3, 4], "the scenario's seed + the attempt");
    assert!(
        std::fs::metadata(out_dir.join("attempts.png"))
            .unwrap()
            .len()
            > 500
    );
    // A trial the table does not have is refused, naming the flag.
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["report", "plan-following", "--trials", "57", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--trials: 57"));
    std::fs::remove_dir_all(&dir).ok();
}

/// A plan task's estimator fuses the fixes as the rover's robot_localization did in ch. 7, any
/// other task's weights its odometry (docs/localisation.md); a scenario may choose, and a bad
/// choice or a bad ceiling is refused naming the file and the field.
#[test]
fn a_plan_task_fuses_the_localisation_as_the_rover_did_and_bad_choices_are_named() {
    use mammoth_control::estimator::{EstimatorConfig, Fusion};
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
    let path = std::path::Path::new(data).join("fusion.toml");
    let text = |controller: &str, task: &str| {
        format!(
            "name = \"f\"\nworld = \"one_step.toml\"\nduration_s = 1.0\n{controller}\
             [start]\nposition = [1.2, 1.05]\nheight_m = 0.6\n[task]\n{task}\n"
        )
    };
    let plan = "kind = \"plan\"\nplan_file = \"gate.path\"";
    let fusion = |controller: &str, task: &str| {
        Scenario::from_toml(&text(controller, task), &path)
            .unwrap()
            .controller
            .estimator
    };
    assert_eq!(fusion("", plan), EstimatorConfig::of(Fusion::RoverEkf));
    assert_eq!(
        fusion("", "kind = \"hold\""),
        EstimatorConfig::of(Fusion::OdometryWeighted)
    );
    assert_eq!(
        fusion(
            "[controller]\nlocalisation_fusion = \"odometry_weighted\"\n",
            plan
        ),
        EstimatorConfig::of(Fusion::OdometryWeighted)
    );
    for (table, field) in [
        (
            "[controller]\nlocalisation_fusion = \"kalman\"\n",
            "controller.localisation_fusion",
        ),
        ("[ceiling]\ngrid = [0, 3]\n", "ceiling.grid"),
        (
            "[ceiling]\nglare = [{ name = \"g\", center = [1.0, 1.0], radius_m = 1.0, detection = 2.0 }]\n",
            "ceiling.glare[0].detection",
        ),
    ] {
        let e = Scenario::from_toml(&text(table, "kind = \"hold\""), &path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("fusion.toml") && e.contains(field),
            "{table}: {e}"
        );
    }
    // Recovery's settings likewise.
    for (task, field) in [
        (
            format!("{plan}\nreplan_on_stop = true\nmax_replans = 0"),
            "task.max_replans",
        ),
        (format!("{plan}\nmax_replans = 2"), "task.max_replans"),
    ] {
        let e = Scenario::from_toml(&text("", &task), &path)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{task}: {e}");
    }
    let gate =
        text("", &format!("{plan}\nreplan_on_stop = true")).replace("one_step.toml", "gate.toml");
    let e = Scenario::from_toml(&gate, &path).unwrap_err().to_string();
    assert!(
        e.contains("task.replan_on_stop") && e.contains("[planning]"),
        "{e}"
    );
}

/// Recovery (`replan_on_stop`): the fixes fall silent for 12 s mid-traverse, the controller
/// holds the rover, and after `stall_s` of no progress the follower has stopped. Without
/// recovery that ends the run, stopped. With it the rover plans again from its estimate and
/// reaches the goal; until the stop the two runs are the same to the bit.
#[test]
fn a_replan_after_a_stop_reaches_the_goal_that_the_stop_alone_does_not() {
    use mammoth::plan_following::PlanRequest;
    use mammoth::scenario::SensorStream;
    let mut without = scenario();
    if let mammoth::scenario::TaskSpec::Plan(task) = &mut without.task {
        task.stall_s = 8.0;
    }
    without.faults = vec![Fault {
        at: 20.0,
        kind: FaultKind::SensorDropout(SensorStream::Localisation, 12.0),
    }];
    let mut with = without.clone();
    if let mammoth::scenario::TaskSpec::Plan(task) = &mut with.task {
        task.replan = Some((
            PlanRequest {
                seed: 1,
                ..PlanRequest::default()
            },
            3,
        ));
    }
    let go = |s: &Scenario| {
        let r = run(s, &RunOptions::default(), &mut []).unwrap();
        (r.metrics.plan_following.unwrap(), r.pass)
    };
    let (stopped, stopped_pass) = go(&without);
    let (recovered, recovered_pass) = go(&with);
    println!(
        "without: {:?} ({:?}); with: {:?} after {:?}",
        stopped.outcome, stopped.stopped_because, recovered.outcome, recovered.replans
    );
    assert_eq!(stopped.outcome, Outcome::Stopped);
    assert!(stopped.replans.is_empty() && !stopped_pass);
    let why = stopped.stopped_because.unwrap();
    assert!(why.contains("localisation stream fell silent"), "{why}");
    assert_eq!(recovered.outcome, Outcome::Success);
    assert!(recovered_pass);
    assert_eq!(recovered.replans.len(), 1);
    let replan = &recovered.replans[0];
    assert!(replan.cost_kj.is_some() && replan.because == why);
    // The same run until the stop: it is where the run without recovery ended.
    assert!((replan.at_s - stopped.traverse_end_s).abs() < 1e-9);
}
