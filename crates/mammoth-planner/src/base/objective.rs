//! OMPL's optimization objective: the arc cost J(a, b) (eq. 6.2 for the rover, length for the
//! abstract problems) whose sum along a path (eq. 6.3) the planners minimise.

/// The cost of motions (OMPL's `OptimizationObjective`).
pub trait Objective {
    /// Arc cost J(a, b) of the straight motion between two complete states.
    fn cost(&self, a: &[f64], b: &[f64]) -> f64;

    /// `cost(a, b)` into `out[j]` for each `b`, state `nodes[j]` of the flat `states`
    /// (`stride` values each): one call for a whole neighbourhood, which a problem may answer
    /// with a loop that inlines its cost. The same values as `cost`, to the bit.
    fn costs_to(&self, a: &[f64], states: &[f64], stride: usize, nodes: &[u32], out: &mut [f64]) {
        for (o, &b) in out.iter_mut().zip(nodes) {
            let b = b as usize * stride;
            *o = self.cost(a, &states[b..b + stride]);
        }
    }
}
