//! The one table of the rover's 16 actuators (sec. 3.2.3): per leg a hip (DXL-Pro H54), a thigh
//! (ballscrew linear actuator), an ankle (steering, DXL-Pro L54) and a wheel drive (DXL-Pro L54).
//!
//! Everything that names or numbers an actuator uses this table: the wire protocol's slots, the
//! controller, the twin's URDF joints, scenario files, metrics and recordings.
//!
//! - Names as people see them: `leg1_hip` .. `leg4_wheel` (legs 1-4 counter-clockwise from the
//!   front left, thesis Fig. 4.2); they are also the URDF joint names.
//! - The 12 rotary units in **slot order**, leg-major, then hip, steer, wheel (slot 3 (leg - 1) +
//!   0, 1, 2): the order of every rotary array of [`crate::messages`] and of docs/protocol.md.
//! - The 4 thighs by leg: the order of every linear array.
//!
//! ```
//! use mammoth_control::actuators::{ActuatorId, ActuatorRole};
//!
//! let steer = ActuatorId::from_name("leg2_steer").unwrap();
//! assert_eq!(steer, ActuatorId::new(1, ActuatorRole::Steer));
//! assert_eq!(steer.rotary_slot(), Some(4));
//! assert_eq!(ActuatorId::from_rotary_slot(4), Some(steer));
//! assert_eq!(ActuatorId::new(0, ActuatorRole::Thigh).rotary_slot(), None);
//! ```

use mammoth_kinematics::LEG_COUNT;

/// The 12 DXL-Pro units: per leg a hip (H54), an ankle and a wheel (L54).
pub const ROTARY_COUNT: usize = 3 * LEG_COUNT;
/// The 4 thigh ballscrew actuators.
pub const LINEAR_COUNT: usize = LEG_COUNT;
/// All 16.
pub const ACTUATOR_COUNT: usize = ROTARY_COUNT + LINEAR_COUNT;

/// Which actuator of a leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ActuatorRole {
    /// The hip, q_H: a DXL-Pro H54 in extended position mode.
    Hip,
    /// The thigh, q_U: the ballscrew linear actuator (commanded as a stroke q_Th, eq. A.18).
    Thigh,
    /// The ankle (steering), q_S: a DXL-Pro L54 in extended position mode.
    Steer,
    /// The wheel drive: a DXL-Pro L54 in velocity mode.
    Wheel,
}

impl ActuatorRole {
    /// The four, in the order of [`ActuatorId::ALL`] within a leg.
    pub const ALL: [ActuatorRole; 4] = [Self::Hip, Self::Thigh, Self::Steer, Self::Wheel];
    /// The three DXL-Pro roles, in slot order within a leg.
    pub const ROTARY: [ActuatorRole; 3] = [Self::Hip, Self::Steer, Self::Wheel];

    /// The name's suffix, also the URDF joint's: `hip`, `thigh`, `steer`, `wheel`.
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Hip => "hip",
            Self::Thigh => "thigh",
            Self::Steer => "steer",
            Self::Wheel => "wheel",
        }
    }

    /// Its offset within a leg's three rotary slots; `None` for the thigh.
    pub fn rotary_offset(self) -> Option<usize> {
        match self {
            Self::Hip => Some(0),
            Self::Steer => Some(1),
            Self::Wheel => Some(2),
            Self::Thigh => None,
        }
    }

    /// Whether it is a DXL-Pro unit (on the rotary bus).
    pub fn is_rotary(self) -> bool {
        self.rotary_offset().is_some()
    }
}

/// One of the 16 actuators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ActuatorId {
    /// The leg, 0-based (leg 1 is 0).
    pub leg: usize,
    /// Which actuator of the leg.
    pub role: ActuatorRole,
}

impl ActuatorId {
    /// All 16, leg by leg: hip, thigh, steer, wheel.
    pub const ALL: [ActuatorId; ACTUATOR_COUNT] = {
        let mut all = [ActuatorId {
            leg: 0,
            role: ActuatorRole::Hip,
        }; ACTUATOR_COUNT];
        let mut i = 0;
        while i < ACTUATOR_COUNT {
            all[i] = ActuatorId {
                leg: i / 4,
                role: ActuatorRole::ALL[i % 4],
            };
            i += 1;
        }
        all
    };

    /// Leg `leg` (0-based)'s `role`.
    pub const fn new(leg: usize, role: ActuatorRole) -> Self {
        Self { leg, role }
    }

    /// Its name as people see it: `leg1_hip` ... `leg4_wheel`.
    pub fn name(&self) -> String {
        format!("leg{}_{}", self.leg + 1, self.role.suffix())
    }

    /// The actuator named `name` (`leg1_hip` ... `leg4_wheel`).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Its slot in the rotary arrays; `None` for a thigh.
    pub fn rotary_slot(&self) -> Option<usize> {
        self.role.rotary_offset().map(|o| 3 * self.leg + o)
    }

    /// The rotary unit in slot `slot`; `None` past the last.
    pub fn from_rotary_slot(slot: usize) -> Option<Self> {
        (slot < ROTARY_COUNT).then(|| Self::new(slot / 3, ActuatorRole::ROTARY[slot % 3]))
    }
}

/// The slot of leg `leg`'s rotary unit `role` (hip, steer or wheel) in the rotary arrays.
///
/// # Panics
/// For [`ActuatorRole::Thigh`], which is not on the rotary bus (a programming error).
pub fn rotary_index(leg: usize, role: ActuatorRole) -> usize {
    ActuatorId::new(leg, role)
        .rotary_slot()
        .expect("only hips, ankles and wheels have rotary slots")
}

/// The name of rotary slot `slot`, e.g. `leg2_steer`.
///
/// # Panics
/// Past the last slot (a programming error).
pub fn rotary_name(slot: usize) -> String {
    ActuatorId::from_rotary_slot(slot)
        .expect("a rotary slot")
        .name()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_names_and_ids_round_trip() {
        for slot in 0..ROTARY_COUNT {
            let id = ActuatorId::from_rotary_slot(slot).unwrap();
            assert_eq!(id.rotary_slot(), Some(slot));
            assert_eq!(rotary_index(id.leg, id.role), slot);
        }
        assert_eq!(ActuatorId::from_rotary_slot(ROTARY_COUNT), None);
        for id in ActuatorId::ALL {
            assert_eq!(ActuatorId::from_name(&id.name()), Some(id));
        }
        assert_eq!(rotary_name(4), "leg2_steer");
        assert_eq!(rotary_name(11), "leg4_wheel");
        assert_eq!(ActuatorId::ALL[5].name(), "leg2_thigh");
        assert_eq!(ActuatorId::from_name("leg5_hip"), None);
        let rotary = ActuatorId::ALL
            .iter()
            .filter(|a| a.role.is_rotary())
            .count();
        assert_eq!(rotary, ROTARY_COUNT);
    }
}
