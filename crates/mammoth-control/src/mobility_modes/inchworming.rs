//! Inchworming (sec. 4.4.2, Fig. 4.7): with the hips fixed along the direction of travel, the
//! thighs raise the body with the front wheels anchored and lower it with the rear wheels
//! anchored; the free wheels roll along the ground.

use mammoth_kinematics::{LEG_COUNT, LegPoint, RoverGeometry};
use nalgebra::{DMatrix, DVector, Vector3, Vector4, Vector6};

use super::{
    Course, Extent, ModePhase, ModeRates, ModeStatus, TravelDirection, hip_rates_towards, hips_at,
};
use crate::estimator::Estimate;
use crate::teleop::{TeleopConfig, ThighControl};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Eq. 4.35's base hip vector (deg): every leg along the direction of travel.
pub const HIP_BASE: [f64; LEG_COUNT] = [-45.0, 45.0, -45.0, 45.0];
/// q_U at the start of a raise and the end of a lower (sec. 4.4.2), rad.
pub const THIGH_LOW: f64 = 10.0 * DEG;
/// q_U at the end of a raise and the start of a lower, rad.
pub const THIGH_HIGH: f64 = 50.0 * DEG;
/// A thigh counts as at its terminal within this (rad).
pub const THIGH_TOLERANCE: f64 = 0.5 * DEG;
/// Hips count as in place within this (rad).
const HIP_TOLERANCE: f64 = 0.5 * DEG;
/// A body turned this far from the heading its hips were laid out for gets them laid out again
/// (rad).
const RELAY_YAW: f64 = 2.0 * DEG;
/// How far (m of stroke) a thigh's reference may run ahead of its nut: a quarter of a second at
/// the ballscrew's full 11.2 mm/s, about two of the Linear Actuator Manager's 10 Hz reports.
/// The reference slows from half of it on and stops at it, so a loaded screw sets the pace.
pub const REFERENCE_LEAD: f64 = 0.25 * crate::BALLSCREW_MAX_SPEED;

/// The primitive running.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InchwormPhase {
    /// Hips to eq. 4.35 with the body still.
    PostureHips,
    /// Thighs to q_U = 10 deg, every wheel free along the ground.
    PostureThighs,
    /// q_U 10 -> 50 deg, the front wheels anchored.
    Raise,
    /// q_U 50 -> 10 deg, the rear wheels anchored.
    Lower,
}

/// How a wheel is constrained (eqs 4.39, 4.40).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// S_A: the contact may not move at all.
    Fixed,
    /// S_B: the contact may move along the ground but not off it.
    Free,
}

/// Each leg's constraint in a primitive: the wheels at the front of the direction of travel
/// (the roles of legs 1 and 4) are anchored while raising, those at the rear (roles 2 and 3)
/// while lowering; in the posture every wheel is free.
pub fn anchors(direction: &TravelDirection, phase: InchwormPhase) -> [Anchor; LEG_COUNT] {
    let roles = direction.roles();
    std::array::from_fn(|leg| {
        let front = matches!(roles[leg], 0 | 3);
        match phase {
            InchwormPhase::Raise if front => Anchor::Fixed,
            InchwormPhase::Lower if !front => Anchor::Fixed,
            _ => Anchor::Free,
        }
    })
}

