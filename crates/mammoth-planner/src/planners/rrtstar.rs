//! RRT* (Karaman and Frazzoli 2011) with k-nearest rewiring and goal bias, and Informed RRT*
//! (Gammell et al. 2014), which once a solution exists samples only states whose admissible
//! cost estimate through them beats it ([`crate::informed`]: each metric group's own informed
//! set drawn directly, their sum by rejection).

use rand::RngExt;

use crate::planners::fmt::Query;
use crate::planners::incremental::GrowingTree;
use crate::samplers::informed::{DrawCount, InformedSet};
use crate::{PlanOutcome, PlannerConfig, Problem, k_rrt};

/// RRT* (or Informed RRT* with `informed`), until the time limit or `c.samples` iterations.
pub fn rrt_star(problem: &dyn Problem, c: &PlannerConfig, informed: bool) -> PlanOutcome {
    let Query {
        mut rng,
        deadline,
        mut counters,
        ..
    } = Query::new(c.seed, c.time_limit_s, c.threads);
    let space = problem.space();
    let d = space.dim();
    let stride = problem.state_len();
    let mut tree = GrowingTree::new(problem, problem.start());
    let set = InformedSet::new(problem);
    let mut draws = DrawCount::default();
    // OMPL's default range: a fifth of the space's maximum extent.
    let range = 0.2 * tree.max_extent();
    let goal = problem.goal();
    let mut goals: Vec<usize> = Vec::new();
    let mut best = f64::INFINITY;
    let mut history = Vec::new();
    let mut x = vec![0.0; stride];
    let mut new = vec![0.0; stride];
    let mut iterations = 0usize;
    while iterations < c.samples.max(1) && !deadline.expired() {
        iterations += 1;
        if rng.random::<f64>() < c.goal_bias {
            x.copy_from_slice(goal);
        } else {
            let bound = if informed { best } else { f64::INFINITY };
            if !set.sample(problem, &mut rng, bound, &mut x, &deadline, &mut draws) {
                break; // out of time, or nothing can beat the path found
            }
        }
        counters.nearest_queries += 1;
        let Some(&(dist, near)) = tree
            .index
            .nearest(space, space.metric(), &x, 1, None)
            .first()
        else {
            continue;
        };
        // Steer: at most `range` from the nearest node.
        let t = if dist > range { range / dist } else { 1.0 };
        space.interpolate(tree.state(near), &x, t, &mut new);
        let reached_goal = t == 1.0 && x[..d] == goal[..d];
        if !problem.complete(&mut new, &mut counters)
            || !problem.motion_valid(tree.state(near), &new, &mut counters)
        {
            continue;
        }
        counters.nearest_queries += 1;
        let k = k_rrt(d, (tree.len() + 1) as f64);
        let neighbours = tree.index.nearest(space, space.metric(), &new, k, None);
        // Choose the parent: cheapest cost-to-come through a valid motion (candidates sorted
        // by cost, so the first valid one wins and later ones need no check).
        let mut candidates: Vec<(f64, usize)> = neighbours
            .iter()
            .filter(|&&(_, j)| tree.connected(j))
            .map(|&(_, j)| (tree.cost[j] + problem.cost(tree.state(j), &new), j))
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let near_cost = tree.cost[near] + problem.cost(tree.state(near), &new);
        let mut parent = (near_cost, near);
        for &(cost, j) in &candidates {
            if cost >= near_cost {
                break;
            }
            if j == near || problem.motion_valid(tree.state(j), &new, &mut counters) {
                parent = (cost, j);
                break;
            }
        }
        let id = tree.add(&new);
        tree.attach(id, parent.1, parent.0);
        // Rewire.
        for &(_, j) in &neighbours {
            if j == parent.1 || !tree.connected(j) {
                continue;
            }
            let through = tree.cost[id] + tree.arc(id, j);
            if through < tree.cost[j] && problem.motion_valid(&new, tree.state(j), &mut counters) {
                tree.attach(j, id, through);
            }
        }
        if reached_goal {
            goals.push(id);
        }
        let now_best = goals
            .iter()
            .map(|&g| tree.cost[g])
            .fold(f64::INFINITY, f64::min);
        if now_best < best {
            best = now_best;
            history.push((deadline.elapsed_s(), best));
        }
    }
    counters.sample_attempts += draws.drawn;
    let time_s = deadline.elapsed_s();
    let samples = tree.len();
    match goals
        .iter()
        .min_by(|&&a, &&b| tree.cost[a].total_cmp(&tree.cost[b]))
    {
        Some(&g) => PlanOutcome {
            success: true,
            path: tree.path_to(g),
            cost: tree.cost[g],
            time_s,
            samples,
            counters,
            subspace_paths: 0,
            cost_history: history,
        },
        None => PlanOutcome::failure(time_s, samples, counters),
    }
}
