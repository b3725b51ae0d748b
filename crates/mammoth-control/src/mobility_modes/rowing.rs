//! Rowing (sec. 4.4.1, Fig. 4.6): the hips propel the body while the wheels roll at right
//! angles to the direction of travel (the body motion), then reset with the body still (the hip
//! motion). The thighs hold throughout.

use mammoth_kinematics::{LEG_COUNT, LegPoint, RoverGeometry};
use nalgebra::{DMatrix, DVector, Vector4, Vector6};

use super::{
    Course, Extent, ModePhase, ModeRates, ModeStatus, TravelDirection, heading_hold,
    hip_rates_towards, hips_at,
};
use crate::estimator::Estimate;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The base hip vector at the start of a body motion (deg), eq. 4.28's q'_H,f: legs 1 and 4
/// along the direction of travel, 2 and 3 across it (see the module notes on the swap).
pub const BODY_MOTION_START: [f64; LEG_COUNT] = [-45.0, -45.0, 45.0, 45.0];
/// The base hip vector at the end of a body motion (deg), eq. 4.28's q'_H,o.
pub const BODY_MOTION_END: [f64; LEG_COUNT] = [45.0, 45.0, -45.0, -45.0];

/// The hip rate limit of eq. 4.33 used on the rover, 6 deg/s (rad/s).
pub const HIP_RATE_MAX: f64 = 6.0 * DEG;

/// A hip counts as at its terminal within this (rad).
pub const HIP_TOLERANCE: f64 = 1.0 * DEG;

/// The thighs' hold is corrected beyond this error (rad).
const THIGH_DEAD_BAND: f64 = 1.0 * DEG;

/// Below this contact lever (m/rad) a hip cannot move its contact along x_I' at all: its rate
/// in eq. 4.32 is unbounded.
const SINGULAR_LEVER: f64 = 1e-9;

/// The primitive running.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowingPhase {
    /// Hips to the start of a body motion, body still.
    HipMotion,
    /// Hips to the end of a body motion, propelling the body.
    BodyMotion,
}

/// The body and hip rates of one instant of a body motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMotion {
    /// x-dot_B^I' (m/s), eq. 4.34.
    pub speed: f64,
    /// q_H-dot (rad/s), eq. 4.33.
    pub hip_rates: [f64; LEG_COUNT],
}

/// The body motion at `state` towards the hips `goals` (eqs 4.31-4.34): the hip rates that keep
/// every contact still along x_I' while the body moves along it, as fast as the hip rate limit
/// `max_rate` allows, slowed so no hip passes its goal within `lead` (s).
pub fn body_motion(
    geometry: &RoverGeometry,
    estimate: &Estimate,
    direction: &TravelDirection,
    goals: &[f64; LEG_COUNT],
    max_rate: f64,
    lead: f64,
) -> BodyMotion {
    let state = &estimate.state;
    let frames = geometry.forward_kinematics(state);
    let x = direction.axis();
    // p_init: a unit body velocity along x_I'; eq. 4.33 then sets the speed.
    let p_init = Vector6::new(x.x, x.y, 0.0, 0.0, 0.0, 0.0);
    // S Lambda Q_{C,q_H} (4 x 4, one row per contact) and S Lambda P_full p_init (4).
    let mut s_q = DMatrix::zeros(LEG_COUNT, LEG_COUNT);
    let mut s_p = DVector::zeros(LEG_COUNT);
    for leg in 0..LEG_COUNT {
        let j = geometry.leg_jacobian(state, &frames, leg, LegPoint::Contact);
        s_q[(leg, leg)] = x.dot(&j.fixed_view::<3, 1>(0, 6).into_owned());
        s_p[leg] = x.dot(&(j.fixed_view::<3, 6>(0, 0) * p_init));
    }
    let remaining: [f64; LEG_COUNT] = std::array::from_fn(|l| goals[l] - state.legs[l].hip);
    // A hip whose lever along x_I' vanishes (its leg along the direction of travel) would need
    // an unbounded rate: it alone moves, at the limit, and the body waits (the limit of 4.33).
    // So does one just short of that line, whose lever would turn it away from its goal
    // (-lever / rate sign opposite to the remaining turn), as a yawed body leaves it.
    if let Some(leg) = (0..LEG_COUNT).find(|&l| {
        remaining[l].abs() > HIP_TOLERANCE
            && (s_q[(l, l)].abs() < SINGULAR_LEVER || s_q[(l, l)] * remaining[l] > 0.0)
    }) {
        let mut hip_rates = [0.0; LEG_COUNT];
        hip_rates[leg] = (remaining[leg] / lead).clamp(-max_rate, max_rate);
        return BodyMotion {
            speed: 0.0,
            hip_rates,
        };
    }
    // Eq. 4.32.
    let pinv = s_q
        .clone()
        .pseudo_inverse(1e-12)
        .expect("the SVD of a 4 x 4 matrix converges");
    let init = &pinv * (-&s_p);
    // Eq. 4.33.
    let largest = init.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let mut scale = if largest > max_rate {
        max_rate / largest
    } else {
        1.0
    };
    // No hip past its goal within the lead.
    for leg in 0..LEG_COUNT {
        let r = init[leg] * scale;
        if r.abs() * lead > remaining[leg].abs() && r.abs() > 0.0 {
            let towards = if r * remaining[leg] > 0.0 { 1.0 } else { 0.0 };
            scale *= towards * remaining[leg].abs() / (r.abs() * lead);
        }
    }
    let hip_rates: [f64; LEG_COUNT] = std::array::from_fn(|l| init[l] * scale);
    // Eq. 4.34: x-dot_B^I' = (-S Lambda P_full)^+ (S Lambda Q q_H-dot).
    let contact = &s_q * DVector::from_column_slice(&hip_rates);
    let minus_p = DMatrix::from_column_slice(LEG_COUNT, 1, (-&s_p).as_slice());
    let speed = (minus_p
        .pseudo_inverse(1e-12)
        .expect("the SVD of a 4 x 1 matrix converges")
        * contact)[0];
    BodyMotion { speed, hip_rates }
}

