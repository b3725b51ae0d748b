//! The thigh's ballscrew linear actuator (sec. 3.1.1, 3.2.3): a brushed DC motor driving a
//! self-locking ballscrew through a PWM H-bridge, under a PI position loop on its potentiometer.
//!
//! The motor: `I = (d V - k_e v) / R` for PWM duty `d`; the screw moves when the motor's force
//! `K_F (I - I_0)` beats the load and the screw friction (static friction to start, a lower
//! dynamic friction once moving), up to the current limit that caps the force at 1500 N. This
//! gives what sec. 3.2.3 reports: 11.2 mm/s unloaded at full duty, a dead band of duty that grows
//! with the load, so slow commands (below about 10 mm/s) move in fits and starts and worse under
//! load. The screw is not back-drivable: with no duty, or the power cut, the nut holds any load.
//! Hard stops bound the stroke. The potentiometer (0-5 V over the travel, 10-bit, noisy) feeds the
//! loop; a +-1 kN load cell at the actuator's end reads the axial force.

use crate::twin::actuators::quantise;

use crate::twin::rover_build::{BALLSCREW_MAX_FORCE, BALLSCREW_MAX_SPEED};

/// Fixed properties of the actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearActuatorSpec {
    /// Hard stops on the stroke (m).
    pub stroke_min: f64,
    /// Hard stops on the stroke (m).
    pub stroke_max: f64,
    /// Supply (V).
    pub voltage: f64,
    /// Motor resistance (ohm).
    pub resistance: f64,
    /// No-load motor current (A).
    pub no_load_current: f64,
    /// Force per ampere above the no-load current (N/A).
    pub force_constant: f64,
    /// Back-EMF per unit nut speed (V s/m).
    pub back_emf: f64,
    /// Screw friction once moving (N).
    pub dynamic_friction: f64,
    /// Screw friction to start moving (N).
    pub static_friction: f64,
    /// Share of an aiding load that the self-locking screw still resists.
    pub self_locking: f64,
    /// Current limit of the driver (A).
    pub current_limit: f64,
    /// Electronics current (A), always drawn while powered.
    pub idle_current: f64,
    /// Travel of the potentiometer, 0 V to 5 V (m).
    pub pot_travel: f64,
    /// This unit's potentiometer: the stroke it reads is `pot_gain * stroke + pot_offset` (m).
    pub pot_offset: f64,
    /// This unit's potentiometer gain (1 for a perfect one).
    pub pot_gain: f64,
    /// Potentiometer noise, standard deviation (V).
    pub pot_noise: f64,
    /// Range of the load cell (N).
    pub load_cell_range: f64,
    /// Load cell noise, standard deviation (N).
    pub load_cell_noise: f64,
}

/// Screw friction to start moving (N).
const STATIC_FRICTION: f64 = 120.0;
/// The position loop's proportional gain (duty per metre): full duty until a third of a
/// millimetre from the goal, just outside the stop band, so a screw runs at its PWM limit and
/// stops at the goal, as the rover's thighs did ("driven at a constant speed of 11 mm/s",
/// sec. 7.2.1). Assumed: the loop was "manually tuned" (sec. 3.2.3).
pub const PROPORTIONAL_GAIN: f64 = 3000.0;
/// The screw's speed under the rated 1500 N as a share of its no-load speed.
pub const LOADED_SPEED_RATIO: f64 = 0.6;

/// `value` as a 10-bit ADC spanning `lo..=hi` reads it: clipped, then on one of 1024 levels.
pub fn adc(value: f64, lo: f64, hi: f64) -> f64 {
    let code = ((value - lo) / (hi - lo) * 1023.0)
        .round()
        .clamp(0.0, 1023.0);
    lo + code / 1023.0 * (hi - lo)
}

impl LinearActuatorSpec {
    /// The thigh actuator, its stroke range that of the thigh limits.
    pub fn thigh(stroke_min: f64, stroke_max: f64) -> Self {
        Self::thigh_unit(stroke_min, stroke_max, LOADED_SPEED_RATIO)
    }

