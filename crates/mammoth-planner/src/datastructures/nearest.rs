//! Nearest neighbours: a k-d tree whose pruning uses the problem's own metric.
//!
//! Why not a crate: the spatial-index crates (kiddo, rstar, ...) take Minkowski metrics over
//! R^n. The planner's metric mixes a Euclidean (x, y) group with weighted absolute differences
//! and an SO(2) yaw that wraps around (eq. 6.2), and singeing queries the same points under a
//! second metric. The tree here keeps a bounding box per node and prunes with
//! [`StateSpace::box_lower_bound`], which is exact for any [`Metric`] of that family and for
//! wrap-around dimensions. Points are inserted one by one (batch planners insert their samples
//! in random order, which keeps the tree balanced), so RRT* and BIT* use it too.

use crate::base::space::FlatMetric;
use crate::{Metric, StateSpace};

/// Points a leaf holds before it splits. In the 8-D rover space a k-nearest query (k = 662 of
/// 10,000) reads a large share of the points (38 % with leaves of 48), so fewer, larger leaves
/// cost less to walk: trial 56 takes 2 % fewer instructions with 96 than with 48, and no fewer
/// with 128 or 192.
const LEAF_SIZE: usize = 96;

/// The k smallest candidates offered so far (by distance, then index). Candidates are buffered
/// and cut back to the k smallest when the first k have gathered (so that pruning starts) and
/// then whenever 2k have, which costs O(1) per candidate instead of a heap's O(log k);
/// `bound` is the k-th distance at the last cut, never below the true k-th, so pruning with it
/// is exact. A candidate is one integer, the distance's bits above the index: distances are
/// never negative, and for those the integers order as (distance, index) do, so selection and
/// sorting compare integers.
struct Selection {
    k: usize,
    buffer: Vec<u128>,
    bound: f64,
}

impl Selection {
    fn new(k: usize) -> Self {
        Self {
            k,
            buffer: Vec::with_capacity(2 * k),
            bound: f64::INFINITY,
        }
    }

    #[inline]
    fn offer(&mut self, distance: f64, index: u32) {
        debug_assert!(distance >= 0.0);
        // + 0.0 turns a -0.0 into 0.0.
        let bits = (distance + 0.0).to_bits();
        self.buffer
            .push((u128::from(bits) << 32) | u128::from(index));
        // The first cut comes at k, so that pruning starts as soon as there is a bound.
        if self.buffer.len() >= 2 * self.k
            || (self.buffer.len() == self.k && self.bound.is_infinite())
        {
            self.cut();
        }
    }

    fn distance(key: u128) -> f64 {
        f64::from_bits((key >> 32) as u64)
    }

    fn cut(&mut self) {
        if self.k == 0 {
            self.buffer.clear();
            return;
        }
        if self.buffer.len() >= self.k {
            self.buffer.select_nth_unstable(self.k - 1);
            self.buffer.truncate(self.k);
            self.bound = Self::distance(self.buffer[self.k - 1]);
        }
    }
    /// (distance, index), nearest first.
    fn into_sorted(mut self) -> Vec<(f64, usize)> {
        self.cut();
        self.buffer.sort_unstable();
        self.pairs()
    }

    /// (distance, index), in no particular order.
    fn into_pairs(mut self) -> Vec<(f64, usize)> {
        self.cut();
        self.pairs()
    }

    fn pairs(&self) -> Vec<(f64, usize)> {
        self.buffer
            .iter()
            .map(|&key| (Self::distance(key), (key as u32) as usize))
            .collect()
    }
}

/// A leaf's points: their indices, and their coordinates one column per axis, so that the
/// distances to a block of them are computed axis by axis.
#[derive(Clone, Debug, Default)]
struct Leaf {
    items: Vec<u32>,
    columns: Vec<Vec<f64>>,
}

impl Leaf {
    fn push(&mut self, id: u32, p: &[f64]) {
        self.items.push(id);
        self.columns.resize(p.len(), Vec::new());
        for (c, &v) in self.columns.iter_mut().zip(p) {
            c.push(v);
        }
    }
}

