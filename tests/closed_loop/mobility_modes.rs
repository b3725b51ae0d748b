//! Rowing and inchworming (sec. 4.4) in closed loop: the controller's modes against the twin and
//! against the kinematic model alone, the scenario fields they take, and a shortened
//! `mammoth report mobility-modes`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

use mammoth::scenario::runner::RunResult;
use mammoth::scenario::{RunOptions, Scenario, run};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mammoth-modes-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A mode scenario: `kind` along `direction_deg` for `extent` (a TOML line), from the start the
/// shipped trials use.
fn mode_scenario(kind: &str, direction_deg: f64, extent: &str) -> String {
    let start = if kind == "rowing" {
        "thighs_deg = [55.0, 55.0, 55.0, 55.0]"
    } else {
        // The hips of eq. 4.35 for this direction, the ankles across the legs.
        "thighs_deg = [10.0, 10.0, 10.0, 10.0]\nsteer_deg = [90.0, 90.0, 90.0, 90.0]"
    };
    let hips = match (kind, direction_deg as i64) {
        ("inchworming", 90) => "hips_deg = [45.0, -45.0, 45.0, -45.0]",
        ("inchworming", _) => "hips_deg = [-45.0, 45.0, -45.0, 45.0]",
        _ => "",
    };
    format!(
        "name = \"{kind}_{direction_deg}\"\nseed = 3\nduration_s = 200.0\nstop_when_done = true\n\
         [start]\nposition = [6.0, 4.0]\n{start}\n{hips}\n\
         [task]\nkind = \"{kind}\"\ndirection_deg = {direction_deg:.1}\n{extent}\n"
    )
}

/// Inchworming's no-slip step per cycle, 2 L4 (cos 10 deg - cos 50 deg) (m).
fn inchworm_step(g: &mammoth_kinematics::RoverGeometry) -> f64 {
    2.0 * g.thigh_length * (10f64.to_radians().cos() - 50f64.to_radians().cos())
}

