//! The path follower of sec. 3.3.2: waypoints in the rover's 11-DOF configuration space (body
//! position, height, attitude, four hips and the thigh of a raised leg). A waypoint is reached
//! when the sum of the norms of the sub-space differences is below epsilon; a PID on each
//! dimension's difference gives its rate, and when a rate exceeds its limit it is set to the
//! limit and the others are scaled by the same factor, so the motion keeps its shape.

use mammoth_kinematics::LEG_COUNT;

use crate::estimator::{Estimate, wrap};
use crate::teleop::{HeightMode, HipGoal, TeleopInput};

/// How many waypoints ahead the follower looks for the nearest one, to register progress.
const PROGRESS_WINDOW: usize = 8;

/// A configuration to pass through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Body position x, y in the inertial frame (m).
    pub position: [f64; 2],
    /// Body clearance above its wheel contacts (m).
    pub height: f64,
    /// Yaw (rad).
    pub yaw: f64,
    /// Hip angles (rad).
    pub hips: [f64; LEG_COUNT],
    /// A lifted leg and its thigh angle (rad).
    pub raised: Option<(usize, f64)>,
}

/// PID gains of one sub-space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid {
    /// Proportional gain (1/s).
    pub kp: f64,
    /// Integral gain (1/s^2).
    pub ki: f64,
    /// Derivative gain (-).
    pub kd: f64,
}

/// Tuning of the follower.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowerConfig {
    /// The tolerance epsilon on the summed sub-space differences (m and rad added).
    pub epsilon: f64,
    /// Gains on translation.
    pub translation: Pid,
    /// Gains on yaw.
    pub yaw: Pid,
    /// Gains on the hips.
    pub hips: Pid,
    /// Largest translation speed (m/s).
    pub max_speed: f64,
    /// Largest yaw rate (rad/s).
    pub max_yaw_rate: f64,
    /// Largest hip rate (rad/s).
    pub max_hip_rate: f64,
    /// Whether the hips are followed (false when a program drives them).
    pub follow_hips: bool,
    /// Whether the height is followed (false when a program drives it).
    pub follow_height: bool,
    /// Pure pursuit: the rates aim at the first waypoint at least this far ahead in the summed
    /// difference (m and rad), so that the heading does not swing as each waypoint is passed.
    pub lookahead: f64,
    /// A gate (a leg lifted or set down, see `is_gate`) is passed only with its raised thigh
    /// this near its goal as well (rad): 0.015 rad is 1 cm at the wheel, the twin's own test
    /// of a wheel on the ground, where epsilon alone would leave a wheel set down 3.5 cm up.
    pub gate_tolerance: f64,
}

impl Default for FollowerConfig {
    fn default() -> Self {
        let p = |kp| Pid {
            kp,
            ki: 0.0,
            kd: 0.0,
        };
        Self {
            epsilon: 0.05,
            translation: p(1.0),
            yaw: p(1.0),
            hips: p(1.0),
            max_speed: 0.03,
            max_yaw_rate: 0.05,
            max_hip_rate: 6f64.to_radians(),
            follow_hips: true,
            follow_height: true,
            lookahead: 0.15,
            gate_tolerance: 0.015,
        }
    }
}

/// The follower's progress.
#[derive(Clone, Debug, PartialEq)]
pub struct PathFollower {
    /// The path.
    pub waypoints: Vec<Waypoint>,
    /// Its tuning.
    pub config: FollowerConfig,
    next: usize,
    /// The waypoint the rates aim at; it only moves forwards (see `step`).
    aim: usize,
    integral: [f64; 3 + LEG_COUNT],
    previous: Option<[f64; 3 + LEG_COUNT]>,
}

impl PathFollower {
    /// Follow `waypoints` from the first.
    pub fn new(waypoints: Vec<Waypoint>, config: FollowerConfig) -> Self {
        Self {
            waypoints,
            config,
            next: 0,
            aim: 0,
            integral: [0.0; 3 + LEG_COUNT],
            previous: None,
        }
    }

    /// The index of the waypoint being driven to (equal to the count when done).
    pub fn next_index(&self) -> usize {
        self.next
    }

    /// The waypoint the rates aim at (pure pursuit, see [`FollowerConfig::lookahead`]).
    pub fn aim_index(&self) -> usize {
        self.aim.max(self.next)
    }

    /// Whether the last waypoint has been reached.
    pub fn done(&self) -> bool {
        self.next >= self.waypoints.len()
    }

    /// The summed sub-space difference between the estimate and waypoint `w`.
    pub fn difference(&self, estimate: &Estimate, w: &Waypoint) -> f64 {
        let p = &estimate.state.pose;
        let translation = (w.position[0] - p.position.x).hypot(w.position[1] - p.position.y);
        let height = if self.config.follow_height {
            (w.height - estimate.clearance).abs()
        } else {
            0.0
        };
        let yaw = wrap(w.yaw - p.yaw).abs();
        let hips = if self.config.follow_hips {
            (0..LEG_COUNT)
                .map(|i| (w.hips[i] - estimate.state.legs[i].hip).powi(2))
                .sum::<f64>()
                .sqrt()
        } else {
            0.0
        };
        let raised = w
            .raised
            .map_or(0.0, |(leg, q)| (q - estimate.state.legs[leg].thigh).abs());
        translation + height + yaw + hips + raised
    }

