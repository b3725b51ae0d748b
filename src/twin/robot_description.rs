//! A URDF read with urdf-rs and checked: links with their inertia and collision solids, joints
//! with frames, axes, limits and mimics, and the forward kinematics of the tree. Errors name the
//! file, and the line of the element at fault where it can be found.

use std::path::{Path, PathBuf};

use mammoth_kinematics::{Frame, rot_x, rot_y, rot_z};
use nalgebra::{Matrix3, Vector3};

/// A URDF that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct UrdfError {
    /// The file.
    pub path: PathBuf,
    /// The 1-based line of the element at fault, where known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// A collision or visual solid of a link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// Box of full extents (m).
    Box([f64; 3]),
    /// Cylinder along the local z-axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// A link of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkDescription {
    /// Its name.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Frame of the centre of mass and principal inertia axes, in the link frame.
    pub inertial_frame: Frame,
    /// Inertia tensor about the centre of mass in `inertial_frame` axes (kg m^2).
    pub inertia: Matrix3<f64>,
    /// Collision solids with their frames in the link frame.
    pub collisions: Vec<(Frame, Solid)>,
}

/// Joint kinds the twin supports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Revolute with limits.
    Revolute,
    /// Revolute without limits.
    Continuous,
    /// Rigid.
    Fixed,
}

/// A joint of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct JointDescription {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// The joint frame in the parent link frame (`<origin>`); the child link frame at q = 0.
    pub origin: Frame,
    /// Unit rotation axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Position limits (rad) of a revolute joint.
    pub limits: Option<(f64, f64)>,
    /// Torque limit (N m).
    pub effort: f64,
    /// Speed limit (rad/s).
    pub velocity: f64,
    /// `q = multiplier * q_other + offset` for a mimic joint: (other joint index, multiplier,
    /// offset).
    pub mimic: Option<(usize, f64, f64)>,
}

/// A checked URDF tree.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotDescription {
    /// The robot's name.
    pub name: String,
    /// Links; the root first.
    pub links: Vec<LinkDescription>,
    /// Joints, each after the joint of its parent link.
    pub joints: Vec<JointDescription>,
    /// The file it came from.
    pub source: PathBuf,
}

/// The frame of a URDF `<origin xyz rpy>`: R = Rz(yaw) Ry(pitch) Rx(roll).
fn pose_frame(pose: &urdf_rs::Pose) -> Frame {
    let (p, r) = (pose.xyz.0, pose.rpy.0);
    Frame {
        position: Vector3::from(p),
        rotation: rot_z(r[2]) * rot_y(r[1]) * rot_x(r[0]),
    }
}

/// The rotation by `angle` about the unit `axis`.
pub fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), angle).into_inner()
}

