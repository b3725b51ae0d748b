//! MAMMOTH's planning problem (sec. 6.4): the 8-DOF state (x, y, z, yaw, q_H1..q_H4), the four
//! thigh angles from the terrain by the kinematics crate's thigh solve, collision checks of
//! every link against the inflated map, force-angle stability over a margin, collision-based
//! feedback sampling (Alg. 9), and the mechanical-work cost of eq. 6.2.
//!
//! A complete state is 13 values: the 8 sampled ones, q_U1..q_U4, and the raised leg (0-based,
//! or -1 when all four wheels are down).

use std::f64::consts::PI;

use mammoth_kinematics::{
    BodyPose, ContactSet, Frame, LEG_COUNT, LegJoints, RoverFrames, RoverGeometry, ThighSweep,
};
use mammoth_world::{PlanningPose, World};

use crate::base::motion::straight_line_free;
use crate::base::motion_order::coarse_to_fine;
use crate::problems::rover_body::CollisionMap;
use crate::{
    Counters, Dimension, Hierarchy, Metric, MetricGroup, MotionValidator, Objective, Problem,
    SpaceError, StateSpace, StateValidityChecker, Topology,
};

/// Gravity (m/s^2).
const G: f64 = 9.81;
/// Eq. 6.2's constants: rolling resistance, masses and the legs' mean reach.
const MU: f64 = 0.1;
const M_BODY: f64 = 35.0;
const M_LEG: f64 = 10.0;
const R_LEG: f64 = 0.7;
/// Total mass M = m_body + 4 m_leg.
const M_TOTAL: f64 = M_BODY + 4.0 * M_LEG;

/// Eq. 6.2's weights, kJ per unit of each term.
const W_XY: f64 = MU * M_TOTAL * G / 1000.0;
const W_Z: f64 = (M_BODY + 2.0 * M_LEG) * G / 1000.0;
const W_YAW: f64 = MU * M_TOTAL * G * R_LEG / 1000.0;
const W_HIP: f64 = MU * M_LEG * G * R_LEG / 1000.0;
const W_THIGH: f64 = 0.5 * R_LEG * M_LEG * G / 1000.0;

/// Distance in the plane between two states (m); `sqrt` is much faster than `hypot` here.
#[inline]
fn planar(a: &[f64], b: &[f64]) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
}

/// Sampled dimensions and the complete state's length.
const SAMPLED: usize = 8;
const STATE_LEN: usize = 13;
const RAISED: usize = 12;

/// Least distance between two wheels' surfaces (m).
const WHEEL_CLEARANCE: f64 = 0.02;

/// Radius of the upright cylinder that stands for the body without legs in the sub-space:
/// the circle inscribed in the 650 mm body, so that every yaw of the body contains it.
const SUB_BODY_RADIUS: f64 = 0.325;

/// Options of the rover problem.
#[derive(Clone, Debug, PartialEq)]
pub struct RoverOptions {
    /// Static-stability margin beta_min (rad).
    pub beta_min: f64,
    /// Collision-based feedback sampling (Alg. 9).
    pub feedback_sampling: bool,
    /// Obstacle inflation (m).
    pub obstacle_margin: f64,
    /// Sampling range of x and of y (m); `None` for the world's extent.
    pub xy_range: Option<[[f64; 2]; 2]>,
    /// Sampling range of z (m).
    pub z_range: [f64; 2],
    /// Sampling range of yaw (rad); [-pi, pi] is SO(2).
    pub yaw_range: [f64; 2],
    /// Sampling range of each hip (rad).
    pub hip_range: [f64; 2],
    /// Equality constraints by dimension name (`x`, `y`, `z`, `yaw`, `q_h1`..`q_h4`), value in
    /// the dimension's unit (rad for angles): sampled within ± `fix_tolerance`.
    pub fixed: Vec<(String, f64)>,
    /// Tolerance of an equality constraint (rad or m); 0.1 deg in sec. 7.1.
    pub fix_tolerance: f64,
    /// Edge checks: the largest distance any part of the rover moves between two checked
    /// states (m); the obstacle margin (10 cm) by default, so that no part can pass through an
    /// obstacle's inflation between checks.
    pub motion_resolution: f64,
}

