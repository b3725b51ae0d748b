//! State spaces of any dimension: per-dimension bounds, linear or SO(2) (wrap-around)
//! dimensions, equality constraints, and the weighted metric the problem gives (sec. 6.1.1).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// How a dimension's values connect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topology {
    /// A bounded interval of the real line.
    Linear,
    /// A full circle [lo, lo + 2 pi) (SO(2)): differences take the short way round.
    Circular,
}

/// One dimension of a state space.
#[derive(Clone, Debug, PartialEq)]
pub struct Dimension {
    /// Its name, for people (`x`, `yaw`, `q_h1`, ...).
    pub name: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Linear or circular.
    pub topology: Topology,
}

/// A group of dimensions whose differences are combined as a weighted Euclidean norm.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricGroup {
    /// Indices of the dimensions.
    pub dims: Vec<usize>,
    /// Weight (cost per unit of the group's norm).
    pub weight: f64,
}

/// A metric sum_g w_g ||Delta_g||_2 over groups of dimensions: Euclidean R^n is one group; the
/// rover's work cost (eq. 6.2) is a group for (x, y) and one per other dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    /// The groups; every dimension should be in at most one.
    pub groups: Vec<MetricGroup>,
}

impl Metric {
    /// The Euclidean metric over dimensions `0..dim`.
    pub fn euclidean(dim: usize) -> Self {
        Self::euclidean_over((0..dim).collect())
    }

    /// The Euclidean metric over the given dimensions (the others do not count).
    pub fn euclidean_over(dims: Vec<usize>) -> Self {
        Self {
            groups: vec![MetricGroup { dims, weight: 1.0 }],
        }
    }

    /// Combine per-dimension absolute differences `delta(i)` into a distance.
    #[inline]
    pub fn combine(&self, delta: impl Fn(usize) -> f64) -> f64 {
        let mut total = 0.0;
        for g in &self.groups {
            match g.dims[..] {
                [i] => total += g.weight * delta(i),
                [i, j] => {
                    let (a, b) = (delta(i), delta(j));
                    total += g.weight * (a * a + b * b).sqrt();
                }
                _ => {
                    let s: f64 = g.dims.iter().map(|&i| delta(i).powi(2)).sum();
                    total += g.weight * s.sqrt();
                }
            }
        }
        total
    }
}

/// A [`Metric`] over a [`StateSpace`] laid out for the nearest-neighbour search's inner loops:
/// each group's dimensions and their topologies resolved once, in one flat list. Distances to a
/// block of points are computed term by term over the block; a box's lower bound walks the list
/// and stops as soon as the sum passes a bound (the terms are never negative). Either way each
/// sum adds the same terms in the same order as [`Metric::combine`], so it is the same to the
/// bit.
pub(crate) struct FlatMetric {
    terms: Vec<Term>,
}

enum Term {
    One {
        i: usize,
        circular: bool,
        w: f64,
    },
    Two {
        i: usize,
        j: usize,
        ci: bool,
        cj: bool,
        w: f64,
    },
    Many {
        dims: Vec<(usize, bool)>,
        w: f64,
    },
}

impl FlatMetric {
    pub fn new(space: &StateSpace, metric: &Metric) -> Self {
        let circular = |i: usize| space.dims[i].topology == Topology::Circular;
        let terms = metric
            .groups
            .iter()
            .map(|g| match g.dims[..] {
                [i] => Term::One {
                    i,
                    circular: circular(i),
                    w: g.weight,
                },
                [i, j] => Term::Two {
                    i,
                    j,
                    ci: circular(i),
                    cj: circular(j),
                    w: g.weight,
                },
                _ => Term::Many {
                    dims: g.dims.iter().map(|&i| (i, circular(i))).collect(),
                    w: g.weight,
                },
            })
            .collect();
        Self { terms }
    }

