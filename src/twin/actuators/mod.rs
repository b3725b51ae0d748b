//! Models of the rover's 16 actuators and of the 24 V bus that powers them.
//!
//! - [`dxl_pro`]: the DXL-Pro H54 and L54 servos (hips; ankles and wheels).
//! - [`linear_actuator`]: the thighs' ballscrew linear actuators.
//! - [`thigh_drive`]: the backlash and compliance between a thigh's nut and its joint.
//! - [`units`]: each actuator its own unit, drawn from stated spreads and a rover seed.
//! - [`PowerBus`]: the 24 V supply and the E-STOP that cuts it.

pub mod dxl_pro;
pub mod linear_actuator;
pub mod thigh_drive;
pub mod units;

/// `value` rounded to the nearest multiple of `step`.
pub fn quantise(value: f64, step: f64) -> f64 {
    (value / step).round() * step
}

/// The actuators' 24 V bus behind the safety PLC's contactor (sec. 3.2.1): the E-STOP cuts it
/// for every actuator at once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerBus {
    /// Regulated bus voltage (V).
    pub nominal: f64,
    estopped: bool,
}

impl Default for PowerBus {
    fn default() -> Self {
        Self {
            nominal: dxl_pro::BUS_VOLTAGE,
            estopped: false,
        }
    }
}

impl PowerBus {
    /// Press (true) or release (false) the E-STOP.
    pub fn set_estop(&mut self, pressed: bool) {
        self.estopped = pressed;
    }

    /// Whether the E-STOP has cut the power.
    pub fn estopped(&self) -> bool {
        self.estopped
    }

    /// The voltage the actuators see now.
    pub fn voltage(&self) -> f64 {
        if self.estopped { 0.0 } else { self.nominal }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantise_rounds_to_the_step_and_the_estop_cuts_the_bus() {
        assert_eq!(quantise(0.26, 0.1), 0.30000000000000004);
        assert_eq!(quantise(-0.24, 0.1), -0.2);
        let mut bus = PowerBus::default();
        assert_eq!(bus.voltage(), 24.0);
        bus.set_estop(true);
        assert_eq!(bus.voltage(), 0.0);
    }
}