/// The body velocity of eq. 4.38, v_B = (-S P_vB)^+ S Q_qU q_U-dot, for thigh rates
/// `thigh_rates` (rad/s) with the body's rotation and the hips held.
pub fn body_velocity(
    geometry: &RoverGeometry,
    estimate: &Estimate,
    anchors: &[Anchor; LEG_COUNT],
    thigh_rates: &[f64; LEG_COUNT],
) -> Vector3<f64> {
    let state = &estimate.state;
    let frames = geometry.forward_kinematics(state);
    let mut rows: Vec<(Vector3<f64>, f64)> = Vec::with_capacity(3 * LEG_COUNT);
    for leg in 0..LEG_COUNT {
        let j = geometry.leg_jacobian(state, &frames, leg, LegPoint::Contact);
        let axes: &[usize] = match anchors[leg] {
            Anchor::Fixed => &[0, 1, 2],
            Anchor::Free => &[2],
        };
        for &a in axes {
            let p_vb = Vector3::new(j[(a, 0)], j[(a, 1)], j[(a, 2)]);
            rows.push((p_vb, j[(a, 7)] * thigh_rates[leg]));
        }
    }
    let minus_s_p = DMatrix::from_fn(rows.len(), 3, |r, c| -rows[r].0[c]);
    let s_q = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    let v = minus_s_p
        .pseudo_inverse(1e-12)
        .expect("the SVD of an 8 x 3 matrix converges")
        * s_q;
    Vector3::new(v[0], v[1], v[2])
}

/// The thigh rates of a primitive towards `goal` (rad): each leg's ballscrew at `stroke_rate`
/// (m/s) through A.20, zero once within half the tolerance or within the linear manager's stop
/// band of it (where a screw sent to the goal stops: driving the wheels on for a thigh that no
/// longer moves would drag the anchored ones).
pub fn thigh_rates(
    geometry: &RoverGeometry,
    estimate: &Estimate,
    goal: f64,
    stroke_rate: f64,
) -> [f64; LEG_COUNT] {
    let t = &geometry.thigh_triangle;
    std::array::from_fn(|leg| {
        let q = estimate.state.legs[leg].thigh;
        let remaining = goal - q;
        let stroke_left = (t.stroke_from_angle(goal) - t.stroke_from_angle(q)).abs();
        if remaining.abs() <= THIGH_TOLERANCE / 2.0 || stroke_left <= crate::THIGH_STOP_BAND {
            return 0.0;
        }
        remaining.signum() * t.angle_rate(q, stroke_rate).abs()
    })
}

/// The thighs' reference in a primitive: the angles the ballscrews are sent to, advanced at the
/// primitive's rate while each nut keeps up. The body velocity (eq. 4.38) and the wheels follow
/// the reference's rates, so a screw that a load slows slows the whole manoeuvre with it, and
/// the free wheels roll only as far as the thighs actually move them (a reference running at the
/// unloaded rate, 15 % ahead of loaded screws, drove the anchored wheels forward 1-4 cm a
/// primitive in the twin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThighReference {
    /// Each thigh's reference q_U (rad).
    pub angles: [f64; LEG_COUNT],
    /// The estimate's time it was advanced to (s).
    pub time: f64,
}

impl ThighReference {
    /// A reference at the measured thighs.
    pub fn at(estimate: &Estimate) -> Self {
        Self {
            angles: std::array::from_fn(|l| estimate.state.legs[l].thigh),
            time: estimate.time,
        }
    }

    /// Advance towards `goal` (rad) at `rates` (rad/s, from [`thigh_rates`]) to the estimate's
    /// time, every leg at one pace set by the nut that lags most: full while its stroke lag is
    /// under half of [`REFERENCE_LEAD`], down to a stop at all of it, so the legs stay in step
    /// and the body's velocity keeps its direction. Returns the rates the reference moved at.
    pub fn advance(
        &mut self,
        geometry: &RoverGeometry,
        estimate: &Estimate,
        goal: f64,
        rates: &[f64; LEG_COUNT],
    ) -> [f64; LEG_COUNT] {
        let t = &geometry.thigh_triangle;
        let dt = (estimate.time - self.time).max(0.0);
        self.time = estimate.time;
        let lag = (0..LEG_COUNT)
            .filter(|&leg| rates[leg] != 0.0)
            .map(|leg| {
                rates[leg].signum()
                    * (t.stroke_from_angle(self.angles[leg])
                        - t.stroke_from_angle(estimate.state.legs[leg].thigh))
            })
            .fold(0.0, f64::max);
        let pace = (2.0 * (1.0 - lag / REFERENCE_LEAD)).clamp(0.0, 1.0);
        std::array::from_fn(|leg| {
            let rate = rates[leg] * pace;
            let next = self.angles[leg] + rate * dt;
            // Not past the terminal.
            self.angles[leg] = if (goal - next) * rate.signum() < 0.0 {
                goal
            } else {
                next
            };
            rate
        })
    }
}

