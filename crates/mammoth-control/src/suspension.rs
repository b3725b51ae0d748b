//! Actively articulated suspension (sec. 4.5.1): driving along x_I while each thigh moves its
//! wheel to the terrain the map shows below and ahead of it.
//!
//! Per leg i, eq. 4.41 with the feed-forward of eq. 4.42 as meant:
//!
//! v_Cz = K_r (r_terrain,z - r_C,z) + (r_look,z - r_C,z) |v_B,xy| / d_look.
//!
//! Eq. 4.42 is printed with d_look / |v_B,xy|, which makes the term m s rather than m/s; the
//! rate meant is the height change over the time the rover takes to cover d_look (FACTS.md).
//! The thigh rates then come from eq. 4.45, q-dot_U = (S Q_qU)^-1 (v_Cz - S P p-dot -
//! S Q_qH q-dot_H), with S of eq. 4.44 picking each contact's z row: a leg's thigh moves only its
//! own contact, so S Q_qU is diagonal and its inverse is one division per leg. The other rates
//! are as sec. 5.3.1 commands them: the body along x_I, nothing along y_I or z_I, no roll, pitch or
//! yaw, hips still (a small heading hold stands in for the operator's re-alignments, a height
//! hold on the body's clearance keeps "nothing along z_I" against the screws' creep, and the
//! teleoperation's levelling keeps "no roll or pitch" against the legs' pushes).
//!
//! Three choices where the thesis is silent, each for a measured reason (README):
//! - r_terrain and r_look are where the wheel's lowest point rests on the map
//!   ([`TerrainMap::wheel_support`](mammoth_perception::TerrainMap::wheel_support)), sec. 4.5.1's
//!   "distance between the surface of the wheel and the surface of the terrain": with the point
//!   right below, a wheel pressed against a step's face stands 0.1 m short of it and the map
//!   there says flat ground, so the thigh never lifts it.
//! - The body slows where the screws cannot give the feed-forward's rate.
//! - The legs' median height error against the map is the track's height drift; it is removed
//!   from the track, so the map stays consistent with itself.
//!
//! A leg whose contact or lookahead point the map does not know yet is held at v_Cz = 0 rather
//! than guessed. Before `start_after` metres (the operator switched the mode on once every
//! wheel was on mapped ground) and with `articulated` off, the thighs are held: rigid legs.

use mammoth_kinematics::{
    LEG_COUNT, LegPoint, RoverFrames, RoverGeometry, RoverState, point_velocity,
};
use mammoth_perception::Mapper;
use nalgebra::{Vector2, Vector3, Vector4, Vector6};

use crate::estimator::{Estimate, wrap};
use crate::mobility_modes::{HEADING_GAIN, HEADING_RATE_MAX, ModeRates};
use crate::teleop::{TeleopConfig, max_thigh_rate};

/// The suspension's task settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuspensionConfig {
    /// Body speed along x_I (m/s).
    pub velocity: f64,
    /// Distance to drive along x_I, all told (m).
    pub distance: f64,
    /// d_look of eq. 4.42 (m).
    pub lookahead: f64,
    /// K_r of eq. 4.41 (1/s).
    pub gain: f64,
    /// Distance driven with rigid legs before the suspension is switched on (m).
    pub start_after: f64,
    /// Whether the legs articulate at all (off: the rigid-leg baseline).
    pub articulated: bool,
}

/// What the suspension is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SuspensionPhase {
    /// Driving with rigid legs, before `start_after`.
    Approach,
    /// Conforming the legs to the map.
    Active,
    /// The distance is driven.
    Done,
}

/// One leg's view of the terrain in a cycle: heights are where the wheel's lowest point rests
/// ([`mammoth_perception::TerrainMap::wheel_support`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegTerrain {
    /// r_C: the contact point in the map's frame (m).
    pub contact: Vector3<f64>,
    /// r_terrain,z below it, if the map knows it (m).
    pub terrain: Option<f64>,
    /// The lookahead point (x, y) (m).
    pub look_at: Vector2<f64>,
    /// r_look,z there, if the map knows it (m).
    pub look: Option<f64>,
    /// v_Cz commanded (m/s): eq. 4.41, or 0 when held.
    pub v_cz: f64,
    /// Whether the leg is held (rigid, or the map does not know its terrain).
    pub held: bool,
}

