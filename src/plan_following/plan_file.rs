//! The plan file: what `mammoth plan --json` writes and a `plan` task reads back
//! (`plan_file = "plan.json"`). Positions in m, angles in deg, costs in kJ, legs 1-4.
//!
//! A task also reads a path in the format of OMPL's `PathGeometric::printAsMatrix`, which
//! `mammoth plan --path-out` writes ([`path_matrix`]): one complete planner state per line, its
//! values separated by spaces, in SI units (for the rover x, y, z, yaw, q_H1..4, q_U1..4 and the
//! raised leg, 0-3 or -1 for none). Any file not ending in `.json` is read so.

use std::path::Path;

use mammoth_planner::{
    PlanOutcome, PlannerConfig, PlannerKind, RoverProblem, SubspaceCost, Waypoint,
};
use serde::{Deserialize, Serialize};

/// One waypoint of the path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanWaypoint {
    /// Body x (m).
    pub x: f64,
    /// Body y (m).
    pub y: f64,
    /// Body z (m).
    pub z: f64,
    /// Yaw (deg).
    pub yaw_deg: f64,
    /// q_H1..q_H4 (deg).
    pub hips_deg: [f64; 4],
    /// q_U1..q_U4 (deg).
    pub thighs_deg: [f64; 4],
    /// The raised leg, 1..4, or null.
    pub raised_leg: Option<usize>,
}

impl PlanWaypoint {
    /// From the planner's waypoint.
    pub fn from_planner(w: &Waypoint) -> Self {
        Self {
            x: w.position[0],
            y: w.position[1],
            z: w.position[2],
            yaw_deg: w.yaw.to_degrees(),
            hips_deg: w.hips.map(f64::to_degrees),
            thighs_deg: w.thighs.map(f64::to_degrees),
            raised_leg: w.raised_leg.map(|l| l + 1),
        }
    }

    /// As the planner's waypoint (SI, legs 0-based).
    pub fn to_planner(&self) -> Waypoint {
        Waypoint {
            position: [self.x, self.y, self.z],
            yaw: self.yaw_deg.to_radians(),
            hips: self.hips_deg.map(f64::to_radians),
            thighs: self.thighs_deg.map(f64::to_radians),
            raised_leg: self.raised_leg.map(|l| l - 1),
        }
    }
}

/// The cost split of Fig. 7.5 (kJ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSplit {
    pub translation: f64,
    pub z: f64,
    pub yaw: f64,
    pub q_h1: f64,
    pub q_h2: f64,
    pub q_h3: f64,
    pub q_h4: f64,
    pub q_u1: f64,
    pub q_u2: f64,
    pub q_u3: f64,
    pub q_u4: f64,
}

impl From<SubspaceCost> for CostSplit {
    fn from(c: SubspaceCost) -> Self {
        Self {
            translation: c.translation,
            z: c.z,
            yaw: c.yaw,
            q_h1: c.hips[0],
            q_h2: c.hips[1],
            q_h3: c.hips[2],
            q_h4: c.hips[3],
            q_u1: c.thighs[0],
            q_u2: c.thighs[1],
            q_u3: c.thighs[2],
            q_u4: c.thighs[3],
        }
    }
}

impl From<CostSplit> for SubspaceCost {
    fn from(c: CostSplit) -> Self {
        Self {
            translation: c.translation,
            z: c.z,
            yaw: c.yaw,
            hips: [c.q_h1, c.q_h2, c.q_h3, c.q_h4],
            thighs: [c.q_u1, c.q_u2, c.q_u3, c.q_u4],
        }
    }
}

/// A planner's result as a file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// The world's name.
    pub world: String,
    /// The planner's name.
    pub planner: String,
    /// Its seed.
    pub seed: u64,
    /// n as asked for.
    pub samples_requested: usize,
    /// Whether a path was found.
    pub success: bool,
    /// The path's cost (eq. 6.3), null without a path.
    pub cost_kj: Option<f64>,
    /// Its split by sub-space.
    pub cost_by_subspace_kj: Option<CostSplit>,
    /// Planning time (s).
    pub time_s: f64,
    /// Samples drawn.
    pub samples: usize,
    /// Collision checks.
    pub collision_checks: u64,
    /// Nearest-neighbour queries.
    pub nearest_neighbour_queries: u64,
    /// Paths through the sub-space (HBFMT*).
    pub subspace_paths: usize,
    /// The path, start to goal.
    pub path: Vec<PlanWaypoint>,
}

