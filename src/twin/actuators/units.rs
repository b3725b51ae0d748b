//! Unit-to-unit spread: each of the rover's 16 actuators is its own unit, not a copy of the
//! datasheet. A rover's units are drawn once from stated spreads and a seed (`[rover]
//! units_seed`, `spread`), so the same seed is the same rover; `spread = 0` gives identical,
//! nominal units. A scenario may also set any unit's values outright (`[rover.units.leg2_hip]`),
//! as a calibration would.
//!
//! The spreads (one standard deviation at `spread = 1`; draws are truncated at 2.5 of them) are
//! assumptions, each with its reason, in docs/parameters.md (gear friction and torque constant are
//! log-normal, the spread that of their logarithm):
//!
//! | parameter | spread |
//! |---|---|
//! | gear friction (hips, ankles, wheels) | 20 % |
//! | torque constant (hips, ankles, wheels) | 5 % |
//! | thigh screw speed under 1500 N (share of no-load) | 0.03 |
//! | thigh potentiometer offset | 0.3 mm |
//! | thigh potentiometer gain | 0.5 % |
//! | tyre radius | 1 mm |

use mammoth_control::actuators::{ActuatorId, ActuatorRole};
use mammoth_kinematics::LEG_COUNT;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::dxl_pro::DxlProSpec;
use super::linear_actuator::LOADED_SPEED_RATIO;

/// One standard deviation of each unit parameter at `spread = 1`.
pub const GEAR_FRICTION_SPREAD: f64 = 0.20;
/// Relative spread of the torque constant.
pub const TORQUE_CONSTANT_SPREAD: f64 = 0.05;
/// Spread of the screw's loaded speed ratio.
pub const LOADED_SPEED_SPREAD: f64 = 0.03;
/// Spread of a potentiometer's offset (m): what is left after zeroing each thigh at a hard stop,
/// about three of the 10-bit reading's 0.11 mm steps (assumed).
pub const POT_OFFSET_SPREAD: f64 = 0.3e-3;
/// Relative spread of a potentiometer's gain: a conductive-plastic track's +-0.5 % linearity
/// class (assumed).
pub const POT_GAIN_SPREAD: f64 = 0.005;
/// Spread of a tyre's radius (m).
pub const TYRE_RADIUS_SPREAD: f64 = 1.0e-3;
/// Draws are truncated at this many standard deviations.
pub const TRUNCATION: f64 = 2.5;
/// The largest `spread` accepted.
pub const MAX_SPREAD: f64 = 3.0;
/// The rover's units when a scenario names no seed.
pub const DEFAULT_UNITS_SEED: u64 = 1;

/// A rotary unit (hip, ankle or wheel servo).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotaryUnit {
    /// Dry friction of its gear at the output (N m).
    pub gear_friction: f64,
    /// Its torque constant (N m/A).
    pub torque_constant: f64,
}

/// A thigh's linear actuator unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThighUnit {
    /// Its screw's speed under 1500 N as a share of its no-load speed.
    pub loaded_speed_ratio: f64,
    /// Its potentiometer's offset (m).
    pub pot_offset: f64,
    /// Its potentiometer's gain.
    pub pot_gain: f64,
}

/// The 16 units of one rover, and its four tyres.
#[derive(Clone, Debug, PartialEq)]
pub struct RoverUnits {
    /// Each leg's hip servo.
    pub hips: [RotaryUnit; LEG_COUNT],
    /// Each leg's ankle servo.
    pub steers: [RotaryUnit; LEG_COUNT],
    /// Each leg's wheel servo.
    pub wheels: [RotaryUnit; LEG_COUNT],
    /// Each leg's thigh actuator.
    pub thighs: [ThighUnit; LEG_COUNT],
    /// Each wheel's tyre radius (m).
    pub tyre_radii: [f64; LEG_COUNT],
}