impl RobotDescription {
    /// Read and check a URDF file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
            path: path.to_path_buf(),
            line: None,
            message: format!("cannot read the URDF: {e}"),
        })?;
        Self::from_str(&text, path)
    }

    /// Parse and check URDF text; `path` names it in errors.
    pub fn from_str(text: &str, path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let fail = |element: Option<(&str, &str)>, message: String| UrdfError {
            path: path.to_path_buf(),
            line: element.and_then(|(tag, name)| line_of_element(text, tag, name)),
            message,
        };
        let robot = urdf_rs::read_from_string(text)
            .map_err(|e| fail(None, format!("not a readable URDF: {e}")))?;
        let mut links = Vec::with_capacity(robot.links.len());
        for l in &robot.links {
            let i = &l.inertial;
            let mass = i.mass.value;
            if !(mass.is_finite() && mass > 0.0) {
                return Err(fail(
                    Some(("link", &l.name)),
                    format!("link `{}` needs a positive <mass>", l.name),
                ));
            }
            let t = &i.inertia;
            let inertia = Matrix3::new(
                t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
            );
            if inertia.iter().any(|v| !v.is_finite())
                || inertia.symmetric_eigenvalues().iter().any(|&e| e <= 0.0)
            {
                return Err(fail(
                    Some(("link", &l.name)),
                    format!(
                        "link `{}` has an inertia that is not positive definite",
                        l.name
                    ),
                ));
            }
            let mut collisions = Vec::new();
            for c in &l.collision {
                let solid = match &c.geometry {
                    urdf_rs::Geometry::Box { size } => Solid::Box(size.0),
                    urdf_rs::Geometry::Cylinder { radius, length } => Solid::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Sphere { radius } => Solid::Sphere { radius: *radius },
                    other => {
                        return Err(fail(
                            Some(("link", &l.name)),
                            format!(
                                "link `{}`: collision geometry {other:?} is not supported (use box, cylinder or sphere)",
                                l.name
                            ),
                        ));
                    }
                };
                collisions.push((pose_frame(&c.origin), solid));
            }
            links.push(LinkDescription {
                name: l.name.clone(),
                mass,
                inertial_frame: pose_frame(&i.origin),
                inertia,
                collisions,
            });
        }
        let link_index = |name: &str| links.iter().position(|l| l.name == name);
        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let missing = |which: &str, link: &str| {
                fail(
                    Some(("joint", &j.name)),
                    format!(
                        "joint `{}`: its {which} link `{link}` is not defined",
                        j.name
                    ),
                )
            };
            let parent =
                link_index(&j.parent.link).ok_or_else(|| missing("parent", &j.parent.link))?;
            let child = link_index(&j.child.link).ok_or_else(|| missing("child", &j.child.link))?;
            let kind = match &j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                other => {
                    return Err(fail(
                        Some(("joint", &j.name)),
                        format!("joint `{}`: type {other:?} is not supported", j.name),
                    ));
                }
            };
            let axis = Vector3::from(j.axis.xyz.0);
            if kind != JointKind::Fixed && (axis.norm().is_nan() || axis.norm() <= 1e-9) {
                return Err(fail(
                    Some(("joint", &j.name)),
                    format!("joint `{}`: zero <axis>", j.name),
                ));
            }
            let lim = &j.limit;
            let limits = (kind == JointKind::Revolute).then_some((lim.lower, lim.upper));
            if let Some((lo, hi)) = limits
                && (lo.is_nan() || hi.is_nan() || lo >= hi)
            {
                return Err(fail(
                    Some(("joint", &j.name)),
                    format!(
                        "joint `{}`: <limit> lower {lo} is not below upper {hi}",
                        j.name
                    ),
                ));
            }
            joints.push(JointDescription {
                name: j.name.clone(),
                kind,
                parent,
                child,
                origin: pose_frame(&j.origin),
                axis: if kind == JointKind::Fixed {
                    Vector3::z()
                } else {
                    axis.normalize()
                },
                limits,
                effort: lim.effort,
                velocity: lim.velocity,
                mimic: None,
            });
        }
        for (k, j) in robot.joints.iter().enumerate() {
            if let Some(m) = &j.mimic {
                let other = joints
                    .iter()
                    .position(|o| o.name == m.joint)
                    .ok_or_else(|| {
                        fail(
                            Some(("joint", &j.name)),
                            format!(
                                "joint `{}` mimics `{}`, which is not defined",
                                j.name, m.joint
                            ),
                        )
                    })?;
                joints[k].mimic =
                    Some((other, m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0)));
            }
        }
        let description = Self {
            name: robot.name.clone(),
            links,
            joints,
            source: path.to_path_buf(),
        };
        description.sorted_as_tree().map_err(|m| fail(None, m))
    }

    /// Reorder links root-first and joints parent-first; refuse anything but one tree.
    fn sorted_as_tree(mut self) -> Result<Self, String> {
        let n = self.links.len();
        let mut parent_joint = vec![None; n];
        for (k, j) in self.joints.iter().enumerate() {
            if parent_joint[j.child].replace(k).is_some() {
                return Err(format!(
                    "link `{}` has two parent joints",
                    self.links[j.child].name
                ));
            }
        }
        let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
        let [root] = roots[..] else {
            let names: Vec<&str> = roots.iter().map(|&i| self.links[i].name.as_str()).collect();
            return Err(format!("the links must form one tree; roots: {names:?}"));
        };
        let mut order = vec![root];
        let mut joint_order = Vec::new();
        let mut k = 0;
        while k < order.len() {
            let link = order[k];
            for (ji, j) in self.joints.iter().enumerate() {
                if j.parent == link {
                    joint_order.push(ji);
                    order.push(j.child);
                }
            }
            k += 1;
        }
        if order.len() != n {
            return Err("the joints contain a loop".into());
        }
        let mut new_link = vec![0; n];
        for (new, &old) in order.iter().enumerate() {
            new_link[old] = new;
        }
        let mut new_joint = vec![0; self.joints.len()];
        for (new, &old) in joint_order.iter().enumerate() {
            new_joint[old] = new;
        }
        let links = order.iter().map(|&i| self.links[i].clone()).collect();
        let joints = joint_order
            .iter()
            .map(|&ji| {
                let mut j = self.joints[ji].clone();
                j.parent = new_link[j.parent];
                j.child = new_link[j.child];
                j.mimic = j.mimic.map(|(o, m, c)| (new_joint[o], m, c));
                j
            })
            .collect();
        self.links = links;
        self.joints = joints;
        Ok(self)
    }

    /// Index of the link named `name`.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint named `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Every link's frame, with the root at `root` and joint `k` at `position(k)` (rad); a mimic
    /// joint follows its leader and ignores `position`.
    pub fn link_frames(&self, root: &Frame, position: impl Fn(usize) -> f64) -> Vec<Frame> {
        let mut frames = vec![*root; self.links.len()];
        for (k, j) in self.joints.iter().enumerate() {
            let q = match j.mimic {
                Some((leader, m, offset)) => m * position(leader) + offset,
                None if j.kind == JointKind::Fixed => 0.0,
                None => position(k),
            };
            let turn = Frame {
                position: Vector3::zeros(),
                rotation: axis_rotation(&j.axis, q),
            };
            frames[j.child] = frames[j.parent].then(&j.origin).then(&turn);
        }
        frames
    }
}

/// The 1-based line of the element `<tag name="name"`.
fn line_of_element(text: &str, tag: &str, name: &str) -> Option<usize> {
    let needle = format!("<{tag} name=\"{name}\"");
    text.find(&needle)
        .map(|offset| text[..offset].matches('\n').count() + 1)
}
