//! Pass criteria: `METRIC OP VALUE`, e.g. `beta_min_deg > 20`, checked against the metrics the
//! run measured (see [`METRICS`]).

use crate::twin::ActuatorId;

/// A comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessOrEqual,
    /// `>`
    Greater,
    /// `>=`
    GreaterOrEqual,
}

impl Comparison {
    /// Whether `value op limit` holds.
    pub fn holds(self, value: f64, limit: f64) -> bool {
        match self {
            Self::Less => value < limit,
            Self::LessOrEqual => value <= limit,
            Self::Greater => value > limit,
            Self::GreaterOrEqual => value >= limit,
        }
    }

    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Less => "<",
            Self::LessOrEqual => "<=",
            Self::Greater => ">",
            Self::GreaterOrEqual => ">=",
        }
    }
}

/// A pass criterion: `metric op limit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Criterion {
    /// The metric's name (see [`METRICS`]).
    pub metric: String,
    /// The comparison.
    pub op: Comparison,
    /// The limit.
    pub limit: f64,
}

impl Criterion {
    /// As written: `beta_min_deg > 0`.
    pub fn name(&self) -> String {
        format!("{} {} {}", self.metric, self.op.symbol(), self.limit)
    }
}

/// The scalar metrics a criterion may name; `energy_j.leg1_hip` and its kin name one actuator,
/// and a plan task adds [`crate::plan_following::PlanFollowingMetrics::SCALARS`].
pub const METRICS: &[&str] = &[
    "body_drift_m",
    "body_drift_xy_m",
    "body_speed_mean_mps",
    "distance_m",
    "beta_min_deg",
    "final_position_error_m",
    "final_yaw_error_deg",
    "heading_error_max_deg",
    "energy_j_total",
    "bus_energy_j_total",
    "attitude_max_deg",
    "speed_final_mps",
    "task_done",
    "link_timeouts",
    "stability_stops",
    "parallelogram_error_max_deg",
    "final_x_m",
    "final_y_m",
    "final_z_m",
    "energy_per_distance_kj_m",
];

/// The scalars a rowing or inchworming task adds; `slip_m.leg1` .. `slip_m.leg4` name a wheel.
pub const MODE_METRICS: &[&str] = &["cycles", "distance_per_cycle_m", "distance_along_m"];

/// The scalars a suspension task adds; `.leg1` .. `.leg4` (and `.total` for the airborne time)
/// name a wheel.
pub const SUSPENSION_METRICS: &[&str] = &[
    "pitch_max_deg",
    "roll_max_deg",
    "wheel_airborne_s",
    "wheel_airborne_s.total",
    "line_offset_max_m",
    "heading_change_max_deg",
    "map_height_rmse_m",
    "map_height_offset_m",
    "map_coverage",
];

/// The suspension's per-wheel scalars, `PREFIX.leg1` .. `PREFIX.leg4`.
pub const SUSPENSION_WHEEL_METRICS: &[&str] = &[
    "wheel_airborne_s.",
    "contact_height_max_m.",
    "wheel_on_top_s.",
    "wheel_crossed.",
];

/// The scalars a run on deformable soil adds ([`super::soil_metrics::SoilMetrics`]).
pub const SOIL_METRICS: &[&str] = &["wheel_slip_mean", "sinkage_mean_m", "sinkage_max_m"];

/// The scalars of the localisation in-process ([`super::localisation_metrics`]).
pub const LOCALISATION_METRICS: &[&str] = &[
    "localisation_error_rms_m",
    "localisation_error_max_m",
    "localisation_yaw_error_rms_deg",
    "localisation_fix_gap_max_s",
];

/// Whether `metric` names one wheel of a per-wheel metric: `PREFIX.leg1` .. `PREFIX.leg4`.
fn per_wheel(metric: &str, prefix: &str) -> bool {
    metric
        .strip_prefix(prefix)
        .is_some_and(|leg| matches!(leg, "leg1" | "leg2" | "leg3" | "leg4"))
}

/// Parse a criterion as written in a scenario file.
pub fn parse_criterion(text: &str) -> Result<Criterion, String> {
    let mut parts = text.split_whitespace();
    let (Some(metric), Some(op), Some(limit), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(format!(
            "`{text}` is not `METRIC OP VALUE`, e.g. `beta_min_deg > 0`"
        ));
    };
    let subspace = |prefix: &str| {
        metric
            .strip_prefix(prefix)
            .is_some_and(|n| mammoth_planner::SubspaceCost::NAMES.contains(&n))
    };
    let plan = crate::plan_following::PlanFollowingMetrics::SCALARS;
    let known = METRICS.contains(&metric)
        || plan.contains(&metric)
        || metric
            .strip_prefix("energy_j.")
            .is_some_and(|a| ActuatorId::from_name(a).is_some())
        || MODE_METRICS.contains(&metric)
        || per_wheel(metric, "slip_m.")
        || SUSPENSION_METRICS.contains(&metric)
        || SOIL_METRICS.contains(&metric)
        || LOCALISATION_METRICS.contains(&metric)
        || SUSPENSION_WHEEL_METRICS
            .iter()
            .any(|prefix| per_wheel(metric, prefix))
        || subspace("nrmse.")
        || subspace("rmse_j.");
    if !known {
        return Err(format!(
            "unknown metric `{metric}`; known: {}, energy_j.leg1_hip .. energy_j.leg4_wheel; \
             for a plan task {}, nrmse.SUBSPACE and rmse_j.SUBSPACE (translation, z, yaw, \
             q_h1 .. q_u4); for rowing and inchworming {}, slip_m.leg1 .. slip_m.leg4; for \
             the suspension {}, and per wheel .leg1 .. .leg4 of {}; on deformable soil {}; \
             in-process {}",
            METRICS.join(", "),
            plan.join(", "),
            MODE_METRICS.join(", "),
            SUSPENSION_METRICS.join(", "),
            SUSPENSION_WHEEL_METRICS
                .iter()
                .map(|p| p.trim_end_matches('.'))
                .collect::<Vec<_>>()
                .join(", "),
            SOIL_METRICS.join(", "),
            LOCALISATION_METRICS.join(", ")
        ));
    }
    let op = match op {
        "<" => Comparison::Less,
        "<=" => Comparison::LessOrEqual,
        ">" => Comparison::Greater,
        ">=" => Comparison::GreaterOrEqual,
        other => return Err(format!("unknown comparison `{other}`: use <, <=, > or >=")),
    };
    let limit: f64 = limit
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("`{limit}` is not a number"))?;
    Ok(Criterion {
        metric: metric.to_string(),
        op,
        limit,
    })
}
