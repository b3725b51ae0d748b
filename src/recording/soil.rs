//! The soil in the recording: each wheel's sinkage and slip as time series, and the ruts the
//! wheels have pressed, as points on the ground coloured by depth.

use mammoth_kinematics::LEG_COUNT;

use super::{Recorder, RecordingError, f};
use crate::scenario::CycleView;

/// The ruts every this many logs (every 5 s at the 20 Hz cycle).
const RUTS_EVERY: u64 = 100;
/// Sinkage (m) drawn at the darkest colour.
const DEEPEST: f64 = 0.06;

impl Recorder {
    /// Per-wheel sinkage (mm) and slip, and every few seconds the rut grid.
    pub(super) fn record_soil(&mut self, view: &CycleView) -> Result<(), RecordingError> {
        let Some(twin) = view.twin else {
            return Ok(());
        };
        let t = view.time;
        for (leg, w) in twin.wheel_soil().iter().enumerate().take(LEG_COUNT) {
            if w.load > 0.0 {
                self.scalar(
                    &format!("plots/soil/sinkage_mm/leg{}", leg + 1),
                    t,
                    w.sinkage * 1e3,
                )?;
                self.scalar(&format!("plots/soil/slip/leg{}", leg + 1), t, w.slip)?;
            }
        }
        if self.logs.is_multiple_of(RUTS_EVERY) && !twin.ruts().is_empty() {
            let world = twin.world();
            let cells = twin.ruts().cells();
            let points: Vec<[f32; 3]> = cells
                .iter()
                .map(|&(x, y, d)| [f(x), f(y), f(world.height_at(x, y) - d + 0.002)])
                .collect();
            let colours: Vec<rerun::Color> = cells
                .iter()
                .map(|&(_, _, d)| {
                    let s = (d / DEEPEST).clamp(0.0, 1.0);
                    let mix = |a: f64, b: f64| (a + (b - a) * s) as u8;
                    rerun::Color::from_rgb(mix(235.0, 120.0), mix(205.0, 30.0), mix(140.0, 20.0))
                })
                .collect();
            self.log(
                "world/ruts",
                Some(t),
                &rerun::Points3D::new(points)
                    .with_colors(colours)
                    .with_radii([0.01]),
            )?;
        }
        Ok(())
    }
}
