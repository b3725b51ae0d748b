//! What a recording shows every logged cycle: the rover's links posed, its trajectory, the wheel
//! contacts, the support polygon and the centre of mass on it, the ruts; time series of beta and
//! each edge's eta, of every actuator's commanded and measured position and velocity, its current
//! (as reported, and in-process the bus current through its drive) and energy, of each wheel's
//! sinkage and slip, and of the link's counters.

use mammoth_control::messages::{LINEAR_COUNT, ROTARY_COUNT, rotary_name};
use mammoth_kinematics::LEG_COUNT;

use super::{Recorder, RecordingError, f, pose};
use crate::scenario::CycleView;
use crate::twin::{ActuatorId, ActuatorRole};

/// A trajectory point every this many logs (2 Hz), the strip re-logged every `TRAIL_EVERY` logs.
const TRAIL_POINT_EVERY: u64 = 5;
const TRAIL_EVERY: u64 = 50;

impl Recorder {
    /// A mobility mode's primitive and cycles as time series, and the wheels' tracks on the
    /// ground as line strips (Fig. 5.4).
    fn record_mode(&mut self, view: &CycleView) -> Result<(), RecordingError> {
        let Some(mode) = view.controller.status().mode else {
            return Ok(());
        };
        let t = view.time;
        self.scalar("plots/mode/primitive", t, f64::from(mode.phase.index()))?;
        self.scalar("plots/mode/cycles", t, f64::from(mode.cycles))?;
        if self.logs.is_multiple_of(TRAIL_POINT_EVERY) {
            for (leg, track) in self.wheel_tracks.iter_mut().enumerate() {
                let c = view.evaluation.frames.legs[leg].contact.position;
                track.push([f(c.x), f(c.y), f(c.z) + 0.005]);
            }
        }
        if self.logs.is_multiple_of(TRAIL_EVERY) {
            let tracks = self.wheel_tracks.clone();
            self.log(
                "world/wheel_tracks",
                Some(t),
                &rerun::LineStrips3D::new(tracks)
                    .with_colors([rerun::Color::from_rgb(120, 90, 60)])
                    .with_radii([0.01]),
            )?;
        }
        Ok(())
    }

