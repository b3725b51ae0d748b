//! BIT* (Gammell, Srinivasa and Barfoot 2015, Algs 1-3), k-nearest version.
//!
//! - Batches: each adds `batch_size` samples, drawn from the informed set of the best cost so
//!   far ([`crate::informed`]), after pruning (Alg. 2): samples that cannot beat it go, tree
//!   vertices whose estimate f^(v) = g^(v) + h^(v) exceeds it go with their edges, and the
//!   vertices this cuts off that could still help come back as samples.
//! - Two queues ordered by the heuristic estimate with the tree's current costs: vertices by
//!   g_T(v) + h^(v), edges by g_T(v) + c^(v, x) + h^(x). A vertex is expanded (Alg. 3) while
//!   its key is no worse than the best edge's: edges to its k nearest samples, and, for a
//!   vertex new to the batch, rewiring edges to its k nearest vertices.
//! - Lazy edge evaluation: an edge's true cost and collision check come only when it is popped
//!   and its estimate can still improve both the solution and its target's cost-to-come; a
//!   batch ends when the best edge's key cannot beat the solution.
//! - k = e (1 + 1/d) log q over the q samples and vertices left (the paper's k-nearest form).
//!
//! Where this differs from the paper: when a rewire lowers the cost of a branch, the queue
//! entries of its vertices are pushed again with their new keys and the old ones skipped when
//! they come up (the paper's queues are ordered by current costs; this is that order, kept by
//! re-insertion instead of re-sorting). Edges found in collision are remembered and never
//! tried again (as OMPL's BIT* does). The number of samples `samples` bounds the samples drawn
//! in all.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

use crate::datastructures::ranked::Ranked;
use crate::planners::fmt::Query;
use crate::planners::incremental::GrowingTree;
use crate::samplers::informed::{DrawCount, InformedSet};
use crate::{PlanOutcome, PlannerConfig, Problem, k_rrt};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Sample,
    Vertex,
    Pruned,
}

type Queue<T> = BinaryHeap<Reverse<Ranked<T>>>;

/// The search's state between batches.
struct Search<'p> {
    problem: &'p dyn Problem,
    tree: GrowingTree<'p>,
    role: Vec<Role>,
    /// In the tree when the batch began (V_old): no rewiring edges from these.
    old: Vec<bool>,
    /// Expanded in this batch.
    expanded: Vec<bool>,
    /// The targets of the edges each vertex queued in this batch (re-queued when its cost
    /// falls).
    queued: Vec<Vec<u32>>,
    vertex_queue: Queue<u32>,
    edge_queue: Queue<(u32, u32)>,
    /// Edges found in collision.
    failed: HashSet<(u32, u32)>,
    goal: usize,
    best: f64,
}

impl<'p> Search<'p> {
    /// The start as the tree's root and the goal as its first sample.
    fn new(problem: &'p dyn Problem) -> Self {
        let mut s = Self {
            problem,
            tree: GrowingTree::new(problem, problem.start()),
            role: vec![Role::Vertex],
            old: vec![false],
            expanded: vec![false],
            queued: vec![Vec::new()],
            vertex_queue: BinaryHeap::new(),
            edge_queue: BinaryHeap::new(),
            failed: HashSet::new(),
            goal: 0,
            best: f64::INFINITY,
        };
        s.goal = s.add_sample(problem.goal());
        s
    }

    /// Add the complete state `x` as a sample; its index.
    fn add_sample(&mut self, x: &[f64]) -> usize {
        let i = self.tree.add(x);
        self.role.push(Role::Sample);
        self.old.push(false);
        self.expanded.push(false);
        self.queued.push(Vec::new());
        i
    }

    /// Queue vertex `v` at its key as it stands.
    fn push_vertex(&mut self, v: usize) {
        let key = self.vertex_key(v);
        self.vertex_queue.push(Reverse(Ranked(key, v as u32)));
    }

