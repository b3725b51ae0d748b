//! The twin's RGB-D camera (sec. 3.2.4): depths by ray casting against a plane at a known
//! distance, its range limits, and the thesis's placement that keeps the front legs out of view.

use mammoth::twin::depth_camera::TwinCamera;
use mammoth::twin::rover_build::RoverBuild;
use mammoth::twin::{StartState, Twin};
use mammoth_kinematics::BodyPose;
use mammoth_perception::{DepthCamera, MastMount, Resolution};
use mammoth_world::World;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A flat floor at z = 0, 12 m x 8 m, nothing on it.
fn flat() -> World {
    World::from_toml(
        "name = \"flat\"\nsize = [12.0, 8.0]\n[terrain]\nresolution = 0.05\nfriction = 0.8\n",
        "flat.toml",
    )
    .expect("a valid world")
}

fn standing(height: f64) -> Twin {
    standing_with_hips(height, [0.0; 4])
}

fn standing_with_hips(height: f64, hips: [f64; 4]) -> Twin {
    let start = StartState {
        pose: BodyPose::new(3.0, 4.0, height, 0.0, 0.0, 0.0),
        hips,
        ..StartState::table_7_1()
    };
    let mut twin = Twin::new(
        flat(),
        &mammoth::default_robot(),
        RoverBuild::default(),
        &start,
        1,
    )
    .unwrap();
    // rapier's query pipeline is the broad phase's tree, built by the first step.
    twin.advance(0.1);
    twin
}

fn exact(resolution: Resolution) -> DepthCamera {
    DepthCamera {
        resolution,
        noise_scale: 0.0,
        ..DepthCamera::default()
    }
}

#[test]
fn a_plane_at_a_known_distance_gives_its_depths_and_count() {
    let twin = standing(0.7);
    let camera = exact(Resolution {
        width: 64,
        height: 48,
    });
    let mount = MastMount::default();
    let mut cam = TwinCamera::new(camera, mount);
    let cloud = cam.capture(&twin, &mut ChaCha8Rng::seed_from_u64(1));
    let sensor = mount.world_from_sensor(&twin.body_pose());
    // Expected: each pixel ray meets z = 0 at the depth where its world z vanishes; counted when
    // that depth is within range and the incidence within the limit.
    let mut expected = 0;
    for ray in camera.pixel_rays() {
        let dir = sensor.rotation * ray;
        if dir.z >= 0.0 {
            continue;
        }
        let depth = -sensor.translation.z / dir.z;
        let incidence = (dir.normalize().z.abs()).acos();
        if camera.returns(depth, incidence) {
            expected += 1;
        }
    }
    assert!(
        expected > 1000,
        "the floor fills most of the image ({expected})"
    );
    assert_eq!(cloud.points.len(), expected);
    for p in cloud.points_m() {
        let w = sensor * p;
        assert!(w.z.abs() < 1e-5, "a floor point at z = {}", w.z);
        assert!((0.8..=3.5).contains(&p.z));
    }
}

#[test]
fn nothing_beyond_range_and_noise_as_modelled() {
    // Raised so that the whole floor lies beyond 3.5 m: no return at all.
    let mut high = TwinCamera::new(
        exact(Resolution::DEFAULT),
        MastMount {
            position: nalgebra::Vector3::new(0.2, 0.0, 3.0),
            ..MastMount::default()
        },
    );
    assert!(
        high.capture(&standing(0.7), &mut ChaCha8Rng::seed_from_u64(1))
            .points
            .is_empty()
    );
    // With the published noise, the floor's points have the modelled spread: each point's
    // height above the floor is its depth error along its ray (axial noise, then the disparity
    // step's rounding, uniform over the step) plus its lateral shift across the image, each seen
    // through that direction's world z.
    let twin = standing(0.7);
    let camera = DepthCamera::default();
    let mount = MastMount::default();
    let mut cam = TwinCamera::new(camera, mount);
    let cloud = cam.capture(&twin, &mut ChaCha8Rng::seed_from_u64(2));
    let sensor = mount.world_from_sensor(&twin.body_pose());
    let fb = camera.vga_focal_length() * camera.baseline;
    let (mut sum, mut n) = (0.0, 0.0);
    for p in cloud.points_m() {
        let ray = p.coords / p.z;
        let dir = sensor.rotation * ray;
        let truth = -sensor.translation.z / dir.z;
        let incidence = dir.normalize().z.abs().acos();
        // Depths lie on the disparity lattice: f b / z in steps of 1/8 pixel (f32 storage).
        let steps = fb / p.z / camera.disparity_step;
        assert!(
            (steps - steps.round()).abs() < 1e-3,
            "{} m: {steps} steps",
            p.z
        );
        let step = truth * truth * camera.disparity_step / fb;
        let axial = camera.depth_sigma(truth, incidence).powi(2) + step * step / 12.0;
        let across = (sensor.rotation * nalgebra::Vector3::x()).z.powi(2)
            + (sensor.rotation * nalgebra::Vector3::y()).z.powi(2);
        let var = dir.z.powi(2) * axial + across * camera.lateral_sigma(truth, incidence).powi(2);
        sum += (sensor * p).z.powi(2) / var;
        n += 1.0;
    }
    let chi = (sum / n).sqrt();
    assert!(
        (chi - 1.0).abs() < 0.05,
        "normalised spread {chi} over {n} points"
    );
}

