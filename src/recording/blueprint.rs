//! The viewer layout every recording carries (rerun's blueprint archetypes): a large 3D view of
//! the world and the rover, its eye 5.5 m from the body's start and following it; beside it a grid
//! of grouped time series — stability, hips, thighs, ankles and wheels (commanded against
//! measured), currents and energy, the link, and only where the run has them the plan's work,
//! the mobility mode, the suspension and the soil — and under the 3D view the scenario and its
//! result (two tabs). The series' legends are hidden (they would cover the lines; hovering a line
//! names it). The side panels start folded and the time panel follows the run to its end.
//!
//! The blueprint is written with rerun's blueprint archetypes (`ViewportBlueprint`,
//! `ContainerBlueprint`, `ViewBlueprint`, `ViewContents`, `EyeControls3D`) rather than the SDK's
//! `Blueprint` builder, because the builder draws a random id for every container and view:
//! these ids come from a counter, so the same run still gives the same file byte for byte.

use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, PlotLegend, TimePanelBlueprint,
    ViewBlueprint, ViewContents, ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{
    AutoLayout, AutoViews, ColumnShare, ContainerKind, GridColumns, IncludedContent, PanelState,
    PlayState, QueryExpression, RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::external::re_sdk_types::datatypes::{Bool, Float32, UInt32, Uuid};
use rerun::log::{Chunk, ChunkId, RowId};
use rerun::{AsComponents, TimeCell, TimePoint, Timeline};

use super::RecordingError;
use crate::twin::{ActuatorId, ActuatorRole};

/// A view of the layout: its class, title, origin and the entities it shows.
struct ViewSpec {
    class: &'static str,
    name: String,
    origin: &'static str,
    contents: Vec<String>,
}

/// What a run has to show beyond the views every run has.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Panels {
    /// A plan task: the plan's work against the twin's.
    pub plan: bool,
    /// A rowing or inchworming task: its primitives and cycles.
    pub mode: bool,
    /// A suspension task: the legs' commanded and measured rates, the load cells' contacts.
    pub suspension: bool,
    /// Deformable soil: the wheels' sinkage and slip.
    pub soil: bool,
}

/// Where the 3D view's eye starts: back and to the right of the body's start, above it.
const EYE_OFFSET: [f32; 3] = [-3.5, -3.5, 2.5];

/// The time series views a run with `panels` shows, in the order of the grid.
fn series_views(panels: &Panels) -> Vec<ViewSpec> {
    let per_actuator = |role: ActuatorRole, quantities: &[&str]| -> Vec<String> {
        (0..4)
            .flat_map(|leg| {
                let name = ActuatorId::new(leg, role).name();
                quantities
                    .iter()
                    .map(move |q| format!("+ /plots/actuators/{name}/{q}/**"))
            })
            .collect()
    };
    let series = |name: &str, contents: Vec<String>| ViewSpec {
        class: "TimeSeries",
        name: name.into(),
        origin: "/",
        contents,
    };
    let currents: Vec<String> = ActuatorId::ALL
        .iter()
        .map(|a| format!("+ /plots/actuators/{}/current", a.name()))
        .chain(["+ /plots/energy/total".to_string()])
        .collect();
    let mut views = vec![
        series(
            "Stability: beta and each edge's eta (deg)",
            vec!["+ /plots/stability/**".into()],
        ),
        series(
            "Hips: position (rad), commanded and measured",
            per_actuator(ActuatorRole::Hip, &["position"]),
        ),
        series(
            "Thighs: stroke (m), commanded and measured",
            per_actuator(ActuatorRole::Thigh, &["stroke"]),
        ),
        series(
            "Ankles: position (rad), commanded and measured",
            per_actuator(ActuatorRole::Steer, &["position"]),
        ),
        series(
            "Wheels: velocity (rad/s), commanded and measured",
            per_actuator(ActuatorRole::Wheel, &["velocity"]),
        ),
        series("Currents (A) and total energy (J)", currents),
        series("Link: packets", vec!["+ /plots/link/**".into()]),
    ];
    let optional = [
        (
            panels.plan,
            series(
                "Plan following: accumulated work (kJ), plan and twin, on the tau_percent timeline",
                vec!["+ /plots/plan_work/**".into()],
            ),
        ),
        (
            panels.mode,
            series(
                "Mobility mode: primitive (1 hip motion, 2 body motion, 3 raise, 4 lower, 0 \
                 posture) and completed cycles",
                vec!["+ /plots/mode/**".into()],
            ),
        ),
        (
            panels.suspension,
            series(
                "Suspension: v_Cz per leg (m/s), commanded (eq. 4.41) and measured",
                vec!["+ /plots/suspension/**".into()],
            ),
        ),
        (
            panels.suspension,
            series(
                "Suspension: wheels down by the thigh load cells (1 down, 0 up) and their filtered \
                 force (kN)",
                vec!["+ /plots/wheel_load/**".into()],
            ),
        ),
        (
            panels.soil,
            series(
                "Soil: each wheel's sinkage (mm) and slip ratio",
                vec!["+ /plots/soil/**".into()],
            ),
        ),
    ];
    views.extend(optional.into_iter().filter(|(on, _)| *on).map(|(_, v)| v));
    views
}

/// The deterministic UUID of layout element `k`.
fn uuid(k: u128) -> (Uuid, String) {
    let v = 0x6d61_6d6d_6f74_6800_0000_0000_0000_0000u128 | k;
    let b = v.to_be_bytes();
    let text = format!(
        "{:08x}-{:04x}-{:04x}-{:04x}-{:012x}",
        v >> 96,
        (v >> 80) & 0xffff,
        (v >> 64) & 0xffff,
        (v >> 48) & 0xffff,
        v & 0xffff_ffff_ffff
    );
    (Uuid { bytes: b }, text)
}