    /// A thigh actuator whose screw runs at `loaded_speed_ratio` of its no-load 11.2 mm/s under
    /// the rated 1500 N.
    pub fn thigh_unit(stroke_min: f64, stroke_max: f64, loaded_speed_ratio: f64) -> Self {
        let voltage = 24.0;
        let resistance = 2.0;
        let no_load_current = 0.2;
        let dynamic_friction = 50.0;
        // At the rated 1500 N the speed falls to `r` of the no-load 11.2 mm/s:
        // V - R (I0 + (F + f)/K) = r (V - R (I0 + f/K))  =>  K = R ((F + f) - r f) / ((V - R I0) (1 - r)).
        let r = loaded_speed_ratio;
        let k_f = {
            let (v, res, i0, f, load) = (
                voltage,
                resistance,
                no_load_current,
                dynamic_friction,
                BALLSCREW_MAX_FORCE,
            );
            res * ((load + f) - r * f) / ((v - res * i0) * (1.0 - r))
        };
        let back_emf = (voltage - resistance * (no_load_current + dynamic_friction / k_f))
            / BALLSCREW_MAX_SPEED;
        Self {
            stroke_min,
            stroke_max,
            voltage,
            resistance,
            no_load_current,
            force_constant: k_f,
            back_emf,
            dynamic_friction,
            static_friction: STATIC_FRICTION,
            self_locking: 0.3,
            // Enough to start the rated 1500 N against the static friction, and no more.
            current_limit: no_load_current + (BALLSCREW_MAX_FORCE + STATIC_FRICTION) / k_f,
            idle_current: 0.05,
            pot_travel: 0.115,
            pot_offset: 0.0,
            pot_gain: 1.0,
            pot_noise: 0.003,
            load_cell_range: 1000.0,
            load_cell_noise: 2.0,
        }
    }

    /// The current drawn from the supply (A) for motor current `motor_current` (A) at nut speed
    /// `speed` (m/s): the H-bridge's duty times the motor current, the copper loss and the
    /// back-EMF's power over the supply voltage, plus the electronics. The self-locking screw is
    /// never back-driven, so the motor never feeds the supply.
    pub fn bus_current(&self, motor_current: f64, speed: f64, voltage: f64) -> f64 {
        if voltage <= 0.0 {
            return 0.0;
        }
        let i = motor_current.abs();
        let power = self.resistance * i * i + self.back_emf * speed.abs() * i;
        self.idle_current + power / voltage
    }

    /// The nut speed (m/s, signed) at duty `duty` in [-1, 1] against the axial force `push` (N,
    /// positive when the load compresses the actuator), starting from rest if `at_rest`, and the
    /// motor current (A).
    pub fn motion(&self, duty: f64, push: f64, at_rest: bool) -> (f64, f64) {
        let dir = duty.signum();
        let drive = duty.abs() * self.voltage;
        if duty == 0.0 {
            return (0.0, 0.0);
        }
        // The load opposes extension when it compresses the actuator, and retraction otherwise.
        let opposing = dir * push > 0.0;
        let load = if opposing {
            push.abs()
        } else {
            self.self_locking * push.abs()
        };
        let friction = if at_rest {
            self.static_friction
        } else {
            self.dynamic_friction
        };
        let needed = self.no_load_current + (load + friction) / self.force_constant;
        let stall_current = (drive / self.resistance).min(self.current_limit);
        if stall_current <= needed {
            return (0.0, stall_current);
        }
        // Moving: the force balance holds with the dynamic friction.
        let running = self.no_load_current + (load + self.dynamic_friction) / self.force_constant;
        let speed = ((drive - self.resistance * running) / self.back_emf).max(0.0);
        (dir * speed, running.min(self.current_limit))
    }
}

/// What the microcontroller is told: a stroke to reach and the speed to do it at (the PWM limit).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearCommand {
    /// Goal stroke (m).
    pub stroke: f64,
    /// Speed cap (m/s); 0 means the full 11.2 mm/s.
    pub speed: f64,
}

/// What the microcontroller reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearReading {
    /// Stroke from the potentiometer (m).
    pub stroke: f64,
    /// Motor and electronics current (A).
    pub current: f64,
    /// Supply voltage (V).
    pub voltage: f64,
    /// Load cell: axial force, positive compressing (N), clipped to its range.
    pub force: f64,
}