    #[inline(always)]
    fn combine_within(&self, delta: impl Fn(usize, bool) -> f64, bound: f64) -> Option<f64> {
        let mut total = 0.0;
        for t in &self.terms {
            match t {
                Term::One { i, circular, w } => total += w * delta(*i, *circular),
                Term::Two { i, j, ci, cj, w } => {
                    let (a, b) = (delta(*i, *ci), delta(*j, *cj));
                    total += w * (a * a + b * b).sqrt();
                }
                Term::Many { dims, w } => {
                    let s: f64 = dims.iter().map(|&(i, c)| delta(i, c).powi(2)).sum();
                    total += w * s.sqrt();
                }
            }
            if total > bound {
                return None;
            }
        }
        Some(total)
    }

    /// [`StateSpace::distance_with`] from `q` to the points `range` of `columns` (one column of
    /// coordinates per dimension), into `out`: term by term over the block, each point's sum
    /// built in the same order as [`Metric::combine`]'s.
    pub fn block_distances(
        &self,
        q: &[f64],
        columns: &[Vec<f64>],
        range: std::ops::Range<usize>,
        out: &mut [f64],
    ) {
        let delta = |v: f64, qi: f64, circular: bool| {
            let d = v - qi;
            if circular { wrap_pi(d).abs() } else { d.abs() }
        };
        out.fill(0.0);
        for t in &self.terms {
            match t {
                Term::One { i, circular, w } => {
                    let (qi, col) = (q[*i], &columns[*i][range.clone()]);
                    if *circular && angle_differences_near(qi, col) {
                        for (o, &v) in out.iter_mut().zip(col) {
                            *o += w * abs_wrap_near(v - qi);
                        }
                    } else if *circular {
                        for (o, &v) in out.iter_mut().zip(col) {
                            *o += w * delta(v, qi, true);
                        }
                    } else {
                        for (o, &v) in out.iter_mut().zip(col) {
                            *o += w * (v - qi).abs();
                        }
                    }
                }
                Term::Two { i, j, ci, cj, w } if !*ci && !*cj => {
                    let (qi, qj) = (q[*i], q[*j]);
                    let (col_i, col_j) = (&columns[*i][range.clone()], &columns[*j][range.clone()]);
                    // |d|² is d², to the bit.
                    for ((o, &vi), &vj) in out.iter_mut().zip(col_i).zip(col_j) {
                        let (a, b) = (vi - qi, vj - qj);
                        *o += w * (a * a + b * b).sqrt();
                    }
                }
                Term::Two { i, j, ci, cj, w } => {
                    let (qi, qj) = (q[*i], q[*j]);
                    let (col_i, col_j) = (&columns[*i][range.clone()], &columns[*j][range.clone()]);
                    for ((o, &vi), &vj) in out.iter_mut().zip(col_i).zip(col_j) {
                        let (a, b) = (delta(vi, qi, *ci), delta(vj, qj, *cj));
                        *o += w * (a * a + b * b).sqrt();
                    }
                }
                Term::Many { dims, w } => {
                    for (k, o) in out.iter_mut().enumerate() {
                        let p = range.start + k;
                        let s: f64 = dims
                            .iter()
                            .map(|&(i, c)| delta(columns[i][p], q[i], c).powi(2))
                            .sum();
                        *o += w * s.sqrt();
                    }
                }
            }
        }
    }

    /// [`StateSpace::box_lower_bound`], or `None` once it is seen to exceed `bound`.
    #[inline]
    pub fn box_lower_bound_within(
        &self,
        q: &[f64],
        lo: &[f64],
        hi: &[f64],
        bound: f64,
    ) -> Option<f64> {
        self.combine_within(
            |i, circular| {
                let (v, l, h) = (q[i], lo[i], hi[i]);
                if (l..=h).contains(&v) {
                    0.0
                } else if circular {
                    wrap_pi(l - v).abs().min(wrap_pi(h - v).abs())
                } else {
                    (l - v).max(v - h)
                }
            },
            bound,
        )
    }
}

