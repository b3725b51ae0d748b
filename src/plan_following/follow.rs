//! From a plan to the on-board path follower (sec. 3.3.2, 6.4): each planned state becomes a
//! follower waypoint (body x, y, its clearance above the wheels, yaw, the four hips, the raised
//! leg's thigh), and each leg raise or lower becomes what the planner modelled: the wheel lifted
//! straight up to q_U min at the state before the motion, on the tripod left (whose beta the
//! controller checks before it lifts), then the motion; lowering mirrors it at the state after.

use mammoth_control::path_follower::{FollowerConfig, Waypoint as FollowerWaypoint};
use mammoth_kinematics::{BodyPose, ContactSet, LEG_COUNT, LegJoints, RoverGeometry, RoverState};
use mammoth_planner::Waypoint;

/// The body's clearance above its wheels in contact at `w` (m), as the controller's estimator
/// measures it: the negated mean height of the contacts below the body origin.
pub fn clearance(geometry: &RoverGeometry, w: &Waypoint) -> f64 {
    let state = RoverState {
        pose: BodyPose::new(0.0, 0.0, 0.0, 0.0, 0.0, w.yaw),
        legs: std::array::from_fn(|leg| LegJoints::new(w.hips[leg], w.thighs[leg])),
    };
    let contacts = w.raised_leg.map_or(ContactSet::ALL, ContactSet::all_but);
    mammoth_control::estimator::clearance(&geometry.forward_kinematics(&state), contacts)
}

/// One waypoint of the follower, and the plan state it stands for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The follower's waypoint.
    pub waypoint: FollowerWaypoint,
    /// The planned state (its thighs as the step leaves them: a lift has the raised thigh at
    /// q_U min, a set-down at the ground).
    pub planned: Waypoint,
}

/// The follower's path for `plan`: its states in order, with a lift inserted before each motion
/// that starts with a leg raised and a set-down after each that ends with one lowered.
pub fn follower_path(geometry: &RoverGeometry, plan: &[Waypoint]) -> Vec<Step> {
    let q_top = geometry.limits.thigh_min;
    let step = |w: &Waypoint, raised: Option<(usize, f64)>| {
        let mut planned = *w;
        if let Some((leg, q)) = raised {
            planned.thighs[leg] = q;
            planned.raised_leg = Some(leg);
        } else {
            planned.raised_leg = None;
        }
        Step {
            waypoint: FollowerWaypoint {
                position: [w.position[0], w.position[1]],
                height: clearance(geometry, &planned),
                yaw: w.yaw,
                hips: w.hips,
                raised,
            },
            planned,
        }
    };
    let mut out: Vec<Step> = Vec::with_capacity(plan.len() + 4);
    for (i, w) in plan.iter().enumerate() {
        let before = i.checked_sub(1).map(|k| &plan[k]);
        match (before.and_then(|b| b.raised_leg), w.raised_leg) {
            (None, Some(leg)) => {
                // Lift at the state before, then carry the wheel at q_U min.
                if let Some(b) = before {
                    out.push(step(b, Some((leg, q_top))));
                }
                out.push(step(w, Some((leg, q_top))));
            }
            (Some(leg), None) => {
                // Carry to this state, then set the wheel down on the ground the plan solved.
                out.push(step(w, Some((leg, q_top))));
                out.push(step(w, Some((leg, w.thighs[leg]))));
                out.push(step(w, None));
            }
            (_, raised) => out.push(step(w, raised.map(|leg| (leg, q_top)))),
        }
    }
    out
}

/// The follower's rate limits, as [`nominal_times`] needs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateLimits {
    /// m/s.
    pub speed: f64,
    /// rad/s.
    pub yaw_rate: f64,
    /// rad/s.
    pub hip_rate: f64,
    /// Body height (m/s).
    pub height_rate: f64,
    /// A raised thigh (rad/s).
    pub thigh_rate: f64,
}

