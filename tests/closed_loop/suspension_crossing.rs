//! The actively articulated suspension in closed loop (sec. 4.5, 5.3): a shortened trial 2 crosses
//! the 0.15 m block with its left wheels on the map the controller builds from the twin's
//! RGB-D clouds; and the depth stream reaches the controller over real UDP sockets from
//! `mammoth serve`.

use std::path::{Path, PathBuf};

use crate::common;

use common::Server;
use mammoth::scenario::{CycleView, Observer, RunOptions, Scenario, run};

fn world() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/block_on_rocks.toml")
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mammoth-suspension-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A 1.5 m suspension drive at 0.05 m/s from x = 3.5 m, switched on at once, `duration_s` long;
/// `articulated` off gives rigid legs.
fn short_drive(name: &str, duration_s: f64, articulated: bool) -> PathBuf {
    write(
        &format!("{name}.toml"),
        &format!(
            "name = {name:?}\nworld = {:?}\nduration_s = {duration_s}\n\
             [start]\nposition = [3.5, 1.5]\nheight_m = 0.7\n\
             [task]\nkind = \"suspension\"\nvelocity_mps = 0.05\ndistance_m = 1.5\n\
             lookahead_m = 0.1\nstart_after_m = 0.0\narticulated = {articulated}\n",
            world()
        ),
    )
}