impl Default for LegTerrain {
    fn default() -> Self {
        Self {
            contact: Vector3::zeros(),
            terrain: None,
            look_at: Vector2::zeros(),
            look: None,
            v_cz: 0.0,
            held: true,
        }
    }
}

/// The suspension's state for the status and the recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuspensionStatus {
    /// Its phase.
    pub phase: SuspensionPhase,
    /// Distance driven along x_I since the start (m).
    pub travelled: f64,
    /// Body speed commanded (m/s): the task's, or less while a leg cannot follow at it.
    pub speed: f64,
    /// Each leg.
    pub legs: [LegTerrain; LEG_COUNT],
}

/// The suspension task.
#[derive(Clone, Debug, PartialEq)]
pub struct Suspension {
    config: SuspensionConfig,
    /// x, yaw and clearance at the start.
    origin: Option<(f64, f64, f64)>,
    status: SuspensionStatus,
}

impl Suspension {
    /// The task.
    pub fn new(config: SuspensionConfig) -> Self {
        Self {
            config,
            origin: None,
            status: SuspensionStatus {
                phase: SuspensionPhase::Approach,
                travelled: 0.0,
                speed: 0.0,
                legs: [LegTerrain::default(); LEG_COUNT],
            },
        }
    }

    /// Its settings.
    pub fn config(&self) -> &SuspensionConfig {
        &self.config
    }

    /// What it did in the last cycle.
    pub fn status(&self) -> &SuspensionStatus {
        &self.status
    }