impl Default for RoverOptions {
    fn default() -> Self {
        Self {
            beta_min: 10f64.to_radians(),
            feedback_sampling: false,
            obstacle_margin: 0.1,
            xy_range: None,
            z_range: [0.3, 0.75],
            yaw_range: [-PI, PI],
            hip_range: [-135f64.to_radians(), 135f64.to_radians()],
            fixed: Vec::new(),
            fix_tolerance: 0.1f64.to_radians(),
            motion_resolution: 0.1,
        }
    }
}

/// Why a rover problem cannot be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RoverProblemError {
    /// The start or goal is not a valid state.
    #[error("the {which} state is not valid: {why}")]
    InvalidEndpoint {
        /// `start` or `goal`.
        which: &'static str,
        /// What is wrong with it.
        why: String,
    },
    /// A bad space or constraint.
    #[error(transparent)]
    Space(#[from] SpaceError),
    /// A sampling range beyond what the rover's joints can do.
    #[error("{what} {range_deg:?} deg reaches beyond the joint limits {limit_deg:?} deg")]
    BeyondLimits {
        /// Which range.
        what: &'static str,
        /// The range asked for (deg).
        range_deg: [f64; 2],
        /// The limits (deg).
        limit_deg: [f64; 2],
    },
    /// A setting out of its range.
    #[error("{0}")]
    Setting(String),
}

/// How far a part of the rover can move per unit of each coordinate of a motion (m per m or
/// rad): the bounds that make an edge check's resolution a bound on every part's motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartReach {
    /// The farthest any part lies from the body's vertical axis (m): a turn of yaw by d moves
    /// no part more than this times d.
    pub body: f64,
    /// The farthest any part of a leg lies from its hip axis (m).
    pub hip: f64,
    /// The farthest any part below a thigh joint lies from its axis (m).
    pub thigh: f64,
}

impl PartReach {
    /// The bounds of `g`'s links, each part's section included (upper bounds, not tight).
    pub fn of(g: &RoverGeometry) -> Self {
        let section = crate::problems::rover_body::PART_HALF_SECTION;
        let below_thigh = g.thigh_length + g.thigh_to_steering;
        let hip = g.hip_to_thigh + below_thigh + g.wheel_radius + section;
        let half_body = 0.5 * g.body_box[0].hypot(g.body_box[1]);
        Self {
            body: (g.body_to_hip + hip).max(half_body),
            hip,
            thigh: below_thigh + g.steering_to_wheel + g.wheel_radius + section,
        }
    }

    /// An upper bound on the distance any part moves along the straight motion from `a` to `b`
    /// (complete states): |dp| + R_body |d yaw| + max over legs (R_hip |dq_H| + R_thigh |dq_U|).
    pub fn motion_bound(&self, space: &StateSpace, a: &[f64], b: &[f64]) -> f64 {
        let translation =
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let yaw = space.difference(3, a[3], b[3]).abs();
        let legs = (0..LEG_COUNT)
            .map(|leg| {
                self.hip * (b[4 + leg] - a[4 + leg]).abs()
                    + self.thigh * (b[8 + leg] - a[8 + leg]).abs()
            })
            .fold(0.0, f64::max);
        translation + self.body * yaw + legs
    }
}

/// The cost of a path split by sub-space, kJ (Fig. 7.5).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SubspaceCost {
    /// Body translation in the plane.
    pub translation: f64,
    /// Body height.
    pub z: f64,
    /// Body yaw.
    pub yaw: f64,
    /// Each hip.
    pub hips: [f64; LEG_COUNT],
    /// Each thigh.
    pub thighs: [f64; LEG_COUNT],
}