    /// h^(x): the metric to the goal.
    fn h(&self, i: usize) -> f64 {
        self.problem
            .space()
            .distance(self.tree.state(i), self.problem.goal())
    }

    /// g^(x): the metric from the start.
    fn g_hat(&self, i: usize) -> f64 {
        self.problem
            .space()
            .distance(self.problem.start(), self.tree.state(i))
    }

    fn vertex_key(&self, v: usize) -> f64 {
        self.tree.cost[v] + self.h(v)
    }

    fn edge_key(&self, v: usize, x: usize) -> f64 {
        self.tree.cost[v] + self.tree.arc_bound(v, x) + self.h(x)
    }

    fn push_edge(&mut self, v: usize, x: usize) {
        let key = self.edge_key(v, x);
        self.edge_queue
            .push(Reverse(Ranked(key, (v as u32, x as u32))));
        self.queued[v].push(x as u32);
    }

    /// Alg. 2: drop what cannot beat `best`; vertices cut off come back as samples if they
    /// still could.
    fn prune(&mut self) {
        let best = self.best;
        let n = self.role.len();
        for i in 0..n {
            if self.role[i] == Role::Sample && self.g_hat(i) + self.h(i) >= best {
                self.role[i] = Role::Pruned;
                self.tree.index.remove(i);
            }
        }
        // The solution's own vertices stay (their estimates are at most its cost, but rounding
        // could put one a bit above).
        let mut on_path = vec![false; n];
        let mut u = self.goal;
        while self.tree.connected(u) && u != 0 {
            on_path[u] = true;
            u = self.tree.parent[u] as usize;
        }
        for (v, &kept) in on_path.iter().enumerate().skip(1) {
            if kept || self.role[v] != Role::Vertex || self.g_hat(v) + self.h(v) <= best {
                continue;
            }
            for u in self.tree.detach(v) {
                if u != v && self.g_hat(u) + self.h(u) < best {
                    self.role[u] = Role::Sample;
                } else {
                    self.role[u] = Role::Pruned;
                    self.tree.index.remove(u);
                }
            }
        }
    }

    /// Alg. 3.
    fn expand(&mut self, v: usize, k: usize) {
        self.expanded[v] = true;
        let space = self.problem.space();
        let near = self
            .tree
            .index
            .nearest(space, space.metric(), self.tree.state(v), k, Some(v));
        let g_hat_v = self.g_hat(v);
        for (bound, w) in near {
            let promising = g_hat_v + bound + self.h(w) < self.best;
            let wanted = match self.role[w] {
                Role::Sample => promising,
                Role::Vertex => {
                    !self.old[v]
                        && promising
                        && self.tree.parent[w] as usize != v
                        && self.tree.parent[v] as usize != w
                        && self.tree.cost[v] + bound < self.tree.cost[w]
                }
                Role::Pruned => false,
            };
            if wanted {
                self.push_edge(v, w);
            }
        }
    }

    /// `w`'s branch got cheaper: queue its vertices and their edges again at their new keys.
    fn requeue_branch(&mut self, w: usize) {
        for u in self.tree.branch(w) {
            if self.expanded[u] {
                let targets = std::mem::take(&mut self.queued[u]);
                for &x in &targets {
                    let key = self.edge_key(u, x as usize);
                    self.edge_queue.push(Reverse(Ranked(key, (u as u32, x))));
                }
                self.queued[u] = targets;
            } else {
                self.push_vertex(u);
            }
        }
    }

    /// The best vertex key still current (stale entries dropped).
    fn best_vertex(&mut self) -> Option<(f64, usize)> {
        while let Some(&Reverse(Ranked(key, v))) = self.vertex_queue.peek() {
            let v = v as usize;
            if self.role[v] == Role::Vertex && !self.expanded[v] && key == self.vertex_key(v) {
                return Some((key, v));
            }
            self.vertex_queue.pop();
        }
        None
    }

