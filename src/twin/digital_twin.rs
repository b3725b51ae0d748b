//! The digital twin: the URDF rover in the rapier world of a [`World`], each of its 16 actuators
//! driven by its model, powered by the 24 V bus behind the E-STOP.
//!
//! Every physics step (500 Hz) the twin reads the joints, runs the actuator models (the DXL-Pro
//! servos give torques, applied as couples on their joints; each ballscrew moves its nut, and the
//! thigh's drive holds the joint through its dead zone and compliance
//! ([`crate::twin::actuators::thigh_drive`]), an implicit spring on the joint towards the engaged
//! side), then steps rapier. Each actuator is its own unit ([`crate::twin::actuators::units`]). The
//! parallelogram's lower thigh joint is coupled to the thigh (q_Lo = -q_U) inside the multibody.
//! The wheels meet the world's soil through [`crate::twin::terramechanics`]: deformable soil by
//! its own model (the solver's tyre-ground contacts dropped), rigid ground and obstacles by the
//! solver's contact and a shear-spring grip.

use mammoth_kinematics::{BodyPose, ContactSet, Frame, LEG_COUNT, LegJoints, RoverState};
use mammoth_world::World;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::twin::actuators::PowerBus;
use crate::twin::actuators::dxl_pro::{
    DxlCommand, DxlGains, DxlMode, DxlPro, DxlProSpec, DxlReading,
};
use crate::twin::actuators::linear_actuator::{
    LinearActuator, LinearActuatorSpec, LinearCommand, LinearReading,
};
use crate::twin::actuators::thigh_drive::Engagement;
use crate::twin::physics_world::{PHYSICS_DT, PhysicsWorld};
use crate::twin::rapier_rover::{RapierRover, RoverContact, from_vector, to_vector};
use crate::twin::robot_description::RobotDescription;
use crate::twin::rover_build::RoverBuild;
use crate::twin::start_state::StartState;
use crate::twin::terramechanics::rigid_ground::{SoilContact, WheelShear};
use crate::twin::terramechanics::{
    GroundPlane, RutGrid, SoilContactFilter, Tyre, WheelMotion, WheelSoil, WheelSoilForce,
};
use crate::twin::touches::{Touch, TouchLog};
use mammoth_control::actuators::{ActuatorId, ActuatorRole};
use mammoth_world::{ShapeRole, Soil};
use rapier3d_f64::prelude::{ColliderHandle, SharedShape};

/// A wheel this close to the world (m) supports the rover: statically a stance on four wheels
/// is over-determined, and the load settles on a diagonal pair with the other two wheels a
/// fraction of a millimetre up, which catch the rover before it turns by a tenth of a degree. A
/// lifted wheel is tens of centimetres up.
pub const WHEEL_ON_GROUND: f64 = 0.01;
/// Structural damping of the thigh joint (N m s/rad): near critical for the leg's inertia about
/// the joint (about 2.2 kg m^2) on the drive's stiffness at mid-stroke (2e7 N/m through the
/// triangle's 58 mm/rad, 6.7e4 N m/rad).
pub const THIGH_DAMPING: f64 = 800.0;
/// Damping of a thigh joint inside its drive's dead zone (N m s/rad): the pins' friction alone,
/// a fortieth of the engaged damping (assumed; a leg crosses the 0.4 mm gap in tens of ms).
pub const THIGH_FREE_DAMPING: f64 = 20.0;

/// Why a twin cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum TwinError {
    /// The URDF lacks a joint the twin drives.
    #[error(
        "{path}: the URDF has no joint `{joint}` (the twin drives leg1..leg4 _hip, _thigh, _lower_thigh, _steer, _wheel)"
    )]
    MissingJoint {
        /// The URDF.
        path: String,
        /// The joint's name.
        joint: String,
    },
    /// The start state cannot stand on the terrain.
    #[error("start state: {0}")]
    Start(#[from] mammoth_kinematics::KinematicsError),
    /// A joint of the start state is out of its limits.
    #[error("start state: {0}")]
    StartLimits(#[from] mammoth_kinematics::OutOfLimits),
}

/// The URDF joint indices of one leg.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LegSlots {
    hip: usize,
    thigh: usize,
    lower_thigh: usize,
    steer: usize,
    wheel: usize,
}

