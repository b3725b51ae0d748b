//! The rover as the kinematic model alone sees it (the thesis's "Sim." columns of Table 5.1):
//! every actuator does exactly what it is told, the wheels roll without slip, and the body moves
//! as eq. 4.20 says. No physics, no noise, no energy. A [`Transport`] like the others, so the
//! same controller runs against it (`mammoth run --kinematic`).

use mammoth_control::link_stats::LinkStats;
use mammoth_control::messages::{ActuatorCommands, SensorFrame, rotary_index};
use mammoth_control::{Transport, TransportError};
use mammoth_kinematics::{
    ContactRows, ContactSet, LEG_COUNT, RoverGeometry, RoverState, body_rates_from_contacts,
    contact_jacobians,
};
use mammoth_world::World;
use nalgebra::{Vector4, Vector6};

use crate::scenario::run_loop::Link;
use crate::twin::{ActuatorRole, StartState, TwinError};

/// Integration step (s).
const STEP: f64 = 0.01;

/// The kinematic rover.
pub struct KinematicRover {
    geometry: RoverGeometry,
    world: World,
    state: RoverState,
    strokes: [f64; LEG_COUNT],
    wheel_angles: [f64; LEG_COUNT],
    wheel_rates: [f64; LEG_COUNT],
    commands: Option<ActuatorCommands>,
    time: f64,
    stats: LinkStats,
}

/// `from` moved towards `to` by at most `rate * dt`.
fn towards(from: f64, to: f64, rate: f64, dt: f64) -> f64 {
    from + (to - from).clamp(-rate * dt, rate * dt)
}

impl KinematicRover {
    /// The rover at `start` on `world`'s terrain (thighs solved onto it when not given).
    pub fn new(
        geometry: RoverGeometry,
        world: World,
        start: &StartState,
    ) -> Result<Self, TwinError> {
        let thighs = start.thighs_on(&geometry, &world)?;
        let mut state = RoverState::uniform(start.pose, 0.0, 0.0);
        for (leg, joints) in state.legs.iter_mut().enumerate() {
            joints.hip = start.hips[leg];
            joints.thigh = thighs[leg];
            joints.steer = start.steer[leg];
        }
        let t = &geometry.thigh_triangle;
        Ok(Self {
            strokes: thighs.map(|q| t.stroke_from_angle(q)),
            geometry,
            world,
            state,
            wheel_angles: [0.0; LEG_COUNT],
            wheel_rates: [0.0; LEG_COUNT],
            commands: None,
            time: 0.0,
            stats: LinkStats::default(),
        })
    }

    /// Its state.
    pub fn state(&self) -> &RoverState {
        &self.state
    }

    /// Advance by `dt` (s) under the last commands.
    fn step(&mut self, dt: f64) {
        let Some(c) = self.commands else {
            return;
        };
        let g = &self.geometry;
        let t = &g.thigh_triangle;
        let (s_lo, s_hi) = g.thigh_stroke_range();
        let mut rates = [Vector4::zeros(); LEG_COUNT];
        let before = self.state;
        for (leg, rate) in rates.iter_mut().enumerate() {
            let j = &mut self.state.legs[leg];
            let full = |v: f64| {
                if v > 0.0 {
                    v
                } else {
                    mammoth_control::DXL_NO_LOAD_SPEED
                }
            };
            let hip = c.rotary[rotary_index(leg, ActuatorRole::Hip)];
            j.hip = towards(j.hip, hip.position, full(hip.velocity.abs()), dt);
            let steer = c.rotary[rotary_index(leg, ActuatorRole::Steer)];
            j.steer = towards(j.steer, steer.position, full(steer.velocity.abs()), dt);
            let lin = c.linear[leg];
            let speed = if lin.speed > 0.0 {
                lin.speed
            } else {
                mammoth_control::BALLSCREW_MAX_SPEED
            };
            self.strokes[leg] = towards(self.strokes[leg], lin.stroke.clamp(s_lo, s_hi), speed, dt);
            if let Ok(q) = t.angle_from_stroke(self.strokes[leg]) {
                j.thigh = q;
            }
            self.wheel_rates[leg] = c.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity;
            self.wheel_angles[leg] += self.wheel_rates[leg] * dt;
            let b = before.legs[leg];
            *rate = Vector4::new(
                (j.hip - b.hip) / dt,
                (j.thigh - b.thigh) / dt,
                (j.steer - b.steer) / dt,
                0.0,
            );
        }
        // Eq. 4.20 at the start of the step: the wheels roll without slip.
        let frames = g.forward_kinematics(&before);
        let jacobians = contact_jacobians(g, &before, &frames);
        let contact_velocities: [Vector6<f64>; LEG_COUNT] = std::array::from_fn(|leg| {
            let v = g.rolling_contact_velocity(&frames, leg, self.wheel_rates[leg]);
            Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0)
        });
        if let Ok(p) = body_rates_from_contacts(
            &jacobians,
            ContactSet::ALL,
            &contact_velocities,
            &rates,
            ContactRows::Translational,
        ) {
            let pose = &mut self.state.pose;
            pose.position += p.fixed_rows::<3>(0) * dt;
            pose.roll += p[3] * dt;
            pose.pitch += p[4] * dt;
            pose.yaw += p[5] * dt;
        }
        // Keep the wheels on the terrain: the integration's drift in height taken out.
        let frames = g.forward_kinematics(&self.state);
        let off = frames
            .contact_points()
            .iter()
            .map(|c| c.z - self.world.height_at(c.x, c.y))
            .sum::<f64>()
            / LEG_COUNT as f64;
        self.state.pose.position.z -= off;
    }

    /// The readings of a perfect sensor suite at the present time.
    fn frame(&self) -> SensorFrame {
        let mut f = SensorFrame::default();
        let now = self.time;
        let per_leg = self.geometry.masses.total() * 9.81 / LEG_COUNT as f64;
        for leg in 0..LEG_COUNT {
            let j = self.state.legs[leg];
            for (role, position, velocity) in [
                (ActuatorRole::Hip, j.hip, 0.0),
                (ActuatorRole::Steer, j.steer, 0.0),
                (
                    ActuatorRole::Wheel,
                    self.wheel_angles[leg],
                    self.wheel_rates[leg],
                ),
            ] {
                let r = &mut f.rotary[rotary_index(leg, role)];
                r.position = position;
                r.velocity = velocity;
                r.mobility_stamp = now;
                r.status_stamp = now;
                r.temperature = 25.0;
            }
            let l = &mut f.linear[leg];
            l.stroke = self.strokes[leg];
            l.force = per_leg;
            l.stamp = now;
        }
        let p = self.state.pose;
        f.imu.attitude = [p.roll, p.pitch, p.yaw];
        f.imu.acceleration = [0.0, 0.0, 9.81];
        f.imu.stamp = now;
        f.localisation.position = [p.position.x, p.position.y, p.position.z];
        f.localisation.attitude = [p.roll, p.pitch, p.yaw];
        f.localisation.stamp = now;
        f
    }
}

impl Transport for KinematicRover {
    fn receive(&mut self, now: f64) -> Result<SensorFrame, TransportError> {
        while self.time + 0.5 * STEP < now {
            self.step(STEP);
            self.time += STEP;
        }
        Ok(self.frame())
    }

    fn send(&mut self, _now: f64, commands: &ActuatorCommands) -> Result<(), TransportError> {
        self.commands = Some(*commands);
        self.stats.sent += 1;
        Ok(())
    }

    fn stats(&self) -> LinkStats {
        self.stats
    }
}

impl Link for KinematicRover {}
