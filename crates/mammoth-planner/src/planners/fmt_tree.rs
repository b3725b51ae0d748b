//! One Fast Marching Tree T = (V, E, H, W) over a [`Roadmap`] and its expansion (Alg. 3,
//! Alg. 4), shared by FMT*, BFMT* and HBFMT*.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use crate::datastructures::ranked::Ranked;
use crate::{Counters, Metric, Roadmap};

/// Neighbours scanned between two tests of whether the cheapest-parent scan can stop.
const SCAN_CHUNK: usize = 8;

/// Where a node stands in one tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// In W: not yet reached.
    Unvisited,
    /// Connected this expansion; joins H when it ends.
    Joining,
    /// In H: on the wavefront.
    Open,
    /// Expanded; its cost is final.
    Closed,
    /// Taken out of H and W by singeing (Alg. 6).
    Singed,
}

/// A tree rooted at one node of the roadmap (Initialize, Alg. 4).
pub struct FmtTree {
    /// The root.
    pub root: usize,
    status: Vec<Status>,
    cost: Vec<f64>,
    /// Cost-to-come of the open nodes and infinity for every other, so that a scan for the
    /// cheapest open parent reads one array and needs no branch on the status.
    open_cost: Vec<f64>,
    parent: Vec<u32>,
    open: BinaryHeap<Reverse<Ranked<u32>>>,
}

/// An unvisited node, its best open neighbour and the verdict on the edge between them.
struct Candidate {
    x: usize,
    parent: usize,
    cost: f64,
    free: bool,
    /// The work of the check, if it was not cached.
    checked: Option<Counters>,
}

/// A node reached by both trees, with its cost through both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Meeting {
    /// The node x_collision.
    pub node: usize,
    /// Cost(x, T) + Cost(x, T').
    pub cost: f64,
}

impl FmtTree {
    /// H = {root}, W = every other node, E empty.
    pub fn new(n: usize, root: usize) -> Self {
        let mut status = vec![Status::Unvisited; n];
        let mut cost = vec![f64::INFINITY; n];
        status[root] = Status::Open;
        cost[root] = 0.0;
        let mut open_cost = vec![f64::INFINITY; n];
        open_cost[root] = 0.0;
        let mut open = BinaryHeap::new();
        open.push(Reverse(Ranked(0.0, root as u32)));
        Self {
            root,
            status,
            cost,
            open_cost,
            parent: vec![u32::MAX; n],
            open,
        }
    }

    /// The node's status.
    pub fn status(&self, i: usize) -> Status {
        self.status[i]
    }

    /// Whether the node is connected (open or closed).
    pub fn reached(&self, i: usize) -> bool {
        matches!(
            self.status[i],
            Status::Open | Status::Closed | Status::Joining
        )
    }

    /// Cost-to-come of node `i` (infinite if not reached).
    pub fn cost(&self, i: usize) -> f64 {
        self.cost[i]
    }

    /// The lowest-cost open node, if any (argmin over H).
    pub fn best_open(&mut self) -> Option<usize> {
        while let Some(Reverse(Ranked(_, i))) = self.open.peek().copied() {
            if self.status[i as usize] == Status::Open {
                return Some(i as usize);
            }
            self.open.pop();
        }
        None
    }

    /// Nodes from `i` back to the root.
    pub fn branch(&self, mut i: usize) -> Vec<usize> {
        let mut out = vec![i];
        while i != self.root {
            i = self.parent[i] as usize;
            out.push(i);
        }
        out
    }

