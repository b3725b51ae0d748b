//! The on-board mapping loop of sec. 4.5.2: each new depth cloud is placed in the map's frame by
//! the sensor's pose and added to the [`TerrainMap`]. The pose is a local track: the body's
//! position integrated from wheel odometry (eq. 4.20) and its attitude from the IMU, so that the
//! map and the wheels' contact points share one smooth frame. (The fused estimate would do for
//! navigation, but its +-10 cm localisation fixes jump it by millimetres to centimetres, and a
//! wheel's height above the mapped terrain must not jump.) With registration on, each
//! frame-to-frame increment of the sensor's pose is refined by ICP (eq. 4.46) between consecutive
//! clouds, as the rover's RGB-D odometry did.

use mammoth_kinematics::BodyPose;
use nalgebra::{Isometry3, Vector2, Vector3};

use crate::cloud::DepthCloud;
use crate::icp::{IcpConfig, register};
use crate::map::{MapConfig, TerrainMap};
use crate::mount::{MastMount, body_isometry};

/// The mapping loop's settings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MapperConfig {
    /// The map.
    pub map: MapConfig,
    /// Frame-to-frame registration, when on.
    pub icp: Option<IcpConfig>,
    /// The camera's place on the mast.
    pub mount: MastMount,
}

/// The sensor's pose when the last cloud was taken: on the odometry track, and as tracked (the
/// same without registration, ICP-refined with it).
#[derive(Clone, Debug)]
struct LastFrame {
    frame_id: u32,
    odometry: Isometry3<f64>,
    tracked: Isometry3<f64>,
    points: Vec<Vector3<f64>>,
}

/// The map and the sensor track that builds it.
#[derive(Clone, Debug)]
pub struct Mapper {
    config: MapperConfig,
    map: TerrainMap,
    /// The body's tracked pose and when it was last advanced.
    track: Option<(f64, BodyPose)>,
    last: Option<LastFrame>,
    pruned_at: Option<Vector2<f64>>,
    clouds: u64,
    registrations_failed: u64,
}

impl Mapper {
    /// An empty map.
    pub fn new(config: MapperConfig) -> Self {
        Self {
            config,
            map: TerrainMap::new(config.map),
            track: None,
            last: None,
            pruned_at: None,
            clouds: 0,
            registrations_failed: 0,
        }
    }

    /// The map.
    pub fn map(&self) -> &TerrainMap {
        &self.map
    }

    /// Its settings.
    pub fn config(&self) -> &MapperConfig {
        &self.config
    }

    /// Clouds integrated.
    pub fn clouds(&self) -> u64 {
        self.clouds
    }

    /// Registrations that found too few correspondences (the estimate's increment was used).
    pub fn registrations_failed(&self) -> u64 {
        self.registrations_failed
    }

    /// Advance the body's track to time `now` (s): its position by the odometry's velocity
    /// `velocity` (m/s, in I) since the last call, its attitude as the IMU has it
    /// (`attitude`: roll, pitch, yaw). The first call starts the track at `start`.
    pub fn advance(
        &mut self,
        now: f64,
        velocity: Vector3<f64>,
        attitude: [f64; 3],
        start: &BodyPose,
    ) {
        let (t0, mut pose) = self.track.unwrap_or((now, *start));
        let dt = (now - t0).max(0.0);
        pose.position += velocity * dt;
        [pose.roll, pose.pitch, pose.yaw] = attitude;
        self.track = Some((now, pose));
    }

    /// The body's pose in the map's frame, once the track has started.
    pub fn body(&self) -> Option<BodyPose> {
        let (_, pose) = self.track?;
        let Some(last) = &self.last else {
            return Some(pose);
        };
        // Registration's correction of the track, carried since the last cloud.
        let t = last.tracked * last.odometry.inverse() * body_isometry(&pose);
        let r = t.rotation.to_rotation_matrix();
        let (roll, pitch, yaw) = BodyPose::angles_from_rotation(r.matrix());
        Some(BodyPose {
            position: t.translation.vector,
            roll,
            pitch,
            yaw,
        })
    }

    /// Take `cloud` (ignored if it is the one taken last) at the track's current pose (call
    /// [`Mapper::advance`] first; a cloud before the track has started is ignored).
    pub fn update(&mut self, cloud: &DepthCloud) {
        if self
            .last
            .as_ref()
            .is_some_and(|l| l.frame_id == cloud.frame_id)
        {
            return;
        }
        let Some((_, body)) = self.track else {
            return;
        };
        let odometry = self.config.mount.world_from_sensor(&body);
        // The cloud is kept for the next registration only when there is one.
        let points: Vec<Vector3<f64>> = match self.config.icp {
            Some(_) => cloud.points_m().map(|p| p.coords).collect(),
            None => Vec::new(),
        };
        let tracked = match (&self.last, &self.config.icp) {
            (None, _) => odometry,
            (Some(last), None) => last.tracked * (last.odometry.inverse() * odometry),
            (Some(last), Some(icp)) => {
                // T_prev^cur as odometry has it, refined by registering the clouds.
                let increment = last.odometry.inverse() * odometry;
                match register(&last.points, &points, increment.inverse(), icp) {
                    Some(r) => last.tracked * r.transform.inverse(),
                    None => {
                        self.registrations_failed += 1;
                        last.tracked * increment
                    }
                }
            }
        };
        self.map.integrate(cloud, &tracked);
        self.clouds += 1;
        let here = Vector2::new(tracked.translation.x, tracked.translation.y);
        if self.pruned_at.is_none_or(|p| (p - here).norm() > 0.25) {
            self.map.prune(here);
            self.pruned_at = Some(here);
        }
        self.last = Some(LastFrame {
            frame_id: cloud.frame_id,
            odometry,
            tracked,
            points,
        });
    }

    /// The sensor's tracked pose at the last cloud (T_I^S), once a cloud has come.
    pub fn sensor_pose(&self) -> Option<Isometry3<f64>> {
        self.last.as_ref().map(|l| l.tracked)
    }
}
