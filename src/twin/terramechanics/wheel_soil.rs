//! A wheel in deformable soil: the Wong-Reece stress distribution over the contact arc, Bekker's
//! pressure-sinkage with the memory of the ruts, Mohr-Coulomb and Janosi-Hanamoto shear along
//! the arc, a compliant tyre on the rigid base under a finite layer.
//!
//! The model, per wheel and physics step (J. Y. Wong, *Theory of Ground Vehicles*, 4th ed., 2008,
//! ch. 2 and 4; Wong and Reece, J. Terramechanics 4(1), 1967; Ishigami et al., J. Field Robotics
//! 24(3), 2007):
//!
//! - The arc: the rim's depth z below the original surface at its lowest point fixes the entry
//!   angle theta_1 = acos(1 - z / r). Rolling, the arc runs from theta_1 ahead to the exit
//!   theta_2 = 0 under the axle; a wheel pressed in standing meets the soil symmetrically
//!   (theta_2 = -theta_1), and the shape turns from one to the other over a travel of the arc's
//!   half chord, as the rear leaves the soil it pressed.
//! - Normal stress: in front of theta_m = theta_2 + (c1 + c2 s)(theta_1 - theta_2), the local
//!   pressure at the rim's depth, p = (k_c / b + k_phi) z^n (Bekker); behind it, Wong and Reece's
//!   mirrored distribution, sigma(theta) = sigma_front(theta_eq), or in an older rut the soil's
//!   own stress on the rut's floor where that is more. Soil that a wheel has already pressed
//!   deeper ([`RutGrid`]) reloads elastically (the soil's unloading modulus in series with the
//!   tyre) until the old pressure, then follows Bekker again, so a rut carries a second pass
//!   with less new sinkage. A damping on the speed of loading (SCM's) is added where the soil
//!   bears.
//! - The base: under a layer of depth D the soil ends, and a rim point below the base presses
//!   the tyre, k_tyre (z - D) with its damping, a Winkler foundation whose tread lies flat on the
//!   base (bearing along its normal, shearing along it); the arc then reaches behind the axle as
//!   far as the rim is below the base, so hard ground gives a patch, not a point.
//! - Shear: each point of the arc carries the shear displacement j of the rim's element there,
//!   along the rim and along the axle. The elements move through the arc as the wheel turns (as
//!   a tyre's brush model carries its bristles) and shear with the rim's velocity over the soil;
//!   an element enters the soil unsheared. In steady rolling this gives Wong and Reece's
//!   j(theta) = r[(theta_1 - theta) - (1 - s)(sin theta_1 - sin theta)] and the lateral j of a
//!   side-slipping or steering wheel; a locked wheel's elements stay and slide; standing still
//!   the shear holds like a spring. The stress is tau = (c + sigma tan phi)(1 - exp(-|j| / K))
//!   against j, its rate of change damped while the soil is still elastic.
//! - The sums over the arc (two lines across the tyre's width, so that the patch resists
//!   steering) give the force and the torque about the axle; the compaction resistance and the
//!   slip-sinkage come out of them.

use mammoth_world::SoilParameters;
use nalgebra::{Vector2, Vector3};

use super::rut_grid::{Presser, RutGrid};

/// Points along the contact arc, per line.
pub const ARC_POINTS: usize = 8;
/// Lines across the tyre's width.
pub const LINES: usize = 2;
/// Below this speed (m/s) the slip ratio fades: a creeping wheel's slip means nothing.
const CREEP: f64 = 0.01;
/// The wheel's rate of turning (rad/s) above which the shear's slip is taken upstream.
const TURNING: f64 = 0.05;
/// The shear displacement stops growing at this many K, where the soil slides at 99.75 % of its
/// strength.
const SHEAR_LIMIT: f64 = 6.0;
/// Damping of the shear's rate of change, as a fraction of critical for a quarter of the rover's
/// mass on the soil's elastic shear stiffness (as on rigid ground).
const SHEAR_DAMPING_RATIO: f64 = 0.7;
/// The share of the rover's mass behind one wheel (kg).
const MASS_PER_WHEEL: f64 = 75.0 / 4.0;