/// Distances are computed for this many leaf points at a time: a whole leaf, so that each
/// axis's loop runs long (4 % faster on trial 56 than blocks of 16; the distances do not
/// depend on the bound, so the offers are the same).
const BLOCK: usize = LEAF_SIZE;

#[derive(Clone, Debug)]
enum Kind {
    Leaf(Leaf),
    Split {
        axis: usize,
        value: f64,
        left: u32,
        right: u32,
    },
}

#[derive(Clone, Debug)]
struct Node {
    kind: Kind,
    /// Offset of this node's box in `lo`/`hi`.
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// A k-d tree over points of a [`StateSpace`], identified by the index they were inserted with.
#[derive(Clone, Debug)]
pub struct KdTree {
    dim: usize,
    /// How much a unit along each axis counts (its metric weight): splits go across the axis
    /// whose weighted extent is largest, so that cheap axes (the hips) do not waste splits.
    scale: Vec<f64>,
    points: Vec<f64>,
    nodes: Vec<Node>,
    /// Points taken out ([`KdTree::remove`]): still stored, never returned. Empty until the
    /// first removal, so that searches of a tree nothing was taken from test nothing.
    removed: Vec<bool>,
}

impl KdTree {
    /// An empty tree for points of dimension `dim`, every axis weighted alike.
    pub fn new(dim: usize) -> Self {
        Self::with_scale(vec![1.0; dim])
    }

    /// An empty tree for the points of `space`, splitting by its metric's weights.
    pub fn for_space(space: &StateSpace) -> Self {
        let groups = &space.metric().groups;
        Self::with_scale(
            (0..space.dim())
                .map(|i| {
                    groups
                        .iter()
                        .find(|g| g.dims.contains(&i))
                        .map_or(0.0, |g| g.weight)
                })
                .collect(),
        )
    }

    fn with_scale(scale: Vec<f64>) -> Self {
        let dim = scale.len();
        Self {
            dim,
            scale,
            points: Vec::new(),
            removed: Vec::new(),
            nodes: vec![Node {
                kind: Kind::Leaf(Leaf::default()),
                lo: vec![f64::INFINITY; dim],
                hi: vec![f64::NEG_INFINITY; dim],
            }],
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len() / self.dim.max(1)
    }

    /// Whether the tree holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Point `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.points[i * self.dim..(i + 1) * self.dim]
    }

    /// Take point `i` out of every later search (BIT*'s pruning); its index stays taken.
    pub fn remove(&mut self, i: usize) {
        if self.removed.len() < self.len() {
            self.removed.resize(self.len(), false);
        }
        self.removed[i] = true;
    }

    /// Whether point `i` was taken out.
    fn is_removed(&self, i: usize) -> bool {
        self.removed.get(i).copied().unwrap_or(false)
    }

    /// Insert `p` (its first `dim` values); returns its index.
    pub fn insert(&mut self, p: &[f64]) -> usize {
        let id = self.len();
        self.points.extend_from_slice(&p[..self.dim]);
        let p = &p[..self.dim];
        let mut n = 0usize;
        loop {
            let node = &mut self.nodes[n];
            for (i, &v) in p.iter().enumerate() {
                node.lo[i] = node.lo[i].min(v);
                node.hi[i] = node.hi[i].max(v);
            }
            match &mut node.kind {
                Kind::Split {
                    axis,
                    value,
                    left,
                    right,
                } => n = if p[*axis] < *value { *left } else { *right } as usize,
                Kind::Leaf(leaf) => {
                    leaf.push(id as u32, p);
                    if leaf.items.len() > LEAF_SIZE {
                        self.split(n);
                    }
                    return id;
                }
            }
        }
    }