/// The twin.
pub struct Twin {
    physics: PhysicsWorld,
    rover: RapierRover,
    build: RoverBuild,
    world: World,
    slots: [LegSlots; LEG_COUNT],
    hips: [DxlPro; LEG_COUNT],
    steers: [DxlPro; LEG_COUNT],
    wheels: [DxlPro; LEG_COUNT],
    thighs: [LinearActuator; LEG_COUNT],
    thigh_load: [f64; LEG_COUNT],
    /// The axial loads summed over the physics steps since each cell's last reading, and the
    /// steps: a cell reads their mean.
    thigh_load_sum: [(f64, u32); LEG_COUNT],
    soil: [WheelShear; LEG_COUNT],
    terrain_soil: [WheelSoil; LEG_COUNT],
    soil_readings: [WheelSoilForce; LEG_COUNT],
    ruts: RutGrid,
    tyres: [Tyre; LEG_COUNT],
    unpowered: Vec<ActuatorId>,
    bus: PowerBus,
    rng: ChaCha8Rng,
    steps: u64,
    touches: TouchLog,
}

/// The gains the operator tuned (sec. 3.2.3: "manually tuned"), chosen here for stiff tracking
/// that stays stable with the servo loop closed once per physics step.
pub fn default_gains(role: ActuatorRole) -> DxlGains {
    match role {
        ActuatorRole::Hip => DxlGains {
            position_p: 6.0,
            velocity_p: 40.0,
            velocity_i: 200.0,
        },
        ActuatorRole::Steer => DxlGains {
            position_p: 10.0,
            velocity_p: 8.0,
            velocity_i: 60.0,
        },
        ActuatorRole::Wheel | ActuatorRole::Thigh => DxlGains {
            position_p: 0.0,
            velocity_p: 10.0,
            velocity_i: 60.0,
        },
    }
}