/// One thigh actuator.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearActuator {
    /// Its spec.
    pub spec: LinearActuatorSpec,
    /// PI gains: duty per metre of error, and per metre-second.
    pub gains: (f64, f64),
    /// Errors below this are not driven (m), as the Arduino loop does, to stop dithering.
    pub tolerance: f64,
    command: LinearCommand,
    nut: f64,
    speed: f64,
    integral: f64,
    duty: f64,
    current: f64,
    bus_current: f64,
    voltage: f64,
    energy: f64,
    bus_energy: f64,
}

impl LinearActuator {
    /// An actuator whose nut stands at `stroke`, its loop holding the stroke its potentiometer
    /// reads there.
    pub fn new(spec: LinearActuatorSpec, stroke: f64) -> Self {
        let stroke = stroke.clamp(spec.stroke_min, spec.stroke_max);
        let mut a = Self {
            spec,
            gains: (PROPORTIONAL_GAIN, 1500.0),
            tolerance: mammoth_control::THIGH_STOP_BAND,
            command: LinearCommand { stroke, speed: 0.0 },
            nut: stroke,
            speed: 0.0,
            integral: 0.0,
            duty: 0.0,
            current: 0.0,
            bus_current: 0.0,
            voltage: spec.voltage,
            energy: 0.0,
            bus_energy: 0.0,
        };
        a.command.stroke = a.measured_stroke(stroke, 0.0);
        a
    }

    /// Write a goal.
    pub fn command(&mut self, command: LinearCommand) {
        if command.stroke.is_finite() && command.speed.is_finite() {
            self.command = command;
        }
    }

    /// The goal in force.
    pub fn goal(&self) -> LinearCommand {
        self.command
    }

    /// One control period: `measured` is the stroke the potentiometer gives the loop (m), `push`
    /// the axial load (N, positive compressing), `voltage` the supply (0 after an E-STOP).
    /// Returns the nut's stroke (m).
    pub fn update(&mut self, measured: f64, push: f64, dt: f64, voltage: f64) -> f64 {
        self.voltage = voltage;
        let powered = voltage > 0.5 * self.spec.voltage;
        let goal = self
            .command
            .stroke
            .clamp(self.spec.stroke_min, self.spec.stroke_max);
        let error = goal - measured;
        let cap = match self.command.speed.abs() {
            s if s > 0.0 => (s / BALLSCREW_MAX_SPEED).min(1.0),
            _ => 1.0,
        };
        self.duty = if !powered || error.abs() < self.tolerance {
            self.integral = 0.0;
            0.0
        } else {
            let (kp, ki) = self.gains;
            let raw = kp * error + ki * self.integral;
            let duty = raw.clamp(-cap, cap);
            if duty == raw {
                self.integral += error * dt;
            }
            duty
        };
        let (speed, motor_current) = self.spec.motion(self.duty, push, self.speed == 0.0);
        let next = (self.nut + speed * dt).clamp(self.spec.stroke_min, self.spec.stroke_max);
        self.speed = (next - self.nut) / dt;
        self.nut = next;
        (self.current, self.bus_current) = if powered {
            (
                motor_current + self.spec.idle_current,
                self.spec.bus_current(motor_current, speed, voltage),
            )
        } else {
            (0.0, 0.0)
        };
        self.energy += voltage * self.current * dt;
        self.bus_energy += voltage * self.bus_current * dt;
        self.nut
    }

    /// Where the nut stands (m).
    pub fn stroke(&self) -> f64 {
        self.nut
    }

    /// The nut's speed over the last update (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The PWM duty of the last update.
    pub fn duty(&self) -> f64 {
        self.duty
    }

    /// The current the microcontroller reads for the last update (A): motor and electronics.
    pub fn current(&self) -> f64 {
        self.current
    }

    /// The current drawn from the supply in the last update (A).
    pub fn bus_current(&self) -> f64 {
        self.bus_current
    }

    /// Eq. (5.1)'s term of this actuator so far (J): its read current times its voltage.
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// The energy drawn from the supply so far (J).
    pub fn bus_energy(&self) -> f64 {
        self.bus_energy
    }