    pub(super) fn record(&mut self, view: &CycleView) -> Result<(), RecordingError> {
        let t = view.time;
        self.record_touches(view)?;
        // The rover: links posed, trajectory, contacts, support polygon, centre of mass.
        match view.twin {
            Some(twin) => {
                for (i, frame) in twin.link_frames().iter().enumerate() {
                    let name = self.description.links[i].name.clone();
                    self.log(&format!("rover/{name}"), Some(t), &pose(frame))?;
                }
                let contacts: Vec<[f32; 3]> = twin
                    .wheel_contacts()
                    .iter()
                    .flatten()
                    .map(|(p, _)| [f(p.x), f(p.y), f(p.z)])
                    .collect();
                self.log(
                    "rover/contacts",
                    Some(t),
                    &rerun::Points3D::new(contacts)
                        .with_radii([0.015])
                        .with_colors([rerun::Color::from_rgb(255, 60, 60)]),
                )?;
            }
            // Over UDP only the estimate is known: pose the body by it.
            None => self.log("rover/body", Some(t), &pose(&view.evaluation.frames.body))?,
        }
        let p = view.state.pose.position;
        if self.logs.is_multiple_of(TRAIL_POINT_EVERY) {
            self.trail.push([f(p.x), f(p.y), f(p.z)]);
        }
        self.record_mode(view)?;
        self.record_suspension(view)?;
        self.record_soil(view)?;
        if self.logs.is_multiple_of(TRAIL_EVERY) {
            let trail = self.trail.clone();
            self.log(
                "world/trajectory",
                Some(t),
                &rerun::LineStrips3D::new([trail])
                    .with_colors([rerun::Color::from_rgb(40, 200, 120)]),
            )?;
        }
        let eval = view.evaluation;
        if let Some(s) = &eval.stability {
            let points: Vec<[f32; 3]> = s
                .edges()
                .iter()
                .chain(s.edges().first())
                .map(|e| {
                    let c = eval.frames.legs[e.from_leg].contact.position;
                    [f(c.x), f(c.y), f(c.z)]
                })
                .collect();
            let ground = points.iter().map(|q| q[2]).sum::<f32>() / points.len().max(1) as f32;
            self.log(
                "rover/support_polygon",
                Some(t),
                &rerun::LineStrips3D::new([points])
                    .with_colors([rerun::Color::from_rgb(250, 200, 40)]),
            )?;
            let com = eval.centre_of_mass;
            self.log(
                "rover/com_projection",
                Some(t),
                &rerun::Points3D::new([[f(com.x), f(com.y), ground]])
                    .with_radii([0.03])
                    .with_colors([rerun::Color::from_rgb(250, 120, 20)]),
            )?;
            self.scalar("plots/stability/beta_deg", t, s.beta.to_degrees())?;
            for e in s.edges() {
                let entity = format!(
                    "plots/stability/eta_deg/edge_{}_{}",
                    e.from_leg + 1,
                    e.to_leg + 1
                );
                self.scalar(&entity, t, e.eta.to_degrees())?;
            }
        }
        // Actuators: commanded and measured, current, energy.
        let frame = view.frame;
        for i in 0..ROTARY_COUNT {
            let name = rotary_name(i);
            let r = frame.rotary[i];
            let base = format!("plots/actuators/{name}");
            self.scalar(&format!("{base}/position/measured"), t, r.position)?;
            self.scalar(&format!("{base}/velocity/measured"), t, r.velocity)?;
            self.scalar(&format!("{base}/current"), t, r.current)?;
            if let Some(c) = view.commands {
                self.scalar(
                    &format!("{base}/position/commanded"),
                    t,
                    c.rotary[i].position,
                )?;
                self.scalar(
                    &format!("{base}/velocity/commanded"),
                    t,
                    c.rotary[i].velocity,
                )?;
            }
        }
        let tri = self.geometry.thigh_triangle;
        for leg in 0..LINEAR_COUNT {
            let l = frame.linear[leg];
            let base = format!("plots/actuators/leg{}_thigh", leg + 1);
            self.scalar(&format!("{base}/stroke/measured"), t, l.stroke)?;
            self.scalar(&format!("{base}/current"), t, l.current)?;
            self.scalar(&format!("{base}/force"), t, l.force)?;
            if let Some(c) = view.commands {
                self.scalar(&format!("{base}/stroke/commanded"), t, c.linear[leg].stroke)?;
                self.scalar(
                    &format!("{base}/velocity/commanded"),
                    t,
                    c.linear[leg].speed,
                )?;
            }
            if let Ok(q) = tri.angle_from_stroke(l.stroke) {
                self.scalar(&format!("{base}/position/measured"), t, q)?;
            }
        }
        if let Some(twin) = view.twin {
            let energy = twin.energy_by_actuator();
            for (name, e) in &energy {
                self.scalar(&format!("plots/energy/{name}"), t, *e)?;
            }
            let total = energy.iter().map(|(_, e)| e).sum();
            self.scalar("plots/energy/total", t, total)?;
            // What the drives draw from the bus, beside the currents they report.
            self.scalar("plots/energy/bus_total", t, twin.total_bus_energy())?;
            for (name, bus) in twin.bus_current_by_actuator() {
                self.scalar(&format!("plots/actuators/{name}/bus_current"), t, bus)?;
            }
            for leg in 0..LEG_COUNT {
                let id = ActuatorId::new(leg, ActuatorRole::Thigh);
                let q = twin.joint_position(id);
                self.scalar(
                    &format!("plots/actuators/leg{}_thigh/position/true", leg + 1),
                    t,
                    q,
                )?;
            }
        }
        for (name, v) in view.link.named() {
            self.scalar(&format!("plots/link/{name}"), t, v as f64)?;
        }
        self.logs += 1;
        Ok(())
    }
}