/// The tyre's radial stiffness as a Winkler foundation (Pa/m): assumed, so that the foam-packed
/// rubber tyre (sec. 3.1.1) of 0.1 m radius and 0.08 m width deflects 5 mm under a quarter of the
/// rover's weight (184 N) on rigid ground, W = k b (4/3) sqrt(2 r) delta^1.5.
pub const TYRE_STIFFNESS: f64 = 1.1e7;

/// The tyre's damping as a time constant (s): its damping stress is the stiffness's times the
/// speed of deflection times this. Assumed: 0.3 of critical for a quarter of the rover on the
/// tyre's stiffness at 184 N (5.5e4 N/m, 54 rad/s), 2 x 0.3 / 54 s; it gives a rolling
/// resistance of about 2.5 % of the load at 0.23 m/s on rigid ground, within the 1-3 % of
/// rubber tyres on hard surfaces (Wong 2008, sec. 1.2).
pub const TYRE_DAMPING_TIME: f64 = 0.011;

/// The tyre as the soil sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tyre {
    /// Radius (m).
    pub radius: f64,
    /// Width (m).
    pub width: f64,
    /// Radial stiffness per unit area of contact (Pa/m).
    pub stiffness: f64,
}

impl Tyre {
    /// MAMMOTH's tyre (the URDF's 0.1 m x 0.08 m wheel).
    pub fn mammoth() -> Self {
        Self {
            radius: 0.1,
            width: 0.08,
            stiffness: TYRE_STIFFNESS,
        }
    }
}

/// The wheel's state of motion in a step (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelMotion {
    /// The wheel's centre (m).
    pub centre: Vector3<f64>,
    /// The axle (unit).
    pub axle: Vector3<f64>,
    /// The centre's velocity (m/s).
    pub linvel: Vector3<f64>,
    /// The wheel's angular velocity (rad/s).
    pub angvel: Vector3<f64>,
}

/// The original soil surface under the wheel, as a plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPlane {
    /// A point of the surface (m).
    pub point: Vector3<f64>,
    /// Its upward normal (unit).
    pub normal: Vector3<f64>,
}

/// The soil's action on the wheel in a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelSoilForce {
    /// The force (N), to apply at the wheel's centre.
    pub force: Vector3<f64>,
    /// The torque about the wheel's centre (N m).
    pub torque: Vector3<f64>,
    /// The rim's depth below the original surface at its lowest point (m).
    pub sinkage: f64,
    /// The slip ratio s = (r omega - v) / max(r omega, v), in [-1, 1].
    pub slip: f64,
    /// The force along the ground's normal (N).
    pub load: f64,
    /// The rim's lowest point, where the soil's contact is reported (m).
    pub point: Vector3<f64>,
}

/// The shear state of one line of the arc.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ShearLine {
    /// Whether the line was in the soil last step.
    active: bool,
    /// The arc's ends last step (rad, geometric: positive ahead along the wheel's own forward
    /// direction).
    lo: f64,
    hi: f64,
    /// The points' angles last step, ascending.
    theta: [f64; ARC_POINTS],
    /// Their shear displacements (m): along the rim's tangent and along the axle.
    j: [Vector2<f64>; ARC_POINTS],
}

impl ShearLine {
    /// The shear displacement that the rim's element now at `at` (rad) carries from last step:
    /// none if it was not yet in contact (beyond the end where the rim enters the soil, the
    /// upper end when `entering_high`), linear between the points and from the entry, the end
    /// point's towards the exit.
    fn carried(&self, at: f64, entering_high: bool) -> Vector2<f64> {
        let last = ARC_POINTS - 1;
        let lerp = |t0: f64, j0: Vector2<f64>, t1: f64, j1: Vector2<f64>| {
            if (t1 - t0).abs() < 1e-12 {
                j1
            } else {
                j0 + (j1 - j0) * ((at - t0) / (t1 - t0))
            }
        };
        if !self.active {
            return Vector2::zeros();
        }
        if entering_high {
            if at >= self.hi {
                return Vector2::zeros();
            }
            if at > self.theta[last] {
                return lerp(self.theta[last], self.j[last], self.hi, Vector2::zeros());
            }
        } else {
            if at <= self.lo {
                return Vector2::zeros();
            }
            if at < self.theta[0] {
                return lerp(self.lo, Vector2::zeros(), self.theta[0], self.j[0]);
            }
        }
        if at <= self.theta[0] {
            return self.j[0];
        }
        if at >= self.theta[last] {
            return self.j[last];
        }
        let k = self.theta.partition_point(|&t| t <= at).clamp(1, last);
        lerp(self.theta[k - 1], self.j[k - 1], self.theta[k], self.j[k])
    }
}