impl SubspaceCost {
    /// Eq. 6.2 term by term for the motion from `a` to `b` (the FACTS errata: M in the yaw term,
    /// the thigh term per leg), kJ; the yaw difference is taken the short way round.
    pub fn between(a: &Waypoint, b: &Waypoint) -> Self {
        let dx = b.position[0] - a.position[0];
        let dy = b.position[1] - a.position[1];
        Self {
            translation: W_XY * (dx * dx + dy * dy).sqrt(),
            z: W_Z * (b.position[2] - a.position[2]).abs(),
            yaw: W_YAW * crate::wrap_pi(b.yaw - a.yaw).abs(),
            hips: std::array::from_fn(|leg| W_HIP * (b.hips[leg] - a.hips[leg]).abs()),
            thighs: std::array::from_fn(|leg| W_THIGH * (b.thighs[leg] - a.thighs[leg]).abs()),
        }
    }

    /// Eq. 6.2's weights: kJ per metre of translation, per metre of height, per radian of yaw,
    /// of a hip and of a thigh.
    pub const WEIGHTS: [f64; 5] = [W_XY, W_Z, W_YAW, W_HIP, W_THIGH];

    /// Every part, in the order of [`SubspaceCost::NAMES`].
    pub fn parts(&self) -> [f64; 11] {
        let mut out = [0.0; 11];
        out[0] = self.translation;
        out[1] = self.z;
        out[2] = self.yaw;
        out[3..7].copy_from_slice(&self.hips);
        out[7..11].copy_from_slice(&self.thighs);
        out
    }

    /// The parts' names, as the plan JSON and the metrics write them.
    pub const NAMES: [&'static str; 11] = [
        "translation",
        "z",
        "yaw",
        "q_h1",
        "q_h2",
        "q_h3",
        "q_h4",
        "q_u1",
        "q_u2",
        "q_u3",
        "q_u4",
    ];

    /// From parts in the order of [`SubspaceCost::NAMES`].
    pub fn from_parts(p: &[f64; 11]) -> Self {
        Self {
            translation: p[0],
            z: p[1],
            yaw: p[2],
            hips: [p[3], p[4], p[5], p[6]],
            thighs: [p[7], p[8], p[9], p[10]],
        }
    }

    /// The sum of every part.
    pub fn total(&self) -> f64 {
        self.translation
            + self.z
            + self.yaw
            + self.hips.iter().sum::<f64>()
            + self.thighs.iter().sum::<f64>()
    }
}

/// One waypoint of a rover path: the 8 sampled values, the thighs and the raised leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Body [x, y, z] (m).
    pub position: [f64; 3],
    /// Yaw (rad).
    pub yaw: f64,
    /// q_H1..q_H4 (rad).
    pub hips: [f64; LEG_COUNT],
    /// q_U1..q_U4 (rad).
    pub thighs: [f64; LEG_COUNT],
    /// The raised leg, 0-based.
    pub raised_leg: Option<usize>,
}

impl Waypoint {
    /// The values of a complete state of [`RoverProblem`]: x, y, z, yaw, q_H1..4, q_U1..4 and
    /// the raised leg (0-3, or negative for none), `STATE_LEN` of them.
    pub const STATE_LEN: usize = STATE_LEN;

    /// The waypoint of a complete state of [`RoverProblem`] ([`Waypoint::STATE_LEN`] values).
    pub fn from_state(x: &[f64]) -> Self {
        Waypoint {
            position: [x[0], x[1], x[2]],
            yaw: x[3],
            hips: [x[4], x[5], x[6], x[7]],
            thighs: [x[8], x[9], x[10], x[11]],
            raised_leg: (x[RAISED] >= 0.0).then_some(x[RAISED] as usize),
        }
    }
}

/// The body-translation sub-space R^3 of HBFMT* (Fig. 6.1a).
pub struct BodySubspace {
    space: StateSpace,
    start: [f64; 3],
    goal: [f64; 3],
    map: std::sync::Arc<CollisionMap>,
    body_height: f64,
    resolution: f64,
}

impl StateValidityChecker for BodySubspace {
    fn complete(&self, x: &mut [f64], counters: &mut Counters) -> bool {
        counters.collision_checks += 1;
        self.space.contains(x)
            && !self.map.upright_cylinder_hits(
                [x[0], x[1], x[2]],
                SUB_BODY_RADIUS,
                self.body_height,
            )
    }
}

