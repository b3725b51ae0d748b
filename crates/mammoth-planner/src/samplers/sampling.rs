//! SampleFree (Algs 7-9): n valid states, the first n·l uniform and the rest drawn around the
//! sub-space paths (SampleBiased, Alg. 8). Feedback sampling (Alg. 9) lives in the problem's
//! [`Problem::complete`].

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::{Counters, Deadline, Problem};

/// Give up drawing when this many candidates per requested sample were all invalid.
const MAX_ATTEMPTS_PER_SAMPLE: usize = 1000;

/// The biased distribution of HBFMT* (Alg. 8): Gaussians of radius r_tunnel centred at points
/// drawn uniformly by cost along lambda, the concatenation of the sub-space paths with every
/// second one reversed (Alg. 7, lines 2-3).
#[derive(Clone, Debug)]
pub struct TunnelBias {
    /// lambda's points, in sub-space coordinates.
    points: Vec<Vec<f64>>,
    /// Cost along lambda up to each point, c(lambda(:, 0:i)).
    along: Vec<f64>,
    /// Standard deviation per sub-space dimension: r_tunnel over that dimension's cost weight,
    /// so that one r_tunnel is the same cost in every direction.
    sigma: Vec<f64>,
    /// Full-space dimension of each sub-space dimension.
    embedding: Vec<usize>,
}

impl TunnelBias {
    /// The bias around `paths` (complete sub-space states) for tunnel radius `r_tunnel` (cost
    /// units). `None` if there is no path.
    pub fn new(
        sub: &dyn Problem,
        embedding: &[usize],
        paths: &[Vec<Vec<f64>>],
        r_tunnel: f64,
    ) -> Option<Self> {
        let mut points: Vec<Vec<f64>> = Vec::new();
        for (i, path) in paths.iter().enumerate() {
            // Alg. 7 counts from 1: the second, fourth, ... paths are reversed.
            if i % 2 == 1 {
                points.extend(path.iter().rev().cloned());
            } else {
                points.extend(path.iter().cloned());
            }
        }
        if points.is_empty() {
            return None;
        }
        let mut along = vec![0.0];
        for w in points.windows(2) {
            let last = *along.last().expect("started with one");
            along.push(last + sub.cost(&w[0], &w[1]));
        }
        let metric = sub.space().metric();
        let sigma = (0..sub.space().dim())
            .map(|j| {
                let w = metric
                    .groups
                    .iter()
                    .find(|g| g.dims.contains(&j))
                    .map_or(1.0, |g| g.weight);
                r_tunnel / w
            })
            .collect();
        Some(Self {
            points,
            along,
            sigma,
            embedding: embedding.to_vec(),
        })
    }

    /// Total cost of lambda, c_lambda.
    pub fn length(&self) -> f64 {
        *self.along.last().expect("never empty")
    }

    /// SampleBiased: overwrite the embedded dimensions of `x` with a draw from
    /// N(y, r_tunnel), y uniform by cost along lambda.
    pub fn sample(&self, rng: &mut ChaCha8Rng, x: &mut [f64]) {
        let d = rng.random::<f64>() * self.length();
        let i = self
            .along
            .partition_point(|&c| c <= d)
            .clamp(1, self.points.len().max(2) - 1);
        let (a, b) = if self.points.len() == 1 {
            (&self.points[0], &self.points[0])
        } else {
            (&self.points[i - 1], &self.points[i])
        };
        let t = if self.points.len() == 1 {
            0.0
        } else {
            let seg = self.along[i] - self.along[i - 1];
            if seg > 0.0 {
                ((d - self.along[i - 1]) / seg).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        for (j, &full) in self.embedding.iter().enumerate() {
            // Alg. 8 line 7 (with its stray term dropped): y = (1 - v) lambda_i + v lambda_i+1.
            let y = (1.0 - t) * a[j] + t * b[j];
            let n: f64 = StandardNormal.sample(rng);
            x[full] = y + self.sigma[j] * n;
        }
    }
}

/// Candidates drawn and checked together; fixed, so that the samples do not depend on the
/// number of threads.
const BATCH: usize = 256;

/// Draw `n` valid complete states of `problem`: the first ceil(n·ell) uniform, the rest from
/// `bias` (all uniform without one). Candidates are drawn in batches from `rng` and checked on
/// `threads` threads; the first valid ones in draw order are kept. Returns the flat states; fewer
/// than `n` if the deadline passes or the free space seems empty.
#[allow(clippy::too_many_arguments)]
pub fn sample_free(
    problem: &dyn Problem,
    n: usize,
    bias: Option<&TunnelBias>,
    ell: f64,
    rng: &mut ChaCha8Rng,
    counters: &mut Counters,
    deadline: &Deadline,
    threads: usize,
) -> Vec<f64> {
    let stride = problem.state_len();
    let space = problem.space();
    let mut out = Vec::with_capacity(n * stride);
    let uniform = if bias.is_some() {
        ((n as f64) * ell).ceil() as usize
    } else {
        n
    };
    let mut attempts_since_valid = 0usize;
    let mut m = 0usize;
    while m < n {
        if attempts_since_valid > MAX_ATTEMPTS_PER_SAMPLE * n.max(1) || deadline.expired() {
            break;
        }
        let biased = m >= uniform;
        let quota = if biased { n - m } else { uniform - m };
        // Draw a batch (in bounds; biased draws off the bounds are counted and dropped).
        let mut batch: Vec<Vec<f64>> = Vec::with_capacity(BATCH);
        // A dropped draw's buffer is drawn into again: with a wide tunnel most biased draws
        // fall off the bounds (over a hundred draws per kept sample in Alternatives), and this
        // loop is serial.
        let mut x = vec![0.0; stride];
        let mut dropped = 0usize;
        while batch.len() < BATCH {
            space.sample_uniform(rng, &mut x);
            counters.sample_attempts += 1;
            if biased && let Some(b) = bias {
                b.sample(rng, &mut x);
                space.normalise(&mut x);
                if !space.contains(&x) {
                    attempts_since_valid += 1;
                    dropped += 1;
                    // A tunnel that hardly meets the bounds (a wide r_tunnel, a fixed
                    // dimension) must not keep this loop past the deadline or for ever.
                    if dropped.is_multiple_of(BATCH)
                        && (deadline.expired()
                            || attempts_since_valid > MAX_ATTEMPTS_PER_SAMPLE * n.max(1))
                    {
                        break;
                    }
                    continue;
                }
            }
            batch.push(std::mem::replace(&mut x, vec![0.0; stride]));
        }
        if batch.is_empty() {
            break;
        }
        let check = |mut x: Vec<f64>| {
            let mut c = Counters::default();
            let ok = problem.complete(&mut x, &mut c);
            (ok.then_some(x), c)
        };
        let checked: Vec<(Option<Vec<f64>>, Counters)> = if threads > 1 {
            use rayon::prelude::*;
            batch.into_par_iter().map(check).collect()
        } else {
            batch.into_iter().map(check).collect()
        };
        let mut taken = 0;
        for (x, c) in checked {
            *counters += c;
            match x {
                Some(x) if taken < quota => {
                    out.extend_from_slice(&x);
                    taken += 1;
                    attempts_since_valid = 0;
                }
                Some(_) => {}
                None => attempts_since_valid += 1,
            }
        }
        m += taken;
    }
    out
}