/// Structured light returns nothing in a band along depth edges (the projector's shadow): the
/// pixels of a box's outline go missing with the band's share of a twin pixel's width, and the
/// same camera without its noise model keeps them.
#[test]
fn a_depth_edge_loses_its_returns() {
    let world = World::from_toml(
        "name = \"box\"\nsize = [12.0, 8.0]\n[terrain]\nresolution = 0.05\nfriction = 0.8\n\
         [[obstacles]]\nname = \"block\"\nshape = \"box\"\ncenter = [5.0, 4.0, 0.15]\nsize = [0.4, 0.4, 0.3]\n",
        "box.toml",
    )
    .expect("a valid world");
    let start = StartState {
        pose: BodyPose::new(3.0, 4.0, 0.7, 0.0, 0.0, 0.0),
        ..StartState::table_7_1()
    };
    let mut twin = Twin::new(
        world,
        &mammoth::default_robot(),
        RoverBuild::default(),
        &start,
        1,
    )
    .unwrap();
    twin.advance(0.1);
    let mount = MastMount::default();
    let count = |camera: DepthCamera| {
        let mut cam = TwinCamera::new(camera, mount);
        cam.capture(&twin, &mut ChaCha8Rng::seed_from_u64(3))
            .points
            .len()
    };
    let exact = count(exact(Resolution::DEFAULT));
    let structured = count(DepthCamera::default());
    // The box's two vertical edges and the floor behind them, about 2 x 2 x 12 pixels seen
    // by 80 x 60 twin pixels; a quarter of them go (the 2-pixel band of 8 VGA pixels).
    let lost = exact - structured;
    println!("{exact} returns exact, {structured} with the structured-light model");
    assert!((4..=40).contains(&lost), "{lost} lost");
}

#[test]
fn the_front_legs_stay_out_of_view_at_hips_0() {
    // Every return lies on the floor: no ray stops on the rover's own links.
    for height in [0.45, 0.6, 0.75] {
        let twin = standing(height);
        let mount = MastMount::default();
        let mut cam = TwinCamera::new(exact(Resolution::VGA), mount);
        let cloud = cam.capture(&twin, &mut ChaCha8Rng::seed_from_u64(1));
        let sensor = mount.world_from_sensor(&twin.body_pose());
        let above = cloud
            .points_m()
            .map(|p| sensor * p)
            .filter(|w| w.z > 1e-4)
            .count();
        assert_eq!(
            above, 0,
            "{above} points on the rover at body height {height} m"
        );
        assert!(cloud.points.len() > 100_000);
    }
}

#[test]
fn the_rovers_own_legs_occlude_when_swung_into_view() {
    // Legs 1 and 4 swung 40 deg towards the front: their wheels come into the lower corners.
    let twin = standing_with_hips(0.6, [-0.7, 0.0, 0.0, 0.7]);
    let mount = MastMount::default();
    let mut cam = TwinCamera::new(exact(Resolution::DEFAULT), mount);
    let cloud = cam.capture(&twin, &mut ChaCha8Rng::seed_from_u64(1));
    let sensor = mount.world_from_sensor(&twin.body_pose());
    let on_rover = cloud
        .points_m()
        .map(|p| sensor * p)
        .filter(|w| w.z > 0.01)
        .count();
    assert!(on_rover > 20, "{on_rover} returns from the legs");
}
