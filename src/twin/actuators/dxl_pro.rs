//! The DXL-Pro servos (sec. 3.2.3): H54 at the hips, L54 at the ankles and wheels.
//!
//! Control, as the firmware runs it: in extended position mode a profile generator moves a
//! reference position towards the goal at the goal velocity (the "profile velocity"), and a P loop
//! on the reference's lead over the joint, with the profile's velocity fed forward, gives the
//! velocity command; then a PI loop on velocity gives torque. Under load the joint lags its
//! reference and the loops push harder, so the servo tracks its profile up to its torque limit.
//! Velocity mode (the wheels) is the PI loop alone. Torque is capped by
//! the DC motor's torque-speed line (stall torque at rest, zero at the no-load speed) and by the
//! peak torque; the firmware's overheating protection turns the torque off above 80 degC.
//!
//! Electrical model: `I = I_idle + |tau| / K_t + k_w |w|` at the 24 V bus. K_t comes from the
//! stall figure (65 Nm at 14 A, 24 Nm at 5.6 A) and the speed term from the wheel operating point
//! (4.8 Nm and 1.9 A at 22.1 RPM). Holding a load costs current: the harmonic gear is
//! back-drivable, so the servo must push back.
//!
//! Sensing: the absolute encoder after the gear (4096 steps per output revolution), velocity in
//! the control table's unit, current, voltage and temperature, each quantised as read.

use std::f64::consts::TAU;

use crate::twin::actuators::quantise;
use crate::twin::rover_build::DXL_NO_LOAD_SPEED;

/// Fixed properties of a DXL-Pro model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DxlProSpec {
    /// Model name.
    pub model: &'static str,
    /// Peak (stall) torque at the output (N m).
    pub peak_torque: f64,
    /// Nominal continuous torque (N m).
    pub nominal_torque: f64,
    /// Current at the peak torque at rest (A).
    pub stall_current: f64,
    /// No-load output speed (rad/s).
    pub no_load_speed: f64,
    /// Current of the electronics with the motor idle (A).
    pub idle_current: f64,
    /// Current per unit of speed, for the losses that grow with speed (A per rad/s).
    pub speed_current: f64,
    /// Rotor inertia reflected through the gear, rotor inertia x ratio^2 (kg m^2).
    pub armature: f64,
    /// Dry friction of the gear train at the output (N m), powered or not.
    pub gear_friction: f64,
    /// Viscous friction of the gear train at the output (N m s/rad).
    pub gear_damping: f64,
    /// Thermal resistance winding to ambient (K/W).
    pub thermal_resistance: f64,
    /// Thermal capacity (J/K).
    pub thermal_capacity: f64,
}

/// How far the profile's reference may run ahead of a joint held back by its load (rad).
pub const MAX_LAG: f64 = 0.2;
/// The firmware's temperature limit (degC): above it the torque is switched off.
pub const TEMPERATURE_LIMIT: f64 = 80.0;
/// Ambient temperature (degC).
pub const AMBIENT: f64 = 25.0;
/// Supply voltage of the actuator bus (sec. 3.2.1), V.
pub const BUS_VOLTAGE: f64 = 24.0;
/// Position resolution of the absolute encoder: 4096 steps per output revolution.
pub const POSITION_STEP: f64 = TAU / 4096.0;
/// The control table's velocity unit, 0.00199234 rev/min.
pub const VELOCITY_STEP: f64 = 0.00199234 * TAU / 60.0;
/// Current resolution as read (A).
pub const CURRENT_STEP: f64 = 0.01;
/// Voltage resolution as read (V).
pub const VOLTAGE_STEP: f64 = 0.1;

impl DxlProSpec {
    /// H54 (hips): 25.3 Nm nominal, 65 Nm peak at 14 A, 100 W.
    pub fn h54() -> Self {
        Self::with_figures(
            "H54",
            65.0,
            25.3,
            14.0,
            0.15,
            2.0 * L54_SPEED_CURRENT,
            0.40,
            1.5,
            0.5,
        )
    }