/// A state space: its dimensions and its metric.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    dims: Vec<Dimension>,
    metric: Metric,
}

/// A bad space definition or constraint.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// A bound pair that is not an interval.
    #[error("dimension `{0}`: bounds must be finite with lo < hi")]
    BadBounds(String),
    /// A circular dimension whose range is not the full circle.
    #[error("dimension `{0}`: a circular dimension spans exactly 2 pi")]
    NotACircle(String),
    /// A metric group with a negative or non-finite weight, or over a dimension the space lacks.
    #[error("metric group {0}: weights must be finite and >= 0, over the space's dimensions")]
    BadMetric(usize),
    /// A name that is not a dimension.
    #[error("no dimension named `{name}` (have {have})")]
    UnknownDimension {
        /// The name asked for.
        name: String,
        /// The names there are.
        have: String,
    },
    /// A fixed value outside the dimension's range.
    #[error("dimension `{name}`: {value} is outside [{lo}, {hi}]")]
    OutOfRange {
        /// The dimension.
        name: String,
        /// The value.
        value: f64,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
}

/// Whether every difference `v - q` over `col` lies in (-2 pi, 2 pi), where
/// [`abs_wrap_near`] applies (always, for angles in [-pi, pi)).
#[inline]
fn angle_differences_near(q: f64, col: &[f64]) -> bool {
    use std::f64::consts::TAU;
    col.iter().fold(true, |ok, &v| ok & ((v - q).abs() < TAU))
}

/// |[`wrap_pi`]`(d)`| for d in (-2 pi, 2 pi), without branches (so that a loop of them
/// vectorises): the same operations as `wrap_pi`'s, chosen by selects, and so the same bits.
#[inline]
fn abs_wrap_near(d: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let t = d + PI;
    // d >= pi makes t >= 2 pi, and d < -pi makes t < 0 (rounding is monotone, and t is exact
    // near 0 by Sterbenz's lemma); |d| < 2 pi keeps t in wrap_pi's two exact cases.
    let down = (t - TAU) - PI;
    let up = (t + TAU) - PI;
    let w = if d >= PI { down } else { d };
    let w = if d < -PI { up } else { w };
    w.abs()
}

/// `a` wrapped into [-pi, pi).
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..PI).contains(&a) {
        return a;
    }
    let t = a + PI;
    // (a + pi) mod 2 pi, which is t's remainder, t - 2 pi (exact, by Sterbenz's lemma) or
    // t + 2 pi for the differences of two angles, without a division; the same bits as
    // rem_euclid.
    let r = if (TAU..2.0 * TAU).contains(&t) {
        t - TAU
    } else if (-TAU..0.0).contains(&t) {
        t + TAU
    } else {
        t.rem_euclid(TAU)
    };
    r - PI
}

impl StateSpace {
    /// A space of the given dimensions and metric.
    pub fn new(dims: Vec<Dimension>, metric: Metric) -> Result<Self, SpaceError> {
        for d in &dims {
            if !(d.lo.is_finite() && d.hi.is_finite() && d.lo < d.hi) {
                return Err(SpaceError::BadBounds(d.name.clone()));
            }
            if d.topology == Topology::Circular
                && ((d.hi - d.lo) - std::f64::consts::TAU).abs() > 1e-9
            {
                return Err(SpaceError::NotACircle(d.name.clone()));
            }
        }
        for (i, g) in metric.groups.iter().enumerate() {
            if !(g.weight.is_finite() && g.weight >= 0.0) || g.dims.iter().any(|&d| d >= dims.len())
            {
                return Err(SpaceError::BadMetric(i));
            }
        }
        Ok(Self { dims, metric })
    }

    /// The dimensions.
    pub fn dims(&self) -> &[Dimension] {
        &self.dims
    }

    /// Number of dimensions d.
    pub fn dim(&self) -> usize {
        self.dims.len()
    }