    /// Expand(T, z) (Alg. 3): connect every unvisited neighbour x of z to its best open
    /// neighbour if that one edge is free (lazy collision checking); z leaves H and the new nodes
    /// join it. With `other`, keeps `meeting` at the cheapest node reached by both trees.
    pub fn expand(
        &mut self,
        map: &mut Roadmap<'_>,
        z: usize,
        other: Option<&FmtTree>,
        meeting: &mut Option<Meeting>,
    ) {
        // Each unvisited neighbour's best open neighbour, and whether that one edge is free.
        // Nodes joining in this expansion are not open yet, so these do not depend on one
        // another: they are worked out together (on the roadmap's threads, which changes no
        // result), then the new edge verdicts are cached in order.
        //
        // Every open node costs at least the cheapest open one, and the neighbours come
        // cheapest arc first: once floor + arc reaches the best so far, nothing later can beat
        // it (float addition is monotone, so this is exact).
        let floor = self.best_open().map_or(self.cost[z], |b| self.cost[b]);
        map.ensure_neighbours([z]);
        let unvisited: Vec<usize> = map
            .neighbours(z)
            .nodes
            .iter()
            .map(|&x| x as usize)
            .filter(|&x| self.status[x] == Status::Unvisited)
            .collect();
        map.ensure_neighbours(unvisited);
        let this = &*self;
        let shared = &*map;
        let connect = |x: u32| -> Option<Candidate> {
            let x = x as usize;
            // Past the deadline some neighbourhoods may not have been found.
            if this.status[x] != Status::Unvisited || !shared.has_neighbours(x) {
                return None;
            }
            let near = shared.neighbours(x);
            // A node that is not open costs infinity here, so it never becomes the best.
            let (mut cost, mut parent) = (f64::INFINITY, u32::MAX);
            // In chunks, with the stop tested on each chunk's cheapest arc: within a chunk the
            // neighbours past the point where the scan would have stopped cost at least the best
            // so far, so they change nothing.
            for (ys, arcs) in near
                .nodes
                .chunks(SCAN_CHUNK)
                .zip(near.costs.chunks(SCAN_CHUNK))
            {
                if floor + arcs[0] >= cost {
                    break;
                }
                for (&y, &arc) in ys.iter().zip(arcs) {
                    let c = this.open_cost[y as usize] + arc;
                    if c < cost {
                        (cost, parent) = (c, y);
                    }
                }
            }
            if parent == u32::MAX {
                return None;
            }
            let y = parent as usize;
            let (free, checked) = match shared.cached_edge(y, x) {
                Some(free) => (free, None),
                None => {
                    let (free, work) = shared.check_edge(y, x);
                    (free, Some(work))
                }
            };
            Some(Candidate {
                x,
                parent: y,
                cost,
                free,
                checked,
            })
        };
        let around = shared.neighbours(z).nodes;
        let candidates: Vec<Candidate> = if shared.threads() > 1 {
            use rayon::prelude::*;
            around
                .par_iter()
                .with_min_len(16)
                .filter_map(|&x| connect(x))
                .collect()
        } else {
            around.iter().filter_map(|&x| connect(x)).collect()
        };
        for c in &candidates {
            if let Some(work) = c.checked {
                map.record_edge(c.parent, c.x, c.free, work);
            }
        }
        let mut joined = Vec::new();
        for &Candidate {
            x,
            parent: y,
            cost: c,
            free,
            ..
        } in &candidates
        {
            if free {
                self.parent[x] = y as u32;
                self.cost[x] = c;
                self.status[x] = Status::Joining;
                joined.push(x);
                if let Some(o) = other
                    && o.reached(x)
                {
                    let total = c + o.cost(x);
                    if meeting.is_none_or(|m| total < m.cost) {
                        *meeting = Some(Meeting {
                            node: x,
                            cost: total,
                        });
                    }
                }
            }
        }
        self.status[z] = Status::Closed;
        self.open_cost[z] = f64::INFINITY;
        for x in joined {
            self.status[x] = Status::Open;
            self.open_cost[x] = self.cost[x];
            self.open.push(Reverse(Ranked(self.cost[x], x as u32)));
        }
    }

    /// SingeBranch (Alg. 6): every node within `radius` (under `metric`) of `from` or of its
    /// descendants leaves H and W.
    pub fn singe(&mut self, map: &Roadmap<'_>, from: usize, metric: &Metric, radius: f64) {
        let n = self.status.len();
        let mut children: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (i, &p) in self.parent.iter().enumerate() {
            if p != u32::MAX && self.reached(i) {
                children[p as usize].push(i as u32);
            }
        }
        let mut queue = VecDeque::from([from]);
        let space = map.problem().space();
        while let Some(v) = queue.pop_front() {
            for j in map.tree().within(space, metric, map.state(v), radius) {
                if matches!(self.status[j], Status::Open | Status::Unvisited) {
                    self.status[j] = Status::Singed;
                    self.open_cost[j] = f64::INFINITY;
                }
            }
            queue.extend(children[v].iter().map(|&c| c as usize));
        }
    }
}
