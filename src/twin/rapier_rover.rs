//! A [`RobotDescription`] as one rapier multibody: reduced coordinates, so joints are exact. The
//! root link is free (six DoFs); each URDF joint is a multibody joint whose x-axis is the URDF
//! axis; a `mimic` joint becomes a DoF coupling (`q = multiplier q_leader + offset`, the
//! parallelogram's q_Lo = -q_U). Joint torques are applied as equal and opposite couples on the
//! joint's two links; per-DoF armature, damping, dry friction and an implicit spring are set
//! through the multibody.

use mammoth_kinematics::Frame;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;

use crate::twin::robot_description::{JointKind, RobotDescription, Solid};

/// nalgebra vector to rapier vector.
pub fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// rapier vector to nalgebra vector.
pub fn from_vector(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A rotation matrix as a rapier rotation.
pub fn to_rotation(m: &Matrix3<f64>) -> Rotation {
    let q = UnitQuaternion::from_matrix(m);
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// A [`Frame`] as a rapier pose.
pub fn to_pose(f: &Frame) -> Pose {
    Pose::from_parts(to_vector(&f.position), to_rotation(&f.rotation))
}

/// A rapier pose as a [`Frame`].
pub fn from_pose(p: &Pose) -> Frame {
    let q = p.rotation;
    let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
    Frame {
        position: from_vector(p.translation),
        rotation: r.to_rotation_matrix().into_inner(),
    }
}

/// The rotation taking x onto the unit `axis` (rapier's revolute joints turn about x).
fn x_onto(axis: &Vector3<f64>) -> Matrix3<f64> {
    let x = Vector3::x();
    UnitQuaternion::rotation_between(&x, axis)
        .unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
        })
        .to_rotation_matrix()
        .into_inner()
}

/// One URDF joint in the multibody.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSlot {
    /// The multibody link it drives.
    pub link: usize,
    /// Index of its DoF in the multibody's generalised vectors (`None` for a fixed joint).
    pub dof: Option<usize>,
    /// Its child's rigid body.
    pub child: RigidBodyHandle,
    /// Its parent's rigid body.
    pub parent: RigidBodyHandle,
    /// Its axis in the child link's frame.
    pub axis: Vector,
}

/// The rover in rapier: the multibody and where each URDF link and joint went.
#[derive(Clone, Debug)]
pub struct RapierRover {
    /// A handle that reaches the multibody.
    pub handle: MultibodyJointHandle,
    /// One rigid body per URDF link, in the description's order.
    pub links: Vec<RigidBodyHandle>,
    /// One slot per URDF joint, in the description's order.
    pub joints: Vec<JointSlot>,
}

/// Friction coefficients of the rover's colliders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoverContact {
    /// The links whose colliders are tyres (by name suffix, e.g. `_wheel`).
    pub tyre_suffix: &'static str,
    /// Tyre friction coefficient, combined with the ground's by the smaller (so 0 leaves the
    /// tyres' grip to [`crate::twin::terramechanics::rigid_ground`]).
    pub tyre_friction: f64,
    /// Friction of every other part.
    pub structure_friction: f64,
}

