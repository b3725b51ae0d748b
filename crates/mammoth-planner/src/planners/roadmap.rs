//! The batch of samples the FMT* family plans over: states, their k-d tree, neighbourhoods
//! computed once per node when first needed, and edge collision results cached (lazy
//! collision checking, as FMT* intends).

use std::collections::HashMap;

use crate::{Counters, Deadline, KdTree, Problem};

/// k of the k-nearest FMT* variants (sec. 6.5.2): k = 2^d (e/d) log n, at least 1.
pub fn k_fmt(dim: usize, n: f64) -> usize {
    let d = dim as f64;
    let k = 2f64.powf(d) * (std::f64::consts::E / d) * n.max(1.0).ln();
    (k.ceil() as usize).max(1)
}

/// k of RRT* and BIT* (sec. 6.5.2): k = (e + e/d) log n, at least 1.
pub fn k_rrt(dim: usize, n: f64) -> usize {
    let e = std::f64::consts::E;
    let k = (e + e / dim as f64) * n.max(1.0).ln();
    (k.ceil() as usize).max(1)
}

/// The k nearest other nodes of one node (nearest under the space's metric), cheapest arc
/// first (ties by index), so that a scan for the cheapest parent can stop as soon as the arcs
/// left cannot beat the best so far.
#[derive(Clone, Copy, Debug)]
pub struct Neighbourhood<'a> {
    /// The neighbours.
    pub nodes: &'a [u32],
    /// J between the node and each neighbour (the arc cost is symmetric), never decreasing.
    pub costs: &'a [f64],
}

/// Nodes whose neighbourhoods are found between two looks at the deadline, at most.
const NEIGHBOUR_BLOCK: usize = 256;

/// Neighbours found between two looks at the deadline, at most: a block holds fewer nodes when k
/// is large (256 nodes of 1,062 neighbours each, 200,000 samples in 13 dimensions, took 0.09 s).
const NEIGHBOUR_SLOTS: usize = 16_384;

/// Nodes put into the k-d tree between two looks at the deadline.
const TREE_BLOCK: usize = 4096;

/// Samples with k-nearest neighbourhoods (found when first needed on one thread, as OMPL's
/// FMT* and BFMT* do, or all up front on several; stored flat, one array per field) and a
/// cache of edge checks.
pub struct Roadmap<'p> {
    problem: &'p dyn Problem,
    stride: usize,
    states: Vec<f64>,
    tree: KdTree,
    k: usize,
    /// Neighbours per node: node i's are entries i·m..(i + 1)·m.
    m: usize,
    nodes: Vec<u32>,
    costs: Vec<f64>,
    /// Whether each node's neighbourhood has been found.
    found: Vec<bool>,
    /// The query's deadline, for the neighbourhoods found along the way.
    deadline: Deadline,
    edges: HashMap<(u32, u32), bool>,
    threads: usize,
    /// Work done so far.
    pub counters: Counters,
}

impl<'p> Roadmap<'p> {
    /// A roadmap of complete `states` (flat, `state_len()` each) with neighbourhoods of `k`.
    /// Past `deadline` the states not yet indexed are dropped and the neighbourhoods left
    /// unfinished (every planner then stops at its first look at the deadline).
    pub fn new(
        problem: &'p dyn Problem,
        mut states: Vec<f64>,
        k: usize,
        counters: Counters,
        threads: usize,
        deadline: &Deadline,
    ) -> Self {
        let stride = problem.state_len();
        let mut tree = KdTree::for_space(problem.space());
        // A block at a time; past the deadline the states not yet in the index are dropped (the
        // start and the goal, nodes 0 and 1, are in the first block). Indexing 200,000 samples
        // drawn just inside a 1 s limit took 0.17 s on the 2-core VM.
        let total = states.len() / stride;
        let mut n = 0;
        while n < total {
            let end = (n + TREE_BLOCK).min(total);
            for i in n..end {
                tree.insert(&states[i * stride..(i + 1) * stride]);
            }
            n = end;
            if deadline.expired() {
                break;
            }
        }
        states.truncate(n * stride);
        let mut map = Self {
            problem,
            stride,
            states,
            tree,
            k: k.min(n.saturating_sub(1)).max(1),
            m: 0,
            nodes: Vec::new(),
            costs: Vec::new(),
            found: Vec::new(),
            deadline: *deadline,
            edges: HashMap::new(),
            threads: threads.max(1),
            counters,
        };
        map.make_room_for_neighbours();
        map
    }