    /// Whether waypoint `k` lifts, carries differently or sets down a leg: its raised leg or
    /// thigh goal differs from the waypoint before. Such a waypoint is reached (within epsilon)
    /// before the path goes on, and the follower neither skips nor aims past it: the wheel is
    /// lifted clear where the plan lifts it before the body moves on, and set down where the
    /// plan sets it down before all four wheels are counted on the ground.
    fn is_gate(&self, k: usize) -> bool {
        k > 0
            && k < self.waypoints.len()
            && self.waypoints[k].raised != self.waypoints[k - 1].raised
    }

    /// The end (exclusive) of the waypoints the follower may skip to or aim at from the next
    /// one: the next alone when it is a gate, otherwise up to the first gate after it.
    fn reachable_end(&self) -> usize {
        if self.is_gate(self.next) {
            return self.next + 1;
        }
        (self.next + 1..self.waypoints.len())
            .find(|&k| self.is_gate(k))
            .unwrap_or(self.waypoints.len())
    }

    /// One control cycle of `dt` (s): the teleoperation request, or `None` when done.
    pub fn step(&mut self, estimate: &Estimate, dt: f64) -> Option<TeleopInput> {
        // Progress: skip waypoints already passed, i.e. move on to the nearest of the next few
        // (up to the next gate, see `is_gate`).
        let end = self.reachable_end();
        let window = (self.next..end.min(self.next + PROGRESS_WINDOW)).min_by(|&a, &b| {
            let da = self.difference(estimate, &self.waypoints[a]);
            let db = self.difference(estimate, &self.waypoints[b]);
            da.total_cmp(&db)
        });
        if let Some(nearest) = window
            && nearest > self.next
        {
            self.next = nearest;
            self.integral = [0.0; 3 + LEG_COUNT];
            self.previous = None;
        }
        while let Some(w) = self.waypoints.get(self.next) {
            let thigh_there = !self.is_gate(self.next)
                || w.raised.is_none_or(|(leg, q)| {
                    (q - estimate.state.legs[leg].thigh).abs() < self.config.gate_tolerance
                });
            if thigh_there && self.difference(estimate, w) < self.config.epsilon {
                self.next += 1;
                self.integral = [0.0; 3 + LEG_COUNT];
                self.previous = None;
            } else {
                break;
            }
        }
        self.waypoints.get(self.next)?;
        // The aim never moves back: a waypoint the rover came within the lookahead of but not
        // within epsilon (its yaw already turning to the next, say) would otherwise pull the aim
        // back each time the rover left it, and the rover would hover between the two. Such a
        // waypoint counts as passed once the one after it is nearer (the progress window above).
        let end = self.reachable_end();
        let aim = (self.aim.max(self.next)..end)
            .find(|&k| self.difference(estimate, &self.waypoints[k]) >= self.config.lookahead)
            .unwrap_or(end - 1);
        self.aim = aim;
        let w = self.waypoints[aim];
        let p = &estimate.state.pose;
        let mut error = [0.0; 3 + LEG_COUNT];
        error[0] = w.position[0] - p.position.x;
        error[1] = w.position[1] - p.position.y;
        error[2] = wrap(w.yaw - p.yaw);
        for i in 0..LEG_COUNT {
            error[3 + i] = w.hips[i] - estimate.state.legs[i].hip;
        }
        let c = &self.config;
        let gains = |k: usize| match k {
            0 | 1 => c.translation,
            2 => c.yaw,
            _ => c.hips,
        };
        let mut rate = [0.0; 3 + LEG_COUNT];
        for k in 0..rate.len() {
            self.integral[k] += error[k] * dt;
            let derivative = self
                .previous
                .map_or(0.0, |prev| (error[k] - prev[k]) / dt.max(1e-9));
            let g = gains(k);
            rate[k] = g.kp * error[k] + g.ki * self.integral[k] + g.kd * derivative;
        }
        self.previous = Some(error);
        if !c.follow_hips {
            rate[3..].fill(0.0);
        }
        // Saturate the worst offender, scale the rest by the same factor.
        let speed = rate[0].hypot(rate[1]);
        let mut ratio = (speed / c.max_speed).max(rate[2].abs() / c.max_yaw_rate);
        for r in &rate[3..] {
            ratio = ratio.max(r.abs() / c.max_hip_rate);
        }
        if ratio > 1.0 {
            for r in rate.iter_mut() {
                *r /= ratio;
            }
        }
        let hips = std::array::from_fn(|i| HipGoal {
            position: w.hips[i],
            max_rate: rate[3 + i].abs(),
        });
        Some(TeleopInput {
            velocity: [rate[0], rate[1]],
            yaw_rate: rate[2],
            hips,
            height: HeightMode::Hold(w.height),
            raised: w.raised,
        })
    }
}