impl RapierRover {
    /// Insert the rover with its root at `root` and joint `k` at `position(k)` (rad).
    pub fn insert(
        description: &RobotDescription,
        root: &Frame,
        position: impl Fn(usize) -> f64,
        contact: RoverContact,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        multibodies: &mut MultibodyJointSet,
    ) -> Self {
        let frames = description.link_frames(root, &position);
        let mut links = Vec::with_capacity(description.links.len());
        for (link, frame) in description.links.iter().zip(&frames) {
            let (eigen, axes) = {
                let e = link.inertia.symmetric_eigen();
                let mut axes = e.eigenvectors;
                if axes.determinant() < 0.0 {
                    axes.column_mut(2).neg_mut();
                }
                (e.eigenvalues, axes)
            };
            let inertial = &link.inertial_frame;
            let mprops = MassProperties::with_principal_inertia_frame(
                to_vector(&inertial.position),
                link.mass,
                to_vector(&eigen),
                to_rotation(&(inertial.rotation * axes)),
            );
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(to_pose(frame))
                    .additional_mass_properties(mprops)
                    .can_sleep(false),
            );
            let tyre = link.name.ends_with(contact.tyre_suffix);
            let (friction, rule) = if tyre {
                (contact.tyre_friction, CoefficientCombineRule::Min)
            } else {
                (contact.structure_friction, CoefficientCombineRule::Average)
            };
            for (at, solid) in &link.collisions {
                // parry's cylinders stand along y; URDF's along z.
                let (shape, turn) = match *solid {
                    Solid::Box(s) => (
                        ColliderBuilder::cuboid(0.5 * s[0], 0.5 * s[1], 0.5 * s[2]),
                        None,
                    ),
                    Solid::Cylinder { radius, length } => (
                        ColliderBuilder::cylinder(0.5 * length, radius),
                        Some(mammoth_kinematics::rot_x(std::f64::consts::FRAC_PI_2)),
                    ),
                    Solid::Sphere { radius } => (ColliderBuilder::ball(radius), None),
                };
                let local = Frame {
                    position: at.position,
                    rotation: at.rotation * turn.unwrap_or_else(Matrix3::identity),
                };
                colliders.insert_with_parent(
                    shape
                        .position(to_pose(&local))
                        .density(0.0)
                        .friction(friction)
                        .friction_combine_rule(rule),
                    body,
                    bodies,
                );
            }
            links.push(body);
        }
        let mut handle = None;
        let mut joints = Vec::with_capacity(description.joints.len());
        for j in &description.joints {
            let align = x_onto(&j.axis);
            let frame1 = Frame {
                position: j.origin.position,
                rotation: j.origin.rotation * align,
            };
            let frame2 = Frame {
                position: Vector3::zeros(),
                rotation: align,
            };
            let locked = match j.kind {
                JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
                JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
            };
            let data = GenericJointBuilder::new(locked)
                .local_frame1(to_pose(&frame1))
                .local_frame2(to_pose(&frame2))
                .build();
            let (parent, child) = (links[j.parent], links[j.child]);
            let h = multibodies
                .insert(parent, child, data, true)
                .expect("a tree of dynamic bodies forms a multibody");
            handle.get_or_insert(h);
            joints.push(JointSlot {
                link: multibodies.get(h).expect("just inserted").1,
                dof: None,
                child,
                parent,
                axis: to_vector(&j.axis),
            });
        }
        let handle = handle.expect("a robot with joints");
        let (mb, _) = multibodies.get_mut(handle).expect("inserted above");
        mb.set_self_contacts_enabled(false);
        // DoF indices: the links' DoFs are laid out in link order.
        let mut offsets = Vec::with_capacity(mb.num_links());
        let mut next = 0;
        for link in mb.links() {
            offsets.push(next);
            next += link.joint().ndofs();
        }
        for (slot, j) in joints.iter_mut().zip(&description.joints) {
            if j.kind != JointKind::Fixed {
                slot.dof = Some(offsets[slot.link]);
            }
        }
        for (k, (slot, j)) in joints.iter().zip(&description.joints).enumerate() {
            let q = match j.mimic {
                Some((leader, m, offset)) => m * position(leader) + offset,
                None if j.kind == JointKind::Fixed => 0.0,
                None => position(k),
            };
            if let Some(link) = mb.link_mut(slot.link)
                && slot.dof.is_some()
            {
                link.joint.apply_displacement(&[q]);
            }
            if let Some((leader, m, offset)) = j.mimic {
                mb.add_dof_coupling(MultibodyDofCoupling {
                    link1: joints[leader].link,
                    dof1: 0,
                    axis1: 3,
                    link2: slot.link,
                    dof2: 0,
                    axis2: 3,
                    coeff: m,
                    offset,
                });
            }
        }
        // No artificial damping anywhere (rapier defaults to 0.1 on angular DoFs).
        mb.damping_mut().fill(0.0);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        Self {
            handle,
            links,
            joints,
        }
    }

    fn multibody<'a>(&self, multibodies: &'a MultibodyJointSet) -> &'a Multibody {
        multibodies
            .get(self.handle)
            .expect("the rover's multibody")
            .0
    }

    fn multibody_mut<'a>(&self, multibodies: &'a mut MultibodyJointSet) -> &'a mut Multibody {
        multibodies
            .get_mut(self.handle)
            .expect("the rover's multibody")
            .0
    }

    /// Position (rad) of joint `k`.
    pub fn position(&self, multibodies: &MultibodyJointSet, k: usize) -> f64 {
        let mb = self.multibody(multibodies);
        mb.link(self.joints[k].link)
            .map_or(0.0, |l| l.joint().coords()[3])
    }

    /// Speed (rad/s) of joint `k`.
    pub fn velocity(&self, multibodies: &MultibodyJointSet, k: usize) -> f64 {
        let mb = self.multibody(multibodies);
        match (self.joints[k].dof, mb.link(self.joints[k].link)) {
            (Some(_), Some(link)) => mb.joint_velocity(link)[0],
            _ => 0.0,
        }
    }

    /// Add torque `torque` (N m) about joint `k`'s axis: on the child, and its reaction on the
    /// parent. User forces persist: clear them each step with [`RapierRover::clear_forces`].
    pub fn add_joint_torque(&self, bodies: &mut RigidBodySet, k: usize, torque: f64) {
        let slot = &self.joints[k];
        let axis = bodies[slot.child].rotation() * slot.axis;
        bodies[slot.child].add_torque(axis * torque, false);
        bodies[slot.parent].add_torque(-axis * torque, false);
    }

    /// Clear the user forces of every link.
    pub fn clear_forces(&self, bodies: &mut RigidBodySet) {
        for &b in &self.links {
            bodies[b].reset_forces(false);
            bodies[b].reset_torques(false);
        }
    }

    /// Set the per-DoF properties of joint `k`: reflected inertia (kg m^2), viscous damping
    /// (N m s/rad) and dry friction (N m), all implicit in the multibody's solve.
    pub fn set_joint_mechanics(
        &self,
        multibodies: &mut MultibodyJointSet,
        k: usize,
        armature: f64,
        damping: f64,
        friction: f64,
    ) {
        let Some(dof) = self.joints[k].dof else {
            return;
        };
        let mb = self.multibody_mut(multibodies);
        mb.armature_mut()[dof] = armature;
        mb.damping_mut()[dof] = damping;
        mb.frictions_mut()[dof] = friction;
    }

    /// Set an implicit spring on joint `k`: torque `-stiffness (q - rest)`.
    pub fn set_joint_spring(
        &self,
        multibodies: &mut MultibodyJointSet,
        k: usize,
        stiffness: f64,
        rest: f64,
    ) {
        let link = self.joints[k].link;
        if let Some(l) = self.multibody_mut(multibodies).link_mut(link) {
            l.joint.set_spring(3, stiffness, rest);
        }
    }

    /// The pose of URDF link `i`.
    pub fn link_frame(&self, bodies: &RigidBodySet, i: usize) -> Frame {
        from_pose(bodies[self.links[i]].position())
    }
}