    /// One cycle: the rates to command, or `None` once the distance is driven.
    pub fn step(
        &mut self,
        geometry: &RoverGeometry,
        estimate: &Estimate,
        map: Option<&mut Mapper>,
        teleop: &TeleopConfig,
    ) -> Option<ModeRates> {
        let pose = estimate.state.pose;
        let (x0, yaw0, clearance0) =
            *self
                .origin
                .get_or_insert((pose.position.x, pose.yaw, estimate.clearance));
        let c = self.config;
        self.status.travelled = pose.position.x - x0;
        if self.status.travelled >= c.distance {
            self.status.phase = SuspensionPhase::Done;
            return None;
        }
        self.status.phase = if c.articulated && self.status.travelled >= c.start_after {
            SuspensionPhase::Active
        } else {
            SuspensionPhase::Approach
        };
        let yaw_rate =
            (-HEADING_GAIN * wrap(pose.yaw - yaw0)).clamp(-HEADING_RATE_MAX, HEADING_RATE_MAX);
        // The body's height held above its contacts as at the start: with every wheel on the
        // ground nothing in eq. 4.41 sees the body sink, and the loaded screws creep (sec.
        // 3.2.3), so zero z motion needs this feedback (the teleoperation's height gain).
        let z_rate = (teleop.height_gain * (clearance0 - estimate.clearance))
            .clamp(-teleop.max_height_rate, teleop.max_height_rate);
        // The contact points in the map's frame: the body on the map's track.
        let mut in_map = estimate.state;
        if let Some(body) = map.as_deref().and_then(Mapper::body) {
            in_map.pose = body;
        }
        let frames = geometry.forward_kinematics(&in_map);
        let heading = Vector2::new(c.velocity.signum(), 0.0);
        let radius = geometry.wheel_radius;
        let mut views = [LegTerrain::default(); LEG_COUNT];
        for (leg, t) in views.iter_mut().enumerate() {
            let contact = frames.legs[leg].contact.position;
            let look_at = contact.xy() + c.lookahead * heading;
            let support = |xy| {
                map.as_deref()
                    .and_then(|m| m.map().wheel_support(xy, heading, radius))
                    .map(|h| h.z)
            };
            *t = LegTerrain {
                contact,
                terrain: support(contact.xy()),
                look_at,
                look: support(look_at),
                v_cz: 0.0,
                held: true,
            };
        }
        // The map's track takes its height from odometry, which drifts (a wheel pressed up a
        // face or lifted by its thigh is not where eq. 4.20 assumes it). With every wheel on
        // the ground the legs measure that drift: their median height error against the map is
        // the track's, and is removed from the contacts now and from the track for the clouds
        // to come, so that the map stays consistent with itself (the median, so that one leg on
        // badly mapped ground, such as the occluded back of a block, does not move the others).
        let mut known: Vec<f64> = views
            .iter()
            .filter_map(|t| t.terrain.map(|z| z - t.contact.z))
            .collect();
        known.sort_by(f64::total_cmp);
        let offset = match known.len() {
            3 => known[1],
            4 => 0.5 * (known[1] + known[2]),
            _ => 0.0,
        };
        if let Some(m) = map {
            m.shift_height(offset);
        }
        let active = self.status.phase == SuspensionPhase::Active;
        // The body no faster than the legs can follow: eq. 4.42 asks a contact for the height
        // change to its lookahead point over the time the body takes to cover d_look, and the
        // screws give at most 11.2 mm/s; where that is too little the body slows until it is
        // enough (as eq. 4.33 slows the body to the hips' rate in rowing).
        let mut speed = c.velocity.abs();
        for (leg, t) in views.iter_mut().enumerate() {
            t.contact.z += offset;
            if let (true, Some(look)) = (active, t.look) {
                let j = geometry.leg_jacobian(&in_map, &frames, leg, LegPoint::Contact);
                let reach = max_thigh_rate(geometry, in_map.legs[leg].thigh) * j[(2, 7)].abs();
                let rise = (look - t.contact.z).abs();
                if rise * speed > reach * c.lookahead {
                    speed = reach * c.lookahead / rise;
                }
            }
        }
        for t in views.iter_mut() {
            if let (true, Some(terrain), Some(look)) = (active, t.terrain, t.look) {
                t.v_cz = articulation_rate(c.gain, terrain, look, t.contact.z, speed, c.lookahead);
                t.held = false;
            }
        }
        self.status.legs = views;
        self.status.speed = speed;
        // "Zero rotational motion for roll and pitch" (sec. 5.3.1) held against the legs'
        // pushes by the teleoperation's levelling.
        let body = Vector6::new(
            speed * c.velocity.signum(),
            0.0,
            z_rate,
            -teleop.level_gain * pose.roll,
            -teleop.level_gain * pose.pitch,
            yaw_rate,
        );
        let mut legs = [Vector4::zeros(); LEG_COUNT];
        if active {
            let v_cz = views.map(|t| t.v_cz);
            let rates = thigh_rates(geometry, &estimate.state, &frames, &body, &legs, &v_cz);
            for leg in 0..LEG_COUNT {
                let limit = max_thigh_rate(geometry, estimate.state.legs[leg].thigh);
                legs[leg][1] = rates[leg].clamp(-limit, limit);
            }
        }
        Some(ModeRates {
            body,
            legs,
            thigh_targets: None,
            hip_goals: None,
        })
    }
}

/// Eq. 4.41 with eq. 4.42 as meant: the contact's commanded vertical rate (m/s) from the terrain
/// height below it, the height at the lookahead point, its own height, the body's horizontal
/// speed and the lookahead distance.
pub fn articulation_rate(
    gain: f64,
    terrain_z: f64,
    look_z: f64,
    contact_z: f64,
    speed_xy: f64,
    lookahead: f64,
) -> f64 {
    let feedback = gain * (terrain_z - contact_z);
    let feed_forward = if lookahead > 0.0 {
        (look_z - contact_z) * speed_xy / lookahead
    } else {
        0.0
    };
    feedback + feed_forward
}

