//! Wheel contact from the thigh load cells: the rover had them "to indicate the terrain contact
//! status of each wheel" (sec. 3.2.4), and sec. 5.3.2 names using them in the suspension as the
//! work left to do.
//!
//! A cell reads the thigh actuator's axial force (positive compressing), which is not the
//! wheel's load: through the screw's backlash and its self-locking a wheel carrying half its
//! share can read 0 N, and a thigh moving reads its structure's damping on top. So each cell is
//! low-passed over [`LoadContactConfig::time_constant`], and a wheel is down once its filtered
//! force rises above [`LoadContactConfig::touch`] and up once it falls below
//! [`LoadContactConfig::release`]: the band between them keeps the status from chattering on the
//! cells' noise and the legs' pushes.

use mammoth_kinematics::{ContactSet, LEG_COUNT};

/// The contact thresholds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadContactConfig {
    /// A wheel is down once its filtered force is above this (N).
    pub touch: f64,
    /// A wheel is up once its filtered force is below this (N).
    pub release: f64,
    /// Time constant of the cells' low-pass (s).
    pub time_constant: f64,
}

impl Default for LoadContactConfig {
    /// Standing on four wheels the twin's cells read 290-800 N for wheel loads of 140-230 N
    /// (thighs at 43 deg); a hanging wheel reads 0 +- 60 N, or the damping of its thigh's motion.
    /// Touch at 150 N and release at 50 N (assumed, from those readings) put the band between
    /// the two; 0.2 s (assumed) is four control cycles, shorter than a wheel's lift at the
    /// screws' 11 mm/s.
    fn default() -> Self {
        Self {
            touch: 150.0,
            release: 50.0,
            time_constant: 0.2,
        }
    }
}

/// Each wheel's contact status as the load cells tell it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadContacts {
    config: LoadContactConfig,
    filtered: Option<[f64; LEG_COUNT]>,
    down: [bool; LEG_COUNT],
}

impl LoadContacts {
    /// All wheels down until the cells say otherwise.
    pub fn new(config: LoadContactConfig) -> Self {
        Self {
            config,
            filtered: None,
            down: [true; LEG_COUNT],
        }
    }

    /// Take the cells' `forces` (N) after `dt` (s); the first reading starts the filter.
    pub fn update(&mut self, forces: &[f64; LEG_COUNT], dt: f64) -> ContactSet {
        let c = self.config;
        let share = if c.time_constant > 0.0 {
            (dt / c.time_constant).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let filtered = self.filtered.get_or_insert(*forces);
        for leg in 0..LEG_COUNT {
            // A cell reading that is not a number is no news: the filter and status hold.
            if forces[leg].is_finite() {
                filtered[leg] += share * (forces[leg] - filtered[leg]);
            }
            if filtered[leg] > c.touch {
                self.down[leg] = true;
            } else if filtered[leg] < c.release {
                self.down[leg] = false;
            }
        }
        self.contacts()
    }

    /// The wheels down.
    pub fn contacts(&self) -> ContactSet {
        (0..LEG_COUNT)
            .filter(|&leg| self.down[leg])
            .fold(ContactSet::NONE, |set, leg| set.with(leg))
    }

    /// Whether leg `leg`'s wheel is down.
    pub fn is_down(&self, leg: usize) -> bool {
        self.down[leg]
    }

    /// The filtered forces (N), once a reading has come.
    pub fn filtered(&self) -> Option<[f64; LEG_COUNT]> {
        self.filtered
    }
}

impl Default for LoadContacts {
    fn default() -> Self {
        Self::new(LoadContactConfig::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wheel_goes_up_below_the_release_and_down_above_the_touch_not_between() {
        let mut c = LoadContacts::default();
        let dt = 0.05;
        assert_eq!(c.update(&[400.0; 4], dt), ContactSet::ALL);
        // Leg 2's cell falls to 100 N: inside the band, still down however long it stays.
        for _ in 0..100 {
            c.update(&[400.0, 100.0, 400.0, 400.0], dt);
        }
        assert!(c.is_down(1));
        // To 0 N: up once the filter is below 50 N (ln(100/50) / ln(1/(1 - 0.25)) ~ 2.4 cycles).
        let mut cycles = 0;
        while c.is_down(1) {
            c.update(&[400.0, 0.0, 400.0, 400.0], dt);
            cycles += 1;
            assert!(cycles < 10, "never released");
        }
        assert_eq!(cycles, 3);
        assert_eq!(c.contacts(), ContactSet::all_but(1));
        // Back to 100 N: still up; to 300 N: down again.
        for _ in 0..100 {
            c.update(&[400.0, 100.0, 400.0, 400.0], dt);
        }
        assert!(!c.is_down(1));
        for _ in 0..10 {
            c.update(&[400.0, 300.0, 400.0, 400.0], dt);
        }
        assert!(c.is_down(1));
    }

    #[test]
    fn one_cycle_of_damping_does_not_lift_a_wheel_and_a_missing_reading_changes_nothing() {
        let mut c = LoadContacts::default();
        c.update(&[300.0; 4], 0.05);
        // A thigh's jerk reads -1 kN for one 10 ms reading: the filter moves 5 % of the way,
        // to 235 N.
        c.update(&[-1000.0, 300.0, 300.0, 300.0], 0.01);
        assert!(c.is_down(0));
        c.update(&[f64::NAN, 300.0, 300.0, 300.0], 0.05);
        assert!(c.is_down(0));
        assert!(c.filtered().unwrap()[0] > 200.0);
    }
}
