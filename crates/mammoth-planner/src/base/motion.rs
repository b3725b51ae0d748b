//! OMPL's motion validator: whether the straight motion between two valid states is valid.

use crate::base::motion_order::coarse_to_fine;
use crate::{Counters, StateSpace};

/// Checks motions (OMPL's `MotionValidator`).
pub trait MotionValidator {
    /// Whether the straight motion from `a` to `b` (both complete and valid) is valid, checked
    /// at the problem's resolution.
    fn motion_valid(&self, a: &[f64], b: &[f64], counters: &mut Counters) -> bool;
}

/// Whether the interior points of the straight motion from `a` to `b` (`length` long, checked
/// every `resolution` at most, coarse to fine) all satisfy `free`; each point counts as a
/// collision check.
pub(crate) fn straight_line_free(
    space: &StateSpace,
    a: &[f64],
    b: &[f64],
    length: f64,
    resolution: f64,
    counters: &mut Counters,
    mut free: impl FnMut(&[f64]) -> bool,
) -> bool {
    let steps = (length / resolution).ceil().max(1.0) as usize;
    let mut p = vec![0.0; space.dim()];
    coarse_to_fine(steps).all(|s| {
        space.interpolate(a, b, s as f64 / steps as f64, &mut p);
        counters.collision_checks += 1;
        free(&p)
    })
}
