//! Planning before a traverse (sec. 7.1): a world's `[planning]` section with a planner and any
//! of its settings replaced, as `mammoth plan` and a scenario's `plan` task both ask for it.

use mammoth_planner::{PlannerConfig, PlannerKind, RoverOptions, RoverProblem, plan};
use mammoth_world::{PlanningPose, World};

use super::plan_file::PlanFile;

/// The dimensions an equality constraint may fix.
pub const FIXABLE: [&str; 8] = ["x", "y", "z", "yaw", "q_h1", "q_h2", "q_h3", "q_h4"];

/// An equality constraint as a person writes it (deg for yaw and the hips, m for x, y, z), in
/// the planner's units; the name is one of [`FIXABLE`], in any case.
pub fn fixed_dimension(name: &str, value: f64) -> Result<(String, f64), String> {
    let name = name.trim().to_lowercase();
    if !FIXABLE.contains(&name.as_str()) {
        return Err(format!(
            "no dimension '{name}' (one of {})",
            FIXABLE.join(", ")
        ));
    }
    if !value.is_finite() {
        return Err(format!("{name} = {value} is not a finite number"));
    }
    let v = if matches!(name.as_str(), "x" | "y" | "z") {
        value
    } else {
        value.to_radians()
    };
    Ok((name, v))
}

/// The planner and the settings that replace the world's `[planning]` values.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRequest {
    /// The planner.
    pub planner: PlannerKind,
    /// Full-space samples n.
    pub samples: Option<usize>,
    /// HBFMT*'s sub-space samples n#.
    pub sub_samples: Option<usize>,
    /// r_singe (m).
    pub r_singe: Option<f64>,
    /// r_tunnel (kJ).
    pub r_tunnel_kj: Option<f64>,
    /// The uniform fraction l.
    pub ell: Option<f64>,
    /// beta_min (rad).
    pub beta_min: Option<f64>,
    /// Collision-based feedback sampling (Alg. 9).
    pub feedback_sampling: Option<bool>,
    /// Equality constraints by dimension name (`x`, `y`, `z`, `yaw`, `q_h1`..`q_h4`), SI units.
    pub fixed: Vec<(String, f64)>,
    /// Seed of the planner's random numbers.
    pub seed: u64,
    /// Time limit (s).
    pub time_limit_s: Option<f64>,
}

impl Default for PlanRequest {
    fn default() -> Self {
        Self {
            planner: PlannerKind::Hbfmt,
            samples: None,
            sub_samples: None,
            r_singe: None,
            r_tunnel_kj: None,
            ell: None,
            beta_min: None,
            feedback_sampling: None,
            fixed: Vec::new(),
            seed: 0,
            time_limit_s: None,
        }
    }
}

/// Why no plan could be made.
#[derive(Debug, thiserror::Error)]
pub enum PlanningError {
    /// The world poses no problem.
    #[error("world `{0}` has no [planning] section (start, goal and parameters)")]
    NoProblem(String),
    /// The problem cannot be set up.
    #[error("the planning problem: {0}")]
    Problem(#[from] mammoth_planner::RoverProblemError),
    /// The planner found no path.
    #[error("{planner} found no path in {time_s:.1} s with n = {samples}")]
    NoPath {
        /// The planner's label.
        planner: &'static str,
        /// Time spent (s).
        time_s: f64,
        /// Samples asked for.
        samples: usize,
    },
}

impl PlanRequest {
    /// The rover problem and the planner's configuration in `world`.
    pub fn problem(&self, world: &World) -> Result<(RoverProblem, PlannerConfig), PlanningError> {
        self.problem_from(world, None)
    }

    /// The same from `start` in place of the world's start, where given.
    fn problem_from(
        &self,
        world: &World,
        start: Option<&PlanningPose>,
    ) -> Result<(RoverProblem, PlannerConfig), PlanningError> {
        let setup = world
            .planning
            .clone()
            .ok_or_else(|| PlanningError::NoProblem(world.name.clone()))?;
        let start = start.unwrap_or(&setup.start);
        let options = RoverOptions {
            beta_min: self.beta_min.unwrap_or(setup.beta_min),
            feedback_sampling: self.feedback_sampling.unwrap_or(setup.feedback_sampling),
            obstacle_margin: setup.obstacle_margin,
            xy_range: Some([setup.x_range, setup.y_range]),
            z_range: setup.z_range,
            yaw_range: setup.yaw_range,
            hip_range: setup.hip_range,
            fixed: self.fixed.clone(),
            ..RoverOptions::default()
        };
        let problem = RoverProblem::new(world, start, &setup.goal, options)?;
        let config = PlannerConfig {
            samples: self.samples.unwrap_or(setup.samples),
            sub_samples: self.sub_samples.unwrap_or(setup.sub_samples),
            r_singe: self.r_singe.unwrap_or(setup.r_singe),
            r_tunnel: self.r_tunnel_kj.unwrap_or(setup.r_tunnel_kj),
            ell: self.ell.unwrap_or(setup.ell),
            time_limit_s: Some(self.time_limit_s.unwrap_or(setup.time_limit_s)),
            seed: self.seed,
            ..PlannerConfig::default()
        };
        Ok((problem, config))
    }

    /// Plan in `world`: the plan file, or why there is none.
    pub fn plan(&self, world: &World) -> Result<PlanFile, PlanningError> {
        self.plan_problem(world, None)
    }

    /// Plan in `world` from `start` to the world's goal (a replan).
    pub fn plan_from(
        &self,
        world: &World,
        start: &PlanningPose,
    ) -> Result<PlanFile, PlanningError> {
        self.plan_problem(world, Some(start))
    }

    fn plan_problem(
        &self,
        world: &World,
        start: Option<&PlanningPose>,
    ) -> Result<PlanFile, PlanningError> {
        let (problem, config) = self.problem_from(world, start)?;
        let outcome = plan(&problem, self.planner, &config);
        if !outcome.success {
            return Err(PlanningError::NoPath {
                planner: self.planner.label(),
                time_s: outcome.time_s,
                samples: config.samples,
            });
        }
        Ok(PlanFile::from_outcome(
            &world.name,
            &problem,
            self.planner,
            &config,
            &outcome,
        ))
    }
}