/// A value of a unit that is out of the range a unit of its kind can have.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitOutOfRange {
    /// The field, e.g. `leg2_hip.gear_friction_nm`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl RoverUnits {
    /// Every unit at its nominal values (the datasheets and the thesis).
    pub fn nominal(tyre_radius: f64) -> Self {
        let rotary = |spec: DxlProSpec| RotaryUnit {
            gear_friction: spec.gear_friction,
            torque_constant: spec.torque_constant(),
        };
        Self {
            hips: [rotary(DxlProSpec::h54()); LEG_COUNT],
            steers: [rotary(DxlProSpec::l54()); LEG_COUNT],
            wheels: [rotary(DxlProSpec::l54()); LEG_COUNT],
            thighs: [ThighUnit {
                loaded_speed_ratio: LOADED_SPEED_RATIO,
                pot_offset: 0.0,
                pot_gain: 1.0,
            }; LEG_COUNT],
            tyre_radii: [tyre_radius; LEG_COUNT],
        }
    }

    /// A rover's units drawn from `seed` at `spread` times the stated spreads (0 gives
    /// [`RoverUnits::nominal`]). The draws are in a fixed order (hips, ankles, wheels, thighs,
    /// tyres; legs 1 to 4), so a seed is one rover whatever else changes.
    pub fn drawn(seed: u64, spread: f64, tyre_radius: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = || {
            let z: f64 = StandardNormal.sample(&mut rng);
            spread * z.clamp(-TRUNCATION, TRUNCATION)
        };
        let nominal = Self::nominal(tyre_radius);
        // Multiplicative values are log-normal: never negative, however wide the spread.
        let mut rotary = |n: RotaryUnit| RotaryUnit {
            gear_friction: n.gear_friction * (GEAR_FRICTION_SPREAD * draw()).exp(),
            torque_constant: n.torque_constant * (TORQUE_CONSTANT_SPREAD * draw()).exp(),
        };
        let hips = nominal.hips.map(&mut rotary);
        let steers = nominal.steers.map(&mut rotary);
        let wheels = nominal.wheels.map(&mut rotary);
        let thighs = nominal.thighs.map(|n| ThighUnit {
            loaded_speed_ratio: n.loaded_speed_ratio + LOADED_SPEED_SPREAD * draw(),
            pot_offset: POT_OFFSET_SPREAD * draw(),
            pot_gain: 1.0 + POT_GAIN_SPREAD * draw(),
        });
        let tyre_radii = nominal.tyre_radii.map(|r| r + TYRE_RADIUS_SPREAD * draw());
        Self {
            hips,
            steers,
            wheels,
            thighs,
            tyre_radii,
        }
    }

    /// The rotary unit of actuator `id` (`None` for a thigh).
    pub fn rotary(&self, id: ActuatorId) -> Option<&RotaryUnit> {
        match id.role {
            ActuatorRole::Hip => Some(&self.hips[id.leg]),
            ActuatorRole::Steer => Some(&self.steers[id.leg]),
            ActuatorRole::Wheel => Some(&self.wheels[id.leg]),
            ActuatorRole::Thigh => None,
        }
    }

    /// The rotary unit of actuator `id`, to change (`None` for a thigh).
    pub fn rotary_mut(&mut self, id: ActuatorId) -> Option<&mut RotaryUnit> {
        match id.role {
            ActuatorRole::Hip => Some(&mut self.hips[id.leg]),
            ActuatorRole::Steer => Some(&mut self.steers[id.leg]),
            ActuatorRole::Wheel => Some(&mut self.wheels[id.leg]),
            ActuatorRole::Thigh => None,
        }
    }

    /// Every value within the range a unit of its kind can have: gear friction 0 to 5 times
    /// nominal, torque constant within 50 % of nominal, loaded speed ratio 0.2 to 0.95,
    /// potentiometer offset within 5 mm and gain within 10 %, tyre radius within 10 mm.
    pub fn check(&self, tyre_radius: f64) -> Result<(), UnitOutOfRange> {
        let nominal = Self::nominal(tyre_radius);
        let within = |field: String, v: f64, lo: f64, hi: f64, unit: &str| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(UnitOutOfRange {
                    field,
                    message: format!("{v} is out of {lo:.4} ..= {hi:.4}{unit}"),
                })
            }
        };
        for leg in 0..LEG_COUNT {
            for role in ActuatorRole::ROTARY {
                let id = ActuatorId::new(leg, role);
                let (u, n) = (self.rotary(id), nominal.rotary(id));
                let (Some(u), Some(n)) = (u, n) else { continue };
                let name = id.name();
                within(
                    format!("{name}.{}", UnitField::GearFriction.key()),
                    u.gear_friction,
                    0.0,
                    5.0 * n.gear_friction,
                    " N m",
                )?;
                within(
                    format!("{name}.{}", UnitField::TorqueConstant.key()),
                    u.torque_constant,
                    0.5 * n.torque_constant,
                    1.5 * n.torque_constant,
                    " N m/A",
                )?;
            }
            let name = ActuatorId::new(leg, ActuatorRole::Thigh).name();
            let t = &self.thighs[leg];
            within(
                format!("{name}.{}", UnitField::LoadedSpeedRatio.key()),
                t.loaded_speed_ratio,
                0.2,
                0.95,
                "",
            )?;
            within(
                format!("{name}.{}", UnitField::PotOffset.key()),
                t.pot_offset * 1e3,
                -5.0,
                5.0,
                " mm",
            )?;
            within(
                format!("{name}.{}", UnitField::PotGain.key()),
                t.pot_gain,
                0.9,
                1.1,
                "",
            )?;
            let wheel = ActuatorId::new(leg, ActuatorRole::Wheel).name();
            within(
                format!("{wheel}.{}", UnitField::TyreRadius.key()),
                self.tyre_radii[leg],
                tyre_radius - 0.01,
                tyre_radius + 0.01,
                " m",
            )?;
        }
        Ok(())
    }

    /// Set one value of actuator `id`'s unit, as a file names it. Returns `false` when the
    /// field is not one that kind of unit has.
    pub fn set(&mut self, id: ActuatorId, field: UnitField, value: f64) -> bool {
        match (field, id.role) {
            (UnitField::GearFriction, r) if r != ActuatorRole::Thigh => {
                self.rotary_mut(id).expect("rotary").gear_friction = value;
            }
            (UnitField::TorqueConstant, r) if r != ActuatorRole::Thigh => {
                self.rotary_mut(id).expect("rotary").torque_constant = value;
            }
            (UnitField::LoadedSpeedRatio, ActuatorRole::Thigh) => {
                self.thighs[id.leg].loaded_speed_ratio = value;
            }
            (UnitField::PotOffset, ActuatorRole::Thigh) => {
                self.thighs[id.leg].pot_offset = value * 1e-3;
            }
            (UnitField::PotGain, ActuatorRole::Thigh) => self.thighs[id.leg].pot_gain = value,
            (UnitField::TyreRadius, ActuatorRole::Wheel) => self.tyre_radii[id.leg] = value,
            _ => return false,
        }
        true
    }
}

