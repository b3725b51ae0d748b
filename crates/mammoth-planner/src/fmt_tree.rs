//! One Fast Marching Tree T = (V, E, H, W) over a [`Roadmap`] and its expansion (Alg. 3,
//! Alg. 4), shared by FMT*, BFMT* and HBFMT*.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use crate::ranked::Ranked;
use crate::{Metric, Roadmap};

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
    parent: Vec<u32>,
    open: BinaryHeap<Reverse<Ranked<u32>>>,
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
        let mut open = BinaryHeap::new();
        open.push(Reverse(Ranked(0.0, root as u32)));
        Self {
            root,
            status,
            cost,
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
        // Each unvisited neighbour's best open neighbour. Nodes joining in this expansion are
        // not open yet, so these do not depend on one another and their edges can be checked
        // together.
        // Every open node costs at least the cheapest open one, and no neighbour after position
        // j costs less than floors[j] to reach: once floor + floors[j] reaches the best so far,
        // nothing later can beat it (float addition is monotone, so this is exact).
        let floor = self.best_open().map_or(self.cost[z], |b| self.cost[b]);
        let mut candidates: Vec<(usize, usize, f64)> = Vec::new();
        for &x in map.neighbours(z).nodes {
            let x = x as usize;
            if self.status[x] != Status::Unvisited {
                continue;
            }
            let near = map.neighbours(x);
            let mut best: Option<(f64, usize)> = None;
            for (j, &y) in near.nodes.iter().enumerate() {
                if let Some((b, _)) = best
                    && floor + near.floors[j] >= b
                {
                    break;
                }
                let y = y as usize;
                if self.status[y] != Status::Open {
                    continue;
                }
                let c = self.cost[y] + near.costs[j];
                if best.is_none_or(|(b, _)| c < b) {
                    best = Some((c, y));
                }
            }
            if let Some((c, y)) = best {
                candidates.push((x, y, c));
            }
        }
        let pairs: Vec<(usize, usize)> = candidates.iter().map(|&(x, y, _)| (y, x)).collect();
        let free = map.edges_free(&pairs);
        let mut joined = Vec::new();
        for (&(x, y, c), free) in candidates.iter().zip(free) {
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
        for x in joined {
            self.status[x] = Status::Open;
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
                }
            }
            queue.extend(children[v].iter().map(|&c| c as usize));
        }
    }
}
