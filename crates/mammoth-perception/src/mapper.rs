//! The on-board mapping loop of sec. 4.5.2: each new depth cloud is placed in the map's frame by
//! the sensor's pose and added to the [`TerrainMap`]. The pose is a local track: the body's
//! position integrated from wheel odometry (eq. 4.20) and pulled slowly towards the fused
//! estimate's horizontal position, and its attitude from the IMU, so that the map and the wheels'
//! contact points share one smooth frame. Odometry alone runs on while the wheels slip (a wheel
//! pressed against a step's face stalls the rover for seconds with its wheels turning: 0.2 m in
//! the sec. 5.3 trials); the fused estimate alone jitters by its +-10 cm localisation fixes
//! (1-3 cm), and a wheel's height above the mapped terrain near a step must not jump. The pull's
//! time constant is the estimator's own for its yaw correction, 5 s. With registration on, each
//! frame-to-frame increment of the sensor's pose is refined by ICP (eq. 4.46) between
//! consecutive clouds, as the rover's RGB-D odometry did.

use mammoth_kinematics::BodyPose;
use nalgebra::{Isometry3, Vector2, Vector3};

use crate::cloud::DepthCloud;
use crate::icp::{IcpConfig, register};
use crate::map::{MapConfig, TerrainMap};
use crate::mount::{MastMount, body_isometry};

/// The mapping loop's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapperConfig {
    /// The map.
    pub map: MapConfig,
    /// Frame-to-frame registration, when on.
    pub icp: Option<IcpConfig>,
    /// The camera's place on the mast.
    pub mount: MastMount,
    /// Time constant of the track's pull towards the fused horizontal position (s); `None`:
    /// odometry alone.
    pub fix_time_constant: Option<f64>,
}

impl Default for MapperConfig {
    fn default() -> Self {
        Self {
            map: MapConfig::default(),
            icp: None,
            mount: MastMount::default(),
            fix_time_constant: Some(FIX_TIME_CONSTANT),
        }
    }
}

/// The track's pull towards the fused position (s): the estimator's yaw time constant.
pub const FIX_TIME_CONSTANT: f64 = 5.0;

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
    /// `velocity` (m/s, in I) since the last call and horizontally towards the fused `estimate`
    /// (by [`MapperConfig::fix_time_constant`]), its attitude as the IMU has it (`attitude`:
    /// roll, pitch, yaw). The first call starts the track at `estimate`.
    pub fn advance(
        &mut self,
        now: f64,
        velocity: Vector3<f64>,
        attitude: [f64; 3],
        estimate: &BodyPose,
    ) {
        let (t0, mut pose) = self.track.unwrap_or((now, *estimate));
        let dt = (now - t0).max(0.0);
        pose.position += velocity * dt;
        if let Some(tau) = self.config.fix_time_constant {
            let share = if tau > 0.0 { (dt / tau).min(1.0) } else { 1.0 };
            pose.position.x += share * (estimate.position.x - pose.position.x);
            pose.position.y += share * (estimate.position.y - pose.position.y);
        }
        [pose.roll, pose.pitch, pose.yaw] = attitude;
        self.track = Some((now, pose));
    }

    /// Move the track by `dz` (m) along z: a height fix, such as the wheels on the ground
    /// measured against the map. Clouds taken from now on are placed at the corrected height.
    pub fn shift_height(&mut self, dz: f64) {
        if let Some((_, pose)) = &mut self.track {
            pose.position.z += dz;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_track_follows_odometry_and_is_pulled_to_the_fixes_over_5_s() {
        let start = BodyPose::new(1.0, 2.0, 0.7, 0.0, 0.0, 0.0);
        let mut mapper = Mapper::new(MapperConfig::default());
        mapper.advance(0.0, Vector3::zeros(), [0.0; 3], &start);
        // The wheels say 0.05 m/s along x; the fixes say the rover stands still (it is stalled
        // against a step, slipping): over one time constant the track keeps 1/e of what
        // odometry alone would have put between them.
        let dt = 1.0 / 30.0;
        let v = Vector3::new(0.05, 0.0, 0.0);
        for k in 1..=150 {
            mapper.advance(f64::from(k) * dt, v, [0.0; 3], &start);
        }
        let x = mapper.body().expect("started").position.x - 1.0;
        // Odometry alone: 0.25 m. The pulled track: 0.05 tau (1 - e^-1) = 0.158 m.
        assert!((x - 0.158).abs() < 0.005, "{x}");
        // z follows odometry only, and takes height fixes.
        mapper.shift_height(-0.02);
        let z = mapper.body().expect("started").position.z;
        assert!((z - 0.68).abs() < 1e-12, "{z}");
        // Without fixes the track is odometry's.
        let mut free = Mapper::new(MapperConfig {
            fix_time_constant: None,
            ..MapperConfig::default()
        });
        free.advance(0.0, Vector3::zeros(), [0.0; 3], &start);
        free.advance(5.0, v, [0.0; 3], &start);
        assert!((free.body().expect("started").position.x - 1.25).abs() < 1e-12);
    }
}
