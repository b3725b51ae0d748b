//! Rerun recordings of a run (`mammoth run --rrd FILE`, or `--connect` to a live viewer).
//!
//! - `scene`: the world and the rover's solids, logged once; the terrain lit and coloured by
//!   height.
//! - `series`: every logged cycle (10 Hz) on the `sim_time` timeline: the links posed, the
//!   trajectory, contacts, support polygon and centre of mass, and the time series; for a
//!   rowing or inchworming task its primitive and cycles, and the wheels' tracks (Fig. 5.4).
//! - `plan`: for a plan task, the planned path and the planned poses at its waypoints
//!   (ghosted), contacts with obstacles as marked events, and the accumulated work of plan and
//!   twin by sub-space on the `tau_percent` timeline.
//! - [`blueprint`]: the default viewer layout the recording carries.
//! - [`rrd_file`]: the file, its stores and footer.
//!
//! Every chunk and row gets an id from a counter and the recording's id comes from the
//! scenario's name and seed, and the RRD footer lists its columns in sorted order (rerun's own
//! lists them in hash-map order), so the same run gives the same file byte for byte. A failure
//! while logging (a chunk that cannot be built) is kept and reported by [`Recorder::finish`].

pub mod blueprint;
mod plan;
pub mod rrd_file;
mod scene;
mod series;
mod soil;
mod suspension;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mammoth_kinematics::{Frame, RoverGeometry};
use rerun::external::re_log_types::{LogMsg, StoreId, StoreKind};
use rerun::log::{Chunk, ChunkId, RowId};
use rerun::{AsComponents, RecordingStream, TimeCell, TimePoint, Timeline};

pub use rrd_file::{read_chunks, read_messages, read_store};

use crate::scenario::{CycleView, Observer, RunResult};
use crate::scenario::{Scenario, TaskSpec};
use crate::twin::robot_description::RobotDescription;

/// Rows per chunk before it is sealed.
const ROWS_PER_CHUNK: usize = 256;
/// Log every this many control cycles (10 Hz at the 20 Hz control rate).
const CYCLES_PER_LOG: u64 = 2;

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
    blueprint_id: StoreId,
    blueprint: Vec<Chunk>,
    failure: Option<RecordingError>,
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
    wheel_tracks: [Vec<[f32; 3]>; mammoth_kinematics::LEG_COUNT],
    touches_logged: usize,
    contact_marks: Vec<[f32; 3]>,
    /// The wheels' contact heights at the last log, for their measured vertical rates.
    last_contacts: Option<(f64, [f64; mammoth_kinematics::LEG_COUNT])>,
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
        let blueprint_id = StoreId::new(
            StoreKind::Blueprint,
            "mammoth",
            format!("{recording_id}-layout").as_str(),
        );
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
        // Blueprint ids above the recording's counter, which starts at 1.
        let mut layout_ids = 1u128 << 96;
        let panels = blueprint::Panels {
            plan: matches!(scenario.task, TaskSpec::Plan(_)),
            mode: matches!(scenario.task, TaskSpec::Mode(_)),
            suspension: matches!(scenario.task, TaskSpec::Suspension(_)),
            soil: !scenario.world.soil.all_rigid(),
        };
        let p = scenario.start.pose.position;
        let blueprint = blueprint::chunks(&mut layout_ids, &panels, [p.x, p.y, p.z])?;
        if let Some(live) = &live {
            let mut msgs = vec![rrd_file::store_info(&blueprint_id)];
            for chunk in &blueprint {
                let arrow = chunk
                    .to_arrow_msg()
                    .map_err(|e| RecordingError::Chunk(e.to_string()))?;
                msgs.push(LogMsg::ArrowMsg(blueprint_id.clone(), arrow));
            }
            live.send_blueprint(msgs, rrd_file::activation(&blueprint_id));
        }
        let mut r = Self {
            store_id,
            blueprint_id,
            blueprint,
            failure: None,
            timeline: Timeline::new_duration("sim_time"),
            file: file.map(Path::to_path_buf),
            live,
            sealed: Vec::new(),
            open: BTreeMap::new(),
            next_id: 1,
            description: crate::default_robot(),
            geometry: scenario.rover.geometry.clone(),
            cycles: 0,
            logs: 0,
            trail: Vec::new(),
            wheel_tracks: Default::default(),
            touches_logged: 0,
            contact_marks: Vec::new(),
            last_contacts: None,
        };
        r.log_world(&scenario.world)?;
        r.log_rover_solids()?;
        r.log_plan(scenario)?;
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
        let timepoint = t.map(|t| {
            TimePoint::default().with(
                self.timeline,
                TimeCell::from_duration_nanos((t * 1e9).round() as i64),
            )
        });
        let key = format!("{}{entity}", if t.is_some() { "t:" } else { "s:" });
        self.log_at(entity, key, timepoint, data)
    }

    /// Log `data` at `entity` at `timepoint` (or statically with `None`), rows of the same
    /// `key` going into one chunk.
    fn log_at(
        &mut self,
        entity: &str,
        key: String,
        timepoint: Option<TimePoint>,
        data: &dyn AsComponents,
    ) -> Result<(), RecordingError> {
        let row = RowId::from_u128(self.id());
        let is_static = timepoint.is_none();
        let timepoint = timepoint.unwrap_or_default();
        let chunk_id = ChunkId::from_u128(self.id());
        let mut pending = self.open.remove(&key).unwrap_or_else(|| PendingChunk {
            id: chunk_id,
            entity: entity.to_string(),
            rows: Vec::new(),
        });
        pending
            .rows
            .push((row, timepoint, data.as_serialized_batches()));
        if pending.rows.len() >= ROWS_PER_CHUNK || is_static {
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

    fn scalar(&mut self, entity: &str, t: f64, v: f64) -> Result<(), RecordingError> {
        if v.is_finite() {
            self.log(entity, Some(t), &rerun::Scalars::single(v))?;
        }
        Ok(())
    }

    /// Seal everything, write the file (atomically) and flush the viewer stream; or report the
    /// first failure met while logging.
    pub fn finish(mut self, result: &RunResult) -> Result<(), RecordingError> {
        if let Some(failure) = self.failure.take() {
            return Err(failure);
        }
        if let Some(p) = &result.metrics.plan_following {
            self.log_work_against_tau(p)?;
        }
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
        let bytes = rrd_file::encode(&[
            rrd_file::Store {
                id: &self.blueprint_id,
                chunks: &self.blueprint,
            },
            rrd_file::Store {
                id: &self.store_id,
                chunks: &self.sealed,
            },
        ])
        .map_err(write_err)?;
        crate::output_file::write(&path, &bytes).map_err(|e| write_err(e.to_string()))
    }
}

impl Observer for Recorder {
    fn cycle(&mut self, view: &CycleView) {
        self.cycles += 1;
        if !(self.cycles - 1).is_multiple_of(CYCLES_PER_LOG) {
            return;
        }
        // A failure cannot stop the run from here: the first is kept for `finish`.
        if self.failure.is_none()
            && let Err(e) = self.record(view)
        {
            self.failure = Some(e);
        }
    }
}