impl MotionValidator for BodySubspace {
    fn motion_valid(&self, a: &[f64], b: &[f64], counters: &mut Counters) -> bool {
        let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        straight_line_free(&self.space, a, b, length, self.resolution, counters, |p| {
            !self
                .map
                .upright_cylinder_hits([p[0], p[1], p[2]], SUB_BODY_RADIUS, self.body_height)
        })
    }
}

impl Objective for BodySubspace {
    fn cost(&self, a: &[f64], b: &[f64]) -> f64 {
        self.space.distance(a, b)
    }
}

impl Problem for BodySubspace {
    fn space(&self) -> &StateSpace {
        &self.space
    }

    fn start(&self) -> &[f64] {
        &self.start
    }

    fn goal(&self) -> &[f64] {
        &self.goal
    }

    fn singe_metric(&self) -> Metric {
        Metric::euclidean(3)
    }
}

/// MAMMOTH in a world.
pub struct RoverProblem {
    geometry: RoverGeometry,
    /// Each leg's [`RoverGeometry::mount_frame`], kept.
    mounts: [Frame; LEG_COUNT],
    world: World,
    flat: bool,
    map: std::sync::Arc<CollisionMap>,
    space: StateSpace,
    options: RoverOptions,
    reach: PartReach,
    start: [f64; STATE_LEN],
    goal: [f64; STATE_LEN],
    sub: BodySubspace,
}

/// What a configuration check needs of a state before its thighs are known: the body frame B
/// and each leg's thigh sweep (which holds its hip and upper-thigh frames).
struct Stance {
    body: Frame,
    sweeps: [ThighSweep; LEG_COUNT],
    /// The body is known to hit nothing (it was tested before the legs were posed).
    body_clear: bool,
}

/// Why one configuration is not valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Invalid {
    Unreachable(usize),
    Body,
    Legs(u8),
    Wheels,
    Unstable,
}

impl Invalid {
    fn describe(&self) -> String {
        match self {
            Invalid::Unreachable(leg) => format!("leg {}'s wheel cannot reach the ground", leg + 1),
            Invalid::Body => "the body hits an obstacle".into(),
            Invalid::Legs(mask) => {
                let legs: Vec<String> = (0..LEG_COUNT)
                    .filter(|i| mask & (1 << i) != 0)
                    .map(|i| (i + 1).to_string())
                    .collect();
                format!("leg(s) {} hit an obstacle", legs.join(", "))
            }
            Invalid::Wheels => "two wheels overlap".into(),
            Invalid::Unstable => "the stability margin is below beta_min".into(),
        }
    }
}

