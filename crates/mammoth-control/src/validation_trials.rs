//! The five kinematic-validation trials of sec. 5.1 as manoeuvres: one path through four targets
//! and the joint program of each trial (sec. 5.1.1).
//!
//! The path (Fig. 5.1), with `d` the side of the square and T1 the start:
//! 1. T1 -> T2 straight ahead (+x), yaw 0;
//! 2. T2 -> T3 sideways (-y), yaw 0;
//! 3. T3 -> T1 turning about an instantaneous centre at T4 (T4 = T1 - d y), a quarter circle
//!    anticlockwise, the body turning with it to yaw 90 deg;
//! 4. at T1, a spot turn anticlockwise on to yaw 360 deg (= 0).
//!
//! The heading profile of sec. 5.1.2 follows: 0 on legs 1-2, rising linearly with the arc to
//! 90 deg on leg 3, then on to 360 deg in the spot turn. All at 0.03 m/s (the spot turn with the
//! wheels at 0.03 m/s).

use mammoth_kinematics::{LEG_COUNT, RoverGeometry};

use crate::controller::{Overlay, Wave};
use crate::path_follower::{FollowerConfig, Waypoint};

/// Driving speed of the trials (m/s).
pub const TRIAL_SPEED: f64 = 0.03;

/// A trial's targets: T1..T4 (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Targets {
    /// T1, the start and end.
    pub t1: [f64; 2],
    /// T2, d ahead of T1.
    pub t2: [f64; 2],
    /// T3, d to the right of T2.
    pub t3: [f64; 2],
    /// T4, the centre of the turn, d to the right of T1.
    pub t4: [f64; 2],
}

impl Targets {
    /// The square of side `d` from `t1`.
    pub fn square(t1: [f64; 2], d: f64) -> Self {
        Self {
            t1,
            t2: [t1[0] + d, t1[1]],
            t3: [t1[0] + d, t1[1] - d],
            t4: [t1[0], t1[1] - d],
        }
    }
}

/// One trial.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// 1..=5.
    pub number: u8,
    /// Its targets.
    pub targets: Targets,
    /// Hip angles at the start (rad).
    pub hips: [f64; LEG_COUNT],
    /// Thigh angles at the start (rad).
    pub thighs: [f64; LEG_COUNT],
    /// The raised leg, if any (trial 5: leg 4).
    pub raised: Option<usize>,
    /// The path.
    pub waypoints: Vec<Waypoint>,
    /// The joint programs.
    pub overlay: Overlay,
    /// The follower's tuning for it.
    pub follower: FollowerConfig,
}

/// The segment of the path a waypoint belongs to, and the heading it should have.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// T1 -> T2.
    Straight,
    /// T2 -> T3.
    Sideways,
    /// T3 -> T1 about T4.
    Arc,
    /// At T1.
    SpotTurn,
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Trial `number` (1..=5) on targets `targets`, starting its programs at time `start` (s).
pub fn trial(number: u8, targets: Targets, start: f64, geometry: &RoverGeometry) -> Option<Trial> {
    let g = geometry;
    let height = |q_u: f64| g.standing_height(deg(q_u));
    // Trials 3 and 4: the body down and up between the thighs at -19 deg (10 mm) and 45 deg
    // (95 mm), from the top, the body moving at 10 mm/s.
    let body_wave = Wave {
        low: height(-19.0),
        high: height(45.0),
        rate: 0.01,
        from: height(45.0),
        start,
    };
    let (hips, thighs, raised, overlay): ([f64; 4], [f64; 4], Option<usize>, Overlay) = match number
    {
        1 => ([0.0; 4], [deg(30.0); 4], None, Overlay::default()),
        2 => {
            let wave = Wave {
                low: deg(-130.0),
                high: deg(130.0),
                rate: deg(2.0),
                from: 0.0,
                start,
            };
            (
                [0.0; 4],
                [deg(22.0); 4],
                None,
                Overlay {
                    hips: Some([wave; 4]),
                    height: None,
                },
            )
        }
        3 => (
            [0.0; 4],
            [deg(45.0); 4],
            None,
            Overlay {
                hips: None,
                height: Some(body_wave),
            },
        ),
        4 => {
            let hips = Wave {
                low: deg(-90.0),
                high: deg(130.0),
                rate: deg(2.0),
                from: 0.0,
                start,
            };
            (
                [0.0; 4],
                [deg(45.0); 4],
                None,
                Overlay {
                    hips: Some([hips; 4]),
                    height: Some(body_wave),
                },
            )
        }
        5 => {
            // Leg 4 raised to its lowest thigh angle (the thesis's -25 deg is past the -24 deg
            // stop), the others at 22 deg, the hips in the tripod of sec. 5.1.1.
            let mut thighs = [deg(22.0); 4];
            thighs[3] = g.limits.thigh_min;
            (
                [deg(-90.0), 0.0, deg(90.0), 0.0],
                thighs,
                Some(3),
                Overlay::default(),
            )
        }
        _ => return None,
    };
    let clearance = height(if number == 3 || number == 4 {
        45.0
    } else {
        thighs[0].to_degrees()
    });
    let waypoints = path(
        &targets,
        clearance,
        hips,
        raised.map(|leg| (leg, thighs[leg])),
    );
    let follower = FollowerConfig {
        max_speed: TRIAL_SPEED,
        // The spot turn with the wheels at the trial speed (contacts about 0.87 m out at hips 0;
        // the tripod of trial 5 and packed hips bring them nearer, which only slows it).
        max_yaw_rate: TRIAL_SPEED / 0.87,
        follow_hips: overlay.hips.is_none(),
        follow_height: overlay.height.is_none(),
        ..FollowerConfig::default()
    };
    Some(Trial {
        number,
        targets,
        hips,
        thighs,
        raised,
        waypoints,
        overlay,
        follower,
    })
}

