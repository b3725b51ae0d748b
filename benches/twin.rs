//! The twin's speed: one simulated second (500 physics steps with all 16 actuator models) of
//! the rover standing at Table 7.1's start and driving the highway at 22.1 RPM. The real-time
//! factor is 1 s divided by the time per iteration. Target (issue 3): 100x on one core.
//! Run with `cargo bench --bench twin`; the measured figures are in BENCHMARKS.md.
//!
//! `twin_with_camera` is the cost of the RGB-D camera (issue 21: within 25 % of the twin's
//! speed without it): one simulated second standing on the sec. 5.3 block-on-rocks world, with
//! no camera, and with the camera's 30 frames at the default and at full resolution.
//!
//! `suspension_closed_loop` is the whole closed loop of sec. 5.3's suspension (issue 40: the
//! camera and the mapper within 1.5x of the same drive without them): 20 simulated seconds of
//! the shortened trial 2 from 3 m before the block, the controller, its terrain map and the twin,
//! with the camera and without it (the legs then held for want of a map).

use std::f64::consts::TAU;

use criterion::{Criterion, criterion_group, criterion_main};
use mammoth::twin::actuators::dxl_pro::DxlCommand;
use mammoth::twin::rover_build::RoverBuild;
use mammoth::twin::{ActuatorId, ActuatorRole, StartState, Twin};

fn twin(drive: bool) -> Twin {
    let mut start = StartState::table_7_1();
    start.pose.position.x = 1.5;
    if drive {
        start.steer = [-45.0f64, 45.0, 135.0, -135.0].map(f64::to_radians);
    }
    let mut t = Twin::new(
        mammoth::default_world(),
        &mammoth::default_robot(),
        RoverBuild::default(),
        &start,
        1,
    )
    .expect("the Table 7.1 start stands");
    if drive {
        for leg in 0..4 {
            let id = ActuatorId {
                leg,
                role: ActuatorRole::Wheel,
            };
            t.command_rotary(
                id,
                DxlCommand {
                    position: 0.0,
                    velocity: 22.1 * TAU / 60.0,
                },
            );
        }
    }
    t.advance(1.0);
    t
}

fn one_simulated_second(c: &mut Criterion) {
    let mut group = c.benchmark_group("twin_one_simulated_second");
    group.sample_size(10);
    for (name, drive) in [("standing", false), ("driving", true)] {
        let mut t = twin(drive);
        group.bench_function(name, |b| {
            b.iter(|| {
                // Keep driving along the highway: restart before the far wall.
                if t.body_pose().position.x > 14.0 {
                    t = twin(drive);
                }
                t.advance(1.0)
            })
        });
    }
    group.finish();
}

fn with_camera(c: &mut Criterion) {
    use mammoth::twin::depth_camera::TwinCamera;
    use mammoth_perception::{DepthCamera, MastMount, Resolution};
    use rand::SeedableRng;

    let world = mammoth_world::World::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/block_on_rocks.toml"),
    )
    .expect("the shipped world loads");
    // On the rock bed, the block and the rocks in view.
    let mut start = StartState::table_7_1();
    start.pose.position.x = 4.0;
    start.pose.position.y = 1.5;
    let mut t = Twin::new(
        world,
        &mammoth::default_robot(),
        RoverBuild::default(),
        &start,
        1,
    )
    .expect("the start stands");
    t.advance(1.0);
    let mut group = c.benchmark_group("twin_with_camera");
    group.sample_size(10);
    for (name, resolution) in [
        ("no_camera", None),
        ("default_80x60", Some(Resolution::DEFAULT)),
        ("vga_640x480", Some(Resolution::VGA)),
    ] {
        let mut camera = resolution.map(|resolution| {
            TwinCamera::new(
                DepthCamera {
                    resolution,
                    ..DepthCamera::default()
                },
                MastMount::default(),
            )
        });
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        group.bench_function(name, |b| {
            b.iter(|| {
                // 500 steps with a frame every 1/30 s, as the bus takes them.
                for k in 0..500u32 {
                    if let Some(cam) = &mut camera
                        && k * 30 % 500 < 30
                    {
                        std::hint::black_box(cam.capture(&t, &mut rng));
                    }
                    t.step();
                }
            })
        });
    }
    group.finish();
}

fn suspension_closed_loop(c: &mut Criterion) {
    use mammoth::scenario::{RunOptions, Scenario, run};
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/block_on_rocks.toml");
    let mut group = c.benchmark_group("suspension_closed_loop");
    group.sample_size(10);
    for (name, camera) in [("no_camera", false), ("camera_and_map", true)] {
        let text = format!(
            "name = \"bench\"\nworld = {world:?}\nduration_s = 20.0\n\
             [controller]\nthigh_control = \"pwm_limited\"\n\
             [start]\nposition = [3.0, 1.5]\nheight_m = 0.7\n[camera]\nenabled = {camera}\n\
             [task]\nkind = \"suspension\"\nvelocity_mps = 0.05\ndistance_m = 4.3\n\
             lookahead_m = 0.1\nstart_after_m = 0.5\n"
        );
        let scenario = Scenario::from_toml(&text, "bench.toml").expect("the bench's scenario");
        group.bench_function(name, |b| {
            b.iter(|| run(&scenario, &RunOptions::default(), &mut []).expect("runs"))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    one_simulated_second,
    with_camera,
    suspension_closed_loop
);
criterion_main!(benches);
