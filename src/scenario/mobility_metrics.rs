//! What a mobility-mode run measures (sec. 5.2): completed cycles, the body's displacement per
//! cycle along the direction of travel, and each wheel's slip while it should have stood still.

use std::collections::BTreeMap;

use mammoth_control::mobility_modes::{ModePhase, TravelDirection};
use mammoth_kinematics::LEG_COUNT;
use nalgebra::Vector3;
use serde::Serialize;

use super::run_loop::CycleView;

/// A mode run's measurements.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ModeMetrics {
    /// Completed cycles.
    pub cycles: u32,
    /// Body displacement along the direction of travel over the completed cycles, divided by
    /// them (m); absent before the first cycle completes.
    pub distance_per_cycle_m: Option<f64>,
    /// Body displacement along the direction of travel from the start of the run to its end (m).
    pub distance_along_m: f64,
    /// Per wheel (`leg1` .. `leg4`): how far its contact point moved while it should have stood
    /// still (m), summed over the primitives: an anchored wheel's horizontal displacement over
    /// each raise or lower while inchworming, and every wheel's displacement along the direction
    /// of travel over each of rowing's body motions (from start to end of the primitive, so
    /// the physics' jitter does not add up).
    pub slip_m: BTreeMap<String, f64>,
}

/// The [`ModeMetrics`] as they accumulate.
#[derive(Default)]
pub struct ModeMeter {
    direction: Option<TravelDirection>,
    cycles_from: Option<Vector3<f64>>,
    last_cycle_at: Option<Vector3<f64>>,
    cycles: u32,
    held_from: [Option<(Vector3<f64>, ModePhase)>; LEG_COUNT],
    slip: [f64; LEG_COUNT],
}

impl ModeMeter {
    /// Account for one cycle of the run.
    pub fn observe(&mut self, view: &CycleView) {
        let position = view.state.pose.position;
        let contacts: [Vector3<f64>; LEG_COUNT] =
            std::array::from_fn(|l| view.evaluation.frames.legs[l].contact.position);
        let Some(status) = view.controller.status().mode else {
            return;
        };
        if status.direction.is_some() {
            self.direction = status.direction;
        }
        if status.cycling && self.cycles_from.is_none() {
            self.cycles_from = Some(position);
        }
        if status.cycles > self.cycles {
            self.cycles = status.cycles;
            self.last_cycle_at = Some(position);
        }
        // Each wheel that should stand still: its contact where the primitive began.
        let still: [bool; LEG_COUNT] =
            std::array::from_fn(|l| status.phase == ModePhase::BodyMotion || status.anchored[l]);
        let x = self.direction.map_or(Vector3::x(), |d| d.axis());
        for leg in 0..LEG_COUNT {
            match (&self.held_from[leg], still[leg]) {
                (None, true) => self.held_from[leg] = Some((contacts[leg], status.phase)),
                (Some((from, phase)), _) if !still[leg] || *phase != status.phase => {
                    let moved = contacts[leg] - from;
                    self.slip[leg] += if *phase == ModePhase::BodyMotion {
                        (moved.x * x.x + moved.y * x.y).abs()
                    } else {
                        moved.xy().norm()
                    };
                    self.held_from[leg] = still[leg].then_some((contacts[leg], status.phase));
                }
                _ => {}
            }
        }
    }

    /// The metrics at the end of the run, the body having gone from `start` to `end`.
    pub fn finish(&self, start: Vector3<f64>, end: Vector3<f64>) -> ModeMetrics {
        let along = |a: Vector3<f64>, b: Vector3<f64>| match self.direction {
            Some(d) => {
                let x = d.axis();
                (b.x - a.x) * x.x + (b.y - a.y) * x.y
            }
            None => 0.0,
        };
        ModeMetrics {
            cycles: self.cycles,
            distance_per_cycle_m: match (self.cycles_from, self.last_cycle_at) {
                (Some(a), Some(b)) if self.cycles > 0 => Some(along(a, b) / f64::from(self.cycles)),
                _ => None,
            },
            distance_along_m: along(start, end),
            slip_m: (0..LEG_COUNT)
                .map(|l| (format!("leg{}", l + 1), self.slip[l]))
                .collect(),
        }
    }
}