/// The rowing task.
#[derive(Clone, Debug, PartialEq)]
pub struct Rowing {
    /// The direction of travel psi in I (rad).
    pub psi: f64,
    /// q_H,max of eq. 4.33 (rad/s).
    pub hip_rate_max: f64,
    course: Course,
    direction: Option<TravelDirection>,
    thighs: Option<[f64; LEG_COUNT]>,
    phase: RowingPhase,
}

impl Rowing {
    /// Row along `psi` (rad) at hip rates up to `hip_rate_max` (rad/s) for `extent`.
    pub fn new(psi: f64, hip_rate_max: f64, extent: Extent) -> Self {
        Self {
            psi,
            hip_rate_max,
            course: Course::new(extent),
            direction: None,
            thighs: None,
            phase: RowingPhase::HipMotion,
        }
    }

    /// A new direction of travel: the cycle restarts with a hip motion (sec. 4.4.1).
    pub fn set_direction(&mut self, psi: f64) {
        if psi != self.psi {
            self.psi = psi;
            self.direction = None;
            self.phase = RowingPhase::HipMotion;
        }
    }

    /// The primitive running.
    pub fn phase(&self) -> RowingPhase {
        self.phase
    }

    /// Its state.
    pub fn status(&self) -> ModeStatus {
        ModeStatus {
            phase: match self.phase {
                RowingPhase::HipMotion => ModePhase::HipMotion,
                RowingPhase::BodyMotion => ModePhase::BodyMotion,
            },
            cycles: self.course.cycles(),
            cycling: self.course.begun(),
            direction: self.direction,
            anchored: [false; LEG_COUNT],
        }
    }

    /// The hip angles at the start and the end of a body motion (rad), eq. 4.29.
    pub fn terminals(direction: &TravelDirection) -> ([f64; LEG_COUNT], [f64; LEG_COUNT]) {
        (
            direction.hips(BODY_MOTION_START.map(|d| d * DEG)),
            direction.hips(BODY_MOTION_END.map(|d| d * DEG)),
        )
    }