/// Eq. 4.45: the thigh rates that give each contact the vertical rate `v_cz` (m/s), the body
/// moving at `body` and the other joints at `legs` (their q_U entries are ignored). A leg whose
/// thigh cannot move its contact vertically (a singular z row) gets 0.
pub fn thigh_rates(
    geometry: &RoverGeometry,
    state: &RoverState,
    frames: &RoverFrames,
    body: &Vector6<f64>,
    legs: &[Vector4<f64>; LEG_COUNT],
    v_cz: &[f64; LEG_COUNT],
) -> [f64; LEG_COUNT] {
    std::array::from_fn(|leg| {
        let j = geometry.leg_jacobian(state, frames, leg, LegPoint::Contact);
        let mut others = legs[leg];
        others[1] = 0.0;
        // S P p-dot + S Q_qH q-dot_H (and the ankle's share, zero at contact angle 0).
        let without_thigh = point_velocity(&j, body, &others)[2];
        // S Q_qU: the z row's thigh column (body 6 columns, then q_H, q_U, q_S, delta).
        let per_thigh = j[(2, 7)];
        if per_thigh.abs() > 1e-9 {
            (v_cz[leg] - without_thigh) / per_thigh
        } else {
            0.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mobility_modes::standing_estimate;

    #[test]
    fn eq_4_45_gives_the_commanded_contact_rates() {
        let g = RoverGeometry::default();
        for (hips, thigh) in [([0.0; 4], 0.6), ([0.3, -0.4, 0.2, -0.1], 0.2)] {
            let mut e = standing_estimate(hips, thigh);
            e.state.pose.pitch = 0.05;
            e.state.pose.roll = -0.03;
            let frames = g.forward_kinematics(&e.state);
            let body = Vector6::new(0.05, 0.01, -0.002, 0.01, -0.02, 0.03);
            let mut legs = [Vector4::new(0.02, 0.0, 0.0, 0.0); LEG_COUNT];
            let v_cz = [0.01, -0.02, 0.0, 0.015];
            let rates = thigh_rates(&g, &e.state, &frames, &body, &legs, &v_cz);
            for leg in 0..LEG_COUNT {
                legs[leg][1] = rates[leg];
                let j = g.leg_jacobian(&e.state, &frames, leg, LegPoint::Contact);
                let v = point_velocity(&j, &body, &legs[leg]);
                assert!(
                    (v[2] - v_cz[leg]).abs() < 1e-9,
                    "leg {leg}: {} vs {}",
                    v[2],
                    v_cz[leg]
                );
            }
        }
    }

    #[test]
    fn eq_4_41_pushes_towards_the_terrain_and_ahead_of_it() {
        // On flat ground nothing moves.
        assert_eq!(articulation_rate(2.0, 0.0, 0.0, 0.0, 0.05, 0.1), 0.0);
        // A 0.15 m step 0.1 m ahead at 0.05 m/s: the height change over the 2 s to reach it.
        assert!((articulation_rate(2.0, 0.0, 0.15, 0.0, 0.05, 0.1) - 0.075).abs() < 1e-12);
        // A wheel 1 cm above flat terrain is lowered at K_r x 1 cm, and the feed-forward adds
        // the 1 cm over the 2 s to the lookahead point.
        assert!((articulation_rate(2.0, 0.0, 0.0, 0.01, 0.05, 0.1) + 0.025).abs() < 1e-12);
    }

    #[test]
    fn without_a_map_every_leg_is_held_and_the_body_drives() {
        let g = RoverGeometry::default();
        let e = standing_estimate([0.0; 4], 0.6);
        let mut s = Suspension::new(SuspensionConfig {
            velocity: 0.05,
            distance: 1.0,
            lookahead: 0.1,
            gain: 2.0,
            start_after: 0.0,
            articulated: true,
        });
        let r = s
            .step(&g, &e, None, &TeleopConfig::default())
            .expect("driving");
        assert_eq!(s.status().phase, SuspensionPhase::Active);
        assert!(
            s.status()
                .legs
                .iter()
                .all(|l| l.held && l.terrain.is_none())
        );
        assert_eq!(r.body[0], 0.05);
        // Held legs keep their contacts' heights: v_Cz = 0 through eq. 4.45.
        let frames = g.forward_kinematics(&e.state);
        for leg in 0..LEG_COUNT {
            let j = g.leg_jacobian(&e.state, &frames, leg, LegPoint::Contact);
            assert!(point_velocity(&j, &r.body, &r.legs[leg])[2].abs() < 1e-9);
        }
        let mut far = e;
        far.state.pose.position.x += 1.0;
        assert!(s.step(&g, &far, None, &TeleopConfig::default()).is_none());
        assert_eq!(s.status().phase, SuspensionPhase::Done);
    }
}
