//! Checking a `plan` task: a plan file that exists and parses, or a planner with settings in
//! the ranges `mammoth plan` accepts, over a world that poses a planning problem; and the
//! follower's limits.

use std::path::Path;
use std::sync::Arc;

use mammoth_control::path_follower::FollowerConfig;
use mammoth_control::teleop::TeleopConfig;
use mammoth_kinematics::RoverGeometry;
use mammoth_planner::PlannerKind;
use mammoth_world::{MAX_SAMPLES, MAX_TIME_LIMIT_S, World};

use super::check::{Bad, Checked, in_range, positive};
use super::check::{MAX_WHEEL_SPEED_MPS, MAX_YAW_RATE_DPS};
use super::file::PlanTaskFile;
use super::{PlanSource, PlanTask, TaskSpec};
use crate::plan_following::follow::RateLimits;
use crate::plan_following::metrics::PreparedPlan;
use crate::plan_following::{DEFAULT_MAX_REPLANS, PlanFile, PlanRequest, fixed_dimension};

/// The longest a follower may make no progress before the run counts it stopped (s).
pub const MAX_STALL_S: f64 = 3600.0;

/// A plan task's follower speed limit unless the scenario sets `max_speed_mps` (m/s): **fitted**
/// to trial 56's traverse, 313 s on the rover (Fig. 7.2), which it makes 324 s; held out, trial
/// 61's 318 s (Fig. 7.3) becomes 329 s. The thesis does not give the follower's speed in ch. 7;
/// the 0.03 m/s of sec. 5.1's trials made them 430 s and 381 s.
pub const PLAN_MAX_SPEED_MPS: f64 = 0.04;

/// The follower's rate limits for a plan `follower` follows.
pub fn limits(follower: &FollowerConfig, g: &RoverGeometry) -> RateLimits {
    RateLimits::of(follower, TeleopConfig::default().max_height_rate, g)
}

