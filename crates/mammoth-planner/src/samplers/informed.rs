//! Informed sampling (Gammell et al. 2014) for the metrics of [`crate::Metric`]: once a path of
//! cost c is known, only states x with h(start, x) + h(x, goal) < c can improve it, h being the
//! space's metric (an admissible estimate of the cost: for the rover, eq. 6.2 without its thigh
//! term).
//!
//! The metric is a weighted sum of group norms, and each group's own informed set has a closed
//! form that can be drawn from directly: the prolate hyperspheroid with the start and goal as
//! foci for a Euclidean group of two or more dimensions (the body's x-y), an interval for a
//! linear dimension, an arc for a circular one (the yaw). What has no closed form is their sum:
//! a draw takes each group from its set given the rest of the budget (c less the other groups'
//! least share, their start-goal distances), which gives a superset, and is drawn again until it
//! lies in the informed set itself. Where a group's set hardly meets the sampling bounds (a
//! dimension fixed to a value), that group's candidate is drawn uniformly within the bounds
//! instead, and the same test keeps every sample inside the informed set. A sample takes at
//! most [`MAX_DRAWS_PER_SAMPLE`] candidates. For the abstract problems' Euclidean cost (one
//! group over every dimension) each candidate is drawn from the prolate hyperspheroid itself,
//! and only those outside the space's bounds are drawn again.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::base::space::Topology;
use crate::{Deadline, Problem};

/// Draws between two looks at the deadline.
const DRAWS_PER_LOOK: usize = 1024;

/// Candidates one sample may take: past this many the informed set counts as too small to
/// sample, and the planner stops as it does when nothing can beat its path (never a uniform
/// sample instead). The rover's set at 1.02 c_min accepts 0.01-0.2 % of its candidates
/// (tests/hardening.rs), 500 to 10,000 draws a sample.
pub const MAX_DRAWS_PER_SAMPLE: usize = 1 << 20;

/// One group of the metric, as the informed set needs it.
#[derive(Clone, Debug)]
struct Group {
    dims: Vec<usize>,
    weight: f64,
    /// The group's start-goal distance, weighted (its least share of any path's estimate).
    least: f64,
}

/// The informed set of one problem's start and goal.
#[derive(Clone, Debug)]
pub struct InformedSet {
    groups: Vec<Group>,
    /// Dimensions in no group: drawn uniformly.
    free: Vec<usize>,
    start: Vec<f64>,
    goal: Vec<f64>,
    /// h(start, goal).
    least: f64,
}

/// What one informed draw took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DrawCount {
    /// Candidates drawn.
    pub drawn: u64,
    /// Of them, in the informed set.
    pub accepted: u64,
}

