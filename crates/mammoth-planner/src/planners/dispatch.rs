//! One entry point for every planner.

use std::fmt;
use std::str::FromStr;

use crate::{HbfmtParams, PlanOutcome, Problem, Termination};

/// The planners (Table 6.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// HBFMT* (Alg. 5).
    Hbfmt,
    /// BFMT* (Alg. 2), BEST termination.
    Bfmt,
    /// FMT* (Alg. 1).
    Fmt,
    /// RRT* with 5 % goal bias.
    RrtStar,
    /// Informed RRT* with 5 % goal bias.
    InformedRrtStar,
    /// BIT*.
    BitStar,
}

impl PlannerKind {
    /// Every planner, in Table 6.1's order.
    pub const ALL: [PlannerKind; 6] = [
        PlannerKind::Hbfmt,
        PlannerKind::Fmt,
        PlannerKind::Bfmt,
        PlannerKind::BitStar,
        PlannerKind::RrtStar,
        PlannerKind::InformedRrtStar,
    ];

    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Hbfmt => "hbfmt",
            PlannerKind::Bfmt => "bfmt",
            PlannerKind::Fmt => "fmt",
            PlannerKind::RrtStar => "rrtstar",
            PlannerKind::InformedRrtStar => "informed-rrtstar",
            PlannerKind::BitStar => "bitstar",
        }
    }

    /// Its name as the thesis writes it.
    pub fn label(self) -> &'static str {
        match self {
            PlannerKind::Hbfmt => "HBFMT*",
            PlannerKind::Bfmt => "BFMT*",
            PlannerKind::Fmt => "FMT*",
            PlannerKind::RrtStar => "RRT*",
            PlannerKind::InformedRrtStar => "Informed RRT*",
            PlannerKind::BitStar => "BIT*",
        }
    }

    /// Whether it plans over one batch of samples (the FMT* family) rather than until a time
    /// limit (the anytime baselines).
    pub fn is_batch(self) -> bool {
        matches!(
            self,
            PlannerKind::Hbfmt | PlannerKind::Bfmt | PlannerKind::Fmt
        )
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlannerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|k| k.name()).collect();
                format!("unknown planner `{s}` (one of {})", names.join(", "))
            })
    }
}

/// Settings of one planning query.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerConfig {
    /// n: full-space samples of the batch planners; for the anytime planners, the most
    /// iterations (samples drawn) before they stop, if they have not hit the time limit.
    pub samples: usize,
    /// n#: HBFMT*'s sub-space samples.
    pub sub_samples: usize,
    /// r_singe (HBFMT*).
    pub r_singe: f64,
    /// r_tunnel (HBFMT*, cost units).
    pub r_tunnel: f64,
    /// l (HBFMT*).
    pub ell: f64,
    /// Seed of the random number generator.
    pub seed: u64,
    /// Wall-time limit (s).
    pub time_limit_s: Option<f64>,
    /// Goal-bias probability of RRT* and Informed RRT*.
    pub goal_bias: f64,
    /// BIT*'s samples per batch.
    pub batch_size: usize,
    /// Threads for the FMT* family's neighbourhood search (results do not depend on it).
    pub threads: usize,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            samples: 5000,
            sub_samples: 1000,
            r_singe: 2.0,
            r_tunnel: 0.1,
            ell: 0.2,
            seed: 0,
            time_limit_s: None,
            goal_bias: 0.05,
            batch_size: 100,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// Plan with planner `kind`.
pub fn plan(problem: &dyn Problem, kind: PlannerKind, c: &PlannerConfig) -> PlanOutcome {
    match kind {
        PlannerKind::Fmt => crate::fmt_star(problem, c),
        PlannerKind::Bfmt => crate::bfmt_star(problem, Termination::Best, c),
        PlannerKind::Hbfmt => crate::hbfmt_star(
            problem,
            &HbfmtParams {
                samples: c.samples,
                sub_samples: c.sub_samples,
                r_singe: c.r_singe,
                r_tunnel: c.r_tunnel,
                ell: c.ell,
            },
            c.seed,
            c.time_limit_s,
            c.threads,
        ),
        PlannerKind::RrtStar => crate::rrt_star(problem, c, false),
        PlannerKind::InformedRrtStar => crate::rrt_star(problem, c, true),
        PlannerKind::BitStar => crate::bit_star(problem, c),
    }
}