    fn split(&mut self, n: usize) {
        let Kind::Leaf(leaf) =
            std::mem::replace(&mut self.nodes[n].kind, Kind::Leaf(Leaf::default()))
        else {
            unreachable!("only leaves split")
        };
        let items = &leaf.items;
        let node = &self.nodes[n];
        let axis = (0..self.dim)
            .max_by(|&a, &b| {
                let (wa, wb) = (self.scale[a], self.scale[b]);
                ((node.hi[a] - node.lo[a]) * wa).total_cmp(&((node.hi[b] - node.lo[b]) * wb))
            })
            .unwrap_or(0);
        let mut values: Vec<f64> = items
            .iter()
            .map(|&i| self.point(i as usize)[axis])
            .collect();
        let mid = values.len() / 2;
        values.select_nth_unstable_by(mid, f64::total_cmp);
        let value = values[mid];
        let (l, r): (Vec<u32>, Vec<u32>) = items
            .iter()
            .partition(|&&i| self.point(i as usize)[axis] < value);
        if l.is_empty() || r.is_empty() {
            // All on one side (equal coordinates): stay a leaf.
            self.nodes[n].kind = Kind::Leaf(leaf);
            return;
        }
        let make = |tree: &Self, ids: Vec<u32>| {
            let mut lo = vec![f64::INFINITY; tree.dim];
            let mut hi = vec![f64::NEG_INFINITY; tree.dim];
            let mut leaf = Leaf::default();
            for &i in &ids {
                let p = tree.point(i as usize);
                for (k, &v) in p.iter().enumerate() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
                leaf.push(i, p);
            }
            Node {
                kind: Kind::Leaf(leaf),
                lo,
                hi,
            }
        };
        let (left, right) = (make(self, l), make(self, r));
        let left_id = self.nodes.len() as u32;
        self.nodes.push(left);
        self.nodes.push(right);
        self.nodes[n].kind = Kind::Split {
            axis,
            value,
            left: left_id,
            right: left_id + 1,
        };
    }

    /// The `k` points nearest `q` under `metric`, nearest first (ties by index), leaving out
    /// `exclude`.
    pub fn nearest(
        &self,
        space: &StateSpace,
        metric: &Metric,
        q: &[f64],
        k: usize,
        exclude: Option<usize>,
    ) -> Vec<(f64, usize)> {
        self.select(space, metric, q, k, exclude).into_sorted()
    }

    /// The same points as [`KdTree::nearest`], in no particular order (for callers that sort
    /// them by something else).
    pub fn nearest_unordered(
        &self,
        space: &StateSpace,
        metric: &Metric,
        q: &[f64],
        k: usize,
        exclude: Option<usize>,
    ) -> Vec<(f64, usize)> {
        self.select(space, metric, q, k, exclude).into_pairs()
    }

    fn select(
        &self,
        space: &StateSpace,
        metric: &Metric,
        q: &[f64],
        k: usize,
        exclude: Option<usize>,
    ) -> Selection {
        let mut best = Selection::new(k);
        if k > 0 && !self.is_empty() {
            let metric = FlatMetric::new(space, metric);
            self.nearest_in(0, &metric, q, exclude, &mut best);
        }
        best
    }

    fn nearest_in(
        &self,
        n: usize,
        metric: &FlatMetric,
        q: &[f64],
        exclude: Option<usize>,
        best: &mut Selection,
    ) {
        match &self.nodes[n].kind {
            Kind::Leaf(leaf) => {
                // The distances of a block of points, axis by axis; then each is offered against
                // the bound as it stands, in order.
                let mut block = [0.0; BLOCK];
                for start in (0..leaf.items.len()).step_by(BLOCK) {
                    let end = (start + BLOCK).min(leaf.items.len());
                    let out = &mut block[..end - start];
                    metric.block_distances(q, &leaf.columns, start..end, out);
                    let any_removed = !self.removed.is_empty();
                    for (&d, &i) in out.iter().zip(&leaf.items[start..end]) {
                        if d > best.bound
                            || Some(i as usize) == exclude
                            || (any_removed && self.is_removed(i as usize))
                        {
                            continue;
                        }
                        best.offer(d, i);
                    }
                }
            }
            Kind::Split { left, right, .. } => {
                let bound = |c: u32| {
                    let node = &self.nodes[c as usize];
                    metric
                        .box_lower_bound_within(q, &node.lo, &node.hi, best.bound)
                        .unwrap_or(f64::INFINITY)
                };
                let (bl, br) = (bound(*left), bound(*right));
                let order = if bl <= br {
                    [(*left, bl), (*right, br)]
                } else {
                    [(*right, br), (*left, bl)]
                };
                for (child, b) in order {
                    if b > best.bound {
                        continue;
                    }
                    self.nearest_in(child as usize, metric, q, exclude, best);
                }
            }
        }
    }