/// The inchworming task.
#[derive(Clone, Debug, PartialEq)]
pub struct Inchworming {
    /// The direction of travel psi in I (rad).
    pub psi: f64,
    /// The ballscrews' rate (m/s): q_Th,max of sec. 4.4.2 by default.
    pub stroke_rate: f64,
    course: Course,
    direction: Option<TravelDirection>,
    phase: InchwormPhase,
    reference: Option<ThighReference>,
}

impl Inchworming {
    /// Inchworm along `psi` (rad) with the ballscrews at `stroke_rate` (m/s) for `extent`.
    pub fn new(psi: f64, stroke_rate: f64, extent: Extent) -> Self {
        Self {
            psi,
            stroke_rate,
            course: Course::new(extent),
            direction: None,
            phase: InchwormPhase::PostureHips,
            reference: None,
        }
    }

    /// The primitive running.
    pub fn phase(&self) -> InchwormPhase {
        self.phase
    }

    /// Its state.
    pub fn status(&self) -> ModeStatus {
        ModeStatus {
            phase: match self.phase {
                InchwormPhase::PostureHips | InchwormPhase::PostureThighs => ModePhase::Posture,
                InchwormPhase::Raise => ModePhase::Raise,
                InchwormPhase::Lower => ModePhase::Lower,
            },
            cycles: self.course.cycles(),
            cycling: self.course.begun(),
            direction: self.direction,
            anchored: match self.direction {
                Some(d) => anchors(&d, self.phase).map(|a| a == Anchor::Fixed),
                None => [false; LEG_COUNT],
            },
        }
    }

    /// The hips of eq. 4.35 for `direction` (rad).
    pub fn hips(direction: &TravelDirection) -> [f64; LEG_COUNT] {
        direction.hips(HIP_BASE.map(|d| d * DEG))
    }

