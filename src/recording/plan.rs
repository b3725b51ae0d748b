//! What a recording shows of a plan task: the planned body path and the planned rover at each
//! of its waypoints, ghosted (static, under `world/plan`); each contact with an obstacle or a
//! wall as an event (a text line under `events` and a mark at the touching link); and, once the
//! run is over, the accumulated work of the plan and of the twin by sub-space against tau
//! (`plots/plan_work/{plan,twin}/SUBSPACE` on the `tau_percent` timeline).

use mammoth_kinematics::{BodyPose, LegJoints, RoverState};
use mammoth_planner::SubspaceCost;
use rerun::{TimeCell, TimePoint, Timeline};

use super::{Recorder, RecordingError, f};
use crate::plan_following::PlanFollowingMetrics;
use crate::scenario::{CycleView, Scenario};

impl Recorder {
    /// The plan of a plan task (nothing for other tasks).
    pub(super) fn log_plan(&mut self, scenario: &Scenario) -> Result<(), RecordingError> {
        let Some((_, plan)) = scenario.task.prepared_plan() else {
            return Ok(());
        };
        let path: Vec<[f32; 3]> = plan
            .plan
            .path
            .iter()
            .map(|w| [f(w.x), f(w.y), f(w.z)])
            .collect();
        self.log_static(
            "world/plan/path",
            &rerun::LineStrips3D::new([path.clone()])
                .with_colors([rerun::Color::from_rgb(60, 120, 255)])
                .with_radii([0.01]),
        )?;
        self.log_static(
            "world/plan/waypoints",
            &rerun::Points3D::new(path)
                .with_radii([0.03])
                .with_colors([rerun::Color::from_rgb(60, 120, 255)]),
        )?;
        // The planned rover at each waypoint: its legs as chains from the body, translucent.
        let mut strips: Vec<Vec<[f32; 3]>> = Vec::new();
        for w in plan.plan.waypoints() {
            let state = RoverState {
                pose: BodyPose::new(w.position[0], w.position[1], w.position[2], 0.0, 0.0, w.yaw),
                legs: std::array::from_fn(|l| LegJoints::new(w.hips[l], w.thighs[l])),
            };
            let frames = self.geometry.forward_kinematics(&state);
            let b = frames.body.position;
            for leg in &frames.legs {
                let chain = [
                    b,
                    leg.hip.position,
                    leg.upper_thigh.position,
                    leg.steering.position,
                    leg.wheel.position,
                    leg.contact.position,
                ];
                strips.push(chain.iter().map(|p| [f(p.x), f(p.y), f(p.z)]).collect());
            }
        }
        self.log_static(
            "world/plan/poses",
            &rerun::LineStrips3D::new(strips)
                .with_colors([rerun::Color::from_unmultiplied_rgba(60, 120, 255, 90)])
                .with_radii([0.008]),
        )
    }

    /// New contacts with obstacles or walls since the last logged cycle, as events.
    pub(super) fn record_touches(&mut self, view: &CycleView) -> Result<(), RecordingError> {
        let Some(twin) = view.twin else {
            return Ok(());
        };
        let touches = twin.touches();
        if touches.len() <= self.touches_logged {
            return Ok(());
        }
        let frames = twin.link_frames();
        for touch in &touches[self.touches_logged..] {
            if touch.kind == crate::twin::touches::TouchKind::Ground {
                self.log(
                    "events",
                    Some(touch.start_s),
                    &rerun::TextLog::new(format!("{} touches the ground", touch.link))
                        .with_level(rerun::TextLogLevel::WARN),
                )?;
                continue;
            }
            self.log(
                "events",
                Some(touch.start_s),
                &rerun::TextLog::new(format!(
                    "contact: {} with {} at {:.1} s",
                    touch.link, touch.part, touch.start_s
                ))
                .with_level(rerun::TextLogLevel::WARN),
            )?;
            if let Some(i) = self
                .description
                .links
                .iter()
                .position(|l| l.name == touch.link)
            {
                let p = frames[i].position;
                self.contact_marks.push([f(p.x), f(p.y), f(p.z)]);
            }
        }
        self.touches_logged = touches.len();
        let marks = self.contact_marks.clone();
        self.log(
            "world/plan/contacts",
            Some(view.time),
            &rerun::Points3D::new(marks)
                .with_radii([0.05])
                .with_colors([rerun::Color::from_rgb(255, 40, 40)]),
        )
    }

    /// The accumulated work of plan and twin by sub-space against tau, in percent.
    pub(super) fn log_work_against_tau(
        &mut self,
        p: &PlanFollowingMetrics,
    ) -> Result<(), RecordingError> {
        let timeline = Timeline::new_sequence("tau_percent");
        for (who, series) in [
            ("plan", &p.plan_work_against_tau),
            ("twin", &p.work_against_tau),
        ] {
            let n = series.len().max(2) - 1;
            for (k, parts) in series.iter().enumerate() {
                let percent = (100 * k / n) as i64;
                let tp = TimePoint::default().with(timeline, TimeCell::from_sequence(percent));
                for (i, name) in SubspaceCost::NAMES.iter().enumerate() {
                    let entity = format!("plots/plan_work/{who}/{name}");
                    self.log_at(
                        &entity,
                        format!("tau:{entity}"),
                        Some(tp.clone()),
                        &rerun::Scalars::single(parts[i]),
                    )?;
                }
            }
        }
        Ok(())
    }
}