    /// The metric.
    pub fn metric(&self) -> &Metric {
        &self.metric
    }

    /// Index of the dimension called `name`.
    pub fn index_of(&self, name: &str) -> Result<usize, SpaceError> {
        self.dims
            .iter()
            .position(|d| d.name == name)
            .ok_or_else(|| SpaceError::UnknownDimension {
                name: name.into(),
                have: self
                    .dims
                    .iter()
                    .map(|d| d.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Constrain dimension `i` to `value` ± `tolerance` (an equality constraint: sec. 7.1
    /// samples within ±0.1 deg of the value), never beyond the dimension's range (a value at a
    /// joint limit is sampled on the limit's side only). A circular dimension becomes linear.
    pub fn fix(&mut self, i: usize, value: f64, tolerance: f64) -> Result<(), SpaceError> {
        let d = &mut self.dims[i];
        let v = match d.topology {
            Topology::Circular => wrap_pi(value),
            Topology::Linear => value,
        };
        if d.topology == Topology::Linear && !(d.lo..=d.hi).contains(&v) {
            return Err(SpaceError::OutOfRange {
                name: d.name.clone(),
                value,
                lo: d.lo,
                hi: d.hi,
            });
        }
        let (lo, hi) = match d.topology {
            Topology::Linear => ((v - tolerance).max(d.lo), (v + tolerance).min(d.hi)),
            Topology::Circular => (v - tolerance, v + tolerance),
        };
        d.lo = lo;
        d.hi = hi;
        d.topology = Topology::Linear;
        Ok(())
    }

    /// Signed difference b - a along dimension `i` (the short way round on a circle).
    #[inline]
    pub fn difference(&self, i: usize, a: f64, b: f64) -> f64 {
        match self.dims[i].topology {
            Topology::Linear => b - a,
            Topology::Circular => wrap_pi(b - a),
        }
    }

    /// The metric distance between the first `dim()` values of `a` and `b`.
    #[inline]
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.metric
            .combine(|i| self.difference(i, a[i], b[i]).abs())
    }

    /// Distance under `metric` (over this space's dimensions).
    #[inline]
    pub fn distance_with(&self, metric: &Metric, a: &[f64], b: &[f64]) -> f64 {
        metric.combine(|i| self.difference(i, a[i], b[i]).abs())
    }

    /// A lower bound of the distance under `metric` from `q` to any point of the box [lo, hi]
    /// (for nearest-neighbour pruning).
    #[inline]
    pub fn box_lower_bound(&self, metric: &Metric, q: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
        FlatMetric::new(self, metric)
            .box_lower_bound_within(q, lo, hi, f64::INFINITY)
            .unwrap_or(f64::INFINITY)
    }

    /// Whether `x` lies within the bounds (a circular dimension takes any value).
    pub fn contains(&self, x: &[f64]) -> bool {
        self.dims.iter().zip(x).all(|(d, &v)| match d.topology {
            Topology::Linear => (d.lo..=d.hi).contains(&v),
            Topology::Circular => v.is_finite(),
        })
    }

    /// Put every circular value into [-pi, pi).
    pub fn normalise(&self, x: &mut [f64]) {
        for (d, v) in self.dims.iter().zip(x.iter_mut()) {
            if d.topology == Topology::Circular {
                *v = wrap_pi(*v);
            }
        }
    }

    /// A point drawn uniformly from the space into `out[..dim()]`.
    pub fn sample_uniform(&self, rng: &mut ChaCha8Rng, out: &mut [f64]) {
        for (d, v) in self.dims.iter().zip(out.iter_mut()) {
            *v = d.lo + (d.hi - d.lo) * rng.random::<f64>();
            if d.topology == Topology::Circular {
                *v = wrap_pi(*v);
            }
        }
    }

    /// The point a fraction `t` of the way from `a` to `b` (the short way on circles).
    pub fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
        for i in 0..self.dim() {
            out[i] = a[i] + t * self.difference(i, a[i], b[i]);
            if self.dims[i].topology == Topology::Circular {
                out[i] = wrap_pi(out[i]);
            }
        }
    }

    /// Lebesgue measure of the space (the product of its extents).
    pub fn volume(&self) -> f64 {
        self.dims.iter().map(|d| d.hi - d.lo).product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn plane_with_yaw() -> StateSpace {
        StateSpace::new(
            vec![
                Dimension {
                    name: "x".into(),
                    lo: 0.0,
                    hi: 10.0,
                    topology: Topology::Linear,
                },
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
                        dims: vec![0],
                        weight: 1.0,
                    },
                    MetricGroup {
                        dims: vec![1],
                        weight: 2.0,
                    },
                ],
            },
        )
        .unwrap()
    }

    #[test]
    fn a_metric_with_a_negative_weight_or_a_missing_dimension_is_refused() {
        let dims = plane_with_yaw().dims().to_vec();
        let group = |dims: Vec<usize>, weight: f64| Metric {
            groups: vec![MetricGroup { dims, weight }],
        };
        assert_eq!(
            StateSpace::new(dims.clone(), group(vec![0], -1.0)),
            Err(SpaceError::BadMetric(0))
        );
        assert_eq!(
            StateSpace::new(dims.clone(), group(vec![0, 2], 1.0)),
            Err(SpaceError::BadMetric(0))
        );
        assert!(StateSpace::new(dims, group(vec![0, 1], 0.5)).is_ok());
    }

    #[test]
    fn wrapping_gives_rem_euclid_s_bits() {
        let reference = |a: f64| (a + PI).rem_euclid(std::f64::consts::TAU) - PI;
        let mut r = crate::rng(5);
        let edges = [
            PI,
            -PI,
            3.0 * PI,
            -3.0 * PI,
            2.0 * PI,
            4.0 * PI,
            -4.0 * PI,
            7.5,
            -7.5,
        ];
        let draws = (0..100_000).map(|_| (r.random::<f64>() - 0.5) * 30.0);
        for a in edges.into_iter().chain(draws) {
            let expected = if (-PI..PI).contains(&a) {
                a
            } else {
                reference(a)
            };
            assert_eq!(wrap_pi(a).to_bits(), expected.to_bits(), "{a}");
        }
    }

    #[test]
    fn the_branch_free_wrap_gives_wrap_pi_s_bits() {
        let edges = [
            0.0,
            -0.0,
            PI,
            -PI,
            PI.next_down(),
            -PI.next_down(),
            (2.0 * PI).next_down(),
            -(2.0 * PI).next_down(),
            1e-300,
        ];
        let mut r = crate::rng(6);
        // Differences of two angles in [-pi, pi), as the kernel meets them.
        let draws = (0..100_000)
            .map(|_| (r.random::<f64>() - 0.5) * 2.0 * PI - (r.random::<f64>() - 0.5) * 2.0 * PI);
        for d in edges.into_iter().chain(draws) {
            assert_eq!(
                abs_wrap_near(d).to_bits(),
                wrap_pi(d).abs().to_bits(),
                "{d}"
            );
        }
    }

    /// The block kernel's distances are [`StateSpace::distance`]'s to the bit, for the rover's
    /// kind of metric (an (x, y) pair, z, a yaw and four light hips), yaws that wrap included,
    /// and for yaws outside [-pi, pi) (the branch-free wrap does not apply there).
    #[test]
    fn block_distances_are_point_distances_to_the_bit() {
        let lin = |name: &str| Dimension {
            name: name.into(),
            lo: -5.0,
            hi: 5.0,
            topology: Topology::Linear,
        };
        let yaw = Dimension {
            name: "yaw".into(),
            lo: -PI,
            hi: PI,
            topology: Topology::Circular,
        };
        let dims = vec![
            lin("x"),
            lin("y"),
            lin("z"),
            yaw,
            lin("h1"),
            lin("h2"),
            lin("h3"),
            lin("h4"),
        ];
        let group = |dims: Vec<usize>, weight: f64| MetricGroup { dims, weight };
        let metric = Metric {
            groups: vec![
                group(vec![0, 1], 73.6),
                group(vec![2], 539.6),
                group(vec![3], 51.5),
                group(vec![4], 6.9),
                group(vec![5], 6.9),
                group(vec![6], 6.9),
                group(vec![7], 6.9),
            ],
        };
        let space = StateSpace::new(dims, metric.clone()).unwrap();
        let flat = FlatMetric::new(&space, &metric);
        let mut r = crate::rng(8);
        for spread in [1.0, 3.0] {
            let mut point = || -> Vec<f64> {
                (0..8)
                    .map(|i| {
                        let u = r.random::<f64>() - 0.5;
                        if i == 3 {
                            u * 2.0 * PI * spread
                        } else {
                            u * 10.0
                        }
                    })
                    .collect()
            };
            let points: Vec<Vec<f64>> = (0..64).map(|_| point()).collect();
            let columns: Vec<Vec<f64>> = (0..8)
                .map(|i| points.iter().map(|p| p[i]).collect())
                .collect();
            for _ in 0..50 {
                let q = point();
                let mut out = vec![0.0; 48];
                flat.block_distances(&q, &columns, 8..56, &mut out);
                for (k, o) in out.iter().enumerate() {
                    let expected = space.distance(&q, &points[8 + k]);
                    assert_eq!(
                        o.to_bits(),
                        expected.to_bits(),
                        "spread {spread}, point {}",
                        8 + k
                    );
                }
            }
        }
    }

    #[test]
    fn yaw_differences_take_the_short_way_round() {
        let s = plane_with_yaw();
        let d = s.distance(&[1.0, 3.0], &[1.0, -3.0]);
        assert!((d - 2.0 * (2.0 * PI - 6.0)).abs() < 1e-12);
        let mut mid = [0.0; 2];
        s.interpolate(&[0.0, 3.0], &[2.0, -3.0], 0.5, &mut mid);
        assert!((mid[0] - 1.0).abs() < 1e-12);
        assert!((mid[1].abs() - PI).abs() < 1e-12);
    }

    #[test]
    fn box_bounds_never_exceed_the_distance_to_points_inside() {
        let s = plane_with_yaw();
        let (lo, hi) = ([2.0, 2.5], [3.0, 3.1]);
        let m = s.metric().clone();
        for q in [[0.0, -3.0], [5.0, 0.0], [2.5, 2.8], [9.0, -2.9]] {
            let bound = s.box_lower_bound(&m, &q, &lo, &hi);
            for p in [[2.0, 2.5], [3.0, 3.1], [2.5, 3.0], [2.2, 2.6]] {
                assert!(bound <= s.distance(&q, &p) + 1e-12);
            }
        }
    }

    #[test]
    fn a_fixed_dimension_samples_within_its_tolerance() {
        let mut s = plane_with_yaw();
        s.fix(1, 0.0, 0.1f64.to_radians()).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut x = [0.0; 2];
        for _ in 0..1000 {
            s.sample_uniform(&mut rng, &mut x);
            assert!(x[1].abs() <= 0.1f64.to_radians());
        }
        assert!(s.fix(0, 11.0, 0.0).is_err());
        // At the end of its range a fixed value samples on the inner side only.
        s.fix(0, 10.0, 0.5).unwrap();
        for _ in 0..1000 {
            s.sample_uniform(&mut rng, &mut x);
            assert!((9.5..=10.0).contains(&x[0]), "{}", x[0]);
        }
        assert!(matches!(
            s.index_of("z"),
            Err(SpaceError::UnknownDimension { .. })
        ));
    }

    use rand::SeedableRng;
}
