//! What the soil did in a run (in-process, where the twin's wheels are in hand): how far the
//! wheels slipped and sank.

use mammoth_kinematics::LEG_COUNT;
use serde::Serialize;

use super::run_loop::CycleView;

/// The soil's measurements of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SoilMetrics {
    /// Mean slip ratio of the wheels in deformable soil (the wheel's s in [-1, 1]).
    pub wheel_slip_mean: f64,
    /// Mean sinkage of the wheels in deformable soil (m).
    pub sinkage_mean_m: f64,
    /// Largest sinkage of any wheel (m).
    pub sinkage_max_m: f64,
}

impl SoilMetrics {
    /// A metric by the name a criterion gives it.
    pub fn value(&self, name: &str) -> Option<Option<f64>> {
        Some(Some(match name {
            "wheel_slip_mean" => self.wheel_slip_mean,
            "sinkage_mean_m" => self.sinkage_mean_m,
            "sinkage_max_m" => self.sinkage_max_m,
            _ => return None,
        }))
    }
}

/// The soil's measurements as they accumulate.
#[derive(Debug, Default)]
pub struct SoilMeter {
    slip: f64,
    sinkage: f64,
    samples: f64,
    sinkage_max: f64,
}

impl SoilMeter {
    /// Account for one control cycle.
    pub fn observe(&mut self, view: &CycleView) {
        let Some(twin) = view.twin else {
            return;
        };
        for wheel in twin.wheel_soil().iter().take(LEG_COUNT) {
            if wheel.load > 0.0 {
                self.slip += wheel.slip;
                self.sinkage += wheel.sinkage;
                self.samples += 1.0;
                self.sinkage_max = self.sinkage_max.max(wheel.sinkage);
            }
        }
    }

    /// The measurements, if any wheel met deformable soil.
    pub fn finish(&self) -> Option<SoilMetrics> {
        (self.samples > 0.0).then(|| SoilMetrics {
            wheel_slip_mean: self.slip / self.samples,
            sinkage_mean_m: self.sinkage / self.samples,
            sinkage_max_m: self.sinkage_max,
        })
    }
}