pub(crate) fn plan_task(
    p: &PlanTaskFile,
    world: &World,
    g: &RoverGeometry,
    scenario: &Path,
) -> Checked<TaskSpec> {
    let defaults = FollowerConfig::default();
    let follower = FollowerConfig {
        max_speed: match p.max_speed_mps {
            Some(v) => positive("task.max_speed_mps", v, MAX_WHEEL_SPEED_MPS, "m/s")?,
            None => PLAN_MAX_SPEED_MPS,
        },
        max_yaw_rate: match p.max_yaw_rate_dps {
            Some(v) => {
                positive("task.max_yaw_rate_dps", v, MAX_YAW_RATE_DPS, "deg/s")?.to_radians()
            }
            None => defaults.max_yaw_rate,
        },
        epsilon: match p.epsilon {
            Some(e) => positive("task.epsilon", e, 1.0, "(m and rad summed)")?,
            None => defaults.epsilon,
        },
        lookahead: match p.lookahead {
            Some(l) => positive("task.lookahead", l, 5.0, "(m and rad summed)")?,
            None => defaults.lookahead,
        },
        ..defaults
    };
    let stall_s = match p.stall_s {
        Some(s) => positive("task.stall_s", s, MAX_STALL_S, "s")?,
        None => 30.0,
    };
    let planner_fields = [
        ("samples", p.samples.is_some()),
        ("sub_samples", p.sub_samples.is_some()),
        ("beta_min_deg", p.beta_min_deg.is_some()),
        ("r_tunnel_kj", p.r_tunnel_kj.is_some()),
        ("r_singe_m", p.r_singe_m.is_some()),
        ("ell", p.ell.is_some()),
        ("fix", p.fix.is_some()),
        ("feedback_sampling", p.feedback_sampling.is_some()),
        ("planner_seed", p.planner_seed.is_some()),
        ("time_limit_s", p.time_limit_s.is_some()),
    ];
    let source: PlanSource = match (&p.plan_file, &p.planner) {
        (Some(_), Some(_)) => {
            return Err(Bad::new(
                "task.plan_file",
                "give either plan_file or planner, not both",
            ));
        }
        (None, None) => {
            return Err(Bad::new(
                "task",
                "a plan task needs plan_file = \"plan.json\" or planner = \"hbfmt\"",
            ));
        }
        (Some(file), None) => {
            if let Some((name, _)) = planner_fields.iter().find(|(_, set)| *set) {
                return Err(Bad::new(
                    format!("task.{name}"),
                    "is a planner setting; a plan file is already planned",
                ));
            }
            let path = scenario.parent().unwrap_or(Path::new(".")).join(file);
            let plan =
                PlanFile::load(&path).map_err(|e| Bad::new("task.plan_file", e.to_string()))?;
            PlanSource::Ready(Arc::new(PreparedPlan::new(plan, g, &limits(&follower, g))))
        }
        (None, Some(name)) => {
            let planner: PlannerKind = name
                .parse()
                .map_err(|e: String| Bad::new("task.planner", e))?;
            if world.planning.is_none() {
                return Err(Bad::new(
                    "task.planner",
                    format!(
                        "world `{}` has no [planning] section to plan in",
                        world.name
                    ),
                ));
            }
            let count = |field: &str, n: Option<u64>| -> Checked<Option<usize>> {
                n.map(|n| {
                    if (2..=MAX_SAMPLES as u64).contains(&n) {
                        Ok(n as usize)
                    } else {
                        Err(Bad::new(
                            format!("task.{field}"),
                            format!("{n} is not in 2..={MAX_SAMPLES}"),
                        ))
                    }
                })
                .transpose()
            };
            let mut fixed = Vec::new();
            for (dim, value) in p.fix.iter().flatten() {
                fixed.push(
                    fixed_dimension(dim, *value)
                        .map_err(|m| Bad::new(format!("task.fix.{dim}"), m))?,
                );
            }
            PlanSource::Planner(PlanRequest {
                planner,
                samples: count("samples", p.samples)?,
                sub_samples: count("sub_samples", p.sub_samples)?,
                r_singe: p
                    .r_singe_m
                    .map(|r| in_range("task.r_singe_m", r, 0.0, 1000.0, "m"))
                    .transpose()?,
                r_tunnel_kj: p
                    .r_tunnel_kj
                    .map(|r| positive("task.r_tunnel_kj", r, 1000.0, "kJ"))
                    .transpose()?,
                ell: p
                    .ell
                    .map(|l| positive("task.ell", l, 1.0, ""))
                    .transpose()?,
                beta_min: p
                    .beta_min_deg
                    .map(|b| {
                        in_range("task.beta_min_deg", b, 0.0, 89.9, "deg").map(f64::to_radians)
                    })
                    .transpose()?,
                feedback_sampling: p.feedback_sampling,
                fixed,
                seed: p.planner_seed.unwrap_or(0),
                time_limit_s: p
                    .time_limit_s
                    .map(|t| positive("task.time_limit_s", t, MAX_TIME_LIMIT_S, "s"))
                    .transpose()?,
            })
        }
    };
    let replan = match (p.replan_on_stop, p.max_replans) {
        (Some(true), max) => {
            if world.planning.is_none() {
                return Err(Bad::new(
                    "task.replan_on_stop",
                    format!(
                        "world `{}` has no [planning] section to plan again in",
                        world.name
                    ),
                ));
            }
            let max = match max {
                Some(m) if (1..=100).contains(&m) => m,
                Some(m) => {
                    return Err(Bad::new(
                        "task.max_replans",
                        format!("{m} is not in 1..=100"),
                    ));
                }
                None => DEFAULT_MAX_REPLANS,
            };
            let request = match &source {
                PlanSource::Planner(r) => r.clone(),
                PlanSource::Ready(_) => PlanRequest::default(),
            };
            Some((request, max))
        }
        (_, Some(_)) => {
            return Err(Bad::new("task.max_replans", "needs replan_on_stop = true"));
        }
        _ => None,
    };
    Ok(TaskSpec::Plan(Box::new(PlanTask {
        source,
        follower,
        stall_s,
        replan,
    })))
}
