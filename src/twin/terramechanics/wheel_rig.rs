//! A single-wheel test rig, as Project Chrono's: the wheel on a carriage that carries a vertical
//! load and moves at a constant speed over a soil bin, while the wheel turns at the rate that
//! gives the slip asked for. The wheel is free to sink (the carriage's vertical slide, the load as
//! its weight), and the rig reads what the soil does to it: drawbar pull (the soil's net force
//! along the travel, which the carriage must hold back), driving torque, sinkage. It runs the
//! same soil model as the twin ([`super::wheel_soil`]) at the twin's step.

use mammoth_world::SoilParameters;
use nalgebra::Vector3;

use super::rut_grid::RutGrid;
use super::wheel_soil::{GroundPlane, Tyre, WheelMotion, WheelSoil, WheelSoilForce};
use crate::twin::physics_world::{GRAVITY, PHYSICS_DT};

/// One test of the rig.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigTest {
    /// Vertical load on the wheel (N).
    pub load: f64,
    /// Slip ratio s = 1 - v / (r omega), in [0, 1).
    pub slip: f64,
    /// Carriage speed (m/s).
    pub speed: f64,
}

/// The steady state of one test: means over the second half of the run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RigResult {
    /// The slip ratio.
    pub slip: f64,
    /// Drawbar pull (N): positive pulls the carriage forward.
    pub drawbar_pull_n: f64,
    /// The torque that turns the wheel against the soil (N m).
    pub torque_nm: f64,
    /// The rim's depth below the original surface (m).
    pub sinkage_m: f64,
    /// The vertical load (N).
    pub load_n: f64,
}

/// How far the carriage travels in a test (m): several contact lengths, so that the shear
/// along the arc reaches its steady state, and the mean is taken over the second half.
pub const RIG_TRAVEL: f64 = 0.6;

/// The carriage: a wheel free to sink under its load, driven along x at a set speed and spin.
#[derive(Clone, Debug)]
pub struct Carriage {
    /// The wheel's soil state.
    pub wheel: WheelSoil,
    /// The soil bin's ruts.
    pub ruts: RutGrid,
    /// The wheel's centre (m).
    pub centre: Vector3<f64>,
    vz: f64,
    mass: f64,
}

impl Carriage {
    /// A carriage carrying `load` (N) with the wheel's rim just touching the surface at x = 0.
    pub fn new(tyre: &Tyre, load: f64) -> Self {
        Self {
            wheel: WheelSoil::default(),
            ruts: RutGrid::default(),
            centre: Vector3::new(0.0, 0.0, tyre.radius),
            vz: 0.0,
            mass: load / GRAVITY,
        }
    }

    /// One physics step at carriage speed `vx` (m/s) and wheel spin `spin` (rad/s, positive
    /// rolls forward along +x); the soil's action on the wheel.
    pub fn step(
        &mut self,
        soil: &SoilParameters,
        tyre: &Tyre,
        vx: f64,
        spin: f64,
    ) -> WheelSoilForce {
        let ground = GroundPlane {
            point: Vector3::zeros(),
            normal: Vector3::z(),
        };
        let motion = WheelMotion {
            centre: self.centre,
            axle: Vector3::y(),
            linvel: Vector3::new(vx, 0.0, self.vz),
            angvel: Vector3::new(0.0, spin, 0.0),
        };
        let f = self
            .wheel
            .step(soil, tyre, &motion, &ground, &mut self.ruts, PHYSICS_DT);
        self.vz += (f.force.z / self.mass - GRAVITY) * PHYSICS_DT;
        self.centre.z += self.vz * PHYSICS_DT;
        self.centre.x += vx * PHYSICS_DT;
        f
    }

    /// Stand still for `seconds`, settling under the load.
    pub fn settle(&mut self, soil: &SoilParameters, tyre: &Tyre, seconds: f64) {
        for _ in 0..(seconds / PHYSICS_DT).round() as usize {
            self.step(soil, tyre, 0.0, 0.0);
        }
    }
}

/// Run one test on `soil` with `tyre`.
pub fn run_rig(soil: &SoilParameters, tyre: &Tyre, test: &RigTest) -> RigResult {
    let omega = test.speed / (tyre.radius * (1.0 - test.slip.min(0.99)));
    let mut carriage = Carriage::new(tyre, test.load);
    carriage.settle(soil, tyre, 1.0);
    let steps = (RIG_TRAVEL / test.speed / PHYSICS_DT).ceil() as usize;
    let (mut pull, mut torque, mut sinkage, mut count) = (0.0, 0.0, 0.0, 0.0);
    for step in 0..steps {
        let f = carriage.step(soil, tyre, test.speed, omega);
        if step >= steps / 2 {
            pull += f.force.x;
            torque -= f.torque.y;
            sinkage += f.sinkage;
            count += 1.0;
        }
    }
    RigResult {
        slip: test.slip,
        drawbar_pull_n: pull / count,
        torque_nm: torque / count,
        sinkage_m: sinkage / count,
        load_n: test.load,
    }
}