    /// The best edge key still current (stale entries dropped).
    fn best_edge(&mut self) -> Option<(f64, usize, usize)> {
        while let Some(&Reverse(Ranked(key, (v, x)))) = self.edge_queue.peek() {
            let (v, x) = (v as usize, x as usize);
            if self.role[v] == Role::Vertex && key == self.edge_key(v, x) {
                return Some((key, v, x));
            }
            self.edge_queue.pop();
        }
        None
    }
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
    let mut s = Search::new(problem);
    let mut history = Vec::new();
    let mut drawn = 0usize;
    let mut x = vec![0.0; stride];
    let set = InformedSet::new(problem);
    let mut draws = DrawCount::default();
    let mut k = 1;
    'search: while !deadline.expired() {
        if s.best_vertex().is_none() && s.best_edge().is_none() {
            // A new batch (Alg. 1, lines 3-7).
            if drawn >= c.samples.max(1) {
                break;
            }
            if s.best.is_finite() {
                s.prune();
            }
            let mut added = 0;
            while added < c.batch_size && drawn < c.samples.max(1) {
                if deadline.expired() {
                    break 'search;
                }
                drawn += 1;
                if !set.sample(problem, &mut rng, s.best, &mut x, &deadline, &mut draws) {
                    break 'search; // out of time, or nothing can beat the path found
                }
                if problem.complete(&mut x, &mut counters) {
                    s.add_sample(&x);
                    added += 1;
                }
            }
            let mut live = 0;
            for v in 0..s.role.len() {
                s.expanded[v] = false;
                s.queued[v].clear();
                s.old[v] = s.role[v] == Role::Vertex;
                live += usize::from(s.role[v] != Role::Pruned);
                if s.role[v] == Role::Vertex {
                    s.push_vertex(v);
                }
            }
            k = k_rrt(d, live as f64);
            continue;
        }
        // Expand vertices while the best of them could give an edge as good as the best queued.
        while let Some((vk, v)) = s.best_vertex() {
            let edge = s.best_edge().map_or(f64::INFINITY, |e| e.0);
            if vk > edge {
                break;
            }
            s.vertex_queue.pop();
            counters.nearest_queries += 1;
            s.expand(v, k);
            if deadline.expired() {
                break 'search;
            }
        }
        let Some((key, v, w)) = s.best_edge() else {
            continue;
        };
        s.edge_queue.pop();
        if key >= s.best {
            // Nothing queued can improve the solution: the batch is done.
            s.edge_queue.clear();
            s.vertex_queue.clear();
            continue;
        }
        // The lazy checks, cheapest first: the estimate through the true arc cost, then
        // whether it improves w, then the collision check.
        if s.tree.cost[v] + s.tree.arc_bound(v, w) >= s.tree.cost[w]
            || s.failed.contains(&(v as u32, w as u32))
        {
            continue;
        }
        let arc = s.tree.arc(v, w);
        if s.g_hat(v) + arc + s.h(w) >= s.best || s.tree.cost[v] + arc >= s.tree.cost[w] {
            continue;
        }
        if !problem.motion_valid(s.tree.state(v), s.tree.state(w), &mut counters) {
            s.failed.insert((v as u32, w as u32));
            continue;
        }
        let rewire = s.role[w] == Role::Vertex;
        if !rewire {
            s.role[w] = Role::Vertex;
            s.old[w] = false;
        }
        s.tree.attach(w, v, s.tree.cost[v] + arc);
        if rewire {
            s.requeue_branch(w);
        } else {
            s.push_vertex(w);
        }
        if s.tree.cost[s.goal] < s.best {
            s.best = s.tree.cost[s.goal];
            history.push((deadline.elapsed_s(), s.best));
        }
    }
    counters.sample_attempts += draws.drawn;
    let time_s = deadline.elapsed_s();
    let samples = s.role.iter().filter(|r| **r != Role::Pruned).count();
    if s.tree.connected(s.goal) {
        PlanOutcome {
            success: true,
            path: s.tree.path_to(s.goal),
            cost: s.tree.cost[s.goal],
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