    /// L54 (ankles, wheels): 11.8 Nm nominal, 24 Nm peak at 5.6 A, 50 W.
    pub fn l54() -> Self {
        Self::with_figures(
            "L54",
            24.0,
            11.8,
            5.6,
            0.10,
            L54_SPEED_CURRENT,
            0.15,
            0.6,
            0.1,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn with_figures(
        model: &'static str,
        peak_torque: f64,
        nominal_torque: f64,
        stall_current: f64,
        idle_current: f64,
        speed_current: f64,
        armature: f64,
        gear_friction: f64,
        gear_damping: f64,
    ) -> Self {
        let mut spec = Self {
            model,
            peak_torque,
            nominal_torque,
            stall_current,
            no_load_speed: DXL_NO_LOAD_SPEED,
            idle_current,
            speed_current,
            armature,
            gear_friction,
            gear_damping,
            thermal_resistance: 0.0,
            thermal_capacity: 0.0,
        };
        // Steady state at the nominal torque reaches the limit; a 10 min time constant.
        let i_nominal = spec.idle_current + nominal_torque / spec.torque_constant();
        let heat = i_nominal * i_nominal * spec.winding_resistance();
        spec.thermal_resistance = (TEMPERATURE_LIMIT - AMBIENT) / heat;
        spec.thermal_capacity = 600.0 / spec.thermal_resistance;
        spec
    }

    /// K_t (N m per A) from the stall figure: peak torque / (stall current - idle current).
    pub fn torque_constant(&self) -> f64 {
        self.peak_torque / (self.stall_current - self.idle_current)
    }

    /// Winding resistance seen from the bus (ohm): the stall current is what 24 V drives.
    pub fn winding_resistance(&self) -> f64 {
        BUS_VOLTAGE / self.stall_current
    }

    /// The supply current (A) for output torque `torque` at speed `speed`.
    pub fn current(&self, torque: f64, speed: f64) -> f64 {
        self.idle_current + torque.abs() / self.torque_constant() + self.speed_current * speed.abs()
    }

    /// The largest torque the motor can give in the direction of `sign` at `speed`: the
    /// torque-speed line when driving, the peak when braking.
    pub fn torque_limit(&self, sign: f64, speed: f64) -> f64 {
        if sign * speed > 0.0 {
            (self.peak_torque * (1.0 - speed.abs() / self.no_load_speed)).max(0.0)
        } else {
            self.peak_torque
        }
    }
}

/// The speed term from the wheels' operating point: 1.9 A at 4.8 Nm and 22.1 RPM (sec. 3.2.3).
const L54_SPEED_CURRENT: f64 = {
    let idle = 0.10;
    let kt = 24.0 / (5.6 - idle);
    let speed = 22.1 * TAU / 60.0;
    (1.9 - idle - 4.8 / kt) / speed
};

/// The servo's operating mode (sec. 3.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DxlMode {
    /// Wheels: the velocity PI loop on the goal velocity.
    Velocity,
    /// Hips and ankles: P on position (goal velocity caps the speed), then PI on velocity.
    ExtendedPosition,
}

/// The operator-tuned gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DxlGains {
    /// Position P gain: velocity command per radian of error (1/s).
    pub position_p: f64,
    /// Velocity P gain (N m per rad/s).
    pub velocity_p: f64,
    /// Velocity I gain (N m per rad).
    pub velocity_i: f64,
}

/// What the bus writes to a servo.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DxlCommand {
    /// Goal position (rad), in extended position mode.
    pub position: f64,
    /// Goal velocity (rad/s): the target in velocity mode; in extended position mode the speed
    /// cap (0 means the no-load speed).
    pub velocity: f64,
}

/// What the bus reads from a servo, as quantised by the servo.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DxlReading {
    /// Present position from the absolute encoder (rad, multi-turn).
    pub position: f64,
    /// Present velocity (rad/s).
    pub velocity: f64,
    /// Present current (A).
    pub current: f64,
    /// Present input voltage (V).
    pub voltage: f64,
    /// Present temperature (degC).
    pub temperature: f64,
    /// The overheating shutdown has switched the torque off.
    pub overheated: bool,
}

