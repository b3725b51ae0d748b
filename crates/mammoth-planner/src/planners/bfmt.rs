//! BFMT* (Algs 2-4, Starek et al. 2015) with the FIRST, BEST and EXHAUSTIVE terminations and
//! singeing (Alg. 6).

use crate::planners::fmt::{Query, finish, roadmap_with};
use crate::{
    Deadline, FmtTree, Meeting, Metric, PlanOutcome, PlannerConfig, Problem, Roadmap, Status,
};

/// When BFMT* stops (sec. 6.1.2, sec. 6.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// As soon as the trees first meet.
    First,
    /// When the node being expanded is already closed in the other tree: the best meeting
    /// node can no longer improve.
    Best,
    /// Record each best path, singe around it, and go on until both open sets are empty.
    Exhaustive,
}

/// Singeing parameters for [`Termination::Exhaustive`].
#[derive(Clone, Debug)]
pub struct Singe {
    /// The metric of the radius.
    pub metric: Metric,
    /// r_singe.
    pub radius: f64,
}

/// Grow the two trees of BFMT* over `map` (node 0 = x_init, node 1 = x_goal). Returns the
/// paths found as node lists from 0 to 1, cheapest first.
pub(crate) fn bfmt_on(
    map: &mut Roadmap<'_>,
    termination: Termination,
    singe: Option<&Singe>,
    deadline: &Deadline,
) -> Vec<Vec<usize>> {
    let n = map.len();
    let mut trees = [FmtTree::new(n, 0), FmtTree::new(n, 1)];
    let mut paths: Vec<(f64, Vec<usize>)> = Vec::new();
    let mut meeting: Option<Meeting> = None;
    let mut side = 0usize;
    let mut z = 0usize;
    loop {
        let (a, b) = trees.split_at_mut(1);
        let (this, other) = if side == 0 {
            (&mut a[0], &b[0])
        } else {
            (&mut b[0], &a[0])
        };
        this.expand(map, z, Some(other), &mut meeting);
        let settled = other.status(z) == Status::Closed;
        if let Some(m) = meeting {
            let done = match termination {
                Termination::First => true,
                Termination::Best | Termination::Exhaustive => settled,
            };
            if done {
                paths.push((m.cost, join(&trees, m.node)));
                if termination != Termination::Exhaustive {
                    break;
                }
                if let Some(s) = singe {
                    for t in &mut trees {
                        t.singe(map, m.node, &s.metric, s.radius);
                    }
                }
                meeting = None;
            }
        }
        if deadline.expired() {
            // Out of time: a meeting not yet settled is still a feasible path.
            if let Some(m) = meeting {
                paths.push((m.cost, join(&trees, m.node)));
            }
            break;
        }
        // z <- argmin over the other tree's open set, then swap (Alg. 2, lines 18-19).
        let next = 1 - side;
        if let Some(zn) = trees[next].best_open() {
            side = next;
            z = zn;
        } else if let Some(zs) = trees[side].best_open() {
            z = zs;
        } else {
            // Both open sets empty: a meeting not yet settled is still the best there is.
            if let Some(m) = meeting {
                paths.push((m.cost, join(&trees, m.node)));
            }
            break;
        }
    }
    paths.sort_by(|a, b| a.0.total_cmp(&b.0));
    paths.into_iter().map(|(_, p)| p).collect()
}

/// Path(x, T) ∪ Path(x, T'): start ... x ... goal.
fn join(trees: &[FmtTree; 2], x: usize) -> Vec<usize> {
    let mut nodes = trees[0].branch(x);
    nodes.reverse();
    nodes.extend(trees[1].branch(x).into_iter().skip(1));
    nodes
}

/// BFMT* with `c.samples` uniform samples; EXHAUSTIVE singes with `c.r_singe` and returns the
/// cheapest of its paths.
pub fn bfmt_star(
    problem: &dyn Problem,
    termination: Termination,
    c: &PlannerConfig,
) -> PlanOutcome {
    let mut q = Query::new(c.seed, c.time_limit_s, c.threads);
    let mut map = roadmap_with(problem, c.samples, None, 1.0, &mut q);
    let deadline = q.deadline;
    let singe = Singe {
        metric: problem.singe_metric(),
        radius: c.r_singe,
    };
    let paths = bfmt_on(&mut map, termination, Some(&singe), &deadline);
    finish(problem, &map, paths.into_iter().next(), &deadline, 0)
}
