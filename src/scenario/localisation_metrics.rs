//! How well the controller knew where the rover was: its estimate against the twin's truth, and
//! the fiducial fixes it was given (how many, how far apart, how sure they said they were).
//! In-process only, where the truth is at hand.

use mammoth_control::estimator::wrap;
use serde::Serialize;

use super::run_loop::CycleView;

/// The localisation's measurements over a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LocalisationMetrics {
    /// RMS over the control cycles of the estimate's horizontal distance from the truth (m).
    pub position_error_rms_m: f64,
    /// Its largest value (m).
    pub position_error_max_m: f64,
    /// RMS of the estimate's yaw error (deg).
    pub yaw_error_rms_deg: f64,
    /// Fixes received.
    pub fixes: u64,
    /// Fixes per second of the run.
    pub fix_rate_hz: f64,
    /// The longest time between two fixes' images, or from the first cycle to the first fix (s).
    pub fix_gap_max_s: f64,
    /// The mean uncertainty the fixes reported per axis (m).
    pub fix_sigma_mean_m: f64,
}

impl LocalisationMetrics {
    /// A scalar by a criterion's name.
    pub fn value(&self, name: &str) -> Option<f64> {
        Some(match name {
            "localisation_error_rms_m" => self.position_error_rms_m,
            "localisation_error_max_m" => self.position_error_max_m,
            "localisation_yaw_error_rms_deg" => self.yaw_error_rms_deg,
            "localisation_fix_gap_max_s" => self.fix_gap_max_s,
            _ => return None,
        })
    }
}

/// Accumulates [`LocalisationMetrics`] cycle by cycle.
#[derive(Clone, Debug, Default)]
pub struct LocalisationMeter {
    cycles: u64,
    position_sq: f64,
    position_max: f64,
    yaw_sq: f64,
    first_time: Option<f64>,
    last_time: f64,
    last_fix: Option<f64>,
    fixes: u64,
    sigma_sum: f64,
    gap_max: f64,
}

impl LocalisationMeter {
    /// Account for one cycle.
    pub fn observe(&mut self, view: &CycleView) {
        let Some(twin) = view.twin else {
            return;
        };
        let start = *self.first_time.get_or_insert(view.time);
        self.last_time = view.time;
        let fix = &view.frame.localisation;
        // A frame holds no fix until the first (its stamp `NEVER`, minus infinity).
        if fix.stamp > self.last_fix.unwrap_or(f64::NEG_INFINITY) {
            let gap = fix.stamp - self.last_fix.unwrap_or(start);
            self.gap_max = self.gap_max.max(gap);
            self.last_fix = Some(fix.stamp);
            self.fixes += 1;
            self.sigma_sum += fix.position_sigma;
        }
        let Some(estimate) = view.controller.status().estimate else {
            return;
        };
        let truth = twin.body_pose();
        let e = estimate.state.pose;
        let d = (e.position - truth.position).xy().norm();
        self.cycles += 1;
        self.position_sq += d * d;
        self.position_max = self.position_max.max(d);
        self.yaw_sq += wrap(e.yaw - truth.yaw).powi(2);
    }

    /// The metrics, if the run had the truth to measure against.
    pub fn finish(&self) -> Option<LocalisationMetrics> {
        let start = self.first_time?;
        let n = self.cycles.max(1) as f64;
        let span = self.last_time - start;
        let since_last = self.last_time - self.last_fix.unwrap_or(start);
        Some(LocalisationMetrics {
            position_error_rms_m: (self.position_sq / n).sqrt(),
            position_error_max_m: self.position_max,
            yaw_error_rms_deg: (self.yaw_sq / n).sqrt().to_degrees(),
            fixes: self.fixes,
            fix_rate_hz: if span > 0.0 {
                self.fixes as f64 / span
            } else {
                0.0
            },
            fix_gap_max_s: self.gap_max.max(since_last),
            fix_sigma_mean_m: if self.fixes > 0 {
                self.sigma_sum / self.fixes as f64
            } else {
                0.0
            },
        })
    }
}
