//! Mechanical work along the twin's true trajectory, eq. 6.2 applied term by term as the rover
//! moves, and its comparison with the plan over the normalised traverse duration tau (eq. 7.1).

use mammoth_kinematics::{LEG_COUNT, RoverState};
use mammoth_planner::{SubspaceCost, Waypoint};

/// Motion below these is not counted until it adds up (m for x, y and z, rad for the angles):
/// eq. 6.2 sums absolute increments, so counting every physics tremor (tenths of a millimetre
/// at each control cycle) would add the vibration's total variation to the work. A move is
/// counted once it exceeds 2 mm or 0.25 deg from where it was last counted, which loses at most
/// that much per reversal of a motion.
pub const DEAD_BAND_M: f64 = 0.002;
/// See [`DEAD_BAND_M`].
pub const DEAD_BAND_RAD: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// The twin's accumulated work by sub-space as a traverse goes on.
#[derive(Clone, Debug, Default)]
pub struct WorkMeter {
    anchor: Option<Waypoint>,
    total: [f64; 11],
    /// (time s, accumulated kJ by sub-space) at each observation.
    pub series: Vec<(f64, [f64; 11])>,
}

/// The planner's view of a rover state (the raised leg does not enter eq. 6.2).
pub fn as_waypoint(state: &RoverState) -> Waypoint {
    Waypoint {
        position: [
            state.pose.position.x,
            state.pose.position.y,
            state.pose.position.z,
        ],
        yaw: state.pose.yaw,
        hips: std::array::from_fn(|leg| state.legs[leg].hip),
        thighs: std::array::from_fn(|leg| state.legs[leg].thigh),
        raised_leg: None,
    }
}

impl WorkMeter {
    /// Account for the rover at `state` at time `t` (s).
    pub fn observe(&mut self, t: f64, state: &RoverState) {
        let now = as_waypoint(state);
        let anchor = self.anchor.get_or_insert(now);
        let step = |a: &mut f64, b: f64, band: f64, wrap: bool| -> f64 {
            let d = if wrap {
                mammoth_planner::wrap_pi(b - *a)
            } else {
                b - *a
            };
            if d.abs() > band {
                *a = b;
                d.abs()
            } else {
                0.0
            }
        };
        // Each term of eq. 6.2 with its own anchor; translation in the plane as one.
        let dxy =
            (now.position[0] - anchor.position[0]).hypot(now.position[1] - anchor.position[1]);
        let translation = if dxy > DEAD_BAND_M {
            anchor.position[0] = now.position[0];
            anchor.position[1] = now.position[1];
            dxy
        } else {
            0.0
        };
        let dz = step(&mut anchor.position[2], now.position[2], DEAD_BAND_M, false);
        let dyaw = step(&mut anchor.yaw, now.yaw, DEAD_BAND_RAD, true);
        let mut dhip = [0.0; LEG_COUNT];
        let mut dthigh = [0.0; LEG_COUNT];
        for leg in 0..LEG_COUNT {
            dhip[leg] = step(&mut anchor.hips[leg], now.hips[leg], DEAD_BAND_RAD, false);
            dthigh[leg] = step(
                &mut anchor.thighs[leg],
                now.thighs[leg],
                DEAD_BAND_RAD,
                false,
            );
        }
        let [w_xy, w_z, w_yaw, w_hip, w_thigh] = SubspaceCost::WEIGHTS;
        self.total[0] += w_xy * translation;
        self.total[1] += w_z * dz;
        self.total[2] += w_yaw * dyaw;
        for leg in 0..LEG_COUNT {
            self.total[3 + leg] += w_hip * dhip[leg];
            self.total[7 + leg] += w_thigh * dthigh[leg];
        }
        self.series.push((t, self.total));
    }

    /// The work so far (kJ), by sub-space.
    pub fn total(&self) -> SubspaceCost {
        SubspaceCost::from_parts(&self.total)
    }
}

/// A series sampled at `tau` in [0, 1] (linear between samples, held beyond them): `times` the
/// sample times, `values` the samples, the traverse running from `start` to `end`.
pub fn at_tau<const N: usize>(
    times: &[f64],
    values: &[[f64; N]],
    start: f64,
    end: f64,
    tau: f64,
) -> [f64; N] {
    let t = start + tau * (end - start);
    let k = times.partition_point(|&s| s <= t);
    if k == 0 {
        return values.first().copied().unwrap_or([0.0; N]);
    }
    if k >= times.len() {
        return values.last().copied().unwrap_or([0.0; N]);
    }
    let (t0, t1) = (times[k - 1], times[k]);
    let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
    std::array::from_fn(|i| values[k - 1][i] + f * (values[k][i] - values[k - 1][i]))
}

