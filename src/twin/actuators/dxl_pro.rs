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
//! Electrical model, two currents:
//!
//! - the winding current `I_w = tau / K_t + k_w w` (the torque it gives, plus the losses that grow
//!   with speed), and what the servo reports as its present current, `I_idle + |I_w|`: what
//!   eq. (5.1) integrated on the rover;
//! - the current it draws from the 24 V bus through its PWM bridge: the duty `d = (R I_w + k_e w) /
//!   V` times the winding current, plus the electronics' standby draw, `I_bus = I_idle + max(0,
//!   (R I_w^2 + k_e w I_w) / V)`. A motor that brakes (`k_e w I_w < -R I_w^2`) pushes current back
//!   into the bridge; the rover's 24 V bus is fed by a one-way regulator (sec. 3.2.1), so none of
//!   it reaches the batteries: it is counted as no draw, and the energy is lost as heat in the
//!   winding and the bridge.
//!
//! K_t and R come from the stall figure (65 Nm at 14 A, 24 Nm at 5.6 A; at stall the bridge is
//! fully on, so R = V / (I_stall - I_idle)), k_e from the no-load speed, k_w from the datasheets'
//! no-load current. Holding a load costs current: the harmonic gear is back-drivable, so the servo
//! must push back.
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
    /// Current of the electronics with the motor idle (A): the datasheets' standby current.
    pub idle_current: f64,
    /// Current at the no-load speed (A), from the datasheet.
    pub no_load_current: f64,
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
    /// H54 (hips), H54-100-S500-R: 25.3 Nm nominal, 65 Nm peak at 14 A, 100 W (sec. 3.1.1,
    /// 3.2.3); 33.3 rev/min and 1.13 A at no load, 80 mA standby (ROBOTIS e-Manual).
    pub fn h54() -> Self {
        Self::with_figures(
            "H54",
            Figures {
                peak_torque: 65.0,
                nominal_torque: 25.3,
                stall_current: 14.0,
                no_load_speed: 33.3 * TAU / 60.0,
                no_load_current: 1.13,
                armature: 0.40,
                gear_friction: 1.5,
                gear_damping: 0.5,
            },
        )
    }

    /// L54 (ankles, wheels): 11.8 Nm nominal, 24 Nm peak at 5.6 A, 50 W (sec. 3.1.1, 3.2.3);
    /// 1.05 A at no load and 80 mA standby (L54-50-S290-R, whose continuous rating is the
    /// wheels' operating point of sec. 3.2.3). Its no-load speed is taken as the H54's 33.1
    /// rev/min (the twin's DXL_NO_LOAD_SPEED): the S290's 26.0 rev/min with the thesis's 24 Nm
    /// stall could not give 4.8 Nm at 22.1 rev/min.
    pub fn l54() -> Self {
        Self::with_figures(
            "L54",
            Figures {
                peak_torque: 24.0,
                nominal_torque: 11.8,
                stall_current: 5.6,
                no_load_speed: DXL_NO_LOAD_SPEED,
                no_load_current: 1.05,
                armature: 0.15,
                gear_friction: 0.6,
                gear_damping: 0.1,
            },
        )
    }

    fn with_figures(model: &'static str, f: Figures) -> Self {
        let mut spec = Self {
            model,
            peak_torque: f.peak_torque,
            nominal_torque: f.nominal_torque,
            stall_current: f.stall_current,
            no_load_speed: f.no_load_speed,
            idle_current: STANDBY_CURRENT,
            no_load_current: f.no_load_current,
            armature: f.armature,
            gear_friction: f.gear_friction,
            gear_damping: f.gear_damping,
            thermal_resistance: 0.0,
            thermal_capacity: 0.0,
        };
        spec.fit_thermal();
        spec
    }

    /// Steady state at the nominal torque reaches the limit; a 10 min time constant.
    fn fit_thermal(&mut self) {
        let i_nominal = self.nominal_torque / self.torque_constant();
        let heat = i_nominal * i_nominal * self.winding_resistance();
        self.thermal_resistance = (TEMPERATURE_LIMIT - AMBIENT) / heat;
        self.thermal_capacity = 600.0 / self.thermal_resistance;
    }

    /// This unit: its gear friction (N m) and its torque constant scaled by `kt_scale` (the
    /// stall current stays, so the peak and nominal torques scale with it).
    pub fn unit(mut self, gear_friction: f64, kt_scale: f64) -> Self {
        self.gear_friction = gear_friction;
        self.peak_torque *= kt_scale;
        self.nominal_torque *= kt_scale;
        self.fit_thermal();
        self
    }

    /// K_t (N m per A) from the stall figure: peak torque / (stall current - idle current).
    pub fn torque_constant(&self) -> f64 {
        self.peak_torque / (self.stall_current - self.idle_current)
    }

    /// Winding resistance (ohm): at stall the bridge is fully on and the winding carries the
    /// stall current less the electronics' share.
    pub fn winding_resistance(&self) -> f64 {
        BUS_VOLTAGE / (self.stall_current - self.idle_current)
    }

    /// Back-EMF constant at the output (V s/rad): at the no-load speed the full bus voltage
    /// balances the back-EMF and the no-load winding current's drop.
    pub fn back_emf(&self) -> f64 {
        let i0 = self.no_load_current - self.idle_current;
        (BUS_VOLTAGE - self.winding_resistance() * i0) / self.no_load_speed
    }

    /// Winding current per unit of speed for the losses that grow with speed (A per rad/s):
    /// the datasheet's no-load current less the standby draw and the gear's dry friction.
    pub fn speed_current(&self) -> f64 {
        let friction = self.gear_friction / self.torque_constant();
        (self.no_load_current - self.idle_current - friction).max(0.0) / self.no_load_speed
    }

    /// The winding current (A, signed) for output torque `torque` at speed `speed`.
    pub fn winding_current(&self, torque: f64, speed: f64) -> f64 {
        torque / self.torque_constant() + self.speed_current() * speed
    }

    /// The current the servo reports (A): electronics plus the winding current's magnitude.
    pub fn current(&self, torque: f64, speed: f64) -> f64 {
        self.idle_current + self.winding_current(torque, speed).abs()
    }

    /// The current drawn from a bus at `voltage` (A): the PWM bridge's duty times the winding
    /// current, never negative (a braking motor does not feed the bus), plus the electronics.
    pub fn bus_current(&self, torque: f64, speed: f64, voltage: f64) -> f64 {
        if voltage <= 0.0 {
            return 0.0;
        }
        let i = self.winding_current(torque, speed);
        let power = self.winding_resistance() * i * i + self.back_emf() * speed * i;
        self.idle_current + power.max(0.0) / voltage
    }

    /// The largest torque the motor can give in the direction of `sign` at `speed`: when
    /// driving, the bridge fully on, K_t ((V - k_e w) / R - k_w w) (the peak at rest, the gear's
    /// friction at the no-load speed); the peak when braking.
    pub fn torque_limit(&self, sign: f64, speed: f64) -> f64 {
        if sign * speed > 0.0 {
            let w = speed.abs();
            let winding = (BUS_VOLTAGE - self.back_emf() * w) / self.winding_resistance();
            (self.torque_constant() * (winding - self.speed_current() * w))
                .clamp(0.0, self.peak_torque)
        } else {
            self.peak_torque
        }
    }
}

