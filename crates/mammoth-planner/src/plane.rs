//! A point robot in a plane among rectangles, with Euclidean path length as cost: a problem
//! whose optimal cost is known in closed form, for checking the planners themselves.

use crate::problem::straight_line_free;
use crate::{Counters, Dimension, Hierarchy, Metric, Problem, StateSpace, Topology};

/// An axis-aligned rectangle [min, max].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rectangle {
    /// Lower corner.
    pub min: [f64; 2],
    /// Upper corner.
    pub max: [f64; 2],
}

/// A point moving in [0, size] among rectangles.
#[derive(Clone, Debug)]
pub struct PlaneProblem {
    space: StateSpace,
    obstacles: Vec<Rectangle>,
    start: [f64; 2],
    goal: [f64; 2],
    /// Edge check resolution (m).
    pub resolution: f64,
    /// Offer the plane itself as HBFMT*'s sub-space (e = d = 2, which sec. 6.1.1 allows).
    pub hierarchical: bool,
}

impl PlaneProblem {
    /// A plane of `size` with `obstacles`, from `start` to `goal`.
    pub fn new(size: [f64; 2], obstacles: Vec<Rectangle>, start: [f64; 2], goal: [f64; 2]) -> Self {
        let dim = |name: &str, hi| Dimension {
            name: name.into(),
            lo: 0.0,
            hi,
            topology: Topology::Linear,
        };
        let space = StateSpace::new(
            vec![dim("x", size[0]), dim("y", size[1])],
            Metric::euclidean(2),
        )
        .expect("positive size");
        Self {
            space,
            obstacles,
            start,
            goal,
            resolution: 0.002 * size[0].max(size[1]),
            hierarchical: false,
        }
    }

    fn free(&self, p: &[f64]) -> bool {
        self.space.contains(p)
            && !self.obstacles.iter().any(|r| {
                (r.min[0]..=r.max[0]).contains(&p[0]) && (r.min[1]..=r.max[1]).contains(&p[1])
            })
    }
}

impl Problem for PlaneProblem {
    fn space(&self) -> &StateSpace {
        &self.space
    }

    fn start(&self) -> &[f64] {
        &self.start
    }

    fn goal(&self) -> &[f64] {
        &self.goal
    }

    fn complete(&self, x: &mut [f64], counters: &mut Counters) -> bool {
        counters.collision_checks += 1;
        self.free(x)
    }

    fn cost(&self, a: &[f64], b: &[f64]) -> f64 {
        self.space.distance(a, b)
    }

    fn hierarchy(&self) -> Option<Hierarchy<'_>> {
        self.hierarchical.then(|| Hierarchy {
            sub: self,
            embedding: vec![0, 1],
        })
    }

    fn motion_valid(&self, a: &[f64], b: &[f64], counters: &mut Counters) -> bool {
        let length = self.cost(a, b);
        straight_line_free(&self.space, a, b, length, self.resolution, counters, |p| {
            self.free(p)
        })
    }
}
