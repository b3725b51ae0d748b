//! What a recording shows once: the world (floor, terrain patches as lit meshes coloured by
//! height, walls, obstacles) and the rover's URDF solids, each in its link's frame.

use mammoth_kinematics::Frame;
use mammoth_world::{HeightGrid, ObstacleShape, World};

use super::{Recorder, RecordingError, f, pose, rerun_quat};
use crate::twin::robot_description::Solid;

/// The floor's sand and the colour of the highest and lowest ground (m) of the height map.
const SAND: [u8; 3] = [194, 160, 118];
const HIGH: [u8; 3] = [236, 214, 170];
const LOW: [u8; 3] = [120, 82, 52];
/// Heights (m, above or below the floor) at which the map reaches `HIGH` and `LOW`.
const RELIEF: f64 = 0.15;

/// Per vertex of `grid`: the surface normal (from central differences) and a colour from `LOW`
/// below the floor through the sand to `HIGH` above it, so that mounds and craters read as
/// shapes under the viewer's light.
pub(super) fn shading(grid: &HeightGrid) -> (Vec<[f32; 3]>, Vec<rerun::Color>) {
    let (rows, cols) = (grid.rows, grid.columns);
    let floor = grid.at(0, 0);
    let mut normals = Vec::with_capacity(rows * cols);
    let mut colors = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let (c0, c1) = (c.saturating_sub(1), (c + 1).min(cols - 1));
            let (r0, r1) = (r.saturating_sub(1), (r + 1).min(rows - 1));
            let dx =
                (grid.at(r, c1) - grid.at(r, c0)) / (grid.spacing[0] * (c1 - c0).max(1) as f64);
            let dy =
                (grid.at(r1, c) - grid.at(r0, c)) / (grid.spacing[1] * (r1 - r0).max(1) as f64);
            let n = nalgebra::Vector3::new(-dx, -dy, 1.0).normalize();
            normals.push([f(n.x), f(n.y), f(n.z)]);
            let t = ((grid.at(r, c) - floor) / RELIEF).clamp(-1.0, 1.0);
            let (to, s) = if t >= 0.0 { (HIGH, t) } else { (LOW, -t) };
            let mix = |k: usize| {
                (f64::from(SAND[k]) + s * (f64::from(to[k]) - f64::from(SAND[k]))).round() as u8
            };
            colors.push(rerun::Color::from_rgb(mix(0), mix(1), mix(2)));
        }
    }
    (normals, colors)
}