impl InformedSet {
    /// The informed set of `problem`'s start and goal.
    pub fn new(problem: &dyn Problem) -> Self {
        let space = problem.space();
        let d = space.dim();
        let start = problem.start()[..d].to_vec();
        let goal = problem.goal()[..d].to_vec();
        let mut grouped = vec![false; d];
        let groups: Vec<Group> = space
            .metric()
            .groups
            .iter()
            .map(|g| {
                for &i in &g.dims {
                    grouped[i] = true;
                }
                let norm = g
                    .dims
                    .iter()
                    .map(|&i| space.difference(i, start[i], goal[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                Group {
                    dims: g.dims.clone(),
                    weight: g.weight,
                    least: g.weight * norm,
                }
            })
            .collect();
        let least = groups.iter().map(|g| g.least).sum();
        Self {
            groups,
            free: (0..d).filter(|&i| !grouped[i]).collect(),
            start,
            goal,
            least,
        }
    }

    /// h(start, goal): no path's estimate is below it.
    pub fn least(&self) -> f64 {
        self.least
    }

    /// Draw into `x[..dim]` a state of `problem`'s space, uniform over the states whose
    /// estimate h(start, x) + h(x, goal) is below `best` (over the whole space when `best` is
    /// not finite). False if `deadline` passed first, if nothing can beat `best`, or if
    /// [`MAX_DRAWS_PER_SAMPLE`] candidates all missed; `count` adds up the draws.
    pub fn sample(
        &self,
        problem: &dyn Problem,
        rng: &mut ChaCha8Rng,
        best: f64,
        x: &mut [f64],
        deadline: &Deadline,
        count: &mut DrawCount,
    ) -> bool {
        let space = problem.space();
        if !best.is_finite() {
            space.sample_uniform(rng, x);
            count.drawn += 1;
            count.accepted += 1;
            return true;
        }
        if best <= self.least {
            return false; // nothing can beat it
        }
        for _ in 0..MAX_DRAWS_PER_SAMPLE / DRAWS_PER_LOOK {
            for _ in 0..DRAWS_PER_LOOK {
                self.draw(problem, rng, best, x);
                count.drawn += 1;
                let inside = space.contains(&x[..space.dim()]);
                if inside
                    && space.distance(&self.start, &x[..space.dim()])
                        + space.distance(&x[..space.dim()], &self.goal)
                        < best
                {
                    count.accepted += 1;
                    return true;
                }
            }
            if deadline.expired() {
                return false;
            }
        }
        false
    }

    /// One candidate from the product of the groups' own informed sets.
    fn draw(&self, problem: &dyn Problem, rng: &mut ChaCha8Rng, best: f64, x: &mut [f64]) {
        let space = problem.space();
        let dims = space.dims();
        for &i in &self.free {
            x[i] = dims[i].lo + (dims[i].hi - dims[i].lo) * rng.random::<f64>();
        }
        for g in &self.groups {
            // The group's sum of distances to the foci, in its own units.
            let budget = (best - (self.least - g.least)) / g.weight;
            let circular = g
                .dims
                .iter()
                .any(|&i| dims[i].topology == Topology::Circular);
            match g.dims[..] {
                [i] if circular => {
                    let delta = space.difference(i, self.start[i], self.goal[i]);
                    let length = budget.min(std::f64::consts::TAU);
                    let v = if budget >= std::f64::consts::TAU - delta.abs() {
                        rng.random::<f64>() * std::f64::consts::TAU
                    } else {
                        let sign = if delta < 0.0 { -1.0 } else { 1.0 };
                        let e = 0.5 * (length - delta.abs());
                        self.start[i] - sign * e + sign * rng.random::<f64>() * length
                    };
                    x[i] = crate::base::space::wrap_pi(v);
                }
                [i] => {
                    let (a, b) = (self.start[i], self.goal[i]);
                    let e = 0.5 * (budget - (b - a).abs());
                    let lo = (a.min(b) - e).max(dims[i].lo);
                    let hi = (a.max(b) + e).min(dims[i].hi);
                    x[i] = if lo < hi {
                        lo + (hi - lo) * rng.random::<f64>()
                    } else {
                        dims[i].lo + (dims[i].hi - dims[i].lo) * rng.random::<f64>()
                    };
                }
                _ if circular || self.group_box_is_mostly_out(problem, g, budget) => {
                    for &i in &g.dims {
                        x[i] = dims[i].lo + (dims[i].hi - dims[i].lo) * rng.random::<f64>();
                    }
                }
                _ => self.draw_spheroid(g, budget, rng, x),
            }
        }
    }

    /// Whether a Euclidean group's spheroid mostly lies outside the sampling bounds (under a
    /// tenth of its bounding box inside), as when one of its dimensions is fixed.
    fn group_box_is_mostly_out(&self, problem: &dyn Problem, g: &Group, budget: f64) -> bool {
        let dims = problem.space().dims();
        let half = 0.5 * budget;
        let mut share = 1.0;
        for &i in &g.dims {
            let mid = 0.5 * (self.start[i] + self.goal[i]);
            let (lo, hi) = (mid - half, mid + half);
            let inside = (hi.min(dims[i].hi) - lo.max(dims[i].lo)).max(0.0);
            share *= inside / (hi - lo).max(f64::MIN_POSITIVE);
        }
        share < 0.1
    }

    /// A point uniform in the prolate hyperspheroid of group `g`: foci at the start and goal,
    /// the sum of distances to them at most `budget`.
    fn draw_spheroid(&self, g: &Group, budget: f64, rng: &mut ChaCha8Rng, x: &mut [f64]) {
        let k = g.dims.len();
        let a: Vec<f64> = g.dims.iter().map(|&i| self.start[i]).collect();
        let b: Vec<f64> = g.dims.iter().map(|&i| self.goal[i]).collect();
        let focal = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (q - p).powi(2))
            .sum::<f64>()
            .sqrt();
        let major = 0.5 * budget;
        let minor = (major * major - 0.25 * focal * focal).max(0.0).sqrt();
        // Uniform in the unit ball: a Gaussian direction, a radius u^(1/k).
        let mut ball: Vec<f64> = (0..k).map(|_| StandardNormal.sample(rng)).collect();
        let norm = ball.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        let radius = rng.random::<f64>().powf(1.0 / k as f64);
        for v in &mut ball {
            *v *= radius / norm;
        }
        ball[0] *= major;
        for v in &mut ball[1..] {
            *v *= minor;
        }
        // Turn the first axis onto the start-goal direction: the reflection that swaps e1 and
        // that direction (the spheroid is symmetric about its axis, so any such map will do).
        if focal > 0.0 {
            let u: Vec<f64> = a.iter().zip(&b).map(|(p, q)| (q - p) / focal).collect();
            let mut v = u.clone();
            v[0] -= 1.0;
            let vv: f64 = v.iter().map(|c| c * c).sum();
            if vv > 1e-24 {
                let dot: f64 = v.iter().zip(&ball).map(|(p, q)| p * q).sum();
                for (c, vi) in ball.iter_mut().zip(&v) {
                    *c -= 2.0 * dot / vv * vi;
                }
            }
        }
        for (j, &i) in g.dims.iter().enumerate() {
            x[i] = 0.5 * (a[j] + b[j]) + ball[j];
        }
    }
}