/// The waypoints of the path, 5 cm or 5 deg apart.
pub fn path(
    t: &Targets,
    height: f64,
    hips: [f64; LEG_COUNT],
    raised: Option<(usize, f64)>,
) -> Vec<Waypoint> {
    let at = |x: f64, y: f64, yaw: f64| Waypoint {
        position: [x, y],
        height,
        yaw,
        hips,
        raised,
    };
    let mut out = Vec::new();
    let line = |out: &mut Vec<Waypoint>, a: [f64; 2], b: [f64; 2]| {
        let n = (((b[0] - a[0]).hypot(b[1] - a[1])) / 0.05).ceil().max(1.0) as usize;
        for k in 1..=n {
            let s = k as f64 / n as f64;
            out.push(at(a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), 0.0));
        }
    };
    line(&mut out, t.t1, t.t2);
    line(&mut out, t.t2, t.t3);
    // The arc from T3 (angle 0 about T4) to T1 (angle 90 deg), the body's yaw turning with it.
    let r = (t.t3[0] - t.t4[0]).hypot(t.t3[1] - t.t4[1]);
    let n = ((r * std::f64::consts::FRAC_PI_2) / 0.05).ceil() as usize;
    for k in 1..=n {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
        out.push(at(t.t4[0] + r * a.cos(), t.t4[1] + r * a.sin(), a));
    }
    // The spot turn from 90 deg to 360 deg (the follower wraps yaw, so every waypoint is a
    // small step anticlockwise).
    let steps = 54;
    for k in 1..=steps {
        let yaw = deg(90.0) + deg(270.0) * k as f64 / steps as f64;
        out.push(at(t.t1[0], t.t1[1], yaw));
    }
    out
}

/// The segment the rover at `position` with heading `yaw` is on, given how far along the path
/// the follower is (`waypoint` of `total`), and the heading sec. 5.1.2 expects there.
pub fn expected_heading(t: &Targets, position: [f64; 2], segment: Segment) -> Option<f64> {
    match segment {
        Segment::Straight | Segment::Sideways => Some(0.0),
        Segment::Arc => Some((position[1] - t.t4[1]).atan2(position[0] - t.t4[0])),
        Segment::SpotTurn => None,
    }
}

/// The segment of waypoint `index` of a path made by [`path`] on `t`.
pub fn segment_of(t: &Targets, index: usize) -> Segment {
    let d = (t.t2[0] - t.t1[0]).hypot(t.t2[1] - t.t1[1]);
    let n_line = (d / 0.05).ceil().max(1.0) as usize;
    let n_arc = ((d * std::f64::consts::FRAC_PI_2) / 0.05).ceil() as usize;
    if index < n_line {
        Segment::Straight
    } else if index < 2 * n_line {
        Segment::Sideways
    } else if index < 2 * n_line + n_arc {
        Segment::Arc
    } else {
        Segment::SpotTurn
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_visits_the_targets_and_ends_at_t1_yaw_zero() {
        let t = Targets::square([4.0, 4.0], 1.0);
        let tr = trial(1, t, 0.0, &RoverGeometry::mammoth()).unwrap();
        let w = &tr.waypoints;
        let near = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]) < 1e-9;
        assert!(w.iter().any(|w| near(w.position, t.t2)));
        assert!(w.iter().any(|w| near(w.position, t.t3)));
        let last = w.last().unwrap();
        assert!(near(last.position, t.t1));
        assert!((last.yaw - std::f64::consts::TAU).abs() < 1e-9);
        assert_eq!(segment_of(&t, 0), Segment::Straight);
        assert_eq!(segment_of(&t, 25), Segment::Sideways);
        assert_eq!(segment_of(&t, 45), Segment::Arc);
        assert_eq!(segment_of(&t, w.len() - 1), Segment::SpotTurn);
        assert!(trial(6, t, 0.0, &RoverGeometry::mammoth()).is_none());
    }
}
