//! OMPL's state validity checker, with the completion the rover's states need.

use crate::Counters;

/// Checks states (OMPL's `StateValidityChecker`); for the rover it also derives the state's
/// other values and applies collision-based feedback sampling (Alg. 9).
pub trait StateValidityChecker {
    /// Make `x` (sampled values set, `state_len()` long) a valid complete state in place: derive
    /// the other values and check collisions and constraints (with any feedback the problem
    /// applies, Alg. 9). False if no valid state follows from these sampled values.
    fn complete(&self, x: &mut [f64], counters: &mut Counters) -> bool;
}