/// One DXL-Pro servo.
#[derive(Clone, Debug, PartialEq)]
pub struct DxlPro {
    /// Its model.
    pub spec: DxlProSpec,
    /// Its mode.
    pub mode: DxlMode,
    /// Its gains.
    pub gains: DxlGains,
    /// Programmed position limits (rad), as on the hips.
    pub position_limits: Option<(f64, f64)>,
    command: DxlCommand,
    /// The profile's reference position (rad), in extended position mode.
    reference: f64,
    integral: f64,
    torque: f64,
    current: f64,
    voltage: f64,
    temperature: f64,
    overheated: bool,
    energy: f64,
}

impl DxlPro {
    /// A servo at ambient temperature holding `position`.
    pub fn new(spec: DxlProSpec, mode: DxlMode, gains: DxlGains, position: f64) -> Self {
        Self {
            spec,
            mode,
            gains,
            position_limits: None,
            command: DxlCommand {
                position,
                velocity: 0.0,
            },
            reference: position,
            integral: 0.0,
            torque: 0.0,
            current: 0.0,
            voltage: BUS_VOLTAGE,
            temperature: AMBIENT,
            overheated: false,
            energy: 0.0,
        }
    }

    /// With programmed position limits (goal positions are clamped into them).
    pub fn with_position_limits(mut self, min: f64, max: f64) -> Self {
        self.position_limits = Some((min, max));
        self
    }

    /// Write a goal (clamped into the programmed limits).
    pub fn command(&mut self, command: DxlCommand) {
        let mut c = command;
        if let Some((lo, hi)) = self.position_limits {
            c.position = c.position.clamp(lo, hi);
        }
        if !c.position.is_finite() {
            c.position = self.command.position;
        }
        if !c.velocity.is_finite() {
            c.velocity = 0.0;
        }
        self.command = c;
    }

    /// The goal in force.
    pub fn goal(&self) -> DxlCommand {
        self.command
    }

    /// One control period of `dt` (s) at joint position `q` and speed `qd`, with the bus at
    /// `voltage` (0 when the E-STOP has cut it). Returns the output torque (N m).
    pub fn update(&mut self, q: f64, qd: f64, dt: f64, voltage: f64) -> f64 {
        self.voltage = voltage;
        let powered = voltage > 0.5 * BUS_VOLTAGE && !self.overheated;
        if !powered {
            self.integral = 0.0;
            self.torque = 0.0;
            self.reference = q;
        } else {
            let vmax = self.spec.no_load_speed;
            let v_cmd = match self.mode {
                DxlMode::Velocity => self.command.velocity.clamp(-vmax, vmax),
                DxlMode::ExtendedPosition => {
                    let cap = match self.command.velocity.abs() {
                        v if v > 0.0 => v.min(vmax),
                        _ => vmax,
                    };
                    let mut target = self.command.position;
                    if let Some((lo, hi)) = self.position_limits {
                        target = target.clamp(lo, hi);
                    }
                    // The profile: the reference moves at the profile velocity, and waits for a
                    // joint held back by more than MAX_LAG.
                    let step = (target - self.reference).clamp(-cap * dt, cap * dt);
                    self.reference = (self.reference + step).clamp(q - MAX_LAG, q + MAX_LAG);
                    (step / dt + self.gains.position_p * (self.reference - q)).clamp(-vmax, vmax)
                }
            };
            let error = v_cmd - qd;
            let unclamped = self.gains.velocity_p * error + self.gains.velocity_i * self.integral;
            let sign = if unclamped >= 0.0 { 1.0 } else { -1.0 };
            let limit = self.spec.torque_limit(sign, qd);
            let torque = unclamped.clamp(-limit, limit);
            // Anti-windup: integrate only while the output is not pushing into its torque limit.
            if torque == unclamped || error.signum() != sign {
                self.integral += error * dt;
            }
            self.torque = torque;
        }
        self.current = if voltage > 0.0 {
            self.spec
                .current(self.torque, if powered { qd } else { 0.0 })
        } else {
            0.0
        };
        self.energy += voltage * self.current * dt;
        let heat = self.current * self.current * self.spec.winding_resistance();
        let cooling = (self.temperature - AMBIENT) / self.spec.thermal_resistance;
        self.temperature += (heat - cooling) / self.spec.thermal_capacity * dt;
        if self.temperature > TEMPERATURE_LIMIT {
            self.overheated = true;
        }
        self.torque
    }

    /// The output torque of the last update (N m).
    pub fn torque(&self) -> f64 {
        self.torque
    }

