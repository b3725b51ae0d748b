//! The thigh solve (App. A.5, eqs A.21-A.22): the upper-thigh angle q_U that puts a wheel on the
//! terrain, for a given body pose, hip angle and steering angle.
//!
//! Because U_i sits before the thigh joint, the contact point is exactly
//! `C(q_U) = C_0 + L4 (cos q_U x_U + sin q_U y_U)` with `C_0`, `x_U`, `y_U` fixed by the pose and
//! the hip. For a known contact height this is solved in closed form (the content of A.21, whose
//! kappa and epsilon are the inclinations of x_U and z_U); on a height field the contact's xy moves
//! with q_U, so the terrain solve brackets the root between the thigh limits and refines it with
//! Brent's method.

use nalgebra::Vector3;

use crate::{BodyPose, Frame, KinematicsError, LEG_COUNT, LegJoints, RoverGeometry, Unreachable};

/// A solved leg: the thigh angle and where its wheel then touches the terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThighSolution {
    /// q_U (rad).
    pub thigh: f64,
    /// The contact point r_{C_i}^I on the terrain (m).
    pub contact: Vector3<f64>,
    /// The contact angle delta used (the wheel's lowest point, see
    /// [`RoverGeometry::lowest_point_contact_angle`]).
    pub contact_angle: f64,
}

/// The contact point of one leg as a function of q_U alone.
#[derive(Clone, Copy, Debug)]
pub struct ThighSweep {
    leg: usize,
    base: Vector3<f64>,
    x_u: Vector3<f64>,
    y_u: Vector3<f64>,
    thigh_length: f64,
    contact_angle: f64,
    hip: Frame,
    upper_thigh: Frame,
}

impl ThighSweep {
    /// The leg (0-based).
    pub fn leg(&self) -> usize {
        self.leg
    }

    /// H_i and U_i relative to I, as [`RoverGeometry::hip_frames`] gives them: the same for
    /// every q_U, so [`RoverGeometry::leg_frames_below`] can finish the chain from them.
    pub fn hip_frames(&self) -> [Frame; 2] {
        [self.hip, self.upper_thigh]
    }

    /// r_{C_i}^I at upper-thigh angle `q_u`.
    pub fn contact(&self, q_u: f64) -> Vector3<f64> {
        let (s, c) = q_u.sin_cos();
        self.base + (self.x_u * c + self.y_u * s) * self.thigh_length
    }

    /// The contact angle delta of the sweep.
    pub fn contact_angle(&self) -> f64 {
        self.contact_angle
    }

    /// The q_U values in [`lo`, `hi`] that put the contact at height `z`, closed form
    /// (`L4 (x_Uz cos q + y_Uz sin q) = z - C_0z`).
    pub fn thighs_for_height(&self, z: f64, lo: f64, hi: f64) -> impl Iterator<Item = f64> {
        let (ax, ay) = (self.x_u.z, self.y_u.z);
        let r = self.thigh_length * ax.hypot(ay);
        let ratio = (z - self.base.z) / r;
        let phi = ay.atan2(ax);
        let spread = if r > 1e-12 && (-1.0..=1.0).contains(&ratio) {
            Some(ratio.acos())
        } else {
            None
        };
        spread
            .into_iter()
            .flat_map(move |s| [phi + s, phi - s])
            .map(wrap_angle)
            .filter(move |q| (lo..=hi).contains(q))
    }
}

/// `a` wrapped into (-pi, pi].
fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a.rem_euclid(tau);
    if w > std::f64::consts::PI { w - tau } else { w }
}

impl RoverGeometry {
    /// The contact sweep of leg `leg` (0-based) over q_U, with the contact at the wheel's lowest
    /// point (delta from [`RoverGeometry::lowest_point_contact_angle`]).
    pub fn thigh_sweep(&self, pose: &BodyPose, leg: usize, hip: f64, steer: f64) -> ThighSweep {
        self.thigh_sweep_from(&self.body_frame(pose), leg, hip, steer)
    }

    /// [`RoverGeometry::thigh_sweep`] given the body frame B (so that four legs share one).
    pub fn thigh_sweep_from(&self, body: &Frame, leg: usize, hip: f64, steer: f64) -> ThighSweep {
        let [hip, upper_thigh] = self.hip_frames(body, leg, hip);
        self.thigh_sweep_below(hip, upper_thigh, leg, steer)
    }