impl Twin {
    /// Build the twin: the world's colliders, the rover at `start`, every actuator holding its
    /// start position. `seed` drives the sensor noise.
    pub fn new(
        world: World,
        description: &RobotDescription,
        build: RoverBuild,
        start: &StartState,
        seed: u64,
    ) -> Result<Self, TwinError> {
        let g = &build.geometry;
        let find = |name: String| {
            description
                .joint(&name)
                .ok_or_else(|| TwinError::MissingJoint {
                    path: description.source.display().to_string(),
                    joint: name,
                })
        };
        let mut slots = Vec::with_capacity(LEG_COUNT);
        for leg in 0..LEG_COUNT {
            let actuated = |role| find(ActuatorId::new(leg, role).name());
            slots.push(LegSlots {
                hip: actuated(ActuatorRole::Hip)?,
                thigh: actuated(ActuatorRole::Thigh)?,
                lower_thigh: find(format!("leg{}_lower_thigh", leg + 1))?,
                steer: actuated(ActuatorRole::Steer)?,
                wheel: actuated(ActuatorRole::Wheel)?,
            });
        }
        let slots: [LegSlots; LEG_COUNT] = slots.try_into().expect("four legs");
        let thighs = start.thighs_on(g, &world)?;
        let mut physics = PhysicsWorld::new(PHYSICS_DT);
        physics.add_world(&world);
        let start_angle = |k: usize| {
            let slot = slots.iter().enumerate().find_map(|(leg, s)| {
                [
                    (s.hip, start.hips[leg]),
                    (s.thigh, thighs[leg]),
                    (s.steer, start.steer[leg]),
                    (s.wheel, 0.0),
                ]
                .into_iter()
                .find(|(j, _)| *j == k)
            });
            slot.map_or(0.0, |(_, q)| q)
        };
        let body = Frame {
            position: start.pose.position,
            rotation: start.pose.rotation(),
        };
        let contact = RoverContact {
            tyre_suffix: "_wheel",
            // The solver's friction does not hold the tyres: the soil model does.
            tyre_friction: 0.0,
            structure_friction: 0.5,
        };
        let rover = RapierRover::insert(
            description,
            &body,
            start_angle,
            contact,
            &mut physics.bodies,
            &mut physics.colliders,
            &mut physics.multibodies,
        );
        let make =
            |spec: DxlProSpec, mode, role, q: f64| DxlPro::new(spec, mode, default_gains(role), q);
        let units = &build.units;
        let unit_spec = |nominal: DxlProSpec, id: ActuatorId| {
            let u = units.rotary(id).expect("a rotary unit");
            nominal.unit(
                u.gear_friction,
                u.torque_constant / nominal.torque_constant(),
            )
        };
        let hips = std::array::from_fn(|leg| {
            make(
                unit_spec(DxlProSpec::h54(), ActuatorId::new(leg, ActuatorRole::Hip)),
                DxlMode::ExtendedPosition,
                ActuatorRole::Hip,
                start.hips[leg],
            )
            .with_position_limits(g.limits.hip_min, g.limits.hip_max)
        });
        let steers = std::array::from_fn(|leg| {
            make(
                unit_spec(DxlProSpec::l54(), ActuatorId::new(leg, ActuatorRole::Steer)),
                DxlMode::ExtendedPosition,
                ActuatorRole::Steer,
                start.steer[leg],
            )
        });
        let wheels = std::array::from_fn(|leg| {
            make(
                unit_spec(DxlProSpec::l54(), ActuatorId::new(leg, ActuatorRole::Wheel)),
                DxlMode::Velocity,
                ActuatorRole::Wheel,
                0.0,
            )
        });
        let t = &g.thigh_triangle;
        let (stroke_min, stroke_max) = g.thigh_stroke_range();
        let thigh_actuators = std::array::from_fn(|leg| {
            let u = &units.thighs[leg];
            let spec = LinearActuatorSpec {
                pot_offset: u.pot_offset,
                pot_gain: u.pot_gain,
                ..LinearActuatorSpec::thigh_unit(stroke_min, stroke_max, u.loaded_speed_ratio)
            };
            // Standing, the wheel's load holds the joint against the compressed side of the
            // dead zone: the nut half the backlash beyond the joint.
            let nut = t.stroke_from_angle(thighs[leg]) + 0.5 * build.thigh_drive.backlash;
            LinearActuator::new(spec, nut)
        });
        let tyres = std::array::from_fn(|leg| Tyre {
            radius: build.units.tyre_radii[leg],
            ..Tyre::mammoth()
        });
        let mut twin = Self {
            physics,
            rover,
            build,
            world,
            slots,
            hips,
            steers,
            wheels,
            thighs: thigh_actuators,
            thigh_load: [0.0; LEG_COUNT],
            thigh_load_sum: [(0.0, 0); LEG_COUNT],
            soil: [WheelShear::default(); LEG_COUNT],
            terrain_soil: std::array::from_fn(|leg| WheelSoil::new(leg as u8)),
            soil_readings: [WheelSoilForce::default(); LEG_COUNT],
            ruts: RutGrid::default(),
            tyres,
            unpowered: Vec::new(),
            bus: PowerBus::default(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            steps: 0,
            touches: TouchLog::default(),
        };
        let rover_colliders: Vec<(ColliderHandle, usize)> = twin
            .rover
            .links
            .iter()
            .enumerate()
            .flat_map(|(i, &body)| {
                twin.physics.bodies[body]
                    .colliders()
                    .iter()
                    .map(move |&c| (c, i))
                    .collect::<Vec<_>>()
            })
            .collect();
        if !twin.world.soil.all_rigid() {
            let tyres = (0..LEG_COUNT)
                .flat_map(|leg| {
                    let wheel = twin.rover.joints[twin.slots[leg].wheel].child;
                    twin.physics.bodies[wheel].colliders().to_vec()
                })
                .collect();
            let ground = twin
                .physics
                .fixed
                .iter()
                .filter(|f| matches!(f.role, ShapeRole::Floor | ShapeRole::Terrain))
                .map(|f| f.collider)
                .collect();
            let soil = twin.world.soil.clone();
            twin.physics.filter_tyres(SoilContactFilter {
                tyres,
                ground,
                soil,
            });
        }
        let names = description.links.iter().map(|l| l.name.clone()).collect();
        twin.touches = TouchLog::new(rover_colliders, names, &twin.physics.fixed);
        for (leg, thigh) in thighs.iter().enumerate() {
            let s = twin.slots[leg];
            let mb = &mut twin.physics.multibodies;
            for (joint, spec) in [
                (s.hip, twin.hips[leg].spec),
                (s.steer, twin.steers[leg].spec),
                (s.wheel, twin.wheels[leg].spec),
            ] {
                twin.rover.set_joint_mechanics(
                    mb,
                    joint,
                    spec.armature,
                    spec.gear_damping,
                    spec.gear_friction,
                );
            }
            twin.rover
                .set_joint_mechanics(mb, s.thigh, 0.0, THIGH_DAMPING, 0.0);
            let stiffness = twin
                .build
                .thigh_drive
                .joint_stiffness(twin.build.geometry.thigh_triangle.stroke_per_radian(*thigh));
            twin.rover.set_joint_spring(mb, s.thigh, stiffness, *thigh);
            // Each wheel's tyre its own radius.
            let wheel = twin.rover.joints[s.wheel].child;
            let radius = twin.build.units.tyre_radii[leg];
            for c in twin.physics.bodies[wheel].colliders().to_vec() {
                let collider = &mut twin.physics.colliders[c];
                if let Some(cylinder) = collider.shape().as_cylinder() {
                    let half = cylinder.half_height;
                    collider.set_shape(SharedShape::cylinder(half, radius));
                }
            }
        }
        Ok(twin)
    }

    /// The world it runs in.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The rover's build.
    pub fn build(&self) -> &RoverBuild {
        &self.build
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * PHYSICS_DT
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    fn joint(&self, leg: usize, role: ActuatorRole) -> usize {
        let s = &self.slots[leg];
        match role {
            ActuatorRole::Hip => s.hip,
            ActuatorRole::Thigh => s.thigh,
            ActuatorRole::Steer => s.steer,
            ActuatorRole::Wheel => s.wheel,
        }
    }

    /// True position of an actuated joint (rad): q_H, q_U, q_S or the wheel angle.
    pub fn joint_position(&self, id: ActuatorId) -> f64 {
        self.rover
            .position(&self.physics.multibodies, self.joint(id.leg, id.role))
    }

    /// True speed of an actuated joint (rad/s).
    pub fn joint_velocity(&self, id: ActuatorId) -> f64 {
        self.rover
            .velocity(&self.physics.multibodies, self.joint(id.leg, id.role))
    }

    /// True position of leg `leg`'s lower thigh joint, q_Lo (rad).
    pub fn lower_thigh_position(&self, leg: usize) -> f64 {
        self.rover
            .position(&self.physics.multibodies, self.slots[leg].lower_thigh)
    }

    /// True speed of leg `leg`'s lower thigh joint (rad/s).
    pub fn lower_thigh_velocity(&self, leg: usize) -> f64 {
        self.rover
            .velocity(&self.physics.multibodies, self.slots[leg].lower_thigh)
    }

    /// Advance one physics step.
    pub fn step(&mut self) {
        let dt = PHYSICS_DT;
        let bus = self.bus.voltage();
        let volts_of = |id: ActuatorId, unpowered: &[ActuatorId]| {
            if unpowered.contains(&id) { 0.0 } else { bus }
        };
        self.rover.clear_forces(&mut self.physics.bodies);
        let t = self.build.geometry.thigh_triangle;
        for leg in 0..LEG_COUNT {
            for role in [ActuatorRole::Hip, ActuatorRole::Steer, ActuatorRole::Wheel] {
                let id = ActuatorId { leg, role };
                let (q, qd) = (self.joint_position(id), self.joint_velocity(id));
                let volts = volts_of(id, &self.unpowered);
                let servo = match role {
                    ActuatorRole::Hip => &mut self.hips[leg],
                    ActuatorRole::Steer => &mut self.steers[leg],
                    _ => &mut self.wheels[leg],
                };
                let torque = servo.update(q, qd, dt, volts);
                let joint = self.joint(leg, role);
                self.rover
                    .add_joint_torque(&mut self.physics.bodies, joint, torque);
            }
            // The thigh: the load through the triangle, the loop on the noisy potentiometer.
            let id = ActuatorId {
                leg,
                role: ActuatorRole::Thigh,
            };
            let (q, qd) = (self.joint_position(id), self.joint_velocity(id));
            let actuator = &mut self.thighs[leg];
            let drive = self.build.thigh_drive;
            let joint_stroke = t.stroke_from_angle(q);
            let lever = t.stroke_per_radian(q);
            // The load cell reads the drive's force less the structure's damping.
            let push = match drive.engagement(actuator.stroke(), joint_stroke) {
                Engagement::Free => 0.0,
                Engagement::Engaged { rest } => {
                    drive.axial_stiffness * (rest - joint_stroke) - THIGH_DAMPING * qd / lever
                }
            };
            self.thigh_load[leg] = push;
            let (sum, steps) = &mut self.thigh_load_sum[leg];
            *sum += push;
            *steps += 1;
            let noise: f64 = self.rng.sample(StandardNormal);
            let measured = actuator.measured_stroke(actuator.stroke(), noise);
            let nut = actuator.update(measured, push, dt, volts_of(id, &self.unpowered));
            // The joint's implicit spring: towards the engaged side of the dead zone, or none
            // inside it.
            let (stiffness, rest) = match drive.engagement(nut, joint_stroke) {
                Engagement::Free => (0.0, q),
                Engagement::Engaged { rest } => (
                    drive.joint_stiffness(lever),
                    // Within the triangle's range for any stroke the hard stops allow.
                    t.angle_from_stroke(rest).unwrap_or(q),
                ),
            };
            let joint = self.slots[leg].thigh;
            let mb = &mut self.physics.multibodies;
            self.rover.set_joint_spring(mb, joint, stiffness, rest);
            // The structure's damping acts through the engaged drive; in the dead zone only the
            // pins' friction holds the joint.
            let damping = if stiffness > 0.0 {
                THIGH_DAMPING
            } else {
                THIGH_FREE_DAMPING
            };
            self.rover.set_joint_mechanics(mb, joint, 0.0, damping, 0.0);
        }
        self.apply_soil(dt);
        self.physics.step();
        self.steps += 1;
        let t = self.time();
        self.touches.record(t, self.physics.drain_forces());
    }

    /// The ground's action on each wheel: the grip of its rigid contacts in the last step
    /// ([`crate::twin::terramechanics::rigid_ground`]), and the deformable soil under it
    /// ([`crate::twin::terramechanics::wheel_soil`]).
    fn apply_soil(&mut self, dt: f64) {
        for leg in 0..LEG_COUNT {
            let slot = &self.rover.joints[self.slots[leg].wheel];
            let wheel = slot.child;
            let axle = from_vector(self.physics.bodies[wheel].rotation() * slot.axis);
            let body = &self.physics.bodies[wheel];
            let centre = from_vector(body.translation());
            self.soil_readings[leg] = match self.world.soil.at(centre.x, centre.y) {
                Soil::Rigid => {
                    self.terrain_soil[leg].reset();
                    WheelSoilForce::default()
                }
                Soil::Deformable(params) => {
                    let [nx, ny, nz] = self.world.normal_at(centre.x, centre.y);
                    let ground = GroundPlane {
                        point: Vector3::new(
                            centre.x,
                            centre.y,
                            self.world.height_at(centre.x, centre.y),
                        ),
                        normal: Vector3::new(nx, ny, nz),
                    };
                    let motion = WheelMotion {
                        centre,
                        axle,
                        linvel: from_vector(body.linvel()),
                        angvel: from_vector(body.angvel()),
                    };
                    self.terrain_soil[leg].step(
                        params,
                        &self.tyres[leg],
                        &motion,
                        &ground,
                        &mut self.ruts,
                        dt,
                    )
                }
            };
            let reading = self.soil_readings[leg];
            if reading.force != Vector3::zeros() {
                let body = &mut self.physics.bodies[wheel];
                body.add_force_at_point(to_vector(&reading.force), to_vector(&centre), false);
                body.add_torque(to_vector(&reading.torque), false);
            }
            let contact = self.physics.ground_contact(wheel);
            let soil = contact.map(|c| {
                let n = from_vector(c.normal);
                let ahead = n
                    .cross(&axle)
                    .try_normalize(1e-9)
                    .unwrap_or_else(Vector3::zeros);
                SoilContact {
                    normal: n,
                    load: c.load,
                    friction: c.friction,
                    slip: from_vector(c.velocity),
                    rolling: ahead * ahead.dot(&from_vector(c.centre_velocity)),
                }
            });
            let force = self.soil[leg].force(soil.as_ref(), dt);
            if let Some(c) = contact {
                let body = &mut self.physics.bodies[wheel];
                body.add_force_at_point(to_vector(&force.grip), c.point, false);
                // Through the axle: the wheel link's centre of mass is on it.
                body.add_force(to_vector(&force.resistance), false);
            }
        }
    }

    /// Every touch of a link with an obstacle or a wall, or of a link other than a wheel with
    /// the ground, so far.
    pub fn touches(&self) -> &[Touch] {
        self.touches.touches()
    }

    /// Advance by `seconds` of simulated time.
    pub fn advance(&mut self, seconds: f64) {
        let n = (seconds / PHYSICS_DT).round() as u64;
        for _ in 0..n {
            self.step();
        }
    }

    /// Write a goal to a rotary actuator (hip, steer or wheel); a thigh id is ignored.
    pub fn command_rotary(&mut self, id: ActuatorId, command: DxlCommand) {
        match id.role {
            ActuatorRole::Hip => self.hips[id.leg].command(command),
            ActuatorRole::Steer => self.steers[id.leg].command(command),
            ActuatorRole::Wheel => self.wheels[id.leg].command(command),
            ActuatorRole::Thigh => {}
        }
    }

    /// Write a goal to leg `leg`'s thigh actuator.
    pub fn command_thigh(&mut self, leg: usize, command: LinearCommand) {
        self.thighs[leg].command(command);
    }

    /// The voltage of the actuators' bus now (V): 0 while the E-STOP is pressed.
    pub fn bus_voltage(&self) -> f64 {
        self.bus.voltage()
    }

    /// Press or release the E-STOP.
    pub fn set_estop(&mut self, pressed: bool) {
        self.bus.set_estop(pressed);
    }

    /// Cut (false) or restore (true) the power of one actuator: a servo goes limp, a ballscrew
    /// holds where it is.
    pub fn set_powered(&mut self, id: ActuatorId, powered: bool) {
        self.unpowered.retain(|a| *a != id);
        if !powered {
            self.unpowered.push(id);
        }
    }

    /// Seize an actuator where it is: a servo's gear train jams (a dry friction no torque of the
    /// rover overcomes), a ballscrew's motor stops (the screw holds).
    pub fn seize(&mut self, id: ActuatorId) {
        match id.role {
            ActuatorRole::Thigh => self.set_powered(id, false),
            _ => {
                let joint = self.joint(id.leg, id.role);
                let spec = self.servo(id).map(|s| s.spec).expect("a rotary actuator");
                self.rover.set_joint_mechanics(
                    &mut self.physics.multibodies,
                    joint,
                    spec.armature,
                    spec.gear_damping,
                    1.0e5,
                );
            }
        }
    }

    /// Whether the E-STOP is pressed.
    pub fn estopped(&self) -> bool {
        self.bus.estopped()
    }

    /// The servo behind a rotary actuator.
    pub fn servo(&self, id: ActuatorId) -> Option<&DxlPro> {
        match id.role {
            ActuatorRole::Hip => Some(&self.hips[id.leg]),
            ActuatorRole::Steer => Some(&self.steers[id.leg]),
            ActuatorRole::Wheel => Some(&self.wheels[id.leg]),
            ActuatorRole::Thigh => None,
        }
    }

    /// Leg `leg`'s thigh actuator.
    pub fn thigh_actuator(&self, leg: usize) -> &LinearActuator {
        &self.thighs[leg]
    }

    /// The axial load on leg `leg`'s thigh actuator (N, positive compressing).
    pub fn thigh_load(&self, leg: usize) -> f64 {
        self.thigh_load[leg]
    }

    /// What a rotary actuator reports now (quantised); `None` for a thigh.
    pub fn rotary_reading(&self, id: ActuatorId) -> Option<DxlReading> {
        let (q, qd) = (self.joint_position(id), self.joint_velocity(id));
        self.servo(id).map(|s| s.reading(q, qd))
    }

    /// What leg `leg`'s thigh actuator reports now (potentiometer and load-cell noise drawn).
    /// The load cell reads the mean axial force since its last reading, as a load cell's
    /// integrating converter does: the instantaneous force chatters by up to 1 kN from step to
    /// step as a lightly loaded drive crosses its backlash, and a point sample of it at the
    /// bus's rate says "no load" of a wheel carrying half its share.
    pub fn thigh_reading(&mut self, leg: usize) -> LinearReading {
        let pot: f64 = self.rng.sample(StandardNormal);
        let cell: f64 = self.rng.sample(StandardNormal);
        let (sum, steps) = std::mem::take(&mut self.thigh_load_sum[leg]);
        let load = if steps > 0 {
            sum / f64::from(steps)
        } else {
            self.thigh_load[leg]
        };
        self.thighs[leg].reading(pot, load, cell)
    }

    /// Electrical energy of each actuator so far (J), named `leg1_hip` ... `leg4_wheel`.
    pub fn energy_by_actuator(&self) -> Vec<(String, f64)> {
        self.by_actuator(LinearActuator::energy, DxlPro::energy)
    }

    /// Q of eq. (5.1): the rover's total electrical energy, the sum over all 16 actuators of
    /// the integral of their reported current times voltage (J).
    pub fn total_energy(&self) -> f64 {
        self.energy_by_actuator().iter().map(|(_, e)| e).sum()
    }

    /// The energy each actuator has drawn from the 24 V bus through its drive (J), by name.
    pub fn bus_energy_by_actuator(&self) -> Vec<(String, f64)> {
        self.by_actuator(LinearActuator::bus_energy, DxlPro::bus_energy)
    }

    /// One value of each of the 16 actuators, by name: `thigh` of a thigh's, `servo` of a
    /// servo's.
    fn by_actuator(
        &self,
        thigh: impl Fn(&LinearActuator) -> f64,
        servo: impl Fn(&DxlPro) -> f64,
    ) -> Vec<(String, f64)> {
        ActuatorId::ALL
            .into_iter()
            .map(|id| {
                let e = match id.role {
                    ActuatorRole::Thigh => thigh(&self.thighs[id.leg]),
                    _ => self.servo(id).map_or(0.0, &servo),
                };
                (id.name(), e)
            })
            .collect()
    }

    /// The current each actuator drew from the 24 V bus in the last step (A), by name.
    pub fn bus_current_by_actuator(&self) -> Vec<(String, f64)> {
        self.by_actuator(LinearActuator::bus_current, DxlPro::bus_current)
    }

    /// The energy all 16 actuators have drawn from the bus (J): less than [`Twin::total_energy`]
    /// wherever a drive's duty is below one or a motor brakes.
    pub fn total_bus_energy(&self) -> f64 {
        self.bus_energy_by_actuator().iter().map(|(_, e)| e).sum()
    }

    /// The rapier world, for queries (the RGB-D camera's rays).
    pub fn physics(&self) -> &PhysicsWorld {
        &self.physics
    }

    /// The rapier world, to change its solver parameters ([`PhysicsWorld::parameters`]) before
    /// stepping.
    pub fn physics_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.physics
    }

    /// The body frame B in the world.
    pub fn body_frame(&self) -> Frame {
        self.rover.link_frame(&self.physics.bodies, 0)
    }

    /// The body pose p (XYZ Euler angles of eq. A.16).
    pub fn body_pose(&self) -> BodyPose {
        let f = self.body_frame();
        let (roll, pitch, yaw) = BodyPose::angles_from_rotation(&f.rotation);
        BodyPose {
            position: f.position,
            roll,
            pitch,
            yaw,
        }
    }

    /// Linear and angular velocity of the body (m/s, rad/s, world frame).
    pub fn body_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        let rb = &self.physics.bodies[self.rover.links[0]];
        (from_vector(rb.linvel()), from_vector(rb.angvel()))
    }