    /// The supply current of the last update (A).
    pub fn current(&self) -> f64 {
        self.current
    }

    /// Electrical energy drawn so far (J), the servo's term of eq. (5.1).
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// Winding temperature (degC).
    pub fn temperature(&self) -> f64 {
        self.temperature
    }

    /// What the servo reports, quantised, for joint position `q` and speed `qd`.
    pub fn reading(&self, q: f64, qd: f64) -> DxlReading {
        DxlReading {
            position: quantise(q, POSITION_STEP),
            velocity: quantise(qd, VELOCITY_STEP),
            current: quantise(self.current, CURRENT_STEP),
            voltage: quantise(self.voltage, VOLTAGE_STEP),
            temperature: self.temperature.round(),
            overheated: self.overheated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> DxlGains {
        DxlGains {
            position_p: 8.0,
            velocity_p: 10.0,
            velocity_i: 60.0,
        }
    }

    #[test]
    fn electrical_model_meets_the_stall_and_operating_figures() {
        let h = DxlProSpec::h54();
        let l = DxlProSpec::l54();
        assert!((h.current(65.0, 0.0) - 14.0).abs() < 1e-9);
        assert!((l.current(24.0, 0.0) - 5.6).abs() < 1e-9);
        let wheel = 22.1 * TAU / 60.0;
        assert!((l.current(4.8, wheel) - 1.9).abs() < 1e-9);
        // The torque-speed line leaves the 4.8 Nm of the operating point available.
        assert!(l.torque_limit(1.0, wheel) > 4.8);
        assert_eq!(
            l.torque_limit(1.0, -wheel),
            24.0,
            "braking may use the peak"
        );
        assert_eq!(l.torque_limit(1.0, 1.2 * l.no_load_speed), 0.0);
    }

    /// A rigid inertia driven by the servo, integrated semi-implicitly.
    fn simulate(servo: &mut DxlPro, inertia: f64, load: f64, seconds: f64) -> (f64, f64) {
        let (mut q, mut qd) = (0.0, 0.0);
        let dt = 0.002;
        for _ in 0..(seconds / dt) as usize {
            let tau = servo.update(q, qd, dt, BUS_VOLTAGE);
            qd += (tau + load) / inertia * dt;
            q += qd * dt;
        }
        (q, qd)
    }

    #[test]
    fn velocity_mode_reaches_and_holds_the_goal_speed() {
        let mut wheel = DxlPro::new(DxlProSpec::l54(), DxlMode::Velocity, gains(), 0.0);
        let goal = 22.1 * TAU / 60.0;
        wheel.command(DxlCommand {
            position: 0.0,
            velocity: goal,
        });
        let (_, qd) = simulate(&mut wheel, 0.2, -3.0, 2.0);
        assert!((qd - goal).abs() < 1e-3, "{qd}");
        // The PI integral carries the 3 Nm load.
        assert!((wheel.torque() - 3.0).abs() < 0.05);
        // It cannot exceed the no-load speed however it is asked.
        wheel.command(DxlCommand {
            position: 0.0,
            velocity: 100.0,
        });
        let (_, qd) = simulate(&mut wheel, 0.2, 0.0, 3.0);
        assert!(qd <= wheel.spec.no_load_speed + 1e-9, "{qd}");
    }

    #[test]
    fn extended_position_mode_tracks_its_profile_and_respects_the_limits() {
        let mut hip = DxlPro::new(DxlProSpec::h54(), DxlMode::ExtendedPosition, gains(), 0.0)
            .with_position_limits(-135f64.to_radians(), 135f64.to_radians());
        hip.command(DxlCommand {
            position: 1.0,
            velocity: 0.3,
        });
        let (q, _) = simulate(&mut hip, 1.5, 0.0, 1.0);
        assert!((q - 0.3).abs() < 0.01, "on its 0.3 rad/s profile: {q}");
        let (q, _) = simulate(&mut hip, 1.5, 0.0, 8.0);
        assert!((q - 1.0).abs() < 2e-3, "{q}");
        hip.command(DxlCommand {
            position: 3.0,
            velocity: 0.0,
        });
        assert!((hip.goal().position - 135f64.to_radians()).abs() < 1e-12);
    }

    /// A rigid inertia against a dry friction of `friction` (N m), from rest at 0.
    fn against_friction(servo: &mut DxlPro, inertia: f64, friction: f64, seconds: f64) -> f64 {
        let (mut q, mut qd) = (0.0f64, 0.0f64);
        let dt = 0.002;
        for _ in 0..(seconds / dt) as usize {
            let tau = servo.update(q, qd, dt, BUS_VOLTAGE);
            // Stuck until the torque beats the friction; then it opposes the motion.
            let net = if qd.abs() < 1e-9 && tau.abs() <= friction {
                -qd * inertia / dt
            } else {
                tau - friction * if qd != 0.0 { qd.signum() } else { tau.signum() }
            };
            qd += net / inertia * dt;
            q += qd * dt;
        }
        q
    }

    #[test]
    fn a_slow_profile_is_tracked_under_load_up_to_the_torque_limit() {
        // An ankle turning a loaded wheel: 6 N m of scrub against 24 N m of peak torque. At a
        // profile of 0.3 rad/s the velocity loop alone gives at most 8 x 0.3 = 2.4 N m.
        for v in [0.3, 1.0] {
            let mut ankle = DxlPro::new(DxlProSpec::l54(), DxlMode::ExtendedPosition, gains(), 0.0);
            ankle.command(DxlCommand {
                position: 10.0,
                velocity: v,
            });
            let q = against_friction(&mut ankle, 0.2, 6.0, 3.0);
            assert!(
                (q - 3.0 * v).abs() < 0.05 * 3.0 * v + 0.02,
                "{v} rad/s: {q} rad in 3 s"
            );
        }
        // Beyond the torque limit it stalls.
        let mut ankle = DxlPro::new(DxlProSpec::l54(), DxlMode::ExtendedPosition, gains(), 0.0);
        ankle.command(DxlCommand {
            position: 10.0,
            velocity: 0.3,
        });
        assert!(against_friction(&mut ankle, 0.2, 30.0, 3.0).abs() < 1e-6);
    }

    #[test]
    fn holding_against_a_load_costs_current_and_power_off_goes_limp() {
        let mut hip = DxlPro::new(DxlProSpec::h54(), DxlMode::ExtendedPosition, gains(), 0.0);
        let spec = hip.spec;
        simulate(&mut hip, 1.5, -20.0, 5.0);
        assert!((hip.torque() - 20.0).abs() < 0.1);
        assert!((hip.current() - spec.current(20.0, 0.0)).abs() < 0.01);
        assert!(hip.current() > 4.0 && hip.energy() > 0.0);
        // E-STOP: no torque, no current, no energy.
        let before = hip.energy();
        assert_eq!(hip.update(0.0, 0.0, 0.002, 0.0), 0.0);
        assert_eq!(hip.current(), 0.0);
        assert_eq!(hip.energy(), before);
    }

    #[test]
    fn stalling_at_peak_overheats_and_the_firmware_cuts_the_torque() {
        let mut ankle = DxlPro::new(DxlProSpec::l54(), DxlMode::ExtendedPosition, gains(), 0.0);
        ankle.command(DxlCommand {
            position: 1.0,
            velocity: 0.0,
        });
        let mut cut_at = None;
        for k in 0..200_000 {
            ankle.update(0.0, 0.0, 0.01, BUS_VOLTAGE);
            if ankle.torque() == 0.0 {
                cut_at = Some(k as f64 * 0.01);
                break;
            }
        }
        let t = cut_at.expect("the servo overheats at stall");
        assert!(t > 30.0 && t < 600.0, "{t} s");
        assert!(ankle.reading(0.0, 0.0).overheated);
    }

    #[test]
    fn readings_are_quantised_like_the_real_servo() {
        let wheel = DxlPro::new(DxlProSpec::l54(), DxlMode::Velocity, gains(), 0.0);
        let r = wheel.reading(0.1234567, 1.0);
        assert!((r.position / POSITION_STEP).fract().abs() < 1e-9);
        assert!((r.position - 0.1234567).abs() <= 0.5 * POSITION_STEP);
        assert!((r.velocity - 1.0).abs() <= 0.5 * VELOCITY_STEP);
        assert_eq!(r.temperature, AMBIENT);
    }
}
