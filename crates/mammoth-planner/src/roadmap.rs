//! The batch of samples the FMT* family plans over: states, their k-d tree, neighbourhoods
//! computed once per node when first needed, and edge collision results cached (lazy
//! collision checking, as FMT* intends).

use std::collections::HashMap;
use std::sync::Arc;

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

/// A neighbour of a node and the arc cost between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// The neighbour's node.
    pub node: u32,
    /// J between the two nodes (the arc cost is symmetric).
    pub cost: f64,
}

/// Samples with k-nearest neighbourhoods (computed up front on `threads` threads, since the
/// FMT* family visits nearly every node) and a cache of edge checks.
pub struct Roadmap<'p> {
    problem: &'p dyn Problem,
    stride: usize,
    states: Vec<f64>,
    tree: KdTree,
    k: usize,
    neighbours: Vec<Option<Arc<[Neighbour]>>>,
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
            neighbours: vec![None; n],
            edges: HashMap::new(),
            threads: threads.max(1),
            counters,
        };
        map.compute_neighbours(threads.max(1));
        map
    }

    /// Every node's neighbourhood, on `threads` threads (the result does not depend on them).
    fn compute_neighbours(&mut self, threads: usize) {
        let n = self.len();
        let this = &*self;
        let lists: Vec<Vec<Neighbour>> = if threads > 1 {
            use rayon::prelude::*;
            (0..n)
                .into_par_iter()
                .map(|i| this.find_neighbours(i))
                .collect()
        } else {
            (0..n).map(|i| this.find_neighbours(i)).collect()
        };
        for (i, list) in lists.into_iter().enumerate() {
            self.neighbours[i] = Some(list.into());
        }
        self.counters.nearest_queries += n as u64;
    }

    fn find_neighbours(&self, i: usize) -> Vec<Neighbour> {
        let space = self.problem.space();
        let x = self.state(i);
        self.tree
            .nearest(space, space.metric(), x, self.k, Some(i))
            .into_iter()
            .map(|(_, j)| Neighbour {
                node: j as u32,
                cost: self.problem.cost(x, self.state(j)),
            })
            .collect()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.neighbours.len()
    }

    /// Whether there is no node.
    pub fn is_empty(&self) -> bool {
        self.neighbours.is_empty()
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
    pub fn neighbours(&mut self, i: usize) -> Arc<[Neighbour]> {
        if let Some(n) = &self.neighbours[i] {
            return n.clone();
        }
        self.counters.nearest_queries += 1;
        let list: Arc<[Neighbour]> = self.find_neighbours(i).into();
        self.neighbours[i] = Some(list.clone());
        list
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