    /// One cycle: the rates, or `None` when rowed as far as asked.
    pub fn step(
        &mut self,
        geometry: &RoverGeometry,
        estimate: &Estimate,
        lead: f64,
    ) -> Option<ModeRates> {
        let state = &estimate.state;
        let psi = self.psi;
        let direction = *self
            .direction
            .get_or_insert_with(|| TravelDirection::new(psi, state.pose.yaw));
        let thighs = *self.thighs.get_or_insert(state.legs.map(|l| l.thigh));
        let (start, end) = Self::terminals(&direction);
        if self.course.over(estimate, &direction) {
            return None;
        }
        // Phase changes.
        match self.phase {
            RowingPhase::HipMotion if hips_at(estimate, &start, HIP_TOLERANCE) => {
                // Back at the start after a body motion: a cycle is complete.
                if self.course.begun() && self.course.complete_cycle() {
                    return None;
                }
                self.course.begin(estimate);
                self.phase = RowingPhase::BodyMotion;
            }
            RowingPhase::BodyMotion
                if (0..LEG_COUNT).any(|l| (end[l] - state.legs[l].hip).abs() <= HIP_TOLERANCE) =>
            {
                self.phase = RowingPhase::HipMotion;
            }
            _ => {}
        }
        // The thighs hold their angles from the start, corrected only beyond a dead band: a
        // correction from the potentiometers' noise would swing the wheels' rolling directions.
        let thigh_rates: [f64; LEG_COUNT] = std::array::from_fn(|l| {
            let error = thighs[l] - state.legs[l].thigh;
            if error.abs() > THIGH_DEAD_BAND {
                error / lead
            } else {
                0.0
            }
        });
        let (body, hips) = match self.phase {
            RowingPhase::HipMotion => (
                Vector6::zeros(),
                hip_rates_towards(estimate, &start, self.hip_rate_max, lead),
            ),
            RowingPhase::BodyMotion => {
                let m = body_motion(
                    geometry,
                    estimate,
                    &direction,
                    &end,
                    self.hip_rate_max,
                    lead,
                );
                let x = direction.axis();
                (
                    Vector6::new(m.speed * x.x, m.speed * x.y, 0.0, 0.0, 0.0, 0.0),
                    m.hip_rates,
                )
            }
        };
        let mut body = body;
        if self.phase == RowingPhase::BodyMotion {
            body[5] = heading_hold(estimate, &direction);
        }
        Some(ModeRates {
            body,
            legs: std::array::from_fn(|l| Vector4::new(hips[l], thigh_rates[l], 0.0, 0.0)),
            thigh_targets: None,
            hip_goals: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mobility_modes::standing_estimate;
    use mammoth_kinematics::point_velocity;

    #[test]
    fn terminal_vectors_in_each_quadrant() {
        // (psi deg, start of a body motion in deg)
        let cases = [
            (0.0, [-45.0, -45.0, 45.0, 45.0]),
            (90.0, [45.0, -45.0, -45.0, 45.0]),
            (180.0, [45.0, 45.0, -45.0, -45.0]),
            (-90.0, [-45.0, 45.0, 45.0, -45.0]),
            (20.0, [-25.0, -25.0, 65.0, 65.0]),
        ];
        for (psi, expected) in cases {
            let (start, end) = Rowing::terminals(&TravelDirection::new(psi * DEG, 0.0));
            for leg in 0..LEG_COUNT {
                assert!((start[leg] / DEG - expected[leg]).abs() < 1e-9, "psi {psi}");
                // The end is the start mirrored about iota.
                let iota = TravelDirection::new(psi * DEG, 0.0).iota();
                assert!((end[leg] - iota + (start[leg] - iota)).abs() < 1e-9);
            }
        }
    }

    /// Midway through a body motion along psi, every contact's velocity along x_I' is zero and
    /// the body moves forwards, in every quadrant.
    #[test]
    fn the_body_motion_keeps_the_contacts_still_along_the_direction_of_travel() {
        let g = RoverGeometry::default();
        for psi_deg in [0.0, 37.0, 90.0, 135.0, 180.0, -60.0, -90.0, -170.0] {
            let direction = TravelDirection::new(psi_deg * DEG, 0.0);
            let (start, end) = Rowing::terminals(&direction);
            for fraction in [0.2, 0.5, 0.8] {
                let hips: [f64; LEG_COUNT] =
                    std::array::from_fn(|l| start[l] + fraction * (end[l] - start[l]));
                let e = standing_estimate(hips, 40.0 * DEG);
                let m = body_motion(&g, &e, &direction, &end, HIP_RATE_MAX, 0.5);
                assert!(
                    m.speed > 0.0,
                    "psi {psi_deg} at {fraction}: speed {}",
                    m.speed
                );
                let largest = m.hip_rates.iter().fold(0.0f64, |a, r| a.max(r.abs()));
                assert!((largest - HIP_RATE_MAX).abs() < 1e-12, "eq. 4.33 binds");
                let x = direction.axis();
                let body = Vector6::new(m.speed * x.x, m.speed * x.y, 0.0, 0.0, 0.0, 0.0);
                let frames = g.forward_kinematics(&e.state);
                for leg in 0..LEG_COUNT {
                    let j = g.leg_jacobian(&e.state, &frames, leg, LegPoint::Contact);
                    let rates = Vector4::new(m.hip_rates[leg], 0.0, 0.0, 0.0);
                    let v = point_velocity(&j, &body, &rates);
                    let along = v.x * x.x + v.y * x.y;
                    assert!(along.abs() < 1e-9, "psi {psi_deg} leg {leg}: {along}");
                    assert!(v.z.abs() < 1e-9);
                    // Each hip turns towards its end.
                    assert!(m.hip_rates[leg] * (end[leg] - hips[leg]) > 0.0);
                }
            }
        }
    }

    #[test]
    fn a_leg_along_the_direction_of_travel_moves_alone_at_the_limit() {
        let g = RoverGeometry::default();
        let direction = TravelDirection::new(0.0, 0.0);
        let (start, end) = Rowing::terminals(&direction);
        let m = body_motion(
            &g,
            &standing_estimate(start, 40.0 * DEG),
            &direction,
            &end,
            HIP_RATE_MAX,
            0.5,
        );
        assert_eq!(m.speed, 0.0);
        assert!((m.hip_rates[0] - HIP_RATE_MAX).abs() < 1e-12);
        assert_eq!(m.hip_rates[1], 0.0);
    }

    #[test]
    fn a_new_direction_restarts_with_a_hip_motion() {
        let mut r = Rowing::new(0.0, HIP_RATE_MAX, Extent::Cycles(2));
        r.phase = RowingPhase::BodyMotion;
        r.set_direction(0.5);
        assert_eq!(r.phase(), RowingPhase::HipMotion);
        assert!(r.direction.is_none());
    }
}