/// A point of the arc: its angle (rad, geometric and in the frame of the motion), and the sines
/// and cosines of it, of where its slip is taken, and of its mirror ahead of theta_m (behind it).
struct ArcAngle {
    theta: f64,
    along: f64,
    sin_cos: (f64, f64),
    upstream: (f64, f64),
    mirror: Option<(f64, f64)>,
}

/// One wheel's soil state: the shear along its arc.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelSoil {
    lines: [ShearLine; LINES],
    /// How far the arc has turned from the standing wheel's symmetric shape (0) to the rolling
    /// wheel's (+1 rolling forward, -1 backward).
    rolling: f64,
    /// How far the wheel has rolled over the ground (m), forwards and backwards alike.
    travel: f64,
    /// Which wheel it is, to tell its fresh track from older ruts.
    pub wheel: u8,
}

/// The pressure law of one soil under one tyre.
struct PressureLaw {
    bekker: f64,
    n: f64,
    reload: f64,
    layer: f64,
    tyre: f64,
    damping: f64,
}

impl PressureLaw {
    fn new(soil: &SoilParameters, tyre: &Tyre) -> Self {
        let e = soil.elastic_modulus;
        Self {
            bekker: soil.bekker_modulus(tyre.width),
            n: soil.n,
            reload: e * tyre.stiffness / (e + tyre.stiffness),
            layer: soil.layer_depth.unwrap_or(f64::INFINITY),
            tyre: tyre.stiffness,
            damping: soil.damping,
        }
    }

    /// The soil's normal stress (Pa) on a rim point `depth` (m) below the original surface,
    /// sinking at `rate` (m/s), over soil whose cell was pressed `rut` (m) deep before and which
    /// the rim now presses `rim_at_cell` (m) deep at the cell's centre: the cell reloads
    /// elastically while the rim is shallower there than the rut, and follows Bekker's curve
    /// from the rim's own depth once it is as deep (so a wheel never meets its own pressing as a
    /// rut). The soil ends at the layer's base.
    fn soil_stress(&self, depth: f64, rate: f64, rut: f64, rim_at_cell: f64) -> f64 {
        if depth <= 0.0 {
            return 0.0;
        }
        let in_soil = depth.min(self.layer);
        let deficit = rut - rim_at_cell.min(self.layer);
        let p = if deficit <= 0.0 {
            self.bekker * in_soil.powf(self.n)
        } else {
            (self.bekker * rut.powf(self.n) - self.reload * deficit).max(0.0)
        };
        if p <= 0.0 {
            0.0
        } else {
            (p + self.damping * rate).max(0.0)
        }
    }

    /// The base's stress (Pa) on a rim point `depth` (m) below the original surface, sinking at
    /// `rate` (m/s): the tyre deflected by the depth below the base, with its damping.
    fn base_stress(&self, depth: f64, rate: f64) -> f64 {
        let deflection = depth - self.layer;
        if deflection <= 0.0 {
            return 0.0;
        }
        (self.tyre * (deflection + TYRE_DAMPING_TIME * rate)).max(0.0)
    }
}

impl WheelSoil {
    /// Wheel `wheel`'s soil state.
    pub fn new(wheel: u8) -> Self {
        Self {
            wheel,
            ..Self::default()
        }
    }

    /// Forget the shear and the arc's shape (the wheel left the soil).
    pub fn reset(&mut self) {
        *self = Self {
            travel: self.travel,
            wheel: self.wheel,
            ..Self::default()
        };
    }