impl Recorder {
    pub(super) fn log_world(&mut self, world: &World) -> Result<(), RecordingError> {
        let sand = rerun::Color::from_rgb(SAND[0], SAND[1], SAND[2]);
        for (i, r) in world.terrain.flat_floor(&world.extent()).iter().enumerate() {
            let c = r.center();
            let h = [
                f(0.5 * (r.max[0] - r.min[0])),
                f(0.5 * (r.max[1] - r.min[1])),
                0.005,
            ];
            let z = f(world.terrain.floor_height) - 0.005;
            self.log_static(
                &format!("world/floor/{i}"),
                &rerun::Boxes3D::from_centers_and_half_sizes([[f(c[0]), f(c[1]), z]], [h])
                    .with_colors([sand])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?;
        }
        for patch in &world.terrain.patches {
            let grid = HeightGrid::sample(&world.terrain, patch);
            let mut positions = Vec::with_capacity(grid.rows * grid.columns);
            for r in 0..grid.rows {
                for c in 0..grid.columns {
                    positions.push([
                        f(patch.area.min[0] + c as f64 * grid.spacing[0]),
                        f(patch.area.min[1] + r as f64 * grid.spacing[1]),
                        f(grid.at(r, c)),
                    ]);
                }
            }
            let mut triangles = Vec::new();
            let at = |r: usize, c: usize| (r * grid.columns + c) as u32;
            for r in 0..grid.rows - 1 {
                for c in 0..grid.columns - 1 {
                    triangles.push([at(r, c), at(r, c + 1), at(r + 1, c + 1)]);
                    triangles.push([at(r, c), at(r + 1, c + 1), at(r + 1, c)]);
                }
            }
            let (normals, colors) = shading(&grid);
            self.log_static(
                &format!("world/terrain/{}", patch.name),
                &rerun::Mesh3D::new(positions)
                    .with_triangle_indices(triangles)
                    .with_vertex_normals(normals)
                    .with_vertex_colors(colors),
            )?;
        }
        let grey = rerun::Color::from_rgb(150, 150, 150);
        for (i, (c, s)) in world.wall_boxes().iter().enumerate() {
            self.log_static(
                &format!("world/walls/{i}"),
                &rerun::Boxes3D::from_centers_and_sizes(
                    [[f(c[0]), f(c[1]), f(c[2])]],
                    [[f(s[0]), f(s[1]), f(s[2])]],
                )
                .with_colors([grey])
                .with_fill_mode(rerun::FillMode::Solid),
            )?;
        }
        let rock = rerun::Color::from_rgb(120, 90, 70);
        for (i, o) in world.obstacles.iter().enumerate() {
            let entity = format!("world/obstacles/{i}");
            let c = [f(o.center[0]), f(o.center[1]), f(o.center[2])];
            match o.shape {
                ObstacleShape::Box { size, yaw } => {
                    let q = nalgebra::UnitQuaternion::from_axis_angle(
                        &nalgebra::Vector3::z_axis(),
                        yaw,
                    );
                    self.log_static(
                        &entity,
                        &rerun::Boxes3D::from_centers_and_sizes(
                            [c],
                            [[f(size[0]), f(size[1]), f(size[2])]],
                        )
                        .with_quaternions([rerun_quat(&q)])
                        .with_colors([rock])
                        .with_labels([o.name.as_str()])
                        .with_fill_mode(rerun::FillMode::Solid),
                    )?;
                }
                ObstacleShape::Cylinder { radius, height } => self.log_static(
                    &entity,
                    &rerun::Cylinders3D::from_lengths_and_radii([f(height)], [f(radius)])
                        .with_centers([c])
                        .with_colors([rock])
                        .with_labels([o.name.as_str()]),
                )?,
                ObstacleShape::Sphere { radius } => self.log_static(
                    &entity,
                    &rerun::Ellipsoids3D::from_centers_and_radii([c], [f(radius)])
                        .with_colors([rock])
                        .with_fill_mode(rerun::FillMode::Solid),
                )?,
            }
        }
        Ok(())
    }

    /// Each URDF link's collision solids, in its own frame under `rover/<link>`.
    pub(super) fn log_rover_solids(&mut self) -> Result<(), RecordingError> {
        let links: Vec<(String, Vec<(Frame, Solid)>)> = self
            .description
            .links
            .iter()
            .map(|l| (l.name.clone(), l.collisions.clone()))
            .collect();
        for (name, solids) in links {
            let color = if name.ends_with("_wheel") {
                rerun::Color::from_rgb(30, 30, 30)
            } else if name.ends_with("_thigh") {
                rerun::Color::from_rgb(60, 90, 180)
            } else {
                rerun::Color::from_rgb(180, 180, 180)
            };
            for (k, (at, solid)) in solids.iter().enumerate() {
                let entity = format!("rover/{name}/solid{k}");
                self.log_static(&entity, &pose(at))?;
                match *solid {
                    Solid::Box(s) => self.log_static(
                        &format!("{entity}/shape"),
                        &rerun::Boxes3D::from_sizes([[f(s[0]), f(s[1]), f(s[2])]])
                            .with_colors([color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    Solid::Cylinder { radius, length } => self.log_static(
                        &format!("{entity}/shape"),
                        &rerun::Cylinders3D::from_lengths_and_radii([f(length)], [f(radius)])
                            .with_colors([color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    Solid::Sphere { radius } => self.log_static(
                        &format!("{entity}/shape"),
                        &rerun::Ellipsoids3D::from_radii([f(radius)])
                            .with_colors([color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                }
            }
        }
        Ok(())
    }
}