    /// The potentiometer voltage for a stroke, before the ADC.
    pub fn pot_voltage(&self, stroke: f64) -> f64 {
        let read = self.spec.pot_gain * stroke + self.spec.pot_offset;
        (5.0 * read / self.spec.pot_travel).clamp(0.0, 5.0)
    }

    /// The stroke the microcontroller reads: potentiometer voltage plus `pot_noise` (a standard
    /// normal draw scaled by the spec's noise), through the 10-bit ADC.
    pub fn measured_stroke(&self, stroke: f64, pot_noise: f64) -> f64 {
        let v = self.pot_voltage(stroke) + pot_noise * self.spec.pot_noise;
        adc(v, 0.0, 5.0) / 5.0 * self.spec.pot_travel
    }

    /// The report: stroke from the potentiometer, current, voltage and the load cell reading of
    /// axial force `push` (N) with a standard normal draw `cell_noise`.
    pub fn reading(&self, pot_noise: f64, push: f64, cell_noise: f64) -> LinearReading {
        let range = self.spec.load_cell_range;
        let force = push + cell_noise * self.spec.load_cell_noise;
        LinearReading {
            stroke: self.measured_stroke(self.nut, pot_noise),
            current: quantise(self.current, 0.01),
            voltage: quantise(self.voltage, 0.1),
            // The load cell's +-range spans the same 10-bit ADC.
            force: adc(force, -range, range),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> LinearActuatorSpec {
        LinearActuatorSpec::thigh(0.0022, 0.109)
    }

    #[test]
    fn full_duty_unloaded_is_11_2_mm_per_s_and_1500_n_slows_it() {
        let s = spec();
        let (v, _) = s.motion(1.0, 0.0, false);
        assert!((v - 0.0112).abs() < 1e-9, "{v}");
        let (loaded, i) = s.motion(1.0, 1500.0, false);
        assert!((loaded - 0.6 * 0.0112).abs() < 1e-6, "{loaded}");
        assert!(i <= s.current_limit + 1e-12);
        // Past the rated load the current limit stalls it; retracting under it still works.
        assert_eq!(s.motion(1.0, 1600.0, true).0, 0.0);
        assert!(s.motion(-1.0, 1600.0, true).0 < 0.0);
    }

    #[test]
    fn supply_current_goes_through_the_bridge() {
        let s = spec();
        let mut a = LinearActuator::new(s, 0.05);
        // Stalled against more than it can lift: the driver's current limit, chopped by the
        // bridge, so the supply sees the copper loss alone.
        a.command(LinearCommand {
            stroke: 0.09,
            speed: 0.0,
        });
        a.update(0.05, 1700.0, 0.002, 24.0);
        assert_eq!(a.speed(), 0.0);
        assert!((a.current() - (s.current_limit + s.idle_current)).abs() < 1e-12);
        let stalled = s.idle_current + s.resistance * s.current_limit.powi(2) / 24.0;
        assert!(
            (a.bus_current() - stalled).abs() < 1e-12,
            "{}",
            a.bus_current()
        );
        // Running free at full duty the supply carries duty x motor current: all of it.
        let (v, i) = s.motion(1.0, 0.0, false);
        let free = s.bus_current(i, v, 24.0);
        assert!((free - (s.idle_current + i)).abs() < 1e-9, "{free} {i}");
        // Holding (no duty), only the electronics.
        assert_eq!(s.bus_current(0.0, 0.0, 24.0), s.idle_current);
    }

    #[test]
    fn a_unit_potentiometer_reads_with_its_offset_and_gain() {
        let mut s = spec();
        s.pot_offset = 0.001;
        s.pot_gain = 1.01;
        let a = LinearActuator::new(s, 0.05);
        let read = a.measured_stroke(0.05, 0.0);
        assert!((read - (1.01 * 0.05 + 0.001)).abs() < 0.12e-3, "{read}");
        let slow = LinearActuatorSpec::thigh_unit(0.0022, 0.109, 0.5);
        let (v, _) = slow.motion(1.0, 1500.0, false);
        assert!((v - 0.5 * 0.0112).abs() < 1e-6, "{v}");
    }

    /// The rover's control (sec. 7.2.1): a goal at a constant 11 mm/s, an unloaded screw there
    /// within one control period (50 ms) of 11 mm/s's time, and stopped there.
    #[test]
    fn constant_speed_thighs_reach_their_goal_in_11_mm_per_s_time() {
        use mammoth_control::teleop::ThighControl;
        let speed = ThighControl::ConstantSpeed.speed(0.0);
        assert_eq!(speed, 0.011);
        let mut a = LinearActuator::new(spec(), 0.03);
        let goal = a.measured_stroke(0.03, 0.0) + 0.02;
        a.command(LinearCommand {
            stroke: goal,
            speed,
        });
        let dt = 0.002;
        let mut reached = None;
        for k in 0..5000 {
            let measured = a.measured_stroke(a.stroke(), 0.0);
            a.update(measured, 0.0, dt, 24.0);
            if reached.is_none() && (a.measured_stroke(a.stroke(), 0.0) - goal).abs() < a.tolerance
            {
                reached = Some((k + 1) as f64 * dt);
            }
        }
        let t = reached.expect("reached");
        let expected = (0.02 - a.tolerance) / 0.011;
        assert!((t - expected).abs() < 0.05, "{t} s against {expected} s");
        assert_eq!(a.speed(), 0.0, "stopped at the goal");
    }

    #[test]
    fn the_dead_band_grows_with_the_load() {
        let s = spec();
        let threshold = |push: f64| {
            (1..=1000)
                .map(|k| k as f64 / 1000.0)
                .find(|&d| s.motion(d, push, true).0 > 0.0)
                .unwrap()
        };
        let (light, heavy) = (threshold(0.0), threshold(800.0));
        assert!(light > 0.02 && heavy > 3.0 * light, "{light} {heavy}");
    }

    #[test]
    fn the_pi_loop_reaches_its_goal_at_the_speed_cap() {
        let mut a = LinearActuator::new(spec(), 0.05);
        a.command(LinearCommand {
            stroke: 0.08,
            speed: 0.005,
        });
        let dt = 0.002;
        let mut fastest: f64 = 0.0;
        for _ in 0..(12.0 / dt) as usize {
            let measured = a.measured_stroke(a.stroke(), 0.0);
            a.update(measured, 400.0, dt, 24.0);
            fastest = fastest.max(a.speed());
        }
        assert!((a.stroke() - 0.08).abs() < 5e-4, "{}", a.stroke());
        assert!(fastest <= 0.0056, "{fastest}");
        assert!(a.energy() > 0.0);
    }

    #[test]
    fn it_holds_any_load_with_the_power_cut_and_stops_at_its_hard_stops() {
        let mut a = LinearActuator::new(spec(), 0.05);
        a.command(LinearCommand {
            stroke: 0.2,
            speed: 0.0,
        });
        for _ in 0..1000 {
            a.update(a.stroke(), 1400.0, 0.002, 0.0);
        }
        assert_eq!(a.stroke(), 0.05, "no power, no motion");
        assert_eq!(a.current(), 0.0);
        // A potentiometer stuck at 0 V keeps the loop driving outwards: the hard stop holds.
        for _ in 0..10_000 {
            a.update(0.0, 0.0, 0.002, 24.0);
        }
        assert_eq!(a.stroke(), 0.109, "the hard stop");
        assert_eq!(a.speed(), 0.0);
    }

    #[test]
    fn sensors_are_quantised_and_clipped() {
        let a = LinearActuator::new(spec(), 0.05);
        let r = a.reading(0.0, 1500.0, 0.0);
        assert_eq!(r.force, 1000.0, "the load cell saturates at 1 kN");
        assert_eq!(adc(-7.0, 0.0, 5.0), 0.0);
        assert!((adc(2.5, 0.0, 5.0) - 2.5).abs() <= 2.5 / 1023.0);
        assert!((r.stroke - 0.05).abs() < 0.12e-3);
        let noisy = a.measured_stroke(0.05, 3.0);
        assert!((noisy - 0.05).abs() > 0.1e-3);
    }
}
