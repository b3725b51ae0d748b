//! A suspension run in the recording (sec. 4.5): the latest depth cloud and the terrain map where
//! the controller placed them, each wheel's r_terrain and r_look points, v_Cz commanded against
//! the contact's measured vertical rate, and each wheel's contact by the thigh load cells with
//! their filtered force.

use mammoth_kinematics::LEG_COUNT;

use super::{Recorder, RecordingError, f};
use crate::scenario::CycleView;

/// The cloud every this many logs (2 Hz at the 20 Hz cycle), the map every `MAP_EVERY`.
const CLOUD_EVERY: u64 = 10;
const MAP_EVERY: u64 = 100;

impl Recorder {
    /// The camera's latest cloud and the map (where the controller has them), the terrain and
    /// lookahead points, and v_Cz commanded and measured per leg.
    pub(super) fn record_suspension(&mut self, view: &CycleView) -> Result<(), RecordingError> {
        let t = view.time;
        if let Some(mapper) = view.controller.mapper() {
            if self.logs.is_multiple_of(CLOUD_EVERY)
                && let (Some(cloud), Some(sensor)) = (&view.frame.depth, mapper.sensor_pose())
            {
                let points: Vec<[f32; 3]> = cloud
                    .points_m()
                    .map(|p| {
                        let w = sensor * p;
                        [f(w.x), f(w.y), f(w.z)]
                    })
                    .collect();
                self.log(
                    "world/rgbd/cloud",
                    Some(t),
                    &rerun::Points3D::new(points)
                        .with_radii([0.006])
                        .with_colors([rerun::Color::from_rgb(80, 170, 255)]),
                )?;
            }
            if self.logs.is_multiple_of(MAP_EVERY) {
                let points: Vec<[f32; 3]> = mapper
                    .map()
                    .points()
                    .map(|p| [f(p[0]), f(p[1]), f(p[2])])
                    .collect();
                self.log(
                    "world/rgbd/map",
                    Some(t),
                    &rerun::Points3D::new(points)
                        .with_radii([0.008])
                        .with_colors([rerun::Color::from_rgb(150, 150, 150)]),
                )?;
            }
        }
        let Some(s) = view.controller.status().suspension else {
            return Ok(());
        };
        let mut marks = Vec::new();
        for leg in &s.legs {
            if let Some(z) = leg.terrain {
                marks.push([f(leg.contact.x), f(leg.contact.y), f(z)]);
            }
            if let Some(z) = leg.look {
                marks.push([f(leg.look_at.x), f(leg.look_at.y), f(z)]);
            }
        }
        self.log(
            "world/suspension/terrain_and_look",
            Some(t),
            &rerun::Points3D::new(marks)
                .with_radii([0.02])
                .with_colors([rerun::Color::from_rgb(255, 200, 0)]),
        )?;
        let contacts: [f64; LEG_COUNT] =
            std::array::from_fn(|leg| view.evaluation.frames.legs[leg].contact.position.z);
        let measured = self
            .last_contacts
            .filter(|(t0, _)| t > *t0)
            .map(|(t0, z0)| {
                std::array::from_fn::<f64, LEG_COUNT, _>(|l| (contacts[l] - z0[l]) / (t - t0))
            });
        self.last_contacts = Some((t, contacts));
        let loads = view.controller.load_contacts().filtered();
        for (leg, l) in s.legs.iter().enumerate() {
            self.scalar(
                &format!("plots/wheel_load/down/leg{}", leg + 1),
                t,
                if l.loaded { 1.0 } else { 0.0 },
            )?;
            if let Some(force) = loads {
                self.scalar(
                    &format!("plots/wheel_load/force_kn/leg{}", leg + 1),
                    t,
                    force[leg] / 1000.0,
                )?;
            }
            self.scalar(
                &format!("plots/suspension/v_cz_commanded/leg{}", leg + 1),
                t,
                l.v_cz,
            )?;
            if let Some(m) = measured {
                self.scalar(
                    &format!("plots/suspension/v_cz_measured/leg{}", leg + 1),
                    t,
                    m[leg],
                )?;
            }
        }
        Ok(())
    }
}