    /// Every point within `radius` of `q` under `metric` (in index order).
    pub fn within(
        &self,
        space: &StateSpace,
        metric: &Metric,
        q: &[f64],
        radius: f64,
    ) -> Vec<usize> {
        let flat = FlatMetric::new(space, metric);
        let mut out = Vec::new();
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if node.lo[0] > node.hi[0]
                || flat
                    .box_lower_bound_within(q, &node.lo, &node.hi, radius)
                    .is_none()
            {
                continue;
            }
            match &node.kind {
                Kind::Leaf(leaf) => {
                    out.extend(leaf.items.iter().map(|&i| i as usize).filter(|&i| {
                        !self.is_removed(i)
                            && space.distance_with(metric, q, self.point(i)) <= radius
                    }))
                }
                Kind::Split { left, right, .. } => {
                    stack.push(*left as usize);
                    stack.push(*right as usize);
                }
            }
        }
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Dimension, MetricGroup, Topology};
    use proptest::prelude::*;
    use std::f64::consts::PI;

    fn space() -> StateSpace {
        let lin = |name: &str| Dimension {
            name: name.into(),
            lo: 0.0,
            hi: 5.0,
            topology: Topology::Linear,
        };
        StateSpace::new(
            vec![
                lin("x"),
                lin("y"),
                Dimension {
                    name: "yaw".into(),
                    lo: -PI,
                    hi: PI,
                    topology: Topology::Circular,
                },
            ],
            Metric {
                groups: vec![
                    MetricGroup {
                        dims: vec![0, 1],
                        weight: 1.0,
                    },
                    MetricGroup {
                        dims: vec![2],
                        weight: 0.7,
                    },
                ],
            },
        )
        .unwrap()
    }

    proptest! {
        #[test]
        fn the_tree_finds_what_brute_force_finds(
            points in prop::collection::vec((0.0..5.0f64, 0.0..5.0f64, -PI..PI), 1..300),
            q in (0.0..5.0f64, 0.0..5.0f64, -PI..PI),
            k in 0usize..40,
            radius in 0.0..3.0f64,
        ) {
            let s = space();
            let mut tree = KdTree::for_space(&s);
            for p in &points {
                tree.insert(&[p.0, p.1, p.2]);
            }
            let q = [q.0, q.1, q.2];
            let mut brute: Vec<(f64, usize)> = points
                .iter()
                .enumerate()
                .map(|(i, p)| (s.distance(&q, &[p.0, p.1, p.2]), i))
                .collect();
            brute.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            brute.truncate(k);
            let found = tree.nearest(&s, s.metric(), &q, k, None);
            let mut unordered = tree.nearest_unordered(&s, s.metric(), &q, k, None);
            unordered.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            prop_assert_eq!(&found, &brute);
            prop_assert_eq!(unordered, brute);
            let euclid = Metric::euclidean_over(vec![0, 1]);
            let near = tree.within(&s, &euclid, &q, radius);
            let expect: Vec<usize> = points
                .iter()
                .enumerate()
                .filter(|(_, p)| ((p.0 - q[0]).powi(2) + (p.1 - q[1]).powi(2)).sqrt() <= radius)
                .map(|(i, _)| i)
                .collect();
            prop_assert_eq!(near, expect);
        }
    }
}
