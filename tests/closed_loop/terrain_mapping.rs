//! The on-board terrain map in closed loop (sec. 4.5.2): the RGB-D clouds the twin sends over the
//! in-process link are mapped by the controller; its sensor track (odometry pulled to the
//! localisation) is measured against the twin's
//! ground truth with and without frame-to-frame ICP (eq. 4.46), and the map against the world.

use mammoth::scenario::Scenario;
use mammoth::scenario::run_loop::{CycleView, Observer};
use mammoth::scenario::runner::{RunOptions, run};
use mammoth_perception::MastMount;
use nalgebra::Vector2;

/// The first and last (tracked, true) sensor positions, and the map's worst floor error.
#[derive(Default)]
struct Track {
    first: Option<(nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)>,
    last: Option<(nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)>,
    floor_error: f64,
    clouds: u64,
}

impl Observer for Track {
    fn cycle(&mut self, view: &CycleView) {
        let (Some(mapper), Some(twin)) = (view.controller.mapper(), view.twin) else {
            return;
        };
        let Some(tracked) = mapper.sensor_pose() else {
            return;
        };
        let truth = MastMount::default().world_from_sensor(&twin.body_pose());
        let pair = (tracked.translation.vector, truth.translation.vector);
        self.first.get_or_insert(pair);
        self.last = Some(pair);
        self.clouds = mapper.clouds();
        // Bare floor 1.2 m ahead of the body, left of the rocks' lane: the world's z = 0 there,
        // seen in the map's frame (which started at the estimate's pose).
        let ahead = twin.body_pose().position.xy() + Vector2::new(1.2, -0.9);
        if let (Some(h), Some((t0, g0))) = (mapper.map().height_at(ahead), self.first) {
            let offset = t0.z - g0.z;
            self.floor_error = self.floor_error.max((h.z - offset).abs());
        }
    }
}

fn drive(icp: bool) -> (f64, f64, f64, u64) {
    let dir = std::env::temp_dir().join(format!("mammoth-mapping-{}-{icp}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let world = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/block_on_rocks.toml");
    let path = dir.join("map.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"mapping\"\nworld = {world:?}\nduration_s = 20.0\nstop_when_done = true\n\
             [start]\nposition = [1.5, 1.5]\nheight_m = 0.7\nsteer_deg = [-45.0, 45.0, -45.0, 45.0]\n\
             [controller]\nicp = {icp}\n[camera]\nenabled = true\n\
             [task]\nkind = \"waypoints\"\nmax_speed_mps = 0.1\n\
             waypoints = [{{ x = 3.0, y = 1.5, height_m = 0.7 }}]\n"
        ),
    )
    .unwrap();
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut track = Track::default();
    let r = run(&scenario, &RunOptions::default(), &mut [&mut track]).unwrap();
    let (t0, g0) = track.first.expect("clouds were mapped");
    let (t1, g1) = track.last.expect("clouds were mapped");
    let travelled = (g1 - g0).norm();
    let drift = ((t1 - t0) - (g1 - g0)).norm() / travelled;
    assert!(travelled > 1.0, "drove {travelled} m");
    assert_eq!(r.metrics.link.depth_frames_dropped, 0);
    (drift, travelled, track.floor_error, track.clouds)
}

/// Odometry pulled to the localisation keeps the map's track within a few per cent per metre (on
/// the Mars Lab's sand the tyres, 5 mm flattened on the base, roll about 5 % short of the 0.1 m
/// radius the odometry takes, and each tyre of the rover as built has its own radius, 1 mm
/// apart: 7.2 % here);
/// point-to-point ICP on whole
/// depth clouds does not help on this ground: the floor fills most of each cloud, and a plane
/// sampled by the same pixel grid frame after frame matches itself best with no motion along it,
/// so registration holds the track still while the rover drives (the rover matched FAST features,
/// sec. 4.5.2, which the twin's depth-only camera has not).
#[test]
fn the_sensor_track_drifts_little_per_metre_without_icp_and_icp_slides_on_the_floor() {
    let (odometry, metres, floor, clouds) = drive(false);
    let (registered, _, floor_icp, _) = drive(true);
    println!(
        "over {metres:.2} m and {clouds} clouds: drift {:.1} % per metre without ICP, {:.1} % with it; \
         floor error {:.1} mm, {:.1} mm with ICP",
        100.0 * odometry,
        100.0 * registered,
        1e3 * floor,
        1e3 * floor_icp
    );
    assert!(
        clouds > 300,
        "{clouds} clouds in 20 s at 30 Hz, seen at the 20 Hz cycle"
    );
    assert!(odometry < 0.08, "odometry drift {odometry}");
    assert!(floor < 0.01, "floor error {floor} m");
    assert!(floor_icp.is_finite());
    assert!(
        registered > 0.5,
        "ICP drift {registered}: no longer degenerate, update the docs"
    );
}