    /// [`RoverGeometry::thigh_sweep`] given leg `leg`'s H_i and U_i (from
    /// [`RoverGeometry::hip_frames`] or [`RoverGeometry::hip_frames_from_mount`]).
    pub fn thigh_sweep_below(
        &self,
        hip: Frame,
        upper_thigh: Frame,
        leg: usize,
        steer: f64,
    ) -> ThighSweep {
        let joints = LegJoints {
            hip: 0.0,
            thigh: 0.0,
            steer,
            contact_angle: 0.0,
        };
        // The wheel's orientation does not depend on q_U (the parallelogram), so one pass of the
        // chain gives the contact angle and, by C = A + L7 (-sin delta x_A + cos delta y_A)
        // (the last DH row), the contact point at q_U = 0.
        let [_, _, w] = self.frames_to_wheel(&upper_thigh, leg, &joints);
        let contact_angle = self.lowest_point_contact_angle(&w);
        let (s, c) = crate::frame::theta_sin_cos(contact_angle);
        let contact = w.position + (w.x_axis() * -s + w.y_axis() * c) * self.wheel_radius;
        let x_u = upper_thigh.x_axis();
        ThighSweep {
            leg,
            base: contact - x_u * self.thigh_length,
            x_u,
            y_u: upper_thigh.y_axis(),
            thigh_length: self.thigh_length,
            contact_angle,
            hip,
            upper_thigh,
        }
    }

    /// q_U that puts leg `leg`'s contact at height `z` (closed form, eqs A.21-A.22); of two
    /// solutions within the limits the one nearer the middle of the range.
    pub fn thigh_for_contact_height(
        &self,
        pose: &BodyPose,
        leg: usize,
        hip: f64,
        steer: f64,
        z: f64,
    ) -> Result<f64, KinematicsError> {
        self.thigh_on_sweep_at_height(&self.thigh_sweep(pose, leg, hip, steer), z)
    }

    /// [`RoverGeometry::thigh_for_contact_height`] on a sweep already made.
    pub fn thigh_on_sweep_at_height(
        &self,
        sweep: &ThighSweep,
        z: f64,
    ) -> Result<f64, KinematicsError> {
        let leg = sweep.leg;
        let (lo, hi) = (self.limits.thigh_min, self.limits.thigh_max);
        let mid = 0.5 * (lo + hi);
        sweep
            .thighs_for_height(z, lo, hi)
            .min_by(|a, b| (a - mid).abs().total_cmp(&(b - mid).abs()))
            .ok_or_else(|| {
                let reason = if sweep.contact(lo).z < z {
                    Unreachable::TerrainTooHigh
                } else {
                    Unreachable::TerrainTooLow
                };
                KinematicsError::ThighUnreachable { leg, reason }
            })
    }

    /// q_U that puts leg `leg`'s wheel on the terrain `height(x, y)` (m), within the thigh limits.
    ///
    /// Fails with [`KinematicsError::ThighUnreachable`] when the wheel is below the terrain even
    /// at q_U min, or above it even at q_U max. Where rough terrain crosses the wheel's sweep more
    /// than once, one of the crossings is returned.
    pub fn solve_thigh_on_terrain<F: Fn(f64, f64) -> f64>(
        &self,
        pose: &BodyPose,
        leg: usize,
        hip: f64,
        steer: f64,
        height: F,
    ) -> Result<ThighSolution, KinematicsError> {
        self.solve_thigh_on_sweep(&self.thigh_sweep(pose, leg, hip, steer), height)
    }