impl RoverProblem {
    /// The problem of going from `start` to `goal` in `world`.
    pub fn new(
        world: &World,
        start: &PlanningPose,
        goal: &PlanningPose,
        options: RoverOptions,
    ) -> Result<Self, RoverProblemError> {
        let geometry = RoverGeometry::mammoth();
        let l = &geometry.limits;
        let [h_lo, h_hi] = options.hip_range;
        if !(h_lo.is_finite() && h_hi.is_finite() && h_lo < h_hi)
            || h_lo < l.hip_min - 1e-12
            || h_hi > l.hip_max + 1e-12
        {
            return Err(RoverProblemError::BeyondLimits {
                what: "the hip range",
                range_deg: options.hip_range.map(f64::to_degrees),
                limit_deg: [l.hip_min, l.hip_max].map(f64::to_degrees),
            });
        }
        if !(options.motion_resolution.is_finite() && options.motion_resolution >= 0.005) {
            return Err(RoverProblemError::Setting(format!(
                "the motion resolution {} m is not at least 5 mm",
                options.motion_resolution
            )));
        }
        let map = std::sync::Arc::new(CollisionMap::new(world, options.obstacle_margin));
        let lin = |name: &str, lo: f64, hi: f64| Dimension {
            name: name.into(),
            lo,
            hi,
            topology: Topology::Linear,
        };
        let full_circle = (options.yaw_range[1] - options.yaw_range[0] - 2.0 * PI).abs() < 1e-9;
        let yaw = Dimension {
            name: "yaw".into(),
            lo: options.yaw_range[0],
            hi: options.yaw_range[1],
            topology: if full_circle {
                Topology::Circular
            } else {
                Topology::Linear
            },
        };
        let [h_lo, h_hi] = options.hip_range;
        let [[x_lo, x_hi], [y_lo, y_hi]] = options
            .xy_range
            .unwrap_or([[0.0, world.size[0]], [0.0, world.size[1]]]);
        let dims = vec![
            lin("x", x_lo, x_hi),
            lin("y", y_lo, y_hi),
            lin("z", options.z_range[0], options.z_range[1]),
            yaw,
            lin("q_h1", h_lo, h_hi),
            lin("q_h2", h_lo, h_hi),
            lin("q_h3", h_lo, h_hi),
            lin("q_h4", h_lo, h_hi),
        ];
        let single = |i: usize, weight: f64| MetricGroup {
            dims: vec![i],
            weight,
        };
        let metric = Metric {
            groups: vec![
                MetricGroup {
                    dims: vec![0, 1],
                    weight: W_XY,
                },
                single(2, W_Z),
                single(3, W_YAW),
                single(4, W_HIP),
                single(5, W_HIP),
                single(6, W_HIP),
                single(7, W_HIP),
            ],
        };
        let mut space = StateSpace::new(dims, metric)?;
        for (name, value) in &options.fixed {
            let i = space.index_of(name)?;
            space.fix(i, *value, options.fix_tolerance)?;
        }
        let sub_space = StateSpace::new(
            vec![
                lin("x", x_lo, x_hi),
                lin("y", y_lo, y_hi),
                lin("z", options.z_range[0], options.z_range[1]),
            ],
            Metric {
                groups: vec![
                    MetricGroup {
                        dims: vec![0, 1],
                        weight: W_XY,
                    },
                    single(2, W_Z),
                ],
            },
        )?;
        let flat = world.terrain.patches.is_empty();
        let pack = |p: &PlanningPose| {
            let mut s = [0.0; STATE_LEN];
            s[..3].copy_from_slice(&p.position);
            s[3] = p.yaw;
            s[4..8].copy_from_slice(&p.hips);
            s
        };
        let mut problem = Self {
            sub: BodySubspace {
                space: sub_space,
                start: start.position,
                goal: goal.position,
                map: map.clone(),
                body_height: geometry.body_box[2],
                resolution: options.motion_resolution,
            },
            reach: PartReach::of(&geometry),
            mounts: std::array::from_fn(|leg| geometry.mount_frame(leg)),
            geometry,
            world: world.clone(),
            flat,
            map,
            space,
            options,
            start: pack(start),
            goal: pack(goal),
        };
        for (which, state) in [("start", problem.start), ("goal", problem.goal)] {
            let mut s = state;
            // The endpoints are taken as given (an equality constraint may not exclude them),
            // but must be valid.
            let mut c = Counters::default();
            if let Err(why) = problem.validate(&mut s, &mut c, false) {
                return Err(RoverProblemError::InvalidEndpoint {
                    which,
                    why: why.describe(),
                });
            }
            if which == "start" {
                problem.start = s;
            } else {
                problem.goal = s;
            }
        }
        Ok(problem)
    }

    /// The kinematic model.
    pub fn geometry(&self) -> &RoverGeometry {
        &self.geometry
    }

    /// The options.
    pub fn options(&self) -> &RoverOptions {
        &self.options
    }

    /// The body-only sub-space problem.
    pub fn subspace(&self) -> &BodySubspace {
        &self.sub
    }

    fn pose(x: &[f64]) -> BodyPose {
        BodyPose::new(x[0], x[1], x[2], 0.0, 0.0, x[3])
    }