    /// The true configuration in the kinematic model's terms (contact angles 0).
    pub fn rover_state(&self) -> RoverState {
        let legs = std::array::from_fn(|leg| {
            let q = |role| self.joint_position(ActuatorId { leg, role });
            LegJoints {
                hip: q(ActuatorRole::Hip),
                thigh: q(ActuatorRole::Thigh),
                steer: q(ActuatorRole::Steer),
                contact_angle: 0.0,
            }
        });
        RoverState {
            pose: self.body_pose(),
            legs,
        }
    }

    /// The contact points of each wheel with the world (m) and the normal impulse of the last
    /// step at each (N s): the solver's rigid contacts, and the soil's at the rim's lowest point.
    pub fn wheel_contacts(&self) -> [Vec<(Vector3<f64>, f64)>; LEG_COUNT] {
        std::array::from_fn(|leg| {
            let child = self.rover.joints[self.slots[leg].wheel].child;
            let mut points: Vec<_> = self
                .physics
                .contacts_of(child)
                .into_iter()
                .map(|(p, impulse)| (from_vector(p), impulse))
                .collect();
            let soil = &self.soil_readings[leg];
            if soil.load > 0.0 {
                points.push((soil.point, soil.load * PHYSICS_DT));
            }
            points
        })
    }

    /// Each wheel's action from the deformable soil in the last step: sinkage, slip, load
    /// (zero on rigid ground).
    pub fn wheel_soil(&self) -> &[WheelSoilForce; LEG_COUNT] {
        &self.soil_readings
    }

