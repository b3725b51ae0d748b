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
//! - The legs' median height error against the map, less its first value (the wheels' sinkage
//!   below the surface the camera sees), is the track's height drift; it is removed from the
//!   track, so the map stays consistent with itself.
//!
//! The wheels' contact status comes from the thigh load cells ([`LoadContacts`], what sec.
//! 5.3.2 leaves as future work); it is reported per leg, and the controller's stability beta is
//! computed on it.
//!
//! A thigh at its stroke limit cannot give its v_Cz: the body's height moves by what it lacks,
//! so that the other legs, and not the stuck one, make it up.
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
use crate::load_contact::LoadContacts;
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
    /// Whether the load cell says the wheel is down.
    pub loaded: bool,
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
            loaded: true,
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
    /// The legs' first height error against the map: the wheels' sinkage below its surface.
    datum: Option<f64>,
    status: SuspensionStatus,
}

/// A thigh within this of its limit (rad; assumed: 1 deg) is not driven further towards it.
pub const STROKE_MARGIN: f64 = 1.0 * std::f64::consts::PI / 180.0;

impl Suspension {
    /// The task.
    pub fn new(config: SuspensionConfig) -> Self {
        Self {
            config,
            origin: None,
            datum: None,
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

    /// One cycle: the rates to command, or `None` once the distance is driven. `loads` are the
    /// wheels' contacts by the load cells.
    pub fn step(
        &mut self,
        geometry: &RoverGeometry,
        estimate: &Estimate,
        map: Option<&mut Mapper>,
        teleop: &TeleopConfig,
        loads: &LoadContacts,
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
                loaded: loads.is_down(leg),
                ..LegTerrain::default()
            };
        }
        // The map's track takes its height from odometry, which drifts (a wheel pressed up a
        // face or lifted by its thigh is not where eq. 4.20 assumes it). With every wheel on
        // the ground the legs measure that drift: their median height error against the map
        // (the median, so that one leg on badly mapped ground, such as the occluded back of a
        // block, does not move the others) is the track's drift plus the wheels' sinkage below
        // the surface the camera sees, which the first such measurement takes as the datum.
        // The contacts are put on the map's surface by the whole error; the track, for the
        // clouds to come, by the drift alone. Moving the track by the sinkage too raised every
        // new cloud by it as the wheels reached the ground the last ones showed: on the Mars
        // Lab's sand (3 cm) a 2 cm/m ramp that tilted the map by 1-2 deg and twisted the legs.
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
        let datum = if known.len() >= 3 {
            *self.datum.get_or_insert(offset)
        } else {
            self.datum.unwrap_or(0.0)
        };
        if let Some(m) = map {
            m.shift_height(offset - datum);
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
                // A wheel the load cell says bears is on the terrain, whatever the map says: the
                // feedback does not press it further down (which only lifts the others).
                let terrain = if t.loaded {
                    terrain.max(t.contact.z)
                } else {
                    terrain
                };
                t.v_cz = articulation_rate(c.gain, terrain, look, t.contact.z, speed, c.lookahead);
                t.held = false;
            }
        }
        self.status.legs = views;
        self.status.speed = speed;
        // "Zero rotational motion for roll and pitch" (sec. 5.3.1) held against the legs'
        // pushes by the teleoperation's levelling.
        let mut body = Vector6::new(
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
            let rates = thigh_rates_within_strokes(
                geometry,
                &estimate.state,
                &frames,
                &mut body,
                &v_cz,
                teleop.max_height_rate,
            );
            for leg in 0..LEG_COUNT {
                legs[leg][1] = rates[leg];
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

/// Eq. 4.45's thigh rates (legs otherwise still), within each screw's rate and its stroke: a
/// thigh at its stroke limit that eq. 4.45 drives further cannot give its v_Cz, so the body's
/// height rate `body[2]` takes what that leg lacks (the largest such share, within
/// `max_height_rate`: all the legs' contacts move with it) and the rates are solved again; the
/// stuck thigh is then held.
pub fn thigh_rates_within_strokes(
    geometry: &RoverGeometry,
    state: &RoverState,
    frames: &RoverFrames,
    body: &mut Vector6<f64>,
    v_cz: &[f64; LEG_COUNT],
    max_height_rate: f64,
) -> [f64; LEG_COUNT] {
    let still = [Vector4::zeros(); LEG_COUNT];
    let mut rates = thigh_rates(geometry, state, frames, body, &still, v_cz);
    let lack = (0..LEG_COUNT)
        .filter(|&leg| at_stroke_limit(geometry, state.legs[leg].thigh, rates[leg]))
        .map(|leg| {
            let j = geometry.leg_jacobian(state, frames, leg, LegPoint::Contact);
            v_cz[leg] - point_velocity(&j, body, &still[leg])[2]
        })
        .max_by(|a, b| a.abs().total_cmp(&b.abs()));
    if let Some(lack) = lack {
        body[2] = (body[2] + lack).clamp(-max_height_rate, max_height_rate);
        rates = thigh_rates(geometry, state, frames, body, &still, v_cz);
    }
    std::array::from_fn(|leg| {
        let q = state.legs[leg].thigh;
        if at_stroke_limit(geometry, q, rates[leg]) {
            0.0
        } else {
            let limit = max_thigh_rate(geometry, q);
            rates[leg].clamp(-limit, limit)
        }
    })
}

/// Whether a thigh at `q` (rad) is within [`STROKE_MARGIN`] of the limit that `rate` drives it
/// towards.
fn at_stroke_limit(geometry: &RoverGeometry, q: f64, rate: f64) -> bool {
    let l = &geometry.limits;
    (rate > 0.0 && q > l.thigh_max - STROKE_MARGIN)
        || (rate < 0.0 && q < l.thigh_min + STROKE_MARGIN)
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
            .step(
                &g,
                &e,
                None,
                &TeleopConfig::default(),
                &LoadContacts::default(),
            )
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
        let loads = LoadContacts::default();
        assert!(
            s.step(&g, &far, None, &TeleopConfig::default(), &loads)
                .is_none()
        );
        assert_eq!(s.status().phase, SuspensionPhase::Done);
    }

    #[test]
    fn a_thigh_at_its_stroke_limit_is_held_and_the_body_takes_its_share() {
        let g = RoverGeometry::default();
        let mut e = standing_estimate([0.0; 4], 0.6);
        // Leg 1's thigh at its upper limit, asked to lower its wheel further (q_U rising lowers
        // it): it cannot, so the body comes down by the 5 mm/s it lacks (within the 20 mm/s
        // height rate) and the other three legs, asked to stay, rise their thighs against it.
        e.state.legs[0].thigh = g.limits.thigh_max - 0.001;
        let frames = g.forward_kinematics(&e.state);
        let v_cz = [-0.005, 0.0, 0.0, 0.0];
        let mut body = Vector6::zeros();
        let rates = thigh_rates_within_strokes(&g, &e.state, &frames, &mut body, &v_cz, 0.02);
        assert_eq!(rates[0], 0.0);
        assert!((body[2] + 0.005).abs() < 1e-9, "{body:?}");
        let legs: [Vector4<f64>; LEG_COUNT] =
            std::array::from_fn(|leg| Vector4::new(0.0, rates[leg], 0.0, 0.0));
        for leg in 0..LEG_COUNT {
            let j = g.leg_jacobian(&e.state, &frames, leg, LegPoint::Contact);
            let v = point_velocity(&j, &body, &legs[leg])[2];
            assert!((v - v_cz[leg]).abs() < 1e-9, "leg {leg}: {v}");
        }
        // Away from the limits nothing changes: eq. 4.45 alone.
        let free = standing_estimate([0.0; 4], 0.6);
        let frames = g.forward_kinematics(&free.state);
        let mut body = Vector6::zeros();
        let rates = thigh_rates_within_strokes(&g, &free.state, &frames, &mut body, &v_cz, 0.02);
        let plain = thigh_rates(
            &g,
            &free.state,
            &frames,
            &Vector6::zeros(),
            &[Vector4::zeros(); 4],
            &v_cz,
        );
        assert_eq!(body[2], 0.0);
        assert_eq!(rates, plain);
    }
}
