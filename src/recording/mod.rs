//! Rerun recordings of a run (`mammoth run --rrd FILE`, or `--connect` to a live viewer).
//!
//! On the `sim_time` timeline: the world (floor, terrain patches as meshes, walls, obstacles);
//! the rover's URDF solids, each link posed by a Transform3D every logged cycle; the body's
//! trajectory; the wheel contact points, the support polygon and the centre of mass projected on
//! it; and time series of beta and each edge's eta, of every actuator's commanded and measured
//! position and velocity, current and energy, and of the link's packet counters.
//!
//! Every chunk and row gets an id from a counter and the recording's id comes from the
//! scenario's name and seed, and the RRD footer lists its columns in sorted order (rerun's own
//! lists them in hash-map order), so the same run gives the same file byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mammoth_control::messages::{LINEAR_COUNT, ROTARY_COUNT, rotary_name};
use mammoth_kinematics::{Frame, LEG_COUNT, RoverGeometry};
use mammoth_world::{HeightGrid, ObstacleShape, World};
use rerun::external::arrow::datatypes::Schema as ArrowSchema;
use rerun::external::re_log_encoding::{
    Encoder, EncodingOptions, RawRrdManifest, RrdFooter, RrdManifestBuilder, ToTransport,
};
use rerun::external::re_log_types::{
    LogMsg, SetStoreInfo, StoreId, StoreInfo, StoreKind, StoreSource,
};
use rerun::log::{Chunk, ChunkId, RowId};
use rerun::{AsComponents, RecordingStream, TimeCell, TimePoint, Timeline};

use crate::scenario::Scenario;
use crate::scenario::{CycleView, Observer, RunResult};
use crate::twin::robot_description::{RobotDescription, Solid};
use crate::twin::{ActuatorId, ActuatorRole};

/// Rows per chunk before it is sealed.
const ROWS_PER_CHUNK: usize = 256;
/// Log every this many control cycles (10 Hz at the 20 Hz control rate).
const CYCLES_PER_LOG: u64 = 2;
/// A trajectory point every this many logs (2 Hz), the strip re-logged every `TRAIL_EVERY` logs.
const TRAIL_POINT_EVERY: u64 = 5;
const TRAIL_EVERY: u64 = 50;

/// Why a recording failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// Building a chunk failed.
    #[error("recording: {0}")]
    Chunk(String),
    /// Writing the file failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The viewer cannot be reached.
    #[error("cannot connect to the rerun viewer at {url}: {message}")]
    Connect {
        /// Where.
        url: String,
        /// Why.
        message: String,
    },
}

fn f(v: f64) -> f32 {
    v as f32
}

fn rerun_quat(q: &nalgebra::UnitQuaternion<f64>) -> rerun::Quaternion {
    rerun::Quaternion::from_xyzw([f(q.i), f(q.j), f(q.k), f(q.w)])
}

fn quat(frame: &Frame) -> rerun::Quaternion {
    rerun_quat(&nalgebra::UnitQuaternion::from_matrix(&frame.rotation))
}

fn pose(frame: &Frame) -> rerun::Transform3D {
    let p = frame.position;
    rerun::Transform3D::from_translation_rotation([f(p.x), f(p.y), f(p.z)], quat(frame))
}

/// The rows of an entity not yet sealed into a chunk.
struct PendingChunk {
    id: ChunkId,
    entity: String,
    rows: Vec<(RowId, TimePoint, Vec<rerun::SerializedComponentBatch>)>,
}

/// The recorder: an [`Observer`] of a run.
pub struct Recorder {
    store_id: StoreId,
    timeline: Timeline,
    file: Option<PathBuf>,
    live: Option<RecordingStream>,
    sealed: Vec<Chunk>,
    open: BTreeMap<String, PendingChunk>,
    next_id: u128,
    description: RobotDescription,
    geometry: RoverGeometry,
    cycles: u64,
    logs: u64,
    trail: Vec<[f32; 3]>,
}

