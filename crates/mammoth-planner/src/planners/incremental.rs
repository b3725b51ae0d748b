//! A growing tree shared by the anytime planners (RRT*, BIT*): states, a k-d tree of them,
//! parents, cost-to-come and children, with cost updates that follow a rewire down the branch.

use crate::{KdTree, Problem};

/// A growing set of states, some of them in a tree rooted at node 0.
pub struct GrowingTree<'p> {
    pub(crate) problem: &'p dyn Problem,
    stride: usize,
    states: Vec<f64>,
    pub(crate) index: KdTree,
    /// Cost-to-come (infinite for states not in the tree).
    pub(crate) cost: Vec<f64>,
    pub(crate) parent: Vec<u32>,
    children: Vec<Vec<u32>>,
}

impl<'p> GrowingTree<'p> {
    /// A tree holding only the root `root` (complete).
    pub fn new(problem: &'p dyn Problem, root: &[f64]) -> Self {
        let mut t = Self {
            problem,
            stride: problem.state_len(),
            states: Vec::new(),
            index: KdTree::for_space(problem.space()),
            cost: Vec::new(),
            parent: Vec::new(),
            children: Vec::new(),
        };
        t.add(root);
        t.cost[0] = 0.0;
        t
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.cost.len()
    }

    /// State `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.states[i * self.stride..(i + 1) * self.stride]
    }

    /// Add a state (not yet connected); returns its index.
    pub fn add(&mut self, x: &[f64]) -> usize {
        self.states.extend_from_slice(&x[..self.stride]);
        self.index.insert(x);
        self.cost.push(f64::INFINITY);
        self.parent.push(u32::MAX);
        self.children.push(Vec::new());
        self.len() - 1
    }

    /// Whether `i` is in the tree.
    pub fn connected(&self, i: usize) -> bool {
        self.cost[i].is_finite()
    }

    /// Arc cost between states.
    pub fn arc(&self, a: usize, b: usize) -> f64 {
        self.problem.cost(self.state(a), self.state(b))
    }

    /// Lower bound of the arc cost (the metric).
    pub fn arc_bound(&self, a: usize, b: usize) -> f64 {
        self.problem.space().distance(self.state(a), self.state(b))
    }

    /// Make `parent` the parent of `child` at cost-to-come `cost`, updating the costs of the
    /// child's branch.
    pub fn attach(&mut self, child: usize, parent: usize, cost: f64) {
        let old = self.parent[child];
        if old != u32::MAX {
            self.children[old as usize].retain(|&c| c as usize != child);
        }
        self.parent[child] = parent as u32;
        self.children[parent].push(child as u32);
        let delta = cost - self.cost[child];
        self.cost[child] = cost;
        if delta.is_finite() {
            let mut stack: Vec<u32> = self.children[child].clone();
            while let Some(c) = stack.pop() {
                self.cost[c as usize] += delta;
                stack.extend_from_slice(&self.children[c as usize]);
            }
        }
    }

    /// Take `v` and its branch out of the tree: each loses its parent, its children and its
    /// cost-to-come (infinite again). Returns them, `v` first.
    pub fn detach(&mut self, v: usize) -> Vec<usize> {
        let old = self.parent[v];
        if old != u32::MAX {
            self.children[old as usize].retain(|&c| c as usize != v);
        }
        let mut out = vec![v];
        let mut i = 0;
        while i < out.len() {
            let n = out[i];
            out.extend(self.children[n].drain(..).map(|c| c as usize));
            self.parent[n] = u32::MAX;
            self.cost[n] = f64::INFINITY;
            i += 1;
        }
        out
    }

    /// `v` and every node below it.
    pub fn branch(&self, v: usize) -> Vec<usize> {
        let mut out = vec![v];
        let mut i = 0;
        while i < out.len() {
            let n = out[i];
            out.extend(self.children[n].iter().map(|&c| c as usize));
            i += 1;
        }
        out
    }

    /// Nodes from the root to `i`.
    pub fn path_to(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut nodes = vec![i];
        while i != 0 {
            i = self.parent[i] as usize;
            nodes.push(i);
        }
        nodes.reverse();
        nodes.into_iter().map(|n| self.state(n).to_vec()).collect()
    }

    /// The largest metric distance across the space (between opposite corners, half a turn on
    /// circles): OMPL's "maximum extent".
    pub fn max_extent(&self) -> f64 {
        let space = self.problem.space();
        let lo: Vec<f64> = space.dims().iter().map(|d| d.lo).collect();
        let hi: Vec<f64> = space
            .dims()
            .iter()
            .map(|d| match d.topology {
                crate::Topology::Linear => d.hi,
                crate::Topology::Circular => d.lo + std::f64::consts::PI,
            })
            .collect();
        space.distance(&lo, &hi)
    }
}