/// Rows of the blueprint store: (entity path, archetype).
struct Rows(Vec<(String, Vec<rerun::SerializedComponentBatch>)>);

impl Rows {
    fn add(&mut self, entity: String, data: &dyn AsComponents) {
        self.0.push((entity, data.as_serialized_batches()));
    }

    /// A view; returns its path.
    fn view(&mut self, k: u128, spec: &ViewSpec, eye: Option<&EyeControls3D>) -> String {
        let path = format!("view/{}", uuid(k).1);
        self.add(
            format!("{path}/ViewContents"),
            &ViewContents::new(
                spec.contents
                    .iter()
                    .map(|q| QueryExpression(q.clone().into())),
            ),
        );
        self.add(
            path.clone(),
            &ViewBlueprint::new(ViewClass(spec.class.into()))
                .with_display_name(spec.name.clone())
                .with_space_origin(spec.origin),
        );
        if let Some(eye) = eye {
            self.add(format!("{path}/EyeControls3D"), eye);
        }
        if spec.class == "TimeSeries" {
            self.add(
                format!("{path}/PlotLegend"),
                &PlotLegend::new().with_visible(false),
            );
        }
        path
    }

    /// A container of `children` (paths); returns its path.
    fn container(&mut self, k: u128, kind: ContainerKind, children: &[String]) -> (String, Uuid) {
        let (id, text) = uuid(k);
        let path = format!("container/{text}");
        let mut arch = ContainerBlueprint::new(kind)
            .with_contents(children.iter().map(|c| IncludedContent(c.clone().into())));
        match kind {
            ContainerKind::Horizontal => {
                arch = arch.with_col_shares([3.0f32, 2.0].map(|s| ColumnShare(Float32(s))));
            }
            ContainerKind::Vertical => {
                arch = arch.with_row_shares([4.0f32, 1.0].map(|s| RowShare(Float32(s))));
            }
            ContainerKind::Grid => arch = arch.with_grid_columns(GridColumns(UInt32(2))),
            ContainerKind::Tabs => {}
        }
        self.add(path.clone(), &arch);
        (path, id)
    }
}

/// The blueprint's chunks for a run with `panels` whose body starts at `start` (m), ids drawn
/// from `next_id`. The 3D view's eye looks at the body from [`EYE_OFFSET`] and follows it.
pub(super) fn chunks(
    next_id: &mut u128,
    panels: &Panels,
    start: [f64; 3],
) -> Result<Vec<Chunk>, RecordingError> {
    let mut rows = Rows(Vec::new());
    let scene = ViewSpec {
        class: "3D",
        name: "World and rover".into(),
        origin: "/",
        contents: vec!["+ /world/**".into(), "+ /rover/**".into()],
    };
    let target = start.map(|v| v as f32);
    let eye = EyeControls3D::new()
        .with_eye_up([0.0f32, 0.0, 1.0])
        .with_position(std::array::from_fn::<f32, 3, _>(|k| {
            target[k] + EYE_OFFSET[k]
        }))
        .with_look_target(target)
        .with_tracking_entity("/rover/body");
    let text = |name: &str, entity: &str| ViewSpec {
        class: "TextDocument",
        name: name.into(),
        origin: "/",
        contents: vec![format!("+ /{entity}")],
    };
    let events = ViewSpec {
        class: "TextLog",
        name: "Events".into(),
        origin: "/",
        contents: vec!["+ /events".into()],
    };
    let scene_path = rows.view(1, &scene, Some(&eye));
    let info = rows.view(2, &text("Scenario", "info"), None);
    let result = rows.view(3, &text("Result", "result"), None);
    let events = rows.view(4, &events, None);
    let (text_path, _) = rows.container(99, ContainerKind::Tabs, &[info, result, events]);
    let series: Vec<String> = series_views(panels)
        .iter()
        .enumerate()
        .map(|(i, v)| rows.view(10 + i as u128, v, None))
        .collect();
    let (left, _) = rows.container(100, ContainerKind::Vertical, &[scene_path, text_path]);
    let (grid, _) = rows.container(101, ContainerKind::Grid, &series);
    let (_, root) = rows.container(102, ContainerKind::Horizontal, &[left, grid]);
    // The side panels folded away, so the views have the room; the time panel on the run's
    // clock, following it to its end.
    for panel in ["blueprint_panel", "selection_panel"] {
        rows.add(
            panel.into(),
            &PanelBlueprint::new().with_state(PanelState::Collapsed),
        );
    }
    rows.add(
        "time_panel".into(),
        &TimePanelBlueprint::new()
            .with_timeline(TimelineName("sim_time".into()))
            .with_play_state(PlayState::Following),
    );
    rows.add(
        "viewport".into(),
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(root))
            .with_auto_layout(AutoLayout(Bool(false)))
            .with_auto_views(AutoViews(Bool(false))),
    );
    let timepoint = TimePoint::default().with(
        Timeline::new_sequence("blueprint"),
        TimeCell::from_sequence(0),
    );
    let mut out = Vec::new();
    for (entity, batches) in rows.0 {
        *next_id += 1;
        let chunk_id = ChunkId::from_u128(*next_id);
        *next_id += 1;
        let row = RowId::from_u128(*next_id);
        let chunk = Chunk::builder_with_id(chunk_id, entity.as_str())
            .with_serialized_batches(row, timepoint.clone(), batches)
            .build()
            .map_err(|e| RecordingError::Chunk(e.to_string()))?;
        out.push(chunk);
    }
    Ok(out)
}