    /// One cycle: the rates, or `None` when gone as far as asked.
    pub fn step(
        &mut self,
        geometry: &RoverGeometry,
        estimate: &Estimate,
        config: &TeleopConfig,
    ) -> Option<ModeRates> {
        let lead = config.lead;
        let state = &estimate.state;
        let psi = self.psi;
        let direction = *self
            .direction
            .get_or_insert_with(|| TravelDirection::new(psi, state.pose.yaw));
        let hips = Self::hips(&direction);
        if self.course.over(estimate, &direction) {
            return None;
        }
        let phase_before = self.phase;
        let thighs_at = |goal: f64| {
            state
                .legs
                .iter()
                .all(|l| (l.thigh - goal).abs() <= THIGH_TOLERANCE)
        };
        match self.phase {
            InchwormPhase::PostureHips if hips_at(estimate, &hips, HIP_TOLERANCE) => {
                self.phase = InchwormPhase::PostureThighs;
            }
            InchwormPhase::PostureThighs if thighs_at(THIGH_LOW) => {
                self.course.begin(estimate);
                self.phase = InchwormPhase::Raise;
            }
            InchwormPhase::Raise if thighs_at(THIGH_HIGH) => self.phase = InchwormPhase::Lower,
            InchwormPhase::Lower if thighs_at(THIGH_LOW) => {
                if self.course.complete_cycle() {
                    return None;
                }
                // Slipping wheels turn the body, and its legs with it; once it has turned
                // RELAY_YAW the hips are laid along psi again before the next raise.
                if crate::estimator::wrap(state.pose.yaw - direction.body_yaw).abs() > RELAY_YAW {
                    self.direction = Some(TravelDirection::new(psi, state.pose.yaw));
                    self.phase = InchwormPhase::PostureHips;
                } else {
                    self.phase = InchwormPhase::Raise;
                }
            }
            _ => {}
        }
        if phase_before != self.phase {
            self.reference = None;
        }
        let (thighs, body, targets) = match self.phase {
            InchwormPhase::PostureHips => ([0.0; LEG_COUNT], Vector3::zeros(), None),
            phase => {
                let goal = match phase {
                    InchwormPhase::Raise => THIGH_HIGH,
                    _ => THIGH_LOW,
                };
                let nominal = thigh_rates(geometry, estimate, goal, self.stroke_rate);
                let anchors = anchors(&direction, phase);
                match config.thigh_control {
                    ThighControl::Synchronised => {
                        let reference = self
                            .reference
                            .get_or_insert_with(|| ThighReference::at(estimate));
                        let thighs = reference.advance(geometry, estimate, goal, &nominal);
                        let v = body_velocity(geometry, estimate, &anchors, &thighs);
                        (
                            thighs,
                            v,
                            Some((reference.angles, crate::BALLSCREW_MAX_SPEED)),
                        )
                    }
                    // As on the rover: each screw to the terminal at its own pace, nothing to
                    // keep the four in step. The body and wheels move for the thighs' measured
                    // rates (the linear manager's broadcasts, filtered), each kept between zero
                    // and the rate asked for, so the wheels roll as far as the thighs move them.
                    ThighControl::ConstantSpeed | ThighControl::PwmLimited => {
                        let measured: [f64; LEG_COUNT] = std::array::from_fn(|leg| {
                            let asked = nominal[leg];
                            let rate = estimate.leg_rates[leg][1];
                            asked.signum() * (rate * asked.signum()).clamp(0.0, asked.abs())
                        });
                        let v = body_velocity(geometry, estimate, &anchors, &measured);
                        let speed = config.thigh_control.speed(self.stroke_rate);
                        (measured, v, Some(([goal; LEG_COUNT], speed)))
                    }
                }
            }
        };
        // In the primitives the hips are fixed (eq. 4.37): held at eq. 4.35 by their servos,
        // at zero rate in the kinematics.
        let (hip_rates, hip_goals) = match self.phase {
            InchwormPhase::Raise | InchwormPhase::Lower => ([0.0; LEG_COUNT], Some(hips)),
            _ => (
                hip_rates_towards(estimate, &hips, super::rowing::HIP_RATE_MAX, lead),
                None,
            ),
        };
        Some(ModeRates {
            body: Vector6::new(body.x, body.y, body.z, 0.0, 0.0, 0.0),
            legs: std::array::from_fn(|l| Vector4::new(hip_rates[l], thighs[l], 0.0, 0.0)),
            thigh_targets: targets,
            hip_goals,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mobility_modes::standing_estimate;
    use mammoth_kinematics::point_velocity;

    #[test]
    fn hips_and_anchors_in_each_quadrant() {
        // psi 0: every leg along x; legs 1 and 4 in front.
        let d = TravelDirection::new(0.0, 0.0);
        let hips = Inchworming::hips(&d).map(|h| (h / DEG).round());
        assert_eq!(hips, [-45.0, 45.0, -45.0, 45.0]);
        use Anchor::{Fixed, Free};
        assert_eq!(
            anchors(&d, InchwormPhase::Raise),
            [Fixed, Free, Free, Fixed]
        );
        assert_eq!(
            anchors(&d, InchwormPhase::Lower),
            [Free, Fixed, Fixed, Free]
        );
        // psi 90: legs 1 and 2 (the left side) in front.
        let d = TravelDirection::new(90.0 * DEG, 0.0);
        assert_eq!(
            anchors(&d, InchwormPhase::Raise),
            [Fixed, Fixed, Free, Free]
        );
        // psi 180: legs 2 and 3 in front.
        let d = TravelDirection::new(180.0 * DEG, 0.0);
        assert_eq!(
            anchors(&d, InchwormPhase::Raise),
            [Free, Fixed, Fixed, Free]
        );
        // psi -90: legs 3 and 4 in front.
        let d = TravelDirection::new(-90.0 * DEG, 0.0);
        assert_eq!(
            anchors(&d, InchwormPhase::Raise),
            [Free, Free, Fixed, Fixed]
        );
        assert_eq!(anchors(&d, InchwormPhase::PostureThighs), [Free; 4]);
    }

    /// In both primitives the anchored contacts stand still, the free ones stay on the ground,
    /// and the body moves along psi, in every quadrant.
    #[test]
    fn anchored_wheels_stand_still_and_free_wheels_stay_on_the_ground() {
        let g = RoverGeometry::default();
        for psi_deg in [0.0, 30.0, 90.0, 180.0, -45.0, -90.0, -150.0] {
            let d = TravelDirection::new(psi_deg * DEG, 0.0);
            for (phase, thigh) in [(InchwormPhase::Raise, 20.0), (InchwormPhase::Lower, 35.0)] {
                let e = standing_estimate(Inchworming::hips(&d), thigh * DEG);
                let goal = if phase == InchwormPhase::Raise {
                    THIGH_HIGH
                } else {
                    THIGH_LOW
                };
                let rates = thigh_rates(&g, &e, goal, 0.0112);
                let a = anchors(&d, phase);
                let v = body_velocity(&g, &e, &a, &rates);
                let along = v.x * d.axis().x + v.y * d.axis().y;
                assert!(along > 0.01, "psi {psi_deg} {phase:?}: {along}");
                let body = Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0);
                let frames = g.forward_kinematics(&e.state);
                for leg in 0..LEG_COUNT {
                    let j = g.leg_jacobian(&e.state, &frames, leg, LegPoint::Contact);
                    let c = point_velocity(&j, &body, &Vector4::new(0.0, rates[leg], 0.0, 0.0));
                    assert!(c.z.abs() < 1e-9, "psi {psi_deg} leg {leg} z {}", c.z);
                    if a[leg] == Anchor::Fixed {
                        assert!(c.x.hypot(c.y) < 1e-9, "psi {psi_deg} leg {leg} anchored");
                    }
                }
                // The thighs run at the ballscrew's rate (A.20).
                let stroke = g.thigh_triangle.stroke_rate(thigh * DEG, rates[0]).abs();
                assert!((stroke - 0.0112).abs() < 1e-12);
            }
        }
    }

    /// The reference runs at the primitive's rate while the nuts keep up, slows all legs alike
    /// once the furthest-behind nut lags half of REFERENCE_LEAD, stops at all of it, and never
    /// passes the terminal.
    #[test]
    fn the_thigh_reference_is_paced_by_the_nut_that_lags_most() {
        let g = RoverGeometry::default();
        let t = &g.thigh_triangle;
        let d = TravelDirection::new(0.0, 0.0);
        let mut e = standing_estimate(Inchworming::hips(&d), 20.0 * DEG);
        let rates = thigh_rates(&g, &e, THIGH_HIGH, 0.0112);
        let mut r = ThighReference::at(&e);
        // The nuts keep up: full rate, 0.1 s of it.
        e.time += 0.1;
        assert_eq!(r.advance(&g, &e, THIGH_HIGH, &rates), rates);
        for leg in 0..LEG_COUNT {
            let stroke = t.stroke_from_angle(r.angles[leg]) - t.stroke_from_angle(20.0 * DEG);
            assert!((stroke - 0.00112).abs() < 2e-5, "{stroke}");
        }
        // One nut three quarters of the lead behind: every leg at half the rate.
        let behind = |e: &Estimate, lag: f64| {
            let mut reference = ThighReference::at(e);
            reference.angles[2] = t
                .angle_from_stroke(t.stroke_from_angle(20.0 * DEG) + lag)
                .unwrap();
            reference
        };
        let mut r = behind(&e, 0.75 * REFERENCE_LEAD);
        e.time += 0.1;
        let paced = r.advance(&g, &e, THIGH_HIGH, &rates);
        for leg in 0..LEG_COUNT {
            assert!((paced[leg] - 0.5 * rates[leg]).abs() < 1e-9 * rates[leg].abs());
        }
        // A whole lead behind: the reference waits.
        let mut r = behind(&e, REFERENCE_LEAD);
        e.time += 0.1;
        let before = r.angles;
        assert_eq!(r.advance(&g, &e, THIGH_HIGH, &rates), [0.0; LEG_COUNT]);
        assert_eq!(r.angles, before);
        // A second from the terminal at full rate: it stops on it.
        let mut r = ThighReference::at(&e);
        r.angles = [THIGH_HIGH - 0.001; LEG_COUNT];
        let mut near = e;
        for leg in near.state.legs.iter_mut() {
            leg.thigh = THIGH_HIGH - 0.001;
        }
        near.time += 1.0;
        r.advance(&g, &near, THIGH_HIGH, &rates);
        assert_eq!(r.angles, [THIGH_HIGH; LEG_COUNT]);
    }

    /// In the primitives the hips are held at eq. 4.35 by goals, at zero rate in the
    /// kinematics. Synchronised, the thighs are sent to the reference, which starts at the
    /// measured thighs, with the PWM limit open; at constant speed, as on the rover, to the
    /// terminal at 11 mm/s.
    #[test]
    fn primitives_hold_the_hips_by_goals_and_send_the_thighs_as_their_control_says() {
        let g = RoverGeometry::default();
        let d = TravelDirection::new(0.0, 0.0);
        let hips = Inchworming::hips(&d);
        let synchronised = TeleopConfig {
            thigh_control: ThighControl::Synchronised,
            ..TeleopConfig::default()
        };
        let rover = TeleopConfig::default();
        for config in [synchronised, rover] {
            let mut e = standing_estimate(hips, THIGH_LOW);
            let mut mode = Inchworming::new(0.0, 0.0112, Extent::Cycles(3));
            // Posture (hips and thighs in place), then the raise begins.
            let mut rates = mode.step(&g, &e, &config).unwrap();
            while mode.phase() != InchwormPhase::Raise {
                e.time += 0.02;
                rates = mode.step(&g, &e, &config).unwrap();
            }
            assert_eq!(rates.hip_goals, Some(hips));
            assert!(rates.legs.iter().all(|l| l[0] == 0.0));
            let (targets, speed) = rates.thigh_targets.expect("the raise sends the thighs");
            if config.thigh_control == ThighControl::Synchronised {
                assert!(rates.body.x > 0.0, "{}", rates.body);
            } else {
                // The body moves for the thighs' measured rates: none yet, then some.
                assert_eq!(rates.body.x, 0.0, "{}", rates.body);
                for r in e.leg_rates.iter_mut() {
                    r[1] = 0.1;
                }
            }
            e.time += 0.1;
            let next = mode.step(&g, &e, &config).unwrap();
            assert!(next.body.x > 0.0, "{}", next.body);
            let (moved, _) = next.thigh_targets.unwrap();
            match config.thigh_control {
                ThighControl::Synchronised => {
                    assert!(targets.iter().all(|&q| (q - THIGH_LOW).abs() < 1e-3));
                    assert_eq!(speed, crate::BALLSCREW_MAX_SPEED);
                    // The reference moves on from there with time.
                    assert!(moved.iter().all(|&q| q > THIGH_LOW), "{moved:?}");
                }
                _ => {
                    assert_eq!(targets, [THIGH_HIGH; LEG_COUNT]);
                    assert_eq!(speed, crate::teleop::CONSTANT_THIGH_SPEED);
                    assert_eq!(moved, targets);
                }
            }
        }
    }
}
