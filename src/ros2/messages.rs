//! The standard ROS 2 message types the face speaks, as plain structs whose fields follow their
//! `.msg` definitions in order: serialised with serde into CDR, they are the bytes any ROS 2
//! node expects (`builtin_interfaces`, `std_msgs`, `geometry_msgs`, `sensor_msgs`, `nav_msgs`,
//! `tf2_msgs`, `rosgraph_msgs`, as in ROS 2 Jazzy).

use serde::de::{SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// builtin_interfaces/Time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`.
    pub nanosec: u32,
}

impl Time {
    /// The time `t` (s, non-negative), to the nanosecond.
    pub fn from_seconds(t: f64) -> Self {
        let ns = (t.max(0.0) * 1e9).round() as i64;
        Self {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// In seconds.
    pub fn seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// std_msgs/Header.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Sample time.
    pub stamp: Time,
    /// The frame the data is in.
    pub frame_id: String,
}

impl Header {
    /// A header at `t` (s) in `frame`.
    pub fn new(t: f64, frame: &str) -> Self {
        Self {
            stamp: Time::from_seconds(t),
            frame_id: frame.to_owned(),
        }
    }
}

/// rosgraph_msgs/Clock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulation time.
    pub clock: Time,
}

/// geometry_msgs/Vector3 (also the layout of geometry_msgs/Point).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<nalgebra::Vector3<f64>> for Vector3 {
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<[f64; 3]> for Vector3 {
    fn from(v: [f64; 3]) -> Self {
        Self {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

/// geometry_msgs/Point.
pub type Point = Vector3;

/// geometry_msgs/Quaternion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl From<nalgebra::UnitQuaternion<f64>> for Quaternion {
    fn from(q: nalgebra::UnitQuaternion<f64>) -> Self {
        Self {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

/// A fixed array of 36 `float64` (a 6 x 6 covariance, row-major): serde's derives stop at 32.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Covariance6(pub [f64; 36]);

impl Default for Covariance6 {
    fn default() -> Self {
        Self([0.0; 36])
    }
}

impl Covariance6 {
    /// The diagonal `d` (variances of x, y, z, rotation about x, y, z).
    pub fn diagonal(d: [f64; 6]) -> Self {
        let mut c = [0.0; 36];
        for (i, v) in d.into_iter().enumerate() {
            c[7 * i] = v;
        }
        Self(c)
    }
}

impl Serialize for Covariance6 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance6 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Values;
        impl<'de> Visitor<'de> for Values {
            type Value = Covariance6;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance6, A::Error> {
                let mut c = [0.0; 36];
                for (i, v) in c.iter_mut().enumerate() {
                    *v = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance6(c))
            }
        }
        d.deserialize_tuple(36, Values)
    }
}

/// geometry_msgs/Pose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// geometry_msgs/PoseStamped.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Time and frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// nav_msgs/Path.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Time and frame.
    pub header: Header,
    /// The poses, first to last.
    pub poses: Vec<PoseStamped>,
}

/// geometry_msgs/PoseWithCovariance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance.
    pub covariance: Covariance6,
}

/// geometry_msgs/Twist.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity (m/s).
    pub linear: Vector3,
    /// Angular velocity (rad/s).
    pub angular: Vector3,
}

/// geometry_msgs/TwistWithCovariance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance6,
}

/// geometry_msgs/Transform.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

impl From<&nalgebra::Isometry3<f64>> for Transform {
    fn from(iso: &nalgebra::Isometry3<f64>) -> Self {
        Self {
            translation: iso.translation.vector.into(),
            rotation: iso.rotation.into(),
        }
    }
}

/// geometry_msgs/TransformStamped.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Time, and the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child frame in the parent frame.
    pub transform: Transform,
}

/// tf2_msgs/TFMessage.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// sensor_msgs/JointState.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Time.
    pub header: Header,
    /// The URDF's joint names.
    pub name: Vec<String>,
    /// Positions (rad).
    pub position: Vec<f64>,
    /// Velocities (rad/s).
    pub velocity: Vec<f64>,
    /// Efforts (N m).
    pub effort: Vec<f64>,
}

/// nav_msgs/Odometry.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Time, and the frame of the pose.
    pub header: Header,
    /// The frame of the twist (the body).
    pub child_frame_id: String,
    /// The body's pose in `header.frame_id`.
    pub pose: PoseWithCovariance,
    /// The body's velocity in `child_frame_id`.
    pub twist: TwistWithCovariance,
}

/// sensor_msgs/Imu.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    /// Time, and the IMU's frame.
    pub header: Header,
    /// Attitude.
    pub orientation: Quaternion,
    /// Its covariance (row-major 3 x 3, rad^2).
    pub orientation_covariance: [f64; 9],
    /// Body rates (rad/s).
    pub angular_velocity: Vector3,
    /// Their covariance.
    pub angular_velocity_covariance: [f64; 9],
    /// Specific force (m/s^2).
    pub linear_acceleration: Vector3,
    /// Its covariance.
    pub linear_acceleration_covariance: [f64; 9],
}