    /// GetThighAngles (Alg. 9): q_U of every leg on the terrain, or the leg that cannot reach.
    fn thighs_on_ground(&self, stance: &Stance) -> Result<[f64; LEG_COUNT], usize> {
        let mut out = [0.0; LEG_COUNT];
        for (slot, sweep) in out.iter_mut().zip(&stance.sweeps) {
            let solved = if self.flat {
                let z = self.world.terrain.floor_height;
                self.geometry.thigh_on_sweep_at_height(sweep, z)
            } else {
                self.geometry
                    .solve_thigh_on_sweep(sweep, |px, py| self.world.height_at(px, py))
                    .map(|s| s.thigh)
            };
            *slot = solved.map_err(|_| sweep.leg())?;
        }
        Ok(out)
    }

    /// The body frame and the legs' thigh sweeps at `x` (straight steering).
    fn stance(&self, x: &[f64]) -> Stance {
        self.stance_from(x, self.geometry.body_frame(&Self::pose(x)), false)
    }

    /// The body frame at `x` if the body hits nothing. The body is tested before the legs are
    /// posed, as it needs none of them: most full-space samples that fail, fail on it (56 % of
    /// the candidates in Mars Lab Boxes at trial 56's settings). [`RoverProblem::stance_from`]
    /// (with `body_clear`) then finishes the stance.
    fn clear_body(&self, x: &[f64]) -> Option<Frame> {
        let body = self.geometry.body_frame(&Self::pose(x));
        (!self.map.body_hits(&self.geometry, &body)).then_some(body)
    }

    /// [`RoverProblem::stance`] from body frame `body`, of which `body_clear` says whether it
    /// is known to hit nothing.
    fn stance_from(&self, x: &[f64], body: Frame, body_clear: bool) -> Stance {
        let sweep = |leg: usize| {
            let g = &self.geometry;
            let [hip, upper_thigh] =
                g.hip_frames_from_mount(&body, &self.mounts[leg], leg, x[4 + leg]);
            g.thigh_sweep_below(hip, upper_thigh, leg, 0.0)
        };
        // An array literal, not `array::from_fn`, which moves each element through a buffer.
        let sweeps = [sweep(0), sweep(1), sweep(2), sweep(3)];
        Stance {
            body,
            sweeps,
            body_clear,
        }
    }

    /// Forward kinematics at `x` with thighs `thighs`, finishing each leg's chain from the hip
    /// and upper-thigh frames its sweep already has (the same frames, to the bit).
    fn frames(&self, x: &[f64], stance: &Stance, thighs: &[f64; LEG_COUNT]) -> RoverFrames {
        let leg = |leg: usize| {
            let [hip, upper_thigh] = stance.sweeps[leg].hip_frames();
            let joints = LegJoints::new(x[4 + leg], thighs[leg]);
            self.geometry
                .leg_frames_below(hip, upper_thigh, leg, &joints)
        };
        RoverFrames {
            body: stance.body,
            legs: [leg(0), leg(1), leg(2), leg(3)],
        }
    }

    /// Collisions and stability of `x` with thighs `thighs` and leg `raised` (if any) in the
    /// air. `cheap_first` tests the wheel clearance and beta before the collision shapes (for
    /// lifting a leg in place, where the three legs left must hold beta);
    /// otherwise collisions come first: feedback sampling needs the reason to be a leg collision
    /// whenever there is one, and the states that fail along a motion nearly all fail on a
    /// collision (93 % in Mars Lab Boxes at trial 56's settings, 85 % on a leg).
    fn check_configuration(
        &self,
        x: &[f64],
        stance: &Stance,
        thighs: &[f64; LEG_COUNT],
        raised: Option<usize>,
        cheap_first: bool,
    ) -> Result<(), Invalid> {
        let frames = self.frames(x, stance, thighs);
        let collisions = || {
            let hits = self
                .map
                .rover_hits(&self.geometry, &frames, !stance.body_clear);
            if hits.body {
                Err(Invalid::Body)
            } else if hits.legs != 0 {
                Err(Invalid::Legs(hits.legs))
            } else {
                Ok(())
            }
        };
        let others = || {
            // Legs may swing towards each other but not through each other: the wheels keep
            // apart.
            let gap = 2.0 * self.geometry.wheel_radius + WHEEL_CLEARANCE;
            for i in 0..LEG_COUNT {
                for j in i + 1..LEG_COUNT {
                    let d = frames.legs[i].wheel.position - frames.legs[j].wheel.position;
                    if d.norm_squared() < gap * gap {
                        return Err(Invalid::Wheels);
                    }
                }
            }
            let contacts = raised.map_or(ContactSet::ALL, ContactSet::all_but);
            match self
                .geometry
                .stability_holds(&frames, contacts, self.options.beta_min)
            {
                Ok(true) => Ok(()),
                _ => Err(Invalid::Unstable),
            }
        };
        if cheap_first {
            others().and_then(|_| collisions())
        } else {
            collisions().and_then(|_| others())
        }
    }