impl Recorder {
    /// A recorder for `scenario`, writing to `file` at the end and/or streaming to the viewer at
    /// `connect`.
    pub fn new(
        scenario: &Scenario,
        file: Option<&Path>,
        connect: Option<&str>,
    ) -> Result<Self, RecordingError> {
        let recording_id = format!("{}-seed{}", scenario.name, scenario.seed);
        let store_id = StoreId::new(StoreKind::Recording, "mammoth", recording_id.as_str());
        let live = match connect {
            None => None,
            Some(url) => Some(
                rerun::RecordingStreamBuilder::new("mammoth")
                    .recording_id(recording_id.as_str())
                    .connect_grpc_opts(url)
                    .map_err(|e| RecordingError::Connect {
                        url: url.to_string(),
                        message: e.to_string(),
                    })?,
            ),
        };
        let mut r = Self {
            store_id,
            timeline: Timeline::new_duration("sim_time"),
            file: file.map(Path::to_path_buf),
            live,
            sealed: Vec::new(),
            open: BTreeMap::new(),
            next_id: 1,
            description: crate::default_robot(),
            geometry: RoverGeometry::mammoth(),
            cycles: 0,
            logs: 0,
            trail: Vec::new(),
        };
        r.log_world(&scenario.world)?;
        r.log_rover_solids()?;
        r.log_static(
            "info",
            &rerun::TextDocument::new(format!(
                "# {}\n\n{}\n\nseed {}, {} s",
                scenario.name, scenario.description, scenario.seed, scenario.duration
            )),
        )?;
        Ok(r)
    }

    fn id(&mut self) -> u128 {
        self.next_id += 1;
        self.next_id
    }

    /// Log `data` at `entity` for time `t` (s) (or statically with `None`).
    fn log(
        &mut self,
        entity: &str,
        t: Option<f64>,
        data: &dyn AsComponents,
    ) -> Result<(), RecordingError> {
        let row = RowId::from_u128(self.id());
        let timepoint = match t {
            Some(t) => TimePoint::default().with(
                self.timeline,
                TimeCell::from_duration_nanos((t * 1e9).round() as i64),
            ),
            None => TimePoint::default(),
        };
        let key = format!("{}{entity}", if t.is_some() { "t:" } else { "s:" });
        let chunk_id = ChunkId::from_u128(self.id());
        let mut pending = self.open.remove(&key).unwrap_or_else(|| PendingChunk {
            id: chunk_id,
            entity: entity.to_string(),
            rows: Vec::new(),
        });
        pending
            .rows
            .push((row, timepoint, data.as_serialized_batches()));
        if pending.rows.len() >= ROWS_PER_CHUNK || t.is_none() {
            self.seal(pending)?;
        } else {
            self.open.insert(key, pending);
        }
        Ok(())
    }

    fn log_static(&mut self, entity: &str, data: &dyn AsComponents) -> Result<(), RecordingError> {
        self.log(entity, None, data)
    }

    fn seal(&mut self, pending: PendingChunk) -> Result<(), RecordingError> {
        let mut builder = Chunk::builder_with_id(pending.id, pending.entity.as_str());
        for (row, timepoint, batches) in pending.rows {
            builder = builder.with_serialized_batches(row, timepoint, batches);
        }
        let chunk = builder
            .build()
            .map_err(|e| RecordingError::Chunk(e.to_string()))?;
        if let Some(live) = &self.live {
            live.send_chunk(chunk.clone());
        }
        if self.file.is_some() {
            self.sealed.push(chunk);
        }
        Ok(())
    }

