//! The batch of samples the FMT* family plans over: states, their k-d tree, neighbourhoods
//! computed once per node when first needed, and edge collision results cached (lazy
//! collision checking, as FMT* intends).

use std::collections::HashMap;

use crate::{Counters, KdTree, Problem};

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

/// The k nearest other nodes of one node, nearest first under the space's metric.
#[derive(Clone, Copy, Debug)]
pub struct Neighbourhood<'a> {
    /// The neighbours.
    pub nodes: &'a [u32],
    /// J between the node and each neighbour (the arc cost is symmetric).
    pub costs: &'a [f64],
    /// For each position, a floor under the arc cost of that neighbour and of every later one
    /// (the suffix minimum of min(distance, cost)), so that a scan for the cheapest parent can
    /// stop early.
    pub floors: &'a [f64],
}

/// Samples with k-nearest neighbourhoods (computed up front on `threads` threads, since the
/// FMT* family visits nearly every node, and stored flat, one array per field) and a cache of
/// edge checks.
pub struct Roadmap<'p> {
    problem: &'p dyn Problem,
    stride: usize,
    states: Vec<f64>,
    tree: KdTree,
    k: usize,
    /// Node i's neighbours are entries offsets[i]..offsets[i + 1].
    offsets: Vec<usize>,
    nodes: Vec<u32>,
    costs: Vec<f64>,
    floors: Vec<f64>,
    edges: HashMap<(u32, u32), bool>,
    threads: usize,
    /// Work done so far.
    pub counters: Counters,
}

impl<'p> Roadmap<'p> {
    /// A roadmap of complete `states` (flat, `state_len()` each) with neighbourhoods of `k`.
    pub fn new(
        problem: &'p dyn Problem,
        states: Vec<f64>,
        k: usize,
        counters: Counters,
        threads: usize,
    ) -> Self {
        let stride = problem.state_len();
        let n = states.len() / stride;
        let mut tree = KdTree::for_space(problem.space());
        for i in 0..n {
            tree.insert(&states[i * stride..(i + 1) * stride]);
        }
        let mut map = Self {
            problem,
            stride,
            states,
            tree,
            k: k.min(n.saturating_sub(1)).max(1),
            offsets: vec![0],
            nodes: Vec::new(),
            costs: Vec::new(),
            floors: Vec::new(),
            edges: HashMap::new(),
            threads: threads.max(1),
            counters,
        };
        map.compute_neighbours(threads.max(1));
        map
    }

    /// Every node's neighbourhood, on `threads` threads (the result does not depend on them).
    fn compute_neighbours(&mut self, threads: usize) {
        let n = (self.states.len() / self.stride) as u32;
        let this = &*self;
        // Queries in the tree's leaf order: consecutive queries visit the same parts of the
        // tree.
        let order = self.tree.leaf_order();
        let lists: Vec<Vec<(u32, f64, f64)>> = if threads > 1 {
            use rayon::prelude::*;
            order
                .par_iter()
                .map(|&i| this.find_neighbours(i as usize))
                .collect()
        } else {
            order
                .iter()
                .map(|&i| this.find_neighbours(i as usize))
                .collect()
        };
        let mut by_node: Vec<Vec<(u32, f64, f64)>> = vec![Vec::new(); n as usize];
        for (&i, list) in order.iter().zip(lists) {
            by_node[i as usize] = list;
        }
        let total = by_node.iter().map(Vec::len).sum();
        self.offsets = Vec::with_capacity(n as usize + 1);
        self.offsets.push(0);
        self.nodes = Vec::with_capacity(total);
        self.costs = Vec::with_capacity(total);
        self.floors = vec![0.0; total];
        for list in by_node {
            let start = self.nodes.len();
            let mut floor = f64::INFINITY;
            for (j, &(_, distance, cost)) in list.iter().enumerate().rev() {
                floor = floor.min(distance.min(cost));
                self.floors[start + j] = floor;
            }
            for (node, _, cost) in list {
                self.nodes.push(node);
                self.costs.push(cost);
            }
            self.offsets.push(self.nodes.len());
        }
        self.counters.nearest_queries += u64::from(n);
    }

    /// Node `i`'s k nearest: (node, metric distance, arc cost), nearest first.
    fn find_neighbours(&self, i: usize) -> Vec<(u32, f64, f64)> {
        let space = self.problem.space();
        let x = self.state(i);
        self.tree
            .nearest(space, space.metric(), x, self.k, Some(i))
            .into_iter()
            .map(|(d, j)| (j as u32, d, self.problem.cost(x, self.state(j))))
            .collect()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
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

    /// The k nearest other nodes of `i`, nearest first, with their arc costs.
    pub fn neighbours(&self, i: usize) -> Neighbourhood<'_> {
        let r = self.offsets[i]..self.offsets[i + 1];
        Neighbourhood {
            nodes: &self.nodes[r.clone()],
            costs: &self.costs[r.clone()],
            floors: &self.floors[r],
        }
    }

    /// Arc cost between nodes.
    pub fn cost(&self, a: usize, b: usize) -> f64 {
        self.problem.cost(self.state(a), self.state(b))
    }

    /// Whether each motion of `pairs` is valid, in order (each pair checked once; the pairs
    /// not seen before are checked on the roadmap's threads, which changes no result).
    pub fn edges_free(&mut self, pairs: &[(usize, usize)]) -> Vec<bool> {
        let key = |&(a, b): &(usize, usize)| (a.min(b) as u32, a.max(b) as u32);
        let unknown: Vec<(usize, usize)> = pairs
            .iter()
            .filter(|p| !self.edges.contains_key(&key(p)))
            .copied()
            .collect();
        if self.threads > 1 && unknown.len() > 1 {
            use rayon::prelude::*;
            let this = &*self;
            let checked: Vec<(bool, Counters)> = unknown
                .par_iter()
                .map(|&(a, b)| {
                    let mut c = Counters::default();
                    let free = this
                        .problem
                        .motion_valid(this.state(a), this.state(b), &mut c);
                    (free, c)
                })
                .collect();
            for (p, (free, c)) in unknown.iter().zip(checked) {
                self.counters += c;
                self.edges.insert(key(p), free);
            }
        }
        pairs.iter().map(|&(a, b)| self.edge_free(a, b)).collect()
    }

    /// Whether the motion between nodes `a` and `b` is valid (checked once per pair).
    pub fn edge_free(&mut self, a: usize, b: usize) -> bool {
        let key = (a.min(b) as u32, a.max(b) as u32);
        if let Some(&free) = self.edges.get(&key) {
            return free;
        }
        let free = self.problem.motion_valid(
            &self.states[a * self.stride..(a + 1) * self.stride],
            &self.states[b * self.stride..(b + 1) * self.stride],
            &mut self.counters,
        );
        self.edges.insert(key, free);
        free
    }
}
