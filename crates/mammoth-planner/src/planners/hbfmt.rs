//! HBFMT* (Alg. 5): an exhaustive BFMT* of the sub-space X# finds alternative paths Pi#; a
//! BEST BFMT* of the full space then samples around them (Algs 7-9).

use crate::planners::bfmt::{Singe, bfmt_on};
use crate::planners::fmt::{Query, finish, roadmap_with, states_of};
use crate::{PlanOutcome, Problem, Termination, TunnelBias};

/// HBFMT*'s parameters (Table 6.2, sec. 7.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HbfmtParams {
    /// Full-space samples n.
    pub samples: usize,
    /// Sub-space samples n#.
    pub sub_samples: usize,
    /// Singe radius r_singe (sub-space singe metric, m for the rover).
    pub r_singe: f64,
    /// Tunnel radius r_tunnel (cost units, kJ for the rover).
    pub r_tunnel: f64,
    /// Uniform fraction l.
    pub ell: f64,
}

/// HBFMT*. Without a hierarchy in `problem` it is BFMT* (every sample uniform).
pub fn hbfmt_star(
    problem: &dyn Problem,
    params: &HbfmtParams,
    seed: u64,
    time_limit_s: Option<f64>,
    threads: usize,
) -> PlanOutcome {
    let mut q = Query::new(seed, time_limit_s, threads);
    let mut sub_paths = Vec::new();
    let mut sub_samples = 0;
    let mut bias = None;
    if let Some(h) = problem.hierarchy() {
        // Alg. 5 line 2: Pi# <- BFMT*(X#_free, ..., l = 1, r_singe, EXHAUSTIVE).
        let mut sub_map = roadmap_with(h.sub, params.sub_samples, None, 1.0, &mut q);
        let singe = Singe {
            metric: h.sub.singe_metric(),
            radius: params.r_singe,
        };
        let found = bfmt_on(
            &mut sub_map,
            Termination::Exhaustive,
            Some(&singe),
            &q.deadline,
        );
        sub_paths = found
            .iter()
            .map(|p| states_of(&sub_map, p))
            .collect::<Vec<_>>();
        q.counters = sub_map.counters;
        sub_samples = sub_map.len().saturating_sub(2);
        bias = TunnelBias::new(h.sub, &h.embedding, &sub_paths, params.r_tunnel);
    }
    // Alg. 5 line 3: Pi <- BFMT*(X_free, ..., Pi#, l, r_tunnel, BEST).
    let mut map = roadmap_with(problem, params.samples, bias.as_ref(), params.ell, &mut q);
    let paths = bfmt_on(&mut map, Termination::Best, None, &q.deadline);
    let mut out = finish(
        problem,
        &map,
        paths.into_iter().next(),
        &q.deadline,
        sub_paths.len(),
    );
    out.samples += sub_samples;
    out
}