    /// [`RoverGeometry::solve_thigh_on_terrain`] on a sweep already made.
    pub fn solve_thigh_on_sweep<F: Fn(f64, f64) -> f64>(
        &self,
        sweep: &ThighSweep,
        height: F,
    ) -> Result<ThighSolution, KinematicsError> {
        let leg = sweep.leg;
        let gap = |q: f64| {
            let c = sweep.contact(q);
            c.z - height(c.x, c.y)
        };
        let (lo, hi) = (self.limits.thigh_min, self.limits.thigh_max);
        let (g_lo, g_hi) = (gap(lo), gap(hi));
        let unreachable = |reason| KinematicsError::ThighUnreachable { leg, reason };
        if g_lo < 0.0 {
            return Err(unreachable(Unreachable::TerrainTooHigh));
        }
        if g_hi > 0.0 {
            return Err(unreachable(Unreachable::TerrainTooLow));
        }
        let thigh = brent_root(&gap, lo, hi, g_lo, g_hi, 1e-12);
        Ok(ThighSolution {
            thigh,
            contact: sweep.contact(thigh),
            contact_angle: sweep.contact_angle(),
        })
    }

    /// [`RoverGeometry::solve_thigh_on_terrain`] for all four legs.
    pub fn solve_thighs_on_terrain<F: Fn(f64, f64) -> f64>(
        &self,
        pose: &BodyPose,
        hips: [f64; LEG_COUNT],
        steer: [f64; LEG_COUNT],
        height: F,
    ) -> Result<[ThighSolution; LEG_COUNT], KinematicsError> {
        let mut out = [ThighSolution {
            thigh: 0.0,
            contact: Vector3::zeros(),
            contact_angle: 0.0,
        }; LEG_COUNT];
        for (leg, slot) in out.iter_mut().enumerate() {
            *slot = self.solve_thigh_on_terrain(pose, leg, hips[leg], steer[leg], &height)?;
        }
        Ok(out)
    }
}

/// Brent's method for a root of `f` in [a, b] with f(a) = fa and f(b) = fb of opposite signs.
fn brent_root(f: &impl Fn(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64, tol: f64) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..100 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or the secant when only two points differ.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * xm * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_a_cubic_root() {
        let f = |x: f64| x * x * x - 2.0 * x - 5.0;
        let r = brent_root(&f, 2.0, 3.0, f(2.0), f(3.0), 1e-14);
        assert!((r - 2.094_551_481_542_326_5).abs() < 1e-12);
    }

    proptest::proptest! {
        /// A sweep's hip and upper-thigh frames are forward kinematics' own, to the bit, and
        /// finishing the chain from them gives forward kinematics' leg frames, to the bit: the
        /// planner's configuration checks rely on it.
        #[test]
        fn sweep_frames_are_forward_kinematics_frames(
            pose in (-5.0..5.0f64, -5.0..5.0f64, 0.0..1.0f64, -0.3..0.3f64, -0.3..0.3f64,
                     -4.0..4.0f64),
            leg in 0usize..LEG_COUNT,
            hip in -2.0..2.0f64,
            thigh in -1.0..1.0f64,
            steer in -1.0..1.0f64,
            level in proptest::bool::ANY,
        ) {
            let g = RoverGeometry::mammoth();
            let (roll, pitch) = if level { (0.0, 0.0) } else { (pose.3, pose.4) };
            let pose = BodyPose::new(pose.0, pose.1, pose.2, roll, pitch, pose.5);
            let body = g.body_frame(&pose);
            let sweep = g.thigh_sweep_from(&body, leg, hip, steer);
            let joints = LegJoints { hip, thigh, steer, contact_angle: sweep.contact_angle() };
            let fk = g.leg_frames(&body, leg, &joints);
            let bits = |f: &Frame| {
                let mut v: Vec<u64> = f.position.iter().map(|x| x.to_bits()).collect();
                v.extend(f.rotation.iter().map(|x| x.to_bits()));
                v
            };
            let [h, u] = sweep.hip_frames();
            proptest::prop_assert_eq!(bits(&h), bits(&fk.hip));
            proptest::prop_assert_eq!(bits(&u), bits(&fk.upper_thigh));
            let below = g.leg_frames_below(h, u, leg, &joints);
            for ((_, a), (_, b)) in below.named().iter().zip(fk.named()) {
                proptest::prop_assert_eq!(bits(a), bits(b));
            }
            let sweep_of_pose = g.thigh_sweep(&pose, leg, hip, steer);
            proptest::prop_assert_eq!(bits(&sweep_of_pose.hip_frames()[1]), bits(&u));
        }
    }

    #[test]
    fn wrap_angle_stays_in_the_half_open_circle() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}