impl RateLimits {
    /// The follower's and the embedded kinematics' limits; the thigh at the ballscrew's speed
    /// through the triangle at mid-stroke (app. A.5).
    pub fn of(follower: &FollowerConfig, max_height_rate: f64, geometry: &RoverGeometry) -> Self {
        let mid = 0.5 * (geometry.limits.thigh_min + geometry.limits.thigh_max);
        Self {
            speed: follower.max_speed,
            yaw_rate: follower.max_yaw_rate,
            hip_rate: follower.max_hip_rate,
            height_rate: max_height_rate,
            thigh_rate: mammoth_control::BALLSCREW_MAX_SPEED
                / geometry.thigh_triangle.stroke_per_radian(mid),
        }
    }
}

/// When the follower would pass each step moving at its limits, the slowest dimension of each
/// motion setting its pace (the follower's saturation keeps a motion's shape), from 0 s: the
/// plan's own time line, for comparing its accumulated work with a traverse over tau.
pub fn nominal_times(steps: &[Step], limits: &RateLimits) -> Vec<f64> {
    let mut t = 0.0;
    let mut out = Vec::with_capacity(steps.len());
    for (i, s) in steps.iter().enumerate() {
        if i > 0 {
            let (a, b) = (&steps[i - 1], s);
            let (pa, pb) = (&a.waypoint, &b.waypoint);
            let d_xy = (pb.position[0] - pa.position[0]).hypot(pb.position[1] - pa.position[1]);
            let d_yaw = mammoth_planner::wrap_pi(pb.yaw - pa.yaw).abs();
            let d_hip = (0..LEG_COUNT)
                .map(|l| (pb.hips[l] - pa.hips[l]).abs())
                .fold(0.0, f64::max);
            let d_z = (pb.height - pa.height).abs();
            let d_thigh = (0..LEG_COUNT)
                .map(|l| (b.planned.thighs[l] - a.planned.thighs[l]).abs())
                .fold(0.0, f64::max);
            t += (d_xy / limits.speed)
                .max(d_yaw / limits.yaw_rate)
                .max(d_hip / limits.hip_rate)
                .max(d_z / limits.height_rate)
                .max(d_thigh / limits.thigh_rate);
        }
        out.push(t);
    }
    out
}

/// The plan's accumulated work by sub-space at each step (kJ, in the order of
/// [`mammoth_planner::SubspaceCost::NAMES`]).
pub fn accumulated_work(steps: &[Step]) -> Vec<[f64; 11]> {
    super::plan_file::running_work(steps.iter().map(|s| &s.planned))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(x: f64, raised: Option<usize>, thigh: f64) -> Waypoint {
        Waypoint {
            position: [x, 4.0, 0.7],
            yaw: 0.0,
            hips: [0.0; 4],
            thighs: [thigh; 4],
            raised_leg: raised,
        }
    }

    #[test]
    fn a_raise_lifts_first_and_a_lower_sets_down_last() {
        let g = RoverGeometry::mammoth();
        let top = g.limits.thigh_min;
        let mut up = w(1.0, Some(2), 0.3);
        up.thighs[2] = top;
        let plan = [w(0.0, None, 0.3), up, w(2.0, None, 0.3)];
        let path = follower_path(&g, &plan);
        let raised: Vec<_> = path.iter().map(|s| s.waypoint.raised).collect();
        assert_eq!(
            raised,
            vec![
                None,
                Some((2, top)), // the lift, at x = 0
                Some((2, top)), // carried to x = 1
                Some((2, top)), // carried to x = 2
                Some((2, 0.3)), // set down at x = 2
                None,
            ]
        );
        assert_eq!(path[1].waypoint.position, path[0].waypoint.position);
        assert_eq!(path[4].waypoint.position, path[5].waypoint.position);
        // The plan's cost is the steps' cost: inserting the lift and set-down adds none.
        let acc = accumulated_work(&path);
        let total: f64 = acc.last().unwrap().iter().sum();
        let plan_cost = crate::plan_following::plan_file::accumulate(&plan).total();
        assert!((total - plan_cost).abs() < 1e-12, "{total} vs {plan_cost}");
        // Clearance: hips 0 and equal thighs put every contact at the same depth.
        assert!(path[0].waypoint.height > 0.3 && path[0].waypoint.height < 1.0);
    }
}