    /// Room for every node's neighbourhood. With one thread none is found until it is needed
    /// ([`Roadmap::ensure_neighbours`]: BFMT* leaves a third of the 2-D maze's nodes
    /// unvisited); with more, all of them up front, spread over the threads (HBFMT* visits 95 %
    /// of trial 56's nodes, and found one by one they kept the second core idle: 0.99 s
    /// against 0.79 s). The paths do not depend on it; the nearest-neighbour query count does.
    fn make_room_for_neighbours(&mut self) {
        let n = self.len();
        let m = self.k.min(n.saturating_sub(1));
        self.m = m;
        self.nodes = vec![0u32; n * m];
        self.costs = vec![0.0; n * m];
        self.found = vec![false; n];
        if self.threads > 1 && m > 0 {
            self.find_all_neighbours();
        }
    }

    /// Every node's neighbourhood, on the roadmap's threads, written straight into the flat
    /// arrays, a block of nodes at a time and none after the deadline.
    fn find_all_neighbours(&mut self) {
        use rayon::prelude::*;
        let m = self.m;
        let block_nodes = (NEIGHBOUR_SLOTS / m).clamp(self.threads, NEIGHBOUR_BLOCK);
        let block = block_nodes * m;
        let mut nodes = std::mem::take(&mut self.nodes);
        let mut costs = std::mem::take(&mut self.costs);
        let mut done = 0;
        for (b, (nodes, costs)) in nodes
            .chunks_mut(block)
            .zip(costs.chunks_mut(block))
            .enumerate()
        {
            if self.deadline.expired() {
                break;
            }
            let first = b * block_nodes;
            let this = &*self;
            nodes
                .par_chunks_mut(m)
                .zip(costs.par_chunks_mut(m))
                .enumerate()
                .for_each(|(i, (nodes, costs))| this.fill(first + i, nodes, costs));
            done = first + nodes.len() / m;
        }
        self.nodes = nodes;
        self.costs = costs;
        for f in &mut self.found[..done] {
            *f = true;
        }
        self.counters.nearest_queries += done as u64;
    }

    /// Node `i`'s k nearest other nodes into `nodes` and their arc costs into `costs`,
    /// cheapest arc first (ties by index).
    fn fill(&self, i: usize, nodes: &mut [u32], costs: &mut [f64]) {
        let space = self.problem.space();
        let x = self.state(i);
        let found = self
            .tree
            .nearest_unordered(space, space.metric(), x, self.m, Some(i));
        debug_assert_eq!(found.len(), self.m);
        for (node, &(_, y)) in nodes.iter_mut().zip(&found) {
            *node = y as u32;
        }
        self.problem
            .costs_to(x, &self.states, self.stride, nodes, costs);
        // Arc costs are never negative, so their bits (above the index) order as
        // (cost, index) do; + 0.0 turns a -0.0 into 0.0.
        let mut keys: Vec<u128> = nodes
            .iter()
            .zip(costs.iter())
            .map(|(&y, &cost)| {
                let cost = cost + 0.0;
                debug_assert!(cost >= 0.0);
                (u128::from(cost.to_bits()) << 32) | u128::from(y)
            })
            .collect();
        keys.sort_unstable();
        for ((node, cost), key) in nodes.iter_mut().zip(costs.iter_mut()).zip(keys) {
            *node = key as u32;
            *cost = f64::from_bits((key >> 32) as u64);
        }
    }