    /// The soil's action on the wheel over a step of `dt` (s); the shear state and the ruts
    /// advance.
    pub fn step(
        &mut self,
        soil: &SoilParameters,
        tyre: &Tyre,
        m: &WheelMotion,
        ground: &GroundPlane,
        ruts: &mut RutGrid,
        dt: f64,
    ) -> WheelSoilForce {
        let n = ground.normal;
        let a = m.axle;
        let Some(down) = (-n + a * a.dot(&n)).try_normalize(1e-9) else {
            self.reset();
            return WheelSoilForce::default();
        };
        let forward = down.cross(&a);
        let r = tyre.radius;
        let depth_of = |p: &Vector3<f64>| (ground.point - p).dot(&n);
        let sinkage = depth_of(&(m.centre + down * r));
        if sinkage <= 0.0 {
            self.reset();
            return WheelSoilForce::default();
        }
        let theta1 = (1.0 - sinkage.min(r) / r).acos();
        let v_f = m.linvel.dot(&forward);
        let bottom_velocity = m.linvel + m.angvel.cross(&(down * r));
        let r_omega = v_f - bottom_velocity.dot(&forward);
        // Positive when the rim runs ahead of the ground, whichever way the axle points.
        let sense = if r_omega.abs() >= v_f.abs() {
            r_omega.signum()
        } else {
            v_f.signum()
        };
        let slip =
            (sense * (r_omega - v_f) / r_omega.abs().max(v_f.abs()).max(CREEP)).clamp(-1.0, 1.0);
        let spin = m.angvel.dot(&a);
        let shape_turn = m.angvel - a * spin;
        // The rear of the arc unloads as the wheel leaves the soil it pressed: over a travel of
        // the arc's half chord, not at once (a wheel rocking on the spot keeps its shape).
        let chord = r * theta1.sin();
        let toward = if v_f > 0.0 {
            1.0
        } else if v_f < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.rolling += (toward - self.rolling) * (v_f.abs() * dt / chord.max(1e-3)).min(1.0);
        let moving = self.rolling.abs();
        self.travel += v_f.abs() * dt;
        let me = Presser {
            wheel: self.wheel,
            travel: self.travel,
        };
        // A cell this wheel pressed within the last two chords is its own track.
        let older_rut = |ruts: &RutGrid, q: &Vector3<f64>| {
            ruts.cell_at(q.x, q.y)
                .is_some_and(|c| c.by.wheel != me.wheel || me.travel - c.by.travel > 2.0 * chord)
        };
        let dir = if self.rolling < 0.0 { -1.0 } else { 1.0 };
        let slip = slip * moving;
        // The arc in the frame of the motion: entry `front`, exit `rear`, peak `theta_m`.
        let front = theta1;
        let exit = -(1.0 - moving) * theta1;
        let share = ((1.0 - moving) * 0.5 + moving * (soil.theta_m_c1 + soil.theta_m_c2 * slip))
            .clamp(0.05, 0.95);
        let theta_m = exit + share * (front - exit);
        let law = PressureLaw::new(soil, tyre);
        // The tyre flattens on the base symmetrically about its bottom: the arc reaches back at
        // least as far as the rim is below the base.
        let below_base = (sinkage - law.layer).max(0.0);
        let rear = exit.min(-(1.0 - below_base.min(r) / r).acos());
        let spacing = (front - rear) / ARC_POINTS as f64;
        let tan_phi = soil.friction();
        let k_shear = soil.shear_modulus;
        let line_width = tyre.width / LINES as f64;
        let area = r * line_width * spacing;
        let point_at = |side: &Vector3<f64>, (sin, cos): (f64, f64)| {
            let radial = down * cos + forward * sin;
            (radial, m.centre + side + radial * r)
        };
        // Where a rim point below the base really is (the tread flattened onto the base), and
        // the direction the tread shears there; a point above the base is where it is.
        let along_base = (forward - n * n.dot(&forward))
            .try_normalize(1e-9)
            .unwrap_or(forward);
        let tread = |q: Vector3<f64>, tangent: Vector3<f64>| {
            let below = depth_of(&q) - law.layer;
            if below > 0.0 {
                (q + n * below, along_base)
            } else {
                (q, tangent)
            }
        };
        // The rim's depth at the centre of the rut cell under a point of the arc.
        let rim_at_cell = |p: &Vector3<f64>| {
            let (x, y) = RutGrid::cell_centre(p.x, p.y);
            let ahead = (Vector3::new(x, y, p.z) - m.centre).dot(&forward);
            let drop = r - (r * r - (ahead * ahead).min(r * r)).sqrt();
            sinkage - drop
        };
        let mut out = WheelSoilForce {
            sinkage,
            slip,
            point: m.centre + down * r,
            ..WheelSoilForce::default()
        };
        let mut elastic_stiffness = 0.0;
        let mut elastic_motion = Vector3::zeros();
        let (lo, hi) = if dir > 0.0 {
            (rear, front)
        } else {
            (-front, -rear)
        };
        // The arc's angles, their sines and cosines, shared by the lines.
        let angles: [ArcAngle; ARC_POINTS] = std::array::from_fn(|k| {
            let theta = lo + (k as f64 + 0.5) * spacing;
            let along = dir * theta;
            // The rim's slip is taken halfway to the next point upstream, so that in steady
            // rolling the sum along the arc is the midpoint rule's, not the rectangle rule's.
            let upstream = if k == 0 && spin < 0.0 || k == ARC_POINTS - 1 && spin >= 0.0 {
                0.25
            } else {
                0.5
            };
            let at = theta + spacing * upstream * (spin / TURNING).tanh();
            let mirror = (along < theta_m && along >= exit).then(|| {
                let m = dir * (front - (along - exit) / (theta_m - exit) * (front - theta_m));
                m.sin_cos()
            });
            ArcAngle {
                theta,
                along,
                sin_cos: theta.sin_cos(),
                upstream: at.sin_cos(),
                mirror,
            }
        });
        for (index, line) in self.lines.iter_mut().enumerate() {
            let offset = tyre.width * ((index as f64 + 0.5) / LINES as f64 - 0.5);
            let side = a * offset;
            let mut next = ShearLine {
                active: true,
                lo,
                hi,
                ..ShearLine::default()
            };
            for (k, angle) in angles.iter().enumerate() {
                let (theta, along) = (angle.theta, angle.along);
                let (radial, p) = point_at(&side, angle.sin_cos);
                let tangent = forward * angle.sin_cos.1 - down * angle.sin_cos.0;
                // The rim's element here was omega dt further round last step (Wong and Reece's
                // shear displacement follows the rim through the arc).
                let (_, slipping) = point_at(&side, angle.upstream);
                let (slipping, tangent_s) = tread(
                    slipping,
                    forward * angle.upstream.1 - down * angle.upstream.0,
                );
                let v_s = m.linvel + m.angvel.cross(&(slipping - m.centre));
                let mut j = line.carried(theta + spin * dt, spin >= 0.0)
                    + Vector2::new(v_s.dot(&tangent_s), v_s.dot(&a)) * dt;
                let before = line.carried(theta, spin >= 0.0);
                let limit = SHEAR_LIMIT * k_shear;
                if j.norm() > limit {
                    j *= limit / j.norm();
                }
                // The normal stress: local in front of theta_m; behind it Wong and Reece's
                // mirror of the front, or in a rut the soil's own stress where that is more.
                let local = |q: &Vector3<f64>| {
                    // The soil under q sinks as the tyre's shape moves over it: its spin about
                    // the axle moves no soil.
                    let rate = -(m.linvel + shape_turn.cross(&(q - m.centre))).dot(&n);
                    law.soil_stress(depth_of(q), rate, ruts.sinkage_at(q.x, q.y), rim_at_cell(q))
                };
                let soil_sigma = if along >= theta_m {
                    local(&p)
                } else if let Some(mirror) = angle.mirror {
                    let ahead = point_at(&side, mirror).1;
                    let wong_reece = local(&ahead);
                    // Wong and Reece's rear mirrors virgin soil ahead; rolling in an older rut,
                    // the rear bears on the rut's floor.
                    if older_rut(ruts, &ahead) {
                        wong_reece.max(local(&p))
                    } else {
                        wong_reece
                    }
                } else if older_rut(ruts, &p) {
                    // Behind Wong and Reece's exit, on the base: the soil there bears only as an
                    // older rut's floor.
                    local(&p)
                } else {
                    0.0
                };
                // On the base the tyre's tread lies flat: it bears along the base's normal and
                // shears along the base, at the flattened point.
                let (contact, tangent) = tread(p, tangent);
                let lever = contact - m.centre;
                let base_sigma =
                    law.base_stress(depth_of(&p), -(m.linvel + m.angvel.cross(&lever)).dot(&n));
                let sigma = soil_sigma + base_sigma;
                for across in [-0.25, 0.25] {
                    let c = p + a * (across * line_width);
                    ruts.press(c.x, c.y, rim_at_cell(&c).min(law.layer), me);
                }
                if sigma <= 0.0 {
                    j = Vector2::zeros();
                }
                next.theta[k] = theta;
                next.j[k] = j;
                let strength = soil.cohesion + sigma * tan_phi;
                let size = j.norm();
                let shear = if size > 0.0 && sigma > 0.0 {
                    let tau = strength * (1.0 - (-size / k_shear).exp());
                    let stiffness = strength / k_shear * (-size / k_shear).exp() * area;
                    let rate = (j - before) / dt;
                    elastic_stiffness += stiffness;
                    elastic_motion += (tangent * rate.x + a * rate.y) * stiffness;
                    -(tangent * j.x + a * j.y) * (tau / size)
                } else {
                    Vector3::zeros()
                };
                let d_force =
                    (-radial * soil_sigma + n * (base_sigma * theta.cos()) + shear) * area;
                out.force += d_force;
                out.torque += lever.cross(&d_force);
            }
            *line = next;
        }
        // Damping of the shear's change where the soil is still elastic (none in steady
        // rolling or sliding, where the shear along the arc stands still).
        if elastic_stiffness > 0.0 {
            let c = 2.0 * SHEAR_DAMPING_RATIO * (elastic_stiffness * MASS_PER_WHEEL).sqrt();
            let d_force = -elastic_motion * (c / elastic_stiffness);
            out.force += d_force;
            out.torque += (down * r).cross(&d_force);
        }
        out.load = out.force.dot(&n);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mammoth_world::Soil;

    fn dry_sand() -> SoilParameters {
        Soil::preset("dry_sand")
            .unwrap()
            .parameters()
            .unwrap()
            .clone()
    }

    fn standing(sinkage: f64) -> (WheelMotion, GroundPlane) {
        (
            WheelMotion {
                centre: Vector3::new(0.0, 0.0, 0.1 - sinkage),
                axle: Vector3::y(),
                linvel: Vector3::zeros(),
                angvel: Vector3::zeros(),
            },
            GroundPlane {
                point: Vector3::zeros(),
                normal: Vector3::z(),
            },
        )
    }

    /// The wheel held at `sinkage` in dry sand, rolling at 0.1 m/s along its heading while its
    /// centre also moves `side` m/s along the axle and the wheel turns about the vertical at
    /// `steer` rad/s, for 2 s; the last step's action.
    fn rolling_sideways(side: f64, steer: f64) -> WheelSoilForce {
        let soil = dry_sand();
        let tyre = Tyre::mammoth();
        let (mut m, g) = standing(0.04);
        m.linvel = Vector3::new(0.1, side, 0.0);
        m.angvel = Vector3::new(0.0, 1.0, steer);
        let mut wheel = WheelSoil::default();
        let mut ruts = RutGrid::default();
        let mut f = WheelSoilForce::default();
        for _ in 0..1000 {
            f = wheel.step(&soil, &tyre, &m, &g, &mut ruts, 0.002);
            m.centre += m.linvel * 0.002;
        }
        f
    }

    #[test]
    fn side_slip_meets_a_lateral_force_that_grows_with_the_slip_angle() {
        let straight = rolling_sideways(0.0, 0.0);
        assert!(
            straight.force.y.abs() < 1e-6 * straight.load,
            "{straight:?}"
        );
        // 5 and 15 deg of side slip: the soil pushes back along the axle, harder at the larger
        // angle, and never more than its strength (c A + W tan phi, well under the load).
        let five = rolling_sideways(0.1 * 5f64.to_radians().tan(), 0.0);
        let fifteen = rolling_sideways(0.1 * 15f64.to_radians().tan(), 0.0);
        assert!(
            five.force.y < 0.0 && fifteen.force.y < five.force.y,
            "{five:?} {fifteen:?}"
        );
        assert!(-fifteen.force.y < 0.6 * fifteen.load, "{fifteen:?}");
    }

    #[test]
    fn steering_in_the_soil_meets_a_resisting_torque() {
        // The tyre turning about the vertical at 0.5 rad/s, either way: the patch's two lines
        // shear against it.
        for steer in [0.5, -0.5] {
            let f = rolling_sideways(0.0, steer);
            assert!(f.torque.z * steer < 0.0, "{steer}: {f:?}");
            assert!(f.torque.z.abs() > 0.1, "{steer}: {f:?}");
        }
    }

    #[test]
    fn a_wheel_pressed_into_sand_bears_bekkers_load() {
        // Standing, the stress is the local Bekker pressure over the whole chord:
        // W = b k r^n integral (cos t - cos t1)^n cos t dt over [-t1, t1].
        let soil = dry_sand();
        let tyre = Tyre::mammoth();
        let (m, g) = standing(0.03);
        let mut w = WheelSoil::default();
        let f = w.step(&soil, &tyre, &m, &g, &mut RutGrid::default(), 0.002);
        let k = soil.bekker_modulus(tyre.width);
        let t1 = (1.0f64 - 0.3).acos();
        let steps = 20000;
        let h = 2.0 * t1 / steps as f64;
        let reference: f64 = (0..steps)
            .map(|i| {
                let t = -t1 + (i as f64 + 0.5) * h;
                k * (0.1 * (t.cos() - t1.cos())).powf(soil.n) * t.cos() * 0.1 * tyre.width * h
            })
            .sum();
        assert!(
            (f.load / reference - 1.0).abs() < 0.03,
            "{} vs {reference}",
            f.load
        );
        assert!(f.force.x.abs() < 1e-9 * f.load, "{f:?}");
        assert_eq!(f.sinkage, 0.03);
    }

    #[test]
    fn soil_pressed_before_carries_the_wheel_with_less_new_sinkage() {
        let soil = dry_sand();
        let tyre = Tyre::mammoth();
        let mut ruts = RutGrid::default();
        let (m, g) = standing(0.03);
        let virgin = WheelSoil::default().step(&soil, &tyre, &m, &g, &mut ruts, 0.002);
        // Lifted 5 mm, the pressed soil springs back only elastically: far less than Bekker's
        // load at 25 mm.
        let (m, _) = standing(0.025);
        let reloaded = WheelSoil::default().step(&soil, &tyre, &m, &g, &mut ruts, 0.002);
        let fresh = WheelSoil::default().step(&soil, &tyre, &m, &g, &mut RutGrid::default(), 0.002);
        assert!(reloaded.load < 0.1 * fresh.load, "{reloaded:?} {fresh:?}");
        assert!(virgin.load > fresh.load);
    }

    #[test]
    fn the_layer_puts_the_tyre_on_the_base() {
        let Some(Soil::Deformable(lab)) = Soil::preset("mars_lab") else {
            panic!()
        };
        let depth = lab.layer_depth.unwrap();
        let tyre = Tyre::mammoth();
        let (m, g) = standing(depth + 0.005);
        let on_base =
            WheelSoil::default().step(&lab, &tyre, &m, &g, &mut RutGrid::default(), 0.002);
        let deep =
            WheelSoil::default().step(&dry_sand(), &tyre, &m, &g, &mut RutGrid::default(), 0.002);
        // 5 mm of tyre on the base carries a quarter of the rover (184 N, by the tyre's
        // definition), less what deep sand bears over those 5 mm.
        assert!(
            on_base.load > deep.load + 100.0 && on_base.load < deep.load + 184.0,
            "{on_base:?} {deep:?}"
        );
    }
}