fn load(dir: &Path, name: &str, text: &str) -> Scenario {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn run_with(scenario: &Scenario, kinematic: bool) -> RunResult {
    let options = RunOptions {
        kinematic,
        ..RunOptions::default()
    };
    run(scenario, &options, &mut []).unwrap()
}

/// Two cycles of each mode, forwards and at psi = 90 deg, in the twin: the body advances along
/// the commanded direction, hardly across it, and stays stable; an inchworm goes no further than
/// its no-slip geometry, 2 L4 (cos 10 deg - cos 50 deg) a cycle, but for the scatter of two
/// cycles: the tyres' stick-slip makes them chaotic, and builds that differ only in the order of
/// the multibody's floating-point sums give 0.252-0.308 m a cycle (0.295 m geometry; 21 cycles of
/// `inchworming_trial1` give 0.292 and 0.293 m), so 7 % is allowed. With the free wheels paced by
/// the unloaded screw rate while the loaded screws ran 15 % slower, it went 0.32-0.33 m.
#[test]
fn two_cycles_of_each_mode_advance_the_body_along_the_commanded_direction() {
    let dir = temp_dir("twin");
    let cases: Vec<(String, Scenario)> = [
        ("rowing", 0.0),
        ("rowing", 90.0),
        ("inchworming", 0.0),
        ("inchworming", 90.0),
    ]
    .into_iter()
    .map(|(kind, psi)| {
        let name = format!("{kind}_{psi}");
        let s = load(
            &dir,
            &format!("{name}.toml"),
            &mode_scenario(kind, psi, "cycles = 2"),
        );
        (name, s)
    })
    .collect();
    let results: Vec<(String, RunResult)> =
        common::two_at_a_time(&cases, |(name, sc)| (name.clone(), run_with(sc, false)));
    for (name, r) in &results {
        let m = &r.metrics;
        let mode = m.mobility.as_ref().expect("a mode run measures its cycles");
        let psi: f64 = if name.ends_with("90") {
            90f64.to_radians()
        } else {
            0.0
        };
        let moved = [m.final_pose.x - 6.0, m.final_pose.y - 4.0];
        let across = -moved[0] * psi.sin() + moved[1] * psi.cos();
        println!(
            "{name}: {} cycles, {:.3} m along, {across:.3} m across, {:?} m per cycle, beta min {:.1} deg, {:?} kJ/m",
            mode.cycles,
            mode.distance_along_m,
            mode.distance_per_cycle_m,
            m.beta_min_deg,
            m.energy_per_distance_kj_m
        );
        assert_eq!(mode.cycles, 2, "{name}");
        assert!(m.task_done, "{name}");
        assert!(
            mode.distance_along_m > 0.45,
            "{name}: {} m",
            mode.distance_along_m
        );
        assert!(across.abs() < 0.2, "{name}: {across} m across");
        // Rowing keeps four wheels down. Inchworming with the rover's own thigh control may
        // rock onto three in a lower (see `unsynchronised_thighs_rock_the_inchworm_onto_three_wheels`);
        // it must not tip.
        let floor = if name.starts_with("rowing") {
            20.0
        } else {
            0.0
        };
        assert!(m.beta_min_deg > floor, "{name}: beta {}", m.beta_min_deg);
        assert_eq!(m.stability_stops, 0, "{name}");
        assert!(
            m.energy_per_distance_kj_m.is_some_and(|e| e > 10.0),
            "{name}"
        );
        assert_eq!(m.source, "truth");
        if name.starts_with("inchworming") {
            let inch = inchworm_step(&mammoth_kinematics::RoverGeometry::default());
            let per_cycle = mode.distance_per_cycle_m.unwrap();
            // At most a tenth past the no-slip step: on the Mars Lab's sand the anchored wheels
            // creep 1-3 cm a primitive the way of travel (the free wheels' tread pushes at the
            // commanded rate, and a wheel's velocity loop at 0 rad/s holds no position).
            assert!(
                per_cycle <= 1.10 * inch,
                "{name}: {per_cycle} m per cycle, geometry {inch}"
            );
        }
    }
}

/// The rover's own thigh control beside the synchronising reference it did not have: two
/// inchworm cycles of the rover as built (units seed 1). Driven at 11 mm/s each to its terminal,
/// the unloaded thighs of the light diagonal outrun the loaded ones in a lower (the self-locking
/// screws resist an aiding load), the potentiometers' offsets leave the diagonals unequal, and the
/// rover rocks onto three wheels: the "incline due to thigh linear actuator positions having
/// different stroke values" of sec. 7.2. Paced by the reference, the four stay in step and all
/// four wheels stay down.
#[test]
fn unsynchronised_thighs_rock_the_inchworm_onto_three_wheels() {
    let dir = temp_dir("sync");
    let with = |name: &str, table: &str| {
        let text = mode_scenario("inchworming", 0.0, "cycles = 2")
            .replace("[start]", &format!("{table}\n[start]"));
        load(&dir, &format!("{name}.toml"), &text)
    };
    let cases = [
        ("rover", with("rover", "")),
        (
            "synchronised",
            with(
                "synchronised",
                "[controller]\nthigh_control = \"synchronised\"\n",
            ),
        ),
    ];
    let results = common::two_at_a_time(&cases, |(name, s)| (*name, run_with(s, false)));
    for (name, r) in &results {
        let m = &r.metrics;
        let mode = m.mobility.as_ref().unwrap();
        println!(
            "{name}: beta min {:.1} deg, {:.3} m per cycle",
            m.beta_min_deg,
            mode.distance_per_cycle_m.unwrap()
        );
        assert_eq!(mode.cycles, 2, "{name}");
        match *name {
            "rover" => assert!(m.beta_min_deg < 10.0, "{name}: beta {}", m.beta_min_deg),
            _ => assert!(m.beta_min_deg > 20.0, "{name}: beta {}", m.beta_min_deg),
        }
    }
}

/// The kinematic model alone reproduces the geometry: rowing's reach at q_U = 55 deg and, with
/// the synchronising reference, inchworming's 2 L4 (cos 10 deg - cos 50 deg) per cycle, within
/// 4 %: rowing's hips stop within 1 deg of their terminals (3 % short), inchworming's thigh
/// reference runs onto them. With the rover's own control the wheels follow the thighs' measured
/// rates (the estimator's 0.3 s filter), which lag each start: 10-20 % short.
#[test]
fn kinematic_runs_move_by_the_geometry_and_report_no_energy() {
    let dir = temp_dir("kinematic");
    let g = mammoth_kinematics::RoverGeometry::default();
    let reach = g.hip_to_thigh + g.thigh_length * 55f64.to_radians().cos() + g.thigh_to_steering;
    let inch = inchworm_step(&g);
    let synchronised = "[controller]\nthigh_control = \"synchronised\"\n[start]";
    for (kind, control, expected, short) in [
        ("rowing", "[start]", reach, (0.96, 1.04)),
        ("inchworming", synchronised, inch, (0.96, 1.04)),
        ("inchworming", "[start]", inch, (0.80, 0.90)),
    ] {
        let text = mode_scenario(kind, 0.0, "cycles = 3").replace("[start]", control);
        let s = load(&dir, &format!("{kind}.toml"), &text);
        let r = run_with(&s, true);
        let m = &r.metrics;
        let per_cycle = m.mobility.as_ref().unwrap().distance_per_cycle_m.unwrap();
        println!("{kind}: {per_cycle:.4} m per cycle, geometry {expected:.4}");
        assert_eq!(m.source, "kinematic");
        let ratio = per_cycle / expected;
        assert!(
            ratio > short.0 && ratio < short.1,
            "{kind}: {per_cycle} vs {expected}"
        );
        assert!(m.energy_per_distance_kj_m.is_none() && m.energy_j.is_empty());
        assert!((m.final_pose.y - 4.0).abs() < 1e-6 && m.final_pose.roll.abs() < 1e-6);
    }
}

#[test]
fn bad_mode_fields_are_refused_naming_the_field() {
    let dir = temp_dir("bad");
    let refused = |name: &str, extent: &str| {
        let path = dir.join(name);
        std::fs::write(&path, mode_scenario("rowing", 0.0, extent)).unwrap();
        Scenario::load(&path).unwrap_err().to_string()
    };
    for (extent, field) in [
        ("cycles = 0", "task.cycles"),
        ("cycles = 2.5", "task.cycles"),
        ("cycles = 2\ndistance_m = 1.0", "task.cycles"),
        ("", "task.cycles"),
        ("distance_m = -1.0", "task.distance_m"),
        ("distance_m = nan", "task.distance_m"),
        ("cycles = 2\nhip_rate_dps = -6.0", "task.hip_rate_dps"),
        ("cycles = 2\nhip_rate_dps = nan", "task.hip_rate_dps"),
    ] {
        let e = refused("bad.toml", extent);
        assert!(e.contains(field) && e.contains("bad.toml"), "{extent}: {e}");
    }
    let path = dir.join("inch.toml");
    std::fs::write(
        &path,
        mode_scenario("inchworming", 0.0, "cycles = 1\nthigh_rate_mm_s = 20.0"),
    )
    .unwrap();
    let e = Scenario::load(&path).unwrap_err().to_string();
    assert!(e.contains("task.thigh_rate_mm_s"), "{e}");
}

/// The report on shortened trials (one cycle, 0.3 m drives): both tables with every trial, the
/// plots, and the exit code of the comparison.
#[test]
fn the_mobility_report_writes_both_tables_and_the_plots() {
    let dir = temp_dir("report");
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for entry in std::fs::read_dir(&shipped).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let short = if name.starts_with("rowing") || name.starts_with("inchworming") {
            with_cycles(&text, 2)
        } else if name.starts_with("driving") {
            text.lines()
                .map(|l| {
                    if l.starts_with("waypoints") {
                        "waypoints = [{ x = 3.3, y = 4.0, height_m = 0.7 }]".to_string()
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
        } else {
            continue;
        };
        std::fs::write(scenarios.join(&name), short).unwrap();
    }
    let out = dir.join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["report", "mobility-modes", "--jobs", "2", "--scenarios"])
        .arg(&scenarios)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&status.stdout);
    assert!(matches!(status.status.code(), Some(0 | 1)), "{status:?}");
    let t51 = std::fs::read_to_string(out.join("table_5_1.md")).unwrap();
    let t52 = std::fs::read_to_string(out.join("table_5_2.md")).unwrap();
    assert!(stdout.contains("Table 5.1") && stdout.contains("Table 5.2"));
    for n in 1..=3 {
        assert!(t51.contains(&format!("| rowing_trial{n} | 2 |")), "{t51}");
    }
    assert!(t51.contains("| inchworming_trial2 | 2 |"), "{t51}");
    for n in 1..=6 {
        assert!(t52.contains(&format!("| driving_trial{n} |")), "{t52}");
    }
    for png in [
        "fig5_5_rowing_translation.png",
        "fig5_7_rowing_cycle.png",
        "fig5_9_inchworming_thighs.png",
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000,
            "{png}"
        );
    }
}

/// `text` with its `cycles = N` set to `n` and its duration shortened to match.
fn with_cycles(text: &str, n: u32) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with("cycles = ") {
                format!("cycles = {n}")
            } else if l.starts_with("duration_s = ") {
                format!("duration_s = {:.1}", 45.0 * f64::from(n) + 60.0)
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}
