//! The `[planning]` section of a world file: the planning problem posed in it (start, goal,
//! sampling bounds) and the planner's defaults (Table 6.2, sec. 6.5.2, sec. 7.1).

use serde::Deserialize;

/// The most samples a planning run may ask for: the FMT* family keeps about 1,060 neighbours of
/// 12 bytes per sample at this count (k of eq. 6.1), 2.5 GB; eight times Table 6.1's largest.
pub const MAX_SAMPLES: usize = 200_000;
/// The longest planning time limit (s): a day (Table 6.1 allows 350-450 s).
pub const MAX_TIME_LIMIT_S: f64 = 86_400.0;

/// A rover configuration of the planner's 8-DOF space (sec. 6.4), in SI units (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanningPose {
    /// Body position [x, y, z] in the world (m).
    pub position: [f64; 3],
    /// Body yaw psi (rad).
    pub yaw: f64,
    /// Hip angles q_H1..q_H4 (rad), legs numbered 1-4 counter-clockwise from front left.
    pub hips: [f64; 4],
}

/// The planning problem of a world and the planner parameters it was tuned with.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanningSetup {
    /// Initial state x_init.
    pub start: PlanningPose,
    /// Goal state x_goal.
    pub goal: PlanningPose,
    /// Sampling range of the body's x (m): the world's extent unless the file narrows it.
    pub x_range: [f64; 2],
    /// Sampling range of the body's y (m), likewise.
    pub y_range: [f64; 2],
    /// Sampling range of the body height z (m).
    pub z_range: [f64; 2],
    /// Sampling range of the yaw (rad); the full circle means SO(2) with wrap-around.
    pub yaw_range: [f64; 2],
    /// Sampling range of every hip (rad).
    pub hip_range: [f64; 2],
    /// Static-stability margin beta_min (rad), sec. 6.4.1.
    pub beta_min: f64,
    /// Collision-based feedback sampling (Alg. 9) on by default.
    pub feedback_sampling: bool,
    /// Full-space samples n.
    pub samples: usize,
    /// Sub-space samples n# (HBFMT*).
    pub sub_samples: usize,
    /// Singe radius r_singe (m), Table 6.2.
    pub r_singe: f64,
    /// Tunnel radius r_tunnel (kJ), Table 6.2.
    pub r_tunnel_kj: f64,
    /// Uniform fraction l of the full-space samples, Table 6.2.
    pub ell: f64,
    /// Obstacle inflation of the planner's map (m), sec. 7.1.
    pub obstacle_margin: f64,
    /// Planning time limit (s), Table 6.1.
    pub time_limit_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PoseFile {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    #[serde(default)]
    pub yaw_deg: f64,
    #[serde(default)]
    pub hips_deg: [f64; 4],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlanningFile {
    pub start: PoseFile,
    pub goal: PoseFile,
    #[serde(default)]
    pub x_range: Option<[f64; 2]>,
    #[serde(default)]
    pub y_range: Option<[f64; 2]>,
    pub z_range: [f64; 2],
    #[serde(default = "full_circle")]
    pub yaw_range_deg: [f64; 2],
    #[serde(default = "hip_limits")]
    pub hip_range_deg: [f64; 2],
    #[serde(default = "default_beta")]
    pub beta_min_deg: f64,
    #[serde(default)]
    pub feedback_sampling: bool,
    #[serde(default = "default_samples")]
    pub samples: usize,
    #[serde(default = "default_sub_samples")]
    pub sub_samples: usize,
    pub r_singe: f64,
    pub r_tunnel_kj: f64,
    #[serde(default = "default_ell")]
    pub ell: f64,
    #[serde(default = "default_margin")]
    pub obstacle_margin: f64,
    #[serde(default = "default_time_limit")]
    pub time_limit_s: f64,
}

fn full_circle() -> [f64; 2] {
    [-180.0, 180.0]
}
fn hip_limits() -> [f64; 2] {
    [-135.0, 135.0]
}
fn default_beta() -> f64 {
    10.0
}
fn default_samples() -> usize {
    5000
}
fn default_sub_samples() -> usize {
    1000
}
fn default_ell() -> f64 {
    0.2
}
fn default_margin() -> f64 {
    0.1
}
fn default_time_limit() -> f64 {
    450.0
}

impl PoseFile {
    fn to_pose(&self) -> PlanningPose {
        PlanningPose {
            position: [self.x, self.y, self.z],
            yaw: self.yaw_deg.to_radians(),
            hips: self.hips_deg.map(f64::to_radians),
        }
    }

    fn finite(&self) -> bool {
        [self.x, self.y, self.z, self.yaw_deg]
            .iter()
            .chain(&self.hips_deg)
            .all(|v| v.is_finite())
    }
}

fn ordered(r: &[f64; 2]) -> bool {
    r[0].is_finite() && r[1].is_finite() && r[0] < r[1]
}

impl PlanningFile {
    /// Check every value; on failure the field's name and what is wrong.
    pub(crate) fn check(&self, size: [f64; 2]) -> Result<PlanningSetup, (String, String)> {
        let bad = |field: &str, msg: String| Err((format!("planning.{field}"), msg));
        let x_range = self.x_range.unwrap_or([0.0, size[0]]);
        let y_range = self.y_range.unwrap_or([0.0, size[1]]);
        for (field, r, extent) in [("x_range", x_range, size[0]), ("y_range", y_range, size[1])] {
            if !ordered(&r) || r[0] < 0.0 || r[1] > extent {
                return bad(
                    field,
                    format!("needs 0 <= min < max <= {extent} (m, the world's extent)"),
                );
            }
        }
        if !ordered(&self.z_range) || self.z_range[0] <= 0.0 {
            return bad("z_range", "needs 0 < min < max (m)".into());
        }
        if !ordered(&self.yaw_range_deg)
            || self.yaw_range_deg[0] < -180.0
            || self.yaw_range_deg[1] > 180.0
        {
            return bad("yaw_range_deg", "needs -180 <= min < max <= 180".into());
        }
        let limits = mammoth_kinematics::RoverGeometry::mammoth().limits;
        let (h_lo, h_hi) = (limits.hip_min.to_degrees(), limits.hip_max.to_degrees());
        if !ordered(&self.hip_range_deg)
            || self.hip_range_deg[0] < h_lo - 1e-9
            || self.hip_range_deg[1] > h_hi + 1e-9
        {
            return bad(
                "hip_range_deg",
                format!("needs {h_lo:.0} <= min < max <= {h_hi:.0} deg (the hips' limits)"),
            );
        }
        for (name, pose) in [("start", &self.start), ("goal", &self.goal)] {
            if !pose.finite() {
                return bad(name, "every value must be finite".into());
            }
            if !(x_range[0]..=x_range[1]).contains(&pose.x)
                || !(y_range[0]..=y_range[1]).contains(&pose.y)
            {
                return bad(
                    name,
                    format!(
                        "({}, {}) lies outside the sampled region x {x_range:?}, y {y_range:?}",
                        pose.x, pose.y
                    ),
                );
            }
            if !(self.z_range[0]..=self.z_range[1]).contains(&pose.z) {
                return bad(
                    &format!("{name}.z"),
                    format!("{} m is outside z_range {:?}", pose.z, self.z_range),
                );
            }
            if let Some(h) = pose
                .hips_deg
                .iter()
                .find(|h| !(self.hip_range_deg[0]..=self.hip_range_deg[1]).contains(*h))
            {
                return bad(
                    &format!("{name}.hips_deg"),
                    format!("{h} deg is outside hip_range_deg {:?}", self.hip_range_deg),
                );
            }
        }
        if !(self.beta_min_deg.is_finite() && (0.0..90.0).contains(&self.beta_min_deg)) {
            return bad("beta_min_deg", "needs 0 <= beta < 90 deg".into());
        }
        for (field, n) in [("samples", self.samples), ("sub_samples", self.sub_samples)] {
            if !(2..=MAX_SAMPLES).contains(&n) {
                return bad(field, format!("needs 2..={MAX_SAMPLES} samples"));
            }
        }
        if !(self.r_singe.is_finite() && self.r_singe >= 0.0) {
            return bad("r_singe", "must be >= 0 (m)".into());
        }
        if !(self.r_tunnel_kj.is_finite() && self.r_tunnel_kj > 0.0) {
            return bad("r_tunnel_kj", "must be > 0 (kJ)".into());
        }
        if !(self.ell > 0.0 && self.ell <= 1.0) {
            return bad("ell", "must be in (0, 1]".into());
        }
        if !(self.obstacle_margin.is_finite() && self.obstacle_margin >= 0.0) {
            return bad("obstacle_margin", "must be >= 0 (m)".into());
        }
        if !(self.time_limit_s.is_finite()
            && self.time_limit_s > 0.0
            && self.time_limit_s <= MAX_TIME_LIMIT_S)
        {
            return bad(
                "time_limit_s",
                format!("must be in (0, {MAX_TIME_LIMIT_S}] s"),
            );
        }
        let rad = |r: [f64; 2]| r.map(f64::to_radians);
        Ok(PlanningSetup {
            start: self.start.to_pose(),
            goal: self.goal.to_pose(),
            x_range,
            y_range,
            z_range: self.z_range,
            yaw_range: rad(self.yaw_range_deg),
            hip_range: rad(self.hip_range_deg),
            beta_min: self.beta_min_deg.to_radians(),
            feedback_sampling: self.feedback_sampling,
            samples: self.samples,
            sub_samples: self.sub_samples,
            r_singe: self.r_singe,
            r_tunnel_kj: self.r_tunnel_kj,
            ell: self.ell,
            obstacle_margin: self.obstacle_margin,
            time_limit_s: self.time_limit_s,
        })
    }
}