/// std_msgs/String.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StringMessage {
    /// The text.
    pub data: String,
}

/// std_msgs/Bool.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Bool {
    /// The value.
    pub data: bool,
}

/// std_msgs/MultiArrayDimension.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayDimension {
    /// What the dimension is.
    pub label: String,
    /// Its length.
    pub size: u32,
    /// Elements per step along it, the dimensions after it included.
    pub stride: u32,
}

/// std_msgs/MultiArrayLayout.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayLayout {
    /// The dimensions, outermost first.
    pub dim: Vec<MultiArrayDimension>,
    /// Padding before the data.
    pub data_offset: u32,
}

/// std_msgs/Float64MultiArray (what ros2_control's forward command controllers take).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64MultiArray {
    /// The layout (empty for a plain vector).
    pub layout: MultiArrayLayout,
    /// The values.
    pub data: Vec<f64>,
}

/// sensor_msgs/BatteryState.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BatteryState {
    /// Time.
    pub header: Header,
    /// Voltage (V).
    pub voltage: f32,
    /// Temperature (deg C), NaN if unmeasured.
    pub temperature: f32,
    /// Current (A), negative while discharging.
    pub current: f32,
    /// Charge (A h), NaN if unmeasured.
    pub charge: f32,
    /// Capacity (A h), NaN if unmeasured.
    pub capacity: f32,
    /// Design capacity (A h), NaN if unmeasured.
    pub design_capacity: f32,
    /// Charge fraction in [0, 1], NaN if unmeasured.
    pub percentage: f32,
    /// POWER_SUPPLY_STATUS_*.
    pub power_supply_status: u8,
    /// POWER_SUPPLY_HEALTH_*.
    pub power_supply_health: u8,
    /// POWER_SUPPLY_TECHNOLOGY_*.
    pub power_supply_technology: u8,
    /// Whether a battery is present.
    pub present: bool,
    /// Cell voltages (V).
    pub cell_voltage: Vec<f32>,
    /// Cell temperatures (deg C).
    pub cell_temperature: Vec<f32>,
    /// Where it is.
    pub location: String,
    /// Its serial number.
    pub serial_number: String,
}

/// sensor_msgs/PointField.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointField {
    /// Field name (`x`, `y`, `z`).
    pub name: String,
    /// Byte offset in a point.
    pub offset: u32,
    /// Its type (7: FLOAT32).
    pub datatype: u8,
    /// Elements in the field.
    pub count: u32,
}

/// sensor_msgs/PointCloud2.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointCloud2 {
    /// Time, and the sensor's frame.
    pub header: Header,
    /// Rows (1: unordered).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The layout of a point.
    pub fields: Vec<PointField>,
    /// Byte order of the data.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    pub data: Vec<u8>,
    /// Whether every point is finite.
    pub is_dense: bool,
}

/// sensor_msgs/PointField datatype FLOAT32.
pub const FLOAT32: u8 = 7;

impl PointCloud2 {
    /// An unordered cloud of x, y, z float32 points (little-endian) in `frame` at `t` (s).
    pub fn xyz(t: f64, frame: &str, points: &[[f32; 3]]) -> Self {
        let field = |name: &str, offset| PointField {
            name: name.into(),
            offset,
            datatype: FLOAT32,
            count: 1,
        };
        let data = points
            .iter()
            .flat_map(|p| p.iter().flat_map(|v| v.to_le_bytes()))
            .collect();
        let n = points.len() as u32;
        Self {
            header: Header::new(t, frame),
            height: 1,
            width: n,
            fields: vec![field("x", 0), field("y", 4), field("z", 8)],
            is_bigendian: false,
            point_step: 12,
            row_step: 12 * n,
            data,
            is_dense: points.iter().all(|p| p.iter().all(|v| v.is_finite())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_split_into_seconds_and_nanoseconds() {
        let t = Time::from_seconds(12.345_678_9);
        assert_eq!((t.sec, t.nanosec), (12, 345_678_900));
        assert_eq!(Time::from_seconds(-1.0), Time::default());
        assert!((t.seconds() - 12.345_678_9).abs() < 1e-9);
    }

    #[test]
    fn a_cloud_packs_its_points_as_little_endian_float32_triples() {
        let c = PointCloud2::xyz(1.0, "cam", &[[1.0, 2.0, 3.0], [4.0, 5.0, f32::NAN]]);
        assert_eq!(
            (c.width, c.height, c.point_step, c.row_step),
            (2, 1, 12, 24)
        );
        assert_eq!(c.data.len(), 24);
        assert_eq!(&c.data[4..8], &2.0f32.to_le_bytes());
        assert!(!c.is_dense);
        assert_eq!(
            c.fields.iter().map(|f| f.offset).collect::<Vec<_>>(),
            [0, 4, 8]
        );
    }
}