/// `mammoth run SCENARIO FLAG OUT --quiet`, which must end with a verdict (exit 0 or 1).
fn run_writing(scenario: &Path, flag: &str, out: &Path) {
    let run = common::mammoth(&[
        "run",
        scenario.to_str().unwrap(),
        flag,
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(run.status.code().is_some_and(|c| c < 2), "{run:?}");
}

/// Trial 2 of `scenarios/suspension_trial2.toml` (0.05 m/s, d_look 0.1 m, the thighs PWM-limited
/// as in sec. 5.3) from 1.5 m nearer the block, switched on once the rear wheels are on mapped ground (1.5 m, the camera's near edge
/// 0.87 m ahead of the body plus the legs' 0.61 m behind it).
#[test]
fn a_shortened_trial_2_crosses_the_block_with_wheel_1_and_meets_it_with_wheel_2() {
    let path = write(
        "trial2_short.toml",
        &format!(
            "name = \"suspension_short\"\nworld = {:?}\nduration_s = 300.0\nstop_when_done = true\n\
             [controller]\nthigh_control = \"pwm_limited\"\n\
             [start]\nposition = [3.0, 1.5]\nheight_m = 0.7\n\
             [task]\nkind = \"suspension\"\nvelocity_mps = 0.05\ndistance_m = 4.3\n\
             lookahead_m = 0.1\nstart_after_m = 1.5\n",
            world()
        ),
    );
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&scenario, &RunOptions::default(), &mut []).unwrap();
    let m = &r.metrics;
    let s = m.suspension.as_ref().expect("suspension metrics");
    println!(
        "{:.0} s simulated: final x {:.2} m, pitch max {:.1} deg, roll max {:.1} deg, airborne {:.1} s, \
         contact heights {:?}",
        r.sim_time_s,
        m.final_pose.x,
        s.pitch_max_deg,
        s.roll_max_deg,
        s.wheel_airborne_s["total"],
        s.contact_height_max_m
    );
    // Across: the block's back face is at x = 6.2 m; the body ends at least 1 m past it.
    assert!(m.task_done, "the distance was driven");
    assert!(m.final_pose.x > 7.2, "ends at x {}", m.final_pose.x);
    // Wheel 1 went up the block and wheel 2 met its face (the block's top is at 0.15 m; here
    // wheel 2 reaches 0.160 m, and over trial 2's seeds 1-6 it crosses in 2); the right ones
    // met only the rocks (their tops stand up to 4 cm above the floor).
    let h = |leg: &str| s.contact_height_max_m[leg];
    assert!(h("leg1") > 0.14 && h("leg2") > 0.06, "{s:?}");
    // Wheel 1 crossed: on the top for the 8 s the 0.05 m/s takes over the 0.4 m, then down
    // beyond it.
    assert_eq!(s.wheel_crossed["leg1"], 1.0, "{s:?}");
    assert!(s.wheel_on_top_s["leg1"] > 8.0, "{s:?}");
    // The map against the world's true surface: most of what the wheels rolled over was mapped;
    // its datum is the world's within 5 cm here (4.5 cm; up to 6.4 cm over the suspension
    // sweep's 24 mapped runs; 10 cm while the legs' height fix also moved the track by the
    // wheels' sinkage), its heights scatter 10 cm about it (the block's and rocks' faces, and
    // the far field, in the tail).
    let (offset, rmse) = (s.map_height_offset_m.unwrap(), s.map_height_rmse_m.unwrap());
    println!(
        "map: offset {offset:.3} m, rmse {rmse:.3} m, coverage {:.2}",
        s.map_coverage
    );
    assert!(s.map_coverage > 0.7, "{s:?}");
    assert!(offset.abs() < 0.08 && rmse < 0.15, "{s:?}");
    assert!(h("leg3") < 0.04 && h("leg4") < 0.04, "{s:?}");
    // No tip-over: pitch within 20 deg, roll within 20 deg. The peaks depend on how the wheels
    // land on the rocks, which rounding alone changes: here 9.0 and 6.1 deg; over seeds 1-6 of
    // trials 1-3, 2.7-13.9 deg of pitch and 3.4-16.0 deg of roll, within sec. 5.3.2's 7 deg in 6
    // of the 18 runs (README, "Suspension").
    assert!(s.pitch_max_deg < 20.0 && s.roll_max_deg < 20.0, "{s:?}");
    assert_eq!(s.unmapped_cycles, 0);
    // The map's track (odometry and IMU, pulled to the ceiling fixes over 5 s; ICP off) against
    // the truth: 0.3 cm per metre at the end of this run, 16 cm at worst while the wheels slip
    // at the block's face. Frame-to-frame ICP on the depth clouds alone drifts metres (trial 2:
    // 0.67 m/m): on the near-flat sand it pins height, roll and pitch but not the motion along
    // the ground (`icp::tests::on_flat_ground_it_finds_the_height_and_not_the_motion_along_it`).
    let (per_m, max) = (s.track_drift_per_m.unwrap(), s.track_drift_max_m.unwrap());
    println!("track drift {per_m:.4} m/m, at worst {max:.3} m");
    assert!(per_m < 0.03 && max < 0.25, "{s:?}");
}

/// The ablations of sec. 5.3's demonstration: the same drive with rigid legs
/// (`suspension_off`) and without the camera (`suspension_no_camera`, the suspension holds the
/// legs for want of a map) carry trial 2's crossing criteria and fail them. Neither wheel crosses
/// (on the block's top for the time it takes to roll across, then down beyond it): the rover
/// slides around the block instead, off its line.
#[test]
fn the_suspension_s_ablations_fail_the_crossing_criteria() {
    let load = |name: &str| {
        let path = common::repo(&format!("scenarios/{name}.toml"));
        Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
    };
    let trial = load("suspension_trial2");
    let names = ["suspension_off", "suspension_no_camera"];
    let ablations: Vec<Scenario> = names.iter().map(|n| load(n)).collect();
    let results = common::two_at_a_time(&ablations, |s| {
        run(s, &RunOptions::default(), &mut []).unwrap()
    });
    let texts = |s: &Scenario| s.criteria.iter().map(|c| c.name()).collect::<Vec<_>>();
    for (s, r) in ablations.iter().zip(&results) {
        assert_eq!(texts(s), texts(&trial), "{}: the trial's criteria", s.name);
        let m = &r.metrics;
        let sm = m.suspension.as_ref().unwrap();
        println!(
            "{}: crossed {:?}, on top {:?} s, line offset {:.2} m, heading change {:.1} deg",
            s.name,
            sm.wheel_crossed,
            sm.wheel_on_top_s,
            sm.line_offset_max_m,
            sm.heading_change_max_deg
        );
        assert!(!r.pass, "{} passes without its feature", s.name);
        if s.name == "suspension_no_camera" {
            assert_eq!(sm.map_height_rmse_m, None, "no camera, no map");
            assert_eq!(sm.map_coverage, 0.0);
        }
        for wheel in ["leg1", "leg2"] {
            assert_eq!(sm.wheel_crossed[wheel], 0.0, "{}: {wheel} crossed", s.name);
            let failed = r
                .criteria
                .iter()
                .any(|c| c.name == format!("wheel_crossed.{wheel} >= 1") && !c.ok);
            assert!(failed, "{}", s.name);
        }
    }
}

/// Counts the clouds the controller's mapper has taken.
#[derive(Default)]
struct Clouds(u64, usize);

impl Observer for Clouds {
    fn cycle(&mut self, view: &CycleView) {
        if let Some(m) = view.controller.mapper() {
            self.0 = m.clouds();
            self.1 = m.map().len();
        }
    }
}

#[test]
fn depth_clouds_cross_udp_from_mammoth_serve_and_build_the_map() {
    let path = write(
        "depth_udp.toml",
        &format!(
            "name = \"depth_udp\"\nworld = {:?}\nduration_s = 4.0\n\
             [start]\nposition = [3.0, 1.5]\nheight_m = 0.7\n[camera]\nenabled = true\n\
             [task]\nkind = \"hold\"\n",
            world()
        ),
    );
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let speed = 2.0;
    let server = Server::for_scenario(&path, speed);
    let options = server.run_options(speed);
    let mut clouds = Clouds::default();
    let r = run(&scenario, &options, &mut [&mut clouds]).unwrap();
    let _ = server.finish();
    println!(
        "{} clouds, {} voxels, link {:?}",
        clouds.0, clouds.1, r.metrics.link
    );
    // 30 Hz for 4 s, seen at the 20 Hz control cycle: about 80, each of 80 x 60 rays.
    assert!(clouds.0 > 50, "{} clouds", clouds.0);
    assert!(clouds.1 > 1000, "{} voxels", clouds.1);
    assert_eq!(r.metrics.link.corrupt, 0);
}

/// `mammoth run --map-out` writes the controller's terrain map as PLY or PCD: read back here by
/// a reader of each format's header and body, the block stands out of the floor by its 0.15 m.
#[test]
fn the_terrain_map_is_written_as_ply_and_pcd_that_read_back() {
    let scenario = short_drive("map_out", 40.0, false);
    let read_back = |ext: &str| -> Vec<[f64; 3]> {
        let out = scenario.with_extension(ext);
        run_writing(&scenario, "--map-out", &out);
        let text = std::fs::read_to_string(&out).unwrap();
        let (header, body) = match ext {
            "ply" => text.split_once("end_header\n").unwrap(),
            _ => text.split_once("DATA ascii\n").unwrap(),
        };
        let count_key = if ext == "ply" {
            "element vertex "
        } else {
            "POINTS "
        };
        let count: usize = header
            .lines()
            .find_map(|l| l.strip_prefix(count_key))
            .unwrap()
            .parse()
            .unwrap();
        let points: Vec<[f64; 3]> = body
            .lines()
            .map(|l| {
                let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect();
        assert_eq!(points.len(), count, "{ext}: the header counts the points");
        points
    };
    let ply = read_back("ply");
    let pcd = read_back("pcd");
    assert_eq!(ply, pcd, "one map in both formats");
    assert!(ply.len() > 10_000, "{} points", ply.len());
    // The block (x 5.8-6.2, y 1.85-2.35) stands 0.15 m out of the floor around it.
    let mut floor: Vec<f64> = ply
        .iter()
        .filter(|p| (4.5..5.5).contains(&p[0]) && (1.5..2.5).contains(&p[1]))
        .map(|p| p[2])
        .collect();
    floor.sort_by(f64::total_cmp);
    let top: Vec<f64> = ply
        .iter()
        .filter(|p| (5.85..6.15).contains(&p[0]) && (1.9..2.3).contains(&p[1]))
        .map(|p| p[2])
        .collect();
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let step = median(&mut top.clone()) - median(&mut floor);
    assert!(
        (step - 0.15).abs() < 0.04,
        "the block stands {step} m out of the floor"
    );
}

/// A suspension run's recording carries each wheel's contact by the thigh load cells and their
/// filtered force, in a panel of its own beside the v_Cz one.
#[cfg(feature = "rerun")]
#[test]
fn a_suspension_recording_shows_the_wheels_the_load_cells_say_are_down() {
    use mammoth::recording::read_store;
    use rerun::external::re_log_types::StoreKind;
    let scenario = short_drive("recorded", 6.0, true);
    let rrd = scenario.with_extension("rrd");
    run_writing(&scenario, "--rrd", &rrd);
    let data: Vec<String> = read_store(&rrd, StoreKind::Recording)
        .unwrap()
        .iter()
        .map(|c| c.entity_path().to_string())
        .collect();
    for leg in 1..=4 {
        for series in ["down", "force_kn"] {
            let entity = format!("/plots/wheel_load/{series}/leg{leg}");
            assert!(data.contains(&entity), "no {entity}");
        }
    }
    let layout: String = read_store(&rrd, StoreKind::Blueprint)
        .unwrap()
        .iter()
        .map(|c| format!("{c}"))
        .collect();
    assert!(layout.contains("wheels down by the thigh load cells"));
}

/// Two processes running the same suspension scenario and seed write the same metrics, the
/// map's height RMSE to its last bit (it summed over a hash map, whose order each process seeds).
#[test]
fn the_same_suspension_run_in_two_processes_gives_the_same_metrics() {
    let scenario = short_drive("twice", 12.0, true);
    let metrics = |k: u32| {
        let json = scenario.with_extension(format!("{k}.json"));
        run_writing(&scenario, "--json", &json);
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert!(v["metrics"]["suspension"]["map_height_rmse_m"].is_number());
        v["metrics"].to_string()
    };
    assert_eq!(metrics(1), metrics(2));
}