    /// Find the neighbourhoods of the nodes in `wanted` not found yet, a block of them at a
    /// time, and none once the deadline has passed (the first block always).
    pub fn ensure_neighbours(&mut self, wanted: impl IntoIterator<Item = usize>) {
        let m = self.m;
        if m == 0 {
            return;
        }
        let todo: Vec<usize> = wanted.into_iter().filter(|&i| !self.found[i]).collect();
        let block = (NEIGHBOUR_SLOTS / m).max(1);
        for (b, nodes) in todo.chunks(block).enumerate() {
            if b > 0 && self.deadline.expired() {
                break;
            }
            self.find_neighbours(nodes);
        }
    }

    /// Whether node `i`'s neighbourhood has been found.
    pub fn has_neighbours(&self, i: usize) -> bool {
        self.m == 0 || self.found[i]
    }

    /// The neighbourhoods of `todo`'s nodes not yet found (a node named twice is found once),
    /// written straight into the flat arrays.
    fn find_neighbours(&mut self, todo: &[usize]) {
        let m = self.m;
        let mut nodes = std::mem::take(&mut self.nodes);
        let mut costs = std::mem::take(&mut self.costs);
        for &i in todo {
            if self.found[i] {
                continue;
            }
            self.fill(
                i,
                &mut nodes[i * m..(i + 1) * m],
                &mut costs[i * m..(i + 1) * m],
            );
            self.found[i] = true;
            self.counters.nearest_queries += 1;
        }
        self.nodes = nodes;
        self.costs = costs;
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.states.len() / self.stride
    }

    /// Whether there is no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The problem planned for.
    pub fn problem(&self) -> &'p dyn Problem {
        self.problem
    }

    /// Complete state of node `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.states[i * self.stride..(i + 1) * self.stride]
    }

    /// The k-d tree of the nodes.
    pub fn tree(&self) -> &KdTree {
        &self.tree
    }

    /// The k nearest other nodes of `i`, cheapest arc first, with their arc costs (found by
    /// [`Roadmap::ensure_neighbours`] first).
    pub fn neighbours(&self, i: usize) -> Neighbourhood<'_> {
        debug_assert!(
            self.m == 0 || self.found[i],
            "neighbourhood {i} not found yet"
        );
        let r = i * self.m..(i + 1) * self.m;
        Neighbourhood {
            nodes: &self.nodes[r.clone()],
            costs: &self.costs[r],
        }
    }

    /// Arc cost between nodes.
    pub fn cost(&self, a: usize, b: usize) -> f64 {
        self.problem.cost(self.state(a), self.state(b))
    }

    /// Threads the roadmap checks on.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The cached verdict on the motion between nodes `a` and `b`, if it was checked.
    pub fn cached_edge(&self, a: usize, b: usize) -> Option<bool> {
        self.edges.get(&Self::key(a, b)).copied()
    }

    /// Check the motion between nodes `a` and `b` without the cache; the work done comes back
    /// with the verdict, for [`Roadmap::record_edge`].
    pub fn check_edge(&self, a: usize, b: usize) -> (bool, Counters) {
        let mut c = Counters::default();
        let free = self
            .problem
            .motion_valid(self.state(a), self.state(b), &mut c);
        (free, c)
    }

    /// Cache a verdict of [`Roadmap::check_edge`] and count its work.
    pub fn record_edge(&mut self, a: usize, b: usize, free: bool, work: Counters) {
        self.counters += work;
        self.edges.insert(Self::key(a, b), free);
    }

    fn key(a: usize, b: usize) -> (u32, u32) {
        (a.min(b) as u32, a.max(b) as u32)
    }

    /// Whether the motion between nodes `a` and `b` is valid (checked once per pair).
    pub fn edge_free(&mut self, a: usize, b: usize) -> bool {
        if let Some(free) = self.cached_edge(a, b) {
            return free;
        }
        let (free, work) = self.check_edge(a, b);
        self.record_edge(a, b, free, work);
        free
    }
}
