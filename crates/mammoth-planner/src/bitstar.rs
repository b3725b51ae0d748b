//! BIT* (Gammell, Srinivasa and Barfoot 2015): batches of samples searched in order of
//! estimated solution cost through an edge queue, with k-nearest neighbourhoods, lazy
//! collision checks, and informed sampling and sample pruning once a solution exists.
//!
//! Simplifications, stated: tree vertices are not pruned (only samples), and queue entries keep
//! the key they were pushed with; a popped entry is re-checked against the current costs.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

use crate::fmt::Query;
use crate::incremental::GrowingTree;
use crate::informed::{DrawCount, InformedSet};
use crate::ranked::Ranked;
use crate::{PlanOutcome, PlannerConfig, Problem, k_rrt};

#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Sample,
    Vertex,
    Pruned,
}

/// BIT*, until the time limit or `c.samples` samples.
pub fn bit_star(problem: &dyn Problem, c: &PlannerConfig) -> PlanOutcome {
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
    let mut role = vec![Role::Vertex];
    let goal = tree.add(problem.goal());
    role.push(Role::Sample);
    let h = |t: &GrowingTree<'_>, i: usize| space.distance(t.state(i), problem.goal());
    let g_hat = |t: &GrowingTree<'_>, i: usize| space.distance(problem.start(), t.state(i));
    let mut best = f64::INFINITY;
    let mut history = Vec::new();
    let mut failed: HashSet<(u32, u32)> = HashSet::new();
    let mut old = vec![false; 2];
    let mut drawn = 0usize;
    let mut x = vec![0.0; stride];
    let set = InformedSet::new(problem);
    let mut draws = DrawCount::default();
    'batches: while !deadline.expired() && drawn < c.samples.max(1) {
        // New batch: prune samples that cannot help, add informed samples.
        if best.is_finite() {
            for (i, r) in role.iter_mut().enumerate() {
                if *r == Role::Sample && g_hat(&tree, i) + h(&tree, i) >= best {
                    *r = Role::Pruned;
                }
            }
        }
        let mut added = 0;
        while added < c.batch_size && drawn < c.samples.max(1) {
            if deadline.expired() {
                break 'batches;
            }
            drawn += 1;
            if !set.sample(problem, &mut rng, best, &mut x, &deadline, &mut draws) {
                break 'batches;
            }
            if problem.complete(&mut x, &mut counters) {
                tree.add(&x);
                role.push(Role::Sample);
                old.push(false);
                added += 1;
            }
        }
        let n = role.iter().filter(|r| **r != Role::Pruned).count();
        let k = k_rrt(d, n as f64);
        let mut vertex_queue: BinaryHeap<Reverse<Ranked<(u32, u32)>>> = BinaryHeap::new();
        for (v, r) in role.iter().enumerate() {
            if *r == Role::Vertex {
                vertex_queue.push(Reverse(Ranked(tree.cost[v] + h(&tree, v), (v as u32, 0))));
            }
        }
        let mut edge_queue: BinaryHeap<Reverse<Ranked<(u32, u32)>>> = BinaryHeap::new();
        loop {
            if deadline.expired() {
                break 'batches;
            }
            // Expand vertices while the best vertex could still give a better edge.
            while let Some(Reverse(Ranked(vk, (v, _)))) = vertex_queue.peek().copied() {
                let edge_best = edge_queue.peek().map_or(f64::INFINITY, |Reverse(k)| k.0);
                if vk > edge_best {
                    break;
                }
                vertex_queue.pop();
                let v = v as usize;
                counters.nearest_queries += 1;
                let near = tree
                    .index
                    .nearest(space, space.metric(), tree.state(v), k, Some(v));
                for (bound, w) in near {
                    let key = tree.cost[v] + bound + h(&tree, w);
                    let promising = g_hat(&tree, v) + bound + h(&tree, w) < best;
                    let wanted = match role[w] {
                        Role::Sample => promising,
                        // Rewiring candidates only from vertices new to this batch.
                        Role::Vertex => {
                            !old[v]
                                && promising
                                && tree.parent[w] as usize != v
                                && tree.parent[v] as usize != w
                                && tree.cost[v] + bound < tree.cost[w]
                        }
                        Role::Pruned => false,
                    };
                    if wanted {
                        edge_queue.push(Reverse(Ranked(key, (v as u32, w as u32))));
                    }
                }
                old[v] = true;
            }
            let Some(Reverse(Ranked(_, (v, w)))) = edge_queue.pop() else {
                break;
            };
            let (v, w) = (v as usize, w as usize);
            let key = tree.cost[v] + tree.arc_bound(v, w) + h(&tree, w);
            if key >= best {
                // Nothing left in this batch can improve the solution.
                break;
            }
            if tree.cost[v] + tree.arc_bound(v, w) >= tree.cost[w]
                || failed.contains(&(v as u32, w as u32))
            {
                continue;
            }
            let arc = tree.arc(v, w);
            if g_hat(&tree, v) + arc + h(&tree, w) >= best || tree.cost[v] + arc >= tree.cost[w] {
                continue;
            }
            let valid = problem.motion_valid(tree.state(v), tree.state(w), &mut counters);
            if !valid {
                failed.insert((v as u32, w as u32));
                continue;
            }
            if role[w] == Role::Sample {
                role[w] = Role::Vertex;
                vertex_queue.push(Reverse(Ranked(
                    tree.cost[v] + arc + h(&tree, w),
                    (w as u32, 0),
                )));
            }
            tree.attach(w, v, tree.cost[v] + arc);
            if tree.cost[goal] < best {
                best = tree.cost[goal];
                history.push((deadline.elapsed_s(), best));
            }
        }
    }
    counters.sample_attempts += draws.drawn;
    let time_s = deadline.elapsed_s();
    let samples = role.iter().filter(|r| **r != Role::Pruned).count();
    if tree.connected(goal) {
        PlanOutcome {
            success: true,
            path: tree.path_to(goal),
            cost: tree.cost[goal],
            time_s,
            samples,
            counters,
            subspace_paths: 0,
            cost_history: history,
        }
    } else {
        PlanOutcome::failure(time_s, samples, counters)
    }
}
