//! What a suspension run measures (sec. 5.3), from the physics rather than the controller: how
//! long each wheel had no contact with the world in rapier's contact graph (every leg is meant
//! to stay down), the body's largest pitch and roll, each wheel's highest contact, and where the
//! body ended relative to the block it was to cross.

use std::collections::BTreeMap;

use mammoth_kinematics::LEG_COUNT;
use serde::Serialize;

use super::run_loop::CycleView;

/// A suspension run's measurements.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SuspensionMetrics {
    /// Seconds each wheel (`leg1`..`leg4`) touched nothing, and their sum (`total`).
    pub wheel_airborne_s: BTreeMap<String, f64>,
    /// Largest |pitch| (deg).
    pub pitch_max_deg: f64,
    /// Largest |roll| (deg).
    pub roll_max_deg: f64,
    /// Each wheel's highest contact point above the start's (m).
    pub contact_height_max_m: BTreeMap<String, f64>,
    /// Control cycles in which the suspension held at least one leg for want of map.
    pub unmapped_cycles: u64,
}

impl SuspensionMetrics {
    /// A scalar by criterion name: `wheel_airborne_s.legN` / `.total`, `pitch_max_deg`,
    /// `roll_max_deg`, `contact_height_max_m.legN`.
    pub fn value(&self, name: &str) -> Option<Option<f64>> {
        if let Some(k) = name.strip_prefix("wheel_airborne_s.") {
            return Some(self.wheel_airborne_s.get(k).copied());
        }
        if let Some(k) = name.strip_prefix("contact_height_max_m.") {
            return Some(self.contact_height_max_m.get(k).copied());
        }
        match name {
            "pitch_max_deg" => Some(Some(self.pitch_max_deg)),
            "roll_max_deg" => Some(Some(self.roll_max_deg)),
            "wheel_airborne_s" => Some(self.wheel_airborne_s.get("total").copied()),
            _ => None,
        }
    }
}

/// Accumulates [`SuspensionMetrics`] cycle by cycle.
#[derive(Clone, Debug, Default)]
pub struct SuspensionMeter {
    last_time: Option<f64>,
    airborne: [f64; LEG_COUNT],
    pitch_max: f64,
    roll_max: f64,
    ground: Option<f64>,
    highest: [f64; LEG_COUNT],
    unmapped: u64,
}

impl SuspensionMeter {
    /// Account for one cycle.
    pub fn observe(&mut self, view: &CycleView) {
        let dt = self.last_time.map_or(0.0, |t| (view.time - t).max(0.0));
        self.last_time = Some(view.time);
        let pose = view.state.pose;
        self.pitch_max = self.pitch_max.max(pose.pitch.abs().to_degrees());
        self.roll_max = self.roll_max.max(pose.roll.abs().to_degrees());
        if let Some(s) = view.controller.status().suspension
            && s.legs
                .iter()
                .any(|l| l.held && (l.terrain.is_none() || l.look.is_none()))
            && s.phase == mammoth_control::suspension::SuspensionPhase::Active
        {
            self.unmapped += 1;
        }
        let Some(twin) = view.twin else {
            return;
        };
        for (leg, points) in twin.wheel_contacts().iter().enumerate() {
            let touching: Vec<_> = points
                .iter()
                .filter(|(_, impulse)| *impulse > 0.0)
                .collect();
            if touching.is_empty() {
                self.airborne[leg] += dt;
                continue;
            }
            let z = touching.iter().map(|(p, _)| p.z).fold(f64::MIN, f64::max);
            let ground = *self.ground.get_or_insert(z);
            self.highest[leg] = self.highest[leg].max(z - ground);
        }
    }

    /// The measurements.
    pub fn finish(&self) -> SuspensionMetrics {
        let name = |leg: usize| format!("leg{}", leg + 1);
        let mut wheel_airborne_s: BTreeMap<String, f64> = (0..LEG_COUNT)
            .map(|l| (name(l), self.airborne[l]))
            .collect();
        wheel_airborne_s.insert("total".into(), self.airborne.iter().sum());
        SuspensionMetrics {
            wheel_airborne_s,
            pitch_max_deg: self.pitch_max,
            roll_max_deg: self.roll_max,
            contact_height_max_m: (0..LEG_COUNT).map(|l| (name(l), self.highest[l])).collect(),
            unmapped_cycles: self.unmapped,
        }
    }
}