/// The datasheet figures of a model.
struct Figures {
    peak_torque: f64,
    nominal_torque: f64,
    stall_current: f64,
    no_load_speed: f64,
    no_load_current: f64,
    armature: f64,
    gear_friction: f64,
    gear_damping: f64,
}

/// Standby current of every DXL-Pro (A): 80 mA (ROBOTIS e-Manual, H54 and L54 pages).
pub const STANDBY_CURRENT: f64 = 0.08;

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
    bus_current: f64,
    voltage: f64,
    temperature: f64,
    overheated: bool,
    energy: f64,
    bus_energy: f64,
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
            bus_current: 0.0,
            voltage: BUS_VOLTAGE,
            temperature: AMBIENT,
            overheated: false,
            energy: 0.0,
            bus_energy: 0.0,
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
        let speed = if powered { qd } else { 0.0 };
        (self.current, self.bus_current) = if voltage > 0.0 {
            (
                self.spec.current(self.torque, speed),
                self.spec.bus_current(self.torque, speed, voltage),
            )
        } else {
            (0.0, 0.0)
        };
        self.energy += voltage * self.current * dt;
        self.bus_energy += voltage * self.bus_current * dt;
        let winding = self.spec.winding_current(self.torque, speed);
        let heat = winding * winding * self.spec.winding_resistance();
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

    /// The current the servo reports for the last update (A).
    pub fn current(&self) -> f64 {
        self.current
    }

    /// The current drawn from the bus in the last update (A).
    pub fn bus_current(&self) -> f64 {
        self.bus_current
    }

    /// Eq. (5.1)'s term of this servo so far (J): its reported current times its voltage.
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// The energy drawn from the bus so far (J).
    pub fn bus_energy(&self) -> f64 {
        self.bus_energy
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
        // At stall the bridge is fully on: reported and bus current are the stall current.
        assert!((h.current(65.0, 0.0) - 14.0).abs() < 1e-9);
        assert!((l.current(24.0, 0.0) - 5.6).abs() < 1e-9);
        assert!((h.bus_current(65.0, 0.0, BUS_VOLTAGE) - 14.0).abs() < 1e-9);
        assert!((l.bus_current(-24.0, 0.0, BUS_VOLTAGE) - 5.6).abs() < 1e-9);
        // At no load, the datasheet's no-load current (the gear's friction is the load).
        let free = l.current(l.gear_friction, l.no_load_speed);
        assert!((free - 1.05).abs() < 1e-9, "{free}");
        // The wheels' operating point of sec. 3.2.3, not fitted: 4.8 Nm delivered (plus the
        // gear's friction) at 22.1 rev/min draws 1.9 A.
        let wheel = 22.1 * TAU / 60.0;
        let at_point = l.current(4.8 + l.gear_friction, wheel);
        assert!((at_point - 1.9).abs() < 0.05, "{at_point}");
        // The bus sees the bridge: mechanical power plus copper loss, over 24 V.
        let bus = l.bus_current(4.8 + l.gear_friction, wheel, BUS_VOLTAGE);
        let i = l.winding_current(4.8 + l.gear_friction, wheel);
        let expected = STANDBY_CURRENT
            + (l.winding_resistance() * i * i + l.back_emf() * wheel * i) / BUS_VOLTAGE;
        assert!((bus - expected).abs() < 1e-12 && bus < at_point, "{bus}");
        // A back-driven (braking) servo draws no more than its standby current.
        assert_eq!(l.bus_current(-5.0, wheel, BUS_VOLTAGE), STANDBY_CURRENT);
        assert!(
            l.current(-5.0, wheel) > 0.5,
            "though its winding carries current"
        );
        // The torque-speed line leaves the 4.8 Nm of the operating point available.
        assert!(l.torque_limit(1.0, wheel) > 4.8);
        assert_eq!(
            l.torque_limit(1.0, -wheel),
            24.0,
            "braking may use the peak"
        );
        assert_eq!(l.torque_limit(1.0, 1.5 * l.no_load_speed), 0.0);
        // At the no-load speed the motor gives just the gear's friction.
        let at_no_load = l.torque_limit(1.0, l.no_load_speed);
        assert!((at_no_load - l.gear_friction).abs() < 1e-9, "{at_no_load}");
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
        assert!(qd <= 1.01 * wheel.spec.no_load_speed, "{qd}");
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