/// A unit's value as a scenario's `[rover.units.<actuator>]` table names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitField {
    /// `gear_friction_nm` (hips, ankles, wheels).
    GearFriction,
    /// `torque_constant_nm_per_a` (hips, ankles, wheels).
    TorqueConstant,
    /// `loaded_speed_ratio` (thighs).
    LoadedSpeedRatio,
    /// `pot_offset_mm` (thighs).
    PotOffset,
    /// `pot_gain` (thighs).
    PotGain,
    /// `tyre_radius_m` (wheels).
    TyreRadius,
}

impl UnitField {
    /// Every field.
    pub const ALL: [UnitField; 6] = [
        Self::GearFriction,
        Self::TorqueConstant,
        Self::LoadedSpeedRatio,
        Self::PotOffset,
        Self::PotGain,
        Self::TyreRadius,
    ];

    /// Its key in files.
    pub fn key(self) -> &'static str {
        match self {
            Self::GearFriction => "gear_friction_nm",
            Self::TorqueConstant => "torque_constant_nm_per_a",
            Self::LoadedSpeedRatio => "loaded_speed_ratio",
            Self::PotOffset => "pot_offset_mm",
            Self::PotGain => "pot_gain",
            Self::TyreRadius => "tyre_radius_m",
        }
    }

    /// The field a key names.
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.key() == key)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_is_one_rover_and_spread_zero_is_the_nominal_one() {
        let a = RoverUnits::drawn(7, 1.0, 0.1);
        assert_eq!(a, RoverUnits::drawn(7, 1.0, 0.1));
        let b = RoverUnits::drawn(8, 1.0, 0.1);
        assert_ne!(a.hips, b.hips);
        assert_ne!(a.thighs, b.thighs);
        assert_ne!(a.tyre_radii, b.tyre_radii);
        assert_eq!(RoverUnits::drawn(7, 0.0, 0.1), RoverUnits::nominal(0.1));
        // Sixteen different units, all within range.
        let frictions: Vec<f64> = a.hips.iter().map(|u| u.gear_friction).collect();
        assert!(frictions.windows(2).all(|w| w[0] != w[1]));
        a.check(0.1).unwrap();
        RoverUnits::drawn(9, MAX_SPREAD, 0.1).check(0.1).unwrap();
    }

    #[test]
    fn values_out_of_range_name_the_unit_and_field() {
        let mut u = RoverUnits::nominal(0.1);
        let id = ActuatorId::new(1, ActuatorRole::Hip);
        assert!(u.set(id, UnitField::TorqueConstant, 9.9));
        let e = u.check(0.1).unwrap_err();
        assert_eq!(e.field, "leg2_hip.torque_constant_nm_per_a");
        assert!(
            !u.set(id, UnitField::PotGain, 1.0),
            "a hip has no potentiometer"
        );
        let mut u = RoverUnits::nominal(0.1);
        assert!(u.set(
            ActuatorId::new(3, ActuatorRole::Thigh),
            UnitField::PotOffset,
            6.0
        ));
        assert_eq!(u.check(0.1).unwrap_err().field, "leg4_thigh.pot_offset_mm");
    }
}