    /// Complete and check `x` in place; with `feedback`, Alg. 9's retry with the colliding
    /// leg raised to q_U min.
    fn validate(
        &self,
        x: &mut [f64],
        counters: &mut Counters,
        feedback: bool,
    ) -> Result<(), Invalid> {
        counters.collision_checks += 1;
        let body = self.clear_body(x).ok_or(Invalid::Body)?;
        let stance = self.stance_from(x, body, true);
        let thighs = self
            .thighs_on_ground(&stance)
            .map_err(Invalid::Unreachable)?;
        x[8..12].copy_from_slice(&thighs);
        x[RAISED] = -1.0;
        match self.check_configuration(x, &stance, &thighs, None, false) {
            Err(Invalid::Legs(mask)) if feedback && mask.count_ones() == 1 => {
                let leg = mask.trailing_zeros() as usize;
                let mut t = thighs;
                t[leg] = self.geometry.limits.thigh_min;
                counters.collision_checks += 1;
                self.check_configuration(x, &stance, &t, Some(leg), false)?;
                x[8 + leg] = t[leg];
                x[RAISED] = leg as f64;
                Ok(())
            }
            other => other,
        }
    }

    fn raised(&self, x: &[f64]) -> Option<usize> {
        (x[RAISED] >= 0.0).then_some(x[RAISED] as usize)
    }

    /// Lifting (or lowering) leg `leg` in place at grounded state `x`: its thigh between the
    /// ground and q_U min, the other three legs holding beta.
    fn lift_valid(&self, x: &[f64], leg: usize, counters: &mut Counters) -> bool {
        let ground = x[8 + leg];
        let top = self.geometry.limits.thigh_min;
        let steps = (self.reach.thigh * (ground - top).abs() / self.options.motion_resolution)
            .ceil() as usize;
        let mut thighs = [x[8], x[9], x[10], x[11]];
        let stance = self.stance(x);
        (0..=steps).all(|s| {
            thighs[leg] = ground + (top - ground) * s as f64 / steps.max(1) as f64;
            counters.collision_checks += 1;
            self.check_configuration(x, &stance, &thighs, Some(leg), true)
                .is_ok()
        })
    }

    /// Eq. 6.2 (kJ), with M in the yaw term and the thigh term summed over the legs (FACTS
    /// errata).
    #[inline(always)]
    fn work(&self, a: &[f64], b: &[f64]) -> f64 {
        let mut c = W_XY * planar(a, b)
            + W_Z * (b[2] - a[2]).abs()
            + W_YAW * self.space.difference(3, a[3], b[3]).abs();
        for leg in 0..LEG_COUNT {
            c +=
                W_HIP * (b[4 + leg] - a[4 + leg]).abs() + W_THIGH * (b[8 + leg] - a[8 + leg]).abs();
        }
        c
    }

    /// The state as a waypoint.
    pub fn waypoint(&self, x: &[f64]) -> Waypoint {
        Waypoint::from_state(x)
    }

