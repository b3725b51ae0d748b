//! FMT* (Alg. 1, Janson et al. 2015) with k-nearest neighbourhoods.

use rand_chacha::ChaCha8Rng;

use crate::{
    Counters, Deadline, FmtTree, PlanOutcome, PlannerConfig, Problem, Roadmap, TunnelBias, k_fmt,
    sample_free,
};

/// What one query carries through its stages: its random numbers, its deadline, the threads
/// for neighbourhood search and the work counted so far.
pub(crate) struct Query {
    pub rng: ChaCha8Rng,
    pub deadline: Deadline,
    pub threads: usize,
    pub counters: Counters,
}

impl Query {
    pub fn new(seed: u64, time_limit_s: Option<f64>, threads: usize) -> Self {
        Self {
            rng: crate::rng(seed),
            deadline: Deadline::new(time_limit_s),
            threads,
            counters: Counters::default(),
        }
    }
}

/// The samples and k of one FMT*-family run: start at node 0, goal at node 1. The roadmap takes
/// over the query's counters.
pub(crate) fn roadmap_with<'p>(
    problem: &'p dyn Problem,
    samples: usize,
    bias: Option<&TunnelBias>,
    ell: f64,
    q: &mut Query,
) -> Roadmap<'p> {
    let mut counters = q.counters;
    let mut states = problem.start().to_vec();
    states.extend_from_slice(problem.goal());
    states.extend(sample_free(
        problem,
        samples,
        bias,
        ell,
        &mut q.rng,
        &mut counters,
        &q.deadline,
        q.threads,
    ));
    let n = states.len() / problem.state_len();
    // Eq. 6.1: with a biased fraction, k follows the n·l uniform samples.
    let k = k_fmt(
        problem.space().dim(),
        n as f64 * if bias.is_some() { ell } else { 1.0 },
    );
    Roadmap::new(problem, states, k, counters, q.threads, &q.deadline)
}

/// The path from node 0 to node `end` of `tree`, as complete states.
pub(crate) fn states_of(map: &Roadmap<'_>, nodes: &[usize]) -> Vec<Vec<f64>> {
    nodes.iter().map(|&i| map.state(i).to_vec()).collect()
}

/// Path cost summed edge by edge (eq. 6.3).
pub(crate) fn path_cost(problem: &dyn Problem, path: &[Vec<f64>]) -> f64 {
    path.windows(2).map(|w| problem.cost(&w[0], &w[1])).sum()
}

/// Run FMT* over `map` from node 0 to node 1.
pub(crate) fn fmt_on(map: &mut Roadmap<'_>, deadline: &Deadline) -> Option<Vec<usize>> {
    let mut tree = FmtTree::new(map.len(), 0);
    let mut z = 0usize;
    loop {
        if z == 1 {
            let mut nodes = tree.branch(1);
            nodes.reverse();
            return Some(nodes);
        }
        // Every step: one expansion can scan a thousand neighbours' motions.
        if deadline.expired() {
            return None;
        }
        tree.expand(map, z, None, &mut None);
        z = tree.best_open()?;
    }
}

/// FMT* with `c.samples` uniform samples.
pub fn fmt_star(problem: &dyn Problem, c: &PlannerConfig) -> PlanOutcome {
    let mut q = Query::new(c.seed, c.time_limit_s, c.threads);
    let mut map = roadmap_with(problem, c.samples, None, 1.0, &mut q);
    let deadline = q.deadline;
    let found = fmt_on(&mut map, &deadline);
    finish(problem, &map, found, &deadline, 0)
}

/// The outcome of a batch planner's run over `map`.
pub(crate) fn finish(
    problem: &dyn Problem,
    map: &Roadmap<'_>,
    found: Option<Vec<usize>>,
    deadline: &Deadline,
    subspace_paths: usize,
) -> PlanOutcome {
    let time_s = deadline.elapsed_s();
    let samples = map.len().saturating_sub(2);
    match found {
        Some(nodes) => {
            let path = states_of(map, &nodes);
            PlanOutcome {
                success: true,
                cost: path_cost(problem, &path),
                path,
                time_s,
                samples,
                counters: map.counters,
                subspace_paths,
                cost_history: Vec::new(),
            }
        }
        None => {
            let mut out = PlanOutcome::failure(time_s, samples, map.counters);
            out.subspace_paths = subspace_paths;
            out
        }
    }
}
