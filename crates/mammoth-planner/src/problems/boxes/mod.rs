//! Abstract problems: a point in an n-dimensional box among axis-aligned box obstacles, with
//! Euclidean path length as the cost. The planners' own test bed (the optimum of a plane with a
//! wall is known in closed form) and the problems that OMPL's planners solve beside ours
//! (`benches/peers/`): the same file ([`BoxProblemFile`]) builds the same problem in both.

mod file;
mod generate;

pub use file::{BOX_PROBLEM_FORMAT, BoxProblemError, BoxProblemFile, ObstacleBox};
pub use generate::{cluttered_hypercube, maze};

use crate::base::motion::straight_line_free;
use crate::{
    Counters, Dimension, Hierarchy, Metric, MotionValidator, Objective, Problem, StateSpace,
    StateValidityChecker, Topology,
};

/// An axis-aligned box [min, max] of any dimension (closed: its faces are in collision).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisBox {
    /// Lower corner.
    pub min: Vec<f64>,
    /// Upper corner.
    pub max: Vec<f64>,
}

impl AxisBox {
    /// The rectangle [min, max] of a plane.
    pub fn rectangle(min: [f64; 2], max: [f64; 2]) -> Self {
        Self {
            min: min.to_vec(),
            max: max.to_vec(),
        }
    }
}

/// A point moving in the box [lower, upper] of R^n among box obstacles, cost the path's
/// Euclidean length.
#[derive(Clone, Debug)]
pub struct BoxProblem {
    name: String,
    space: StateSpace,
    start: Vec<f64>,
    goal: Vec<f64>,
    /// The obstacles' lower and upper corners, obstacle j at `[j * n .. (j + 1) * n]`: the
    /// validity check walks them in one pass.
    obstacle_min: Vec<f64>,
    obstacle_max: Vec<f64>,
    /// Motions are checked every `resolution` of their length at most.
    pub resolution: f64,
    /// Offer the whole space as HBFMT*'s sub-space (e = d, which sec. 6.1.1 allows).
    pub hierarchical: bool,
}

impl BoxProblem {
    /// The problem in [`lower`, `upper`] with `obstacles`, from `start` to `goal`, motions
    /// checked every `resolution`. The file format ([`BoxProblemFile::problem`]) checks its
    /// input; this constructor trusts it (lower < upper, every vector n long).
    pub fn new(
        name: &str,
        lower: &[f64],
        upper: &[f64],
        obstacles: &[AxisBox],
        start: &[f64],
        goal: &[f64],
        resolution: f64,
    ) -> Self {
        let dims = lower
            .iter()
            .zip(upper)
            .enumerate()
            .map(|(i, (&lo, &hi))| Dimension {
                name: format!("x{i}"),
                lo,
                hi,
                topology: Topology::Linear,
            })
            .collect::<Vec<_>>();
        let n = dims.len();
        let space = StateSpace::new(dims, Metric::euclidean(n)).expect("bounds checked");
        Self {
            name: name.to_string(),
            space,
            start: start.to_vec(),
            goal: goal.to_vec(),
            obstacle_min: obstacles.iter().flat_map(|b| b.min.clone()).collect(),
            obstacle_max: obstacles.iter().flat_map(|b| b.max.clone()).collect(),
            resolution,
            hierarchical: false,
        }
    }

    /// A plane [0, size] with rectangles, motions checked every 0.2 % of its longer side.
    pub fn plane(size: [f64; 2], obstacles: Vec<AxisBox>, start: [f64; 2], goal: [f64; 2]) -> Self {
        Self::new(
            "plane",
            &[0.0, 0.0],
            &size,
            &obstacles,
            &start,
            &goal,
            0.002 * size[0].max(size[1]),
        )
    }

    /// The problem's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.obstacle_min.len() / self.space.dim().max(1)
    }

    /// Whether `p` lies within the bounds and outside every obstacle: a box at a time, each
    /// left at its first axis that `p` is outside of (the OMPL peer's checker is the same
    /// loop).
    pub fn free(&self, p: &[f64]) -> bool {
        let n = self.space.dim();
        self.space.contains(&p[..n]) && self.obstacle_at(p).is_none()
    }

    /// The first obstacle (in the file's order) that holds `p`, if any.
    pub fn obstacle_at(&self, p: &[f64]) -> Option<usize> {
        let n = self.space.dim();
        let p = &p[..n];
        self.obstacle_min
            .chunks_exact(n)
            .zip(self.obstacle_max.chunks_exact(n))
            .position(|(lo, hi)| {
                p.iter()
                    .zip(lo.iter().zip(hi))
                    .all(|(&v, (&l, &h))| l <= v && v <= h)
            })
    }
}

impl StateValidityChecker for BoxProblem {
    fn complete(&self, x: &mut [f64], counters: &mut Counters) -> bool {
        counters.collision_checks += 1;
        self.free(x)
    }
}

impl MotionValidator for BoxProblem {
    fn motion_valid(&self, a: &[f64], b: &[f64], counters: &mut Counters) -> bool {
        let length = self.cost(a, b);
        straight_line_free(&self.space, a, b, length, self.resolution, counters, |p| {
            self.free(p)
        })
    }
}

impl Objective for BoxProblem {
    fn cost(&self, a: &[f64], b: &[f64]) -> f64 {
        self.space.distance(a, b)
    }
}

impl Problem for BoxProblem {
    fn space(&self) -> &StateSpace {
        &self.space
    }

    fn start(&self) -> &[f64] {
        &self.start
    }

    fn goal(&self) -> &[f64] {
        &self.goal
    }

    fn hierarchy(&self) -> Option<Hierarchy<'_>> {
        self.hierarchical.then(|| Hierarchy {
            sub: self,
            embedding: (0..self.space.dim()).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_are_in_collision_and_the_bounds_hold() {
        let b = AxisBox {
            min: vec![0.4, 0.4, 0.4],
            max: vec![0.6, 0.6, 0.6],
        };
        let p = BoxProblem::new(
            "cube",
            &[0.0; 3],
            &[1.0; 3],
            &[b],
            &[0.1; 3],
            &[0.9; 3],
            0.01,
        );
        assert!(p.free(&[0.1, 0.1, 0.1]));
        assert!(!p.free(&[0.5, 0.5, 0.5]));
        assert!(!p.free(&[0.6, 0.5, 0.4]), "a corner is part of the box");
        assert!(p.free(&[0.6000001, 0.5, 0.5]));
        assert!(!p.free(&[1.1, 0.5, 0.5]), "outside the bounds");
        let mut c = Counters::default();
        assert!(!p.motion_valid(&[0.1; 3], &[0.9; 3], &mut c));
        assert!(p.motion_valid(&[0.1, 0.1, 0.1], &[0.1, 0.9, 0.9], &mut c));
    }
}