    /// A path's cost split by sub-space (eq. 6.2 term by term, summed as eq. 6.3).
    pub fn cost_by_subspace(&self, path: &[Vec<f64>]) -> SubspaceCost {
        let mut c = SubspaceCost::default();
        for w in path.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            c.translation += W_XY * planar(a, b);
            c.z += W_Z * (b[2] - a[2]).abs();
            c.yaw += W_YAW * self.space.difference(3, a[3], b[3]).abs();
            for leg in 0..LEG_COUNT {
                c.hips[leg] += W_HIP * (b[4 + leg] - a[4 + leg]).abs();
                c.thighs[leg] += W_THIGH * (b[8 + leg] - a[8 + leg]).abs();
            }
        }
        c
    }

    /// Why `x` (8 sampled values) is not valid, or `None` if it is (feedback as configured).
    pub fn explain(&self, x: &[f64]) -> Option<String> {
        let mut s = [0.0; STATE_LEN];
        s[..SAMPLED].copy_from_slice(&x[..SAMPLED]);
        let mut c = Counters::default();
        self.validate(&mut s, &mut c, self.options.feedback_sampling)
            .err()
            .map(|e| e.describe())
    }
}

impl StateValidityChecker for RoverProblem {
    fn complete(&self, x: &mut [f64], counters: &mut Counters) -> bool {
        if !self.space.contains(&x[..SAMPLED]) {
            return false;
        }
        self.validate(x, counters, self.options.feedback_sampling)
            .is_ok()
    }
}

impl MotionValidator for RoverProblem {
    /// A motion is checked at the stated resolution. A leg is raised and lowered in place, as
    /// the rover clambers: from a state with all wheels down to one with leg i up, the wheel first
    /// lifts straight up to q_U min at the first state (on the other three, which must hold
    /// beta), then the rover moves with it raised; lowering mirrors this at the last state.
    fn motion_valid(&self, a: &[f64], b: &[f64], counters: &mut Counters) -> bool {
        let (ra, rb) = (self.raised(a), self.raised(b));
        if let (Some(i), Some(j)) = (ra, rb)
            && i != j
        {
            // One leg at a time: lower one before raising another.
            return false;
        }
        let lifted = ra.or(rb);
        if let (None, Some(leg)) = (ra, rb)
            && !self.lift_valid(a, leg, counters)
        {
            return false;
        }
        // No part moves more than the resolution between two checked states.
        let distance = self.reach.motion_bound(&self.space, a, b);
        let steps = (distance / self.options.motion_resolution).ceil().max(1.0) as usize;
        let mut x = [0.0; STATE_LEN];
        for s in coarse_to_fine(steps) {
            let t = s as f64 / steps as f64;
            self.space
                .interpolate(&a[..SAMPLED], &b[..SAMPLED], t, &mut x[..SAMPLED]);
            counters.collision_checks += 1;
            let Some(body) = self.clear_body(&x) else {
                return false;
            };
            let stance = self.stance_from(&x, body, true);
            let Ok(mut thighs) = self.thighs_on_ground(&stance) else {
                return false;
            };
            if let Some(leg) = lifted {
                thighs[leg] = self.geometry.limits.thigh_min;
            }
            if self
                .check_configuration(&x, &stance, &thighs, lifted, false)
                .is_err()
            {
                return false;
            }
        }
        match (ra, rb) {
            (Some(leg), None) => self.lift_valid(b, leg, counters),
            _ => true,
        }
    }
}

impl Objective for RoverProblem {
    /// Eq. 6.2, the work cost (with the errata of FACTS.md).
    fn cost(&self, a: &[f64], b: &[f64]) -> f64 {
        self.work(a, b)
    }

    fn costs_to(&self, a: &[f64], states: &[f64], _stride: usize, nodes: &[u32], out: &mut [f64]) {
        for (o, &b) in out.iter_mut().zip(nodes) {
            let b = b as usize * STATE_LEN;
            *o = self.work(a, &states[b..b + STATE_LEN]);
        }
    }
}

impl Problem for RoverProblem {
    fn space(&self) -> &StateSpace {
        &self.space
    }

    fn state_len(&self) -> usize {
        STATE_LEN
    }

    fn start(&self) -> &[f64] {
        &self.start
    }

    fn goal(&self) -> &[f64] {
        &self.goal
    }

    fn singe_metric(&self) -> Metric {
        Metric::euclidean(3)
    }

    fn hierarchy(&self) -> Option<Hierarchy<'_>> {
        Some(Hierarchy {
            sub: &self.sub,
            embedding: vec![0, 1, 2],
        })
    }
}