    /// The ruts the wheels have left.
    pub fn ruts(&self) -> &RutGrid {
        &self.ruts
    }

    /// How far leg `leg`'s wheel is above the world (m), up to 1 m.
    pub fn wheel_clearance(&self, leg: usize) -> f64 {
        let wheel = self.rover.joints[self.slots[leg].wheel].child;
        self.physics.clearance(wheel, 1.0).unwrap_or(1.0)
    }

    /// The legs whose wheel is on the world now, in deformable soil or within
    /// [`WHEEL_ON_GROUND`] of a rigid part: the support the physics really has, which stability
    /// is judged on. A lifted wheel drops out.
    pub fn wheels_on_ground(&self) -> ContactSet {
        (0..LEG_COUNT)
            .filter(|&leg| {
                let wheel = self.rover.joints[self.slots[leg].wheel].child;
                self.soil_readings[leg].load > 0.0
                    || self.physics.clearance(wheel, WHEEL_ON_GROUND).is_some()
            })
            .fold(ContactSet::NONE, |set, leg| set.with(leg))
    }

    /// The pose of every URDF link, in the description's order.
    pub fn link_frames(&self) -> Vec<Frame> {
        (0..self.rover.links.len())
            .map(|i| self.rover.link_frame(&self.physics.bodies, i))
            .collect()
    }
}