/// Samples of tau for eq. 7.1's expectation.
pub const TAU_SAMPLES: usize = 201;

/// Eq. 7.1 per sub-space: the RMSE (J) between the twin's accumulated work `twin_v` (kJ, at
/// times `twin_t`) over its traverse `[start, end]` and the plan's `plan` (kJ, at nominal times
/// `plan_times`), each over its own tau in [0, 1], and the NRMSE (the RMSE over the range of the
/// twin's accumulated work; `None` where that range is zero). Both accumulate from the
/// traverse's start.
pub fn rmse(
    twin_t: &[f64],
    twin_v: &[[f64; 11]],
    start: f64,
    end: f64,
    plan_times: &[f64],
    plan: &[[f64; 11]],
) -> ([f64; 11], [Option<f64>; 11]) {
    let base = at_tau(twin_t, twin_v, start, end, 0.0);
    let plan_end = plan_times.last().copied().unwrap_or(0.0);
    let mut sum = [0.0; 11];
    let mut lo = [f64::INFINITY; 11];
    let mut hi = [f64::NEG_INFINITY; 11];
    for k in 0..TAU_SAMPLES {
        let tau = k as f64 / (TAU_SAMPLES - 1) as f64;
        let c_hat = at_tau(twin_t, twin_v, start, end, tau);
        let c = at_tau(plan_times, plan, 0.0, plan_end, tau);
        for i in 0..11 {
            let ours = c_hat[i] - base[i];
            sum[i] += (ours - c[i]).powi(2);
            lo[i] = lo[i].min(ours);
            hi[i] = hi[i].max(ours);
        }
    }
    let rmse: [f64; 11] = std::array::from_fn(|i| 1000.0 * (sum[i] / TAU_SAMPLES as f64).sqrt());
    let nrmse = std::array::from_fn(|i| {
        let range = 1000.0 * (hi[i] - lo[i]);
        (range > 1e-9).then(|| rmse[i] / range)
    });
    (rmse, nrmse)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mammoth_kinematics::BodyPose;

    #[test]
    fn a_straight_drive_costs_eq_6_2_and_tremor_costs_nothing() {
        let mut m = WorkMeter::default();
        for k in 0..=1000 {
            // 1 m in x over 1000 cycles, with a 0.2 mm tremor in z.
            let z = 0.7 + if k % 2 == 0 { 0.0002 } else { -0.0002 };
            let state = RoverState::uniform(
                BodyPose::new(k as f64 * 0.001, 0.0, z, 0.0, 0.0, 0.0),
                0.0,
                0.3,
            );
            m.observe(k as f64 * 0.05, &state);
        }
        let c = m.total();
        let w_xy = SubspaceCost::WEIGHTS[0];
        assert!(
            (c.translation - w_xy).abs() < w_xy * DEAD_BAND_M * 2.0,
            "{c:?}"
        );
        assert_eq!(c.z, 0.0);
    }

    #[test]
    fn the_same_work_at_another_pace_has_no_error() {
        // The plan accrues 1 kJ of yaw linearly over 10 s, the twin over 40 s after a 5 s wait.
        let plan_t = vec![0.0, 10.0];
        let mut one = [0.0; 11];
        one[2] = 1.0;
        let plan = vec![[0.0; 11], one];
        let twin: Vec<(f64, [f64; 11])> = (0..=450)
            .map(|k| {
                let t = k as f64 * 0.1;
                let mut v = [0.0; 11];
                v[2] = ((t - 5.0) / 40.0).clamp(0.0, 1.0);
                (t, v)
            })
            .collect();
        let twin_t: Vec<f64> = twin.iter().map(|s| s.0).collect();
        let twin_v: Vec<[f64; 11]> = twin.iter().map(|s| s.1).collect();
        let (rmse, nrmse) = rmse(&twin_t, &twin_v, 5.0, 45.0, &plan_t, &plan);
        assert!(rmse[2] < 1.0, "{rmse:?}");
        assert!(nrmse[2].unwrap() < 1e-3);
        assert!(nrmse[0].is_none());
        // Half the work done: a large error.
        let half: Vec<[f64; 11]> = twin_v.iter().map(|v| v.map(|x| 0.5 * x)).collect();
        let (rmse, _) = super::rmse(&twin_t, &half, 5.0, 45.0, &plan_t, &plan);
        assert!(rmse[2] > 200.0, "{rmse:?}");
    }
}