    fn log_world(&mut self, world: &World) -> Result<(), RecordingError> {
        let sand = rerun::Color::from_rgb(194, 160, 118);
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
            let colors = vec![sand; positions.len()];
            self.log_static(
                &format!("world/terrain/{}", patch.name),
                &rerun::Mesh3D::new(positions)
                    .with_triangle_indices(triangles)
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
    fn log_rover_solids(&mut self) -> Result<(), RecordingError> {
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

    fn scalar(&mut self, entity: &str, t: f64, v: f64) -> Result<(), RecordingError> {
        if v.is_finite() {
            self.log(entity, Some(t), &rerun::Scalars::single(v))?;
        }
        Ok(())
    }

    fn record(&mut self, view: &CycleView) -> Result<(), RecordingError> {
        let t = view.time;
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
            for leg in 0..LEG_COUNT {
                let id = ActuatorId {
                    leg,
                    role: ActuatorRole::Thigh,
                };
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

    /// Seal everything, write the file (atomically) and flush the viewer stream.
    pub fn finish(mut self, result: &RunResult) -> Result<(), RecordingError> {
        let summary = serde_json::to_string_pretty(&result.metrics).unwrap_or_default();
        self.log_static(
            "result",
            &rerun::TextDocument::new(format!(
                "{}: {}\n\n{summary}",
                result.scenario,
                if result.pass { "PASS" } else { "FAIL" }
            )),
        )?;
        let open = std::mem::take(&mut self.open);
        for (_, pending) in open {
            self.seal(pending)?;
        }
        if let Some(live) = &self.live {
            live.flush_blocking().map_err(|e| RecordingError::Connect {
                url: "the viewer".into(),
                message: e.to_string(),
            })?;
        }
        let Some(path) = self.file.clone() else {
            return Ok(());
        };
        let write_err = |message: String| RecordingError::Write {
            path: path.clone(),
            message,
        };
        let bytes = self.encode_file().map_err(write_err)?;
        crate::output_file::write(&path, &bytes).map_err(|e| write_err(e.to_string()))
    }

    /// The recording as an RRD file: the store info, every sealed chunk, and the RRD footer.
    ///
    /// rerun's own footer lists the recording's columns in hash-map order, so the same run would
    /// give different files; this builds the same footer with its columns sorted by name.
    fn encode_file(&self) -> Result<Vec<u8>, String> {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        let compression = EncodingOptions::PROTOBUF_COMPRESSED.compression;
        let mut encoder = Encoder::local().map_err(|e| err(&e))?;
        let info = StoreInfo::new(self.store_id.clone(), StoreSource::Other("mammoth".into()));
        encoder
            .append(&LogMsg::SetStoreInfo(SetStoreInfo {
                row_id: RowId::from_u128(1).as_tuid(),
                info,
            }))
            .map_err(|e| err(&e))?;
        let mut manifest = RrdManifestBuilder::default();
        for chunk in &self.sealed {
            let msg = LogMsg::ArrowMsg(
                self.store_id.clone(),
                chunk.to_arrow_msg().map_err(|e| err(&e))?,
            );
            let transport = msg.to_transport(compression).map_err(|e| err(&e))?;
            // SAFETY: (an API contract, not memory safety) the message is compressed as the
            // encoder's own options say.
            let (span, size) = unsafe { encoder.append_transport_without_footer(&transport) }
                .map_err(|e| err(&e))?;
            let batch = chunk.to_chunk_batch().map_err(|e| err(&e))?;
            manifest.append(&batch, span, size).map_err(|e| err(&e))?;
        }
        let mut raw = manifest.build(self.store_id.clone()).map_err(|e| err(&e))?;
        let mut fields: Vec<_> = raw.sorbet_schema.fields().iter().cloned().collect();
        fields.sort_by(|a, b| a.name().cmp(b.name()));
        raw.sorbet_schema =
            ArrowSchema::new_with_metadata(fields, raw.sorbet_schema.metadata().clone());
        raw.sorbet_schema_sha256 = RawRrdManifest::compute_sorbet_schema_sha256(&raw.sorbet_schema)
            .map_err(|e| err(&e))?;
        let footer = RrdFooter {
            manifests: std::collections::HashMap::from([(self.store_id.clone(), raw)]),
        };
        // SAFETY: (an API contract) the footer catalogues exactly the chunks written above, at
        // the spans the encoder reported; tests read it back and check it.
        unsafe { encoder.finish_with_custom_footer(&footer) }.map_err(|e| err(&e))?;
        encoder.into_inner().map_err(|e| err(&e))
    }
}

impl Observer for Recorder {
    fn cycle(&mut self, view: &CycleView) {
        self.cycles += 1;
        if !(self.cycles - 1).is_multiple_of(CYCLES_PER_LOG) {
            return;
        }
        // A failed log call cannot be reported mid-run; it surfaces when the chunk is sealed.
        let _ = self.record(view);
    }
}

/// The chunks of a recording file, decoded (for tests and tools).
pub fn read_chunks(path: &Path) -> Result<Vec<Chunk>, String> {
    use rerun::external::re_log_encoding::DecoderApp;
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for msg in DecoderApp::decode_eager(std::io::BufReader::new(file)).map_err(|e| e.to_string())? {
        if let LogMsg::ArrowMsg(_, a) = msg.map_err(|e| e.to_string())? {
            out.push(Chunk::from_arrow_msg(&a).map_err(|e| e.to_string())?);
        }
    }
    Ok(out)
}