/// Why a plan file cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct PlanFileError {
    /// The file.
    pub path: std::path::PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl PlanFile {
    /// The file of `outcome`, planned by `kind` with `config` for `problem` in the world `world`.
    pub fn from_outcome(
        world: &str,
        problem: &RoverProblem,
        kind: PlannerKind,
        config: &PlannerConfig,
        o: &PlanOutcome,
    ) -> Self {
        Self {
            world: world.to_string(),
            planner: kind.name().into(),
            seed: config.seed,
            samples_requested: config.samples,
            success: o.success,
            cost_kj: o.success.then_some(o.cost),
            cost_by_subspace_kj: o.success.then(|| problem.cost_by_subspace(&o.path).into()),
            time_s: o.time_s,
            samples: o.samples,
            collision_checks: o.counters.collision_checks,
            nearest_neighbour_queries: o.counters.nearest_queries,
            subspace_paths: o.subspace_paths,
            path: o
                .path
                .iter()
                .map(|s| PlanWaypoint::from_planner(&problem.waypoint(s)))
                .collect(),
        }
    }

    /// Read and check a plan file: a successful plan of at least two finite waypoints, legs
    /// 1-4, at most one leg raised per waypoint. A file not ending in `.json` is read as a path
    /// matrix ([`PlanFile::from_path_matrix`]).
    pub fn load(path: &Path) -> Result<Self, PlanFileError> {
        let fail = |line, message: String| PlanFileError {
            path: path.to_path_buf(),
            line,
            message,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| fail(None, format!("cannot read the plan: {e}")))?;
        let file: Self = if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_str(&text).map_err(|e| fail(Some(e.line()), e.to_string()))?
        } else {
            let world = path
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned());
            Self::from_path_matrix(&text, &world).map_err(|(line, m)| fail(Some(line), m))?
        };
        file.check().map_err(|m| fail(None, m))?;
        Ok(file)
    }

    /// The plan of a path matrix (OMPL's `printAsMatrix`: a complete rover state of
    /// [`Waypoint::STATE_LEN`] values per line; blank lines skipped): its cost from the path by
    /// eq. 6.3, nothing known of how it was planned. Errors name the 1-based line.
    pub fn from_path_matrix(text: &str, name: &str) -> Result<Self, (usize, String)> {
        let mut path = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let values: Vec<f64> = line
                .split_whitespace()
                .map(|w| {
                    w.parse::<f64>()
                        .map_err(|_| (i + 1, format!("`{w}` is not a number")))
                })
                .collect::<Result<_, _>>()?;
            if values.len() != Waypoint::STATE_LEN {
                return Err((
                    i + 1,
                    format!(
                        "{} values; a rover state has {} (x y z yaw q_H1..4 q_U1..4 raised)",
                        values.len(),
                        Waypoint::STATE_LEN
                    ),
                ));
            }
            let raised = values[Waypoint::STATE_LEN - 1];
            if !(raised == -1.0 || (0.0..=3.0).contains(&raised) && raised.fract() == 0.0) {
                return Err((i + 1, format!("raised leg {raised}: 0-3, or -1 for none")));
            }
            path.push(PlanWaypoint::from_planner(&Waypoint::from_state(&values)));
        }
        let waypoints: Vec<Waypoint> = path.iter().map(PlanWaypoint::to_planner).collect();
        Ok(Self {
            world: name.to_string(),
            planner: "path matrix".into(),
            seed: 0,
            samples_requested: 0,
            success: true,
            cost_kj: Some(accumulate(&waypoints).total()),
            cost_by_subspace_kj: None,
            time_s: 0.0,
            samples: 0,
            collision_checks: 0,
            nearest_neighbour_queries: 0,
            subspace_paths: 0,
            path,
        })
    }

    /// The checks of [`PlanFile::load`].
    pub fn check(&self) -> Result<(), String> {
        if !self.success {
            return Err("the plan found no path (`success` is false)".into());
        }
        if self.path.len() < 2 {
            return Err(format!(
                "`path` has {} waypoint(s); a plan needs a start and a goal",
                self.path.len()
            ));
        }
        for (i, w) in self.path.iter().enumerate() {
            let numbers = [w.x, w.y, w.z, w.yaw_deg]
                .into_iter()
                .chain(w.hips_deg)
                .chain(w.thighs_deg);
            if numbers.clone().any(|v| !v.is_finite()) {
                return Err(format!("path[{i}]: every number must be finite"));
            }
            if numbers.into_iter().any(|v| v.abs() > 1e4) {
                return Err(format!("path[{i}]: a value is beyond any world"));
            }
            if let Some(l) = w.raised_leg
                && !(1..=4).contains(&l)
            {
                return Err(format!("path[{i}].raised_leg: {l} is not a leg 1-4"));
            }
        }
        match self.cost_kj {
            Some(c) if c.is_finite() && c >= 0.0 => Ok(()),
            _ => Err("`cost_kj` must be a finite cost >= 0".into()),
        }
    }

    /// The path in the planner's units.
    pub fn waypoints(&self) -> Vec<Waypoint> {
        self.path.iter().map(PlanWaypoint::to_planner).collect()
    }

    /// The cost split (computed from the path when the file has none).
    pub fn split(&self) -> SubspaceCost {
        match self.cost_by_subspace_kj {
            Some(c) => c.into(),
            None => accumulate(&self.waypoints()),
        }
    }
}

/// Complete planner states as OMPL's `PathGeometric::printAsMatrix` prints a path: one state a
/// line, each value followed by a space; every value in Rust's shortest form that reads back to
/// the same bits.
pub fn path_matrix(states: &[Vec<f64>]) -> String {
    let mut s = String::new();
    for state in states {
        for v in state {
            s += &format!("{v} ");
        }
        s += "\n";
    }
    s
}

/// Eq. 6.3 split by sub-space along a path of waypoints.
pub fn accumulate(path: &[Waypoint]) -> SubspaceCost {
    let running = running_work(path);
    SubspaceCost::from_parts(running.last().unwrap_or(&[0.0; 11]))
}

/// The work by sub-space accumulated along `path` up to each of its waypoints (kJ, in the order
/// of [`SubspaceCost::NAMES`]; 0 at the first).
pub fn running_work<'a>(path: impl IntoIterator<Item = &'a Waypoint>) -> Vec<[f64; 11]> {
    let mut total = [0.0; 11];
    let mut previous: Option<&Waypoint> = None;
    let mut out = Vec::new();
    for w in path {
        if let Some(p) = previous {
            for (t, v) in total.iter_mut().zip(SubspaceCost::between(p, w).parts()) {
                *t += v;
            }
        }
        out.push(total);
        previous = Some(w);
    }
    out
}
