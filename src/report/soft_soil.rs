//! `mammoth report soft-soil`: which mode climbs soft sand (the question sec. 5.2.4 leaves
//! open). The rover drives, rows and inchworms up inclines of each slope on each soil, in
//! parallel; for every case the progress up the slope, the wheels' mean slip and sinkage, the
//! energy per metre and whether it was immobilised. Writes `soft_soil.md`, `soft_soil.json`,
//! `mobility_map.png`, and the worlds and scenarios it ran (so that one case can be rerun with
//! `mammoth run`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use mammoth::scenario::run_loop::{CycleView, Observer};
use mammoth::scenario::{RunOptions, RunResult, Scenario, run};
use plotters::prelude::*;
use serde::Serialize;

use super::planner_plots::{plot_error, register_font};
use crate::cli::list_arg::{each_within, within};
use crate::cli::rig::{SoilList, deformable_soils};

/// The modes the report compares.
pub const MODES: [&str; 3] = ["drive", "row", "inchworm"];

/// A case is immobilised when some window of this length (s) gains less than
/// [`IMMOBILISED_GAIN_M`] up the slope. Longer than the 30 s: rowing's hip motion holds
/// the body still for up to 30 s of every cycle by design.
pub const IMMOBILISED_WINDOW_S: f64 = 60.0;
/// The least gain up the slope (m) in any window that is not immobilised.
pub const IMMOBILISED_GAIN_M: f64 = 0.05;

/// Arguments of `mammoth report soft-soil`.
#[derive(Debug, Clone, clap::Args)]
pub struct SoftSoilArgs {
    /// Slopes (deg), comma-separated, each in 0..=25.
    #[arg(long, value_parser = slopes, default_value = "0,5,10,15,20,25")]
    pub slopes: SlopeList,
    /// Soils, comma-separated (deformable presets).
    #[arg(long, value_parser = deformable_soils, default_value = "dry_sand,mars_lab")]
    pub soils: SoilList,
    /// Modes, comma-separated (drive, row, inchworm).
    #[arg(long, value_parser = modes, default_value = "drive,row,inchworm")]
    pub modes: NameList,
    /// How far up the slope each case aims (m).
    #[arg(long = "distance-m", value_parser = distance, default_value_t = 3.0)]
    pub distance: f64,
    /// Parallel runs (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: Option<u64>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "reports/soft_soil")]
    pub out: PathBuf,
}

/// Slopes (deg).
#[derive(Clone, Debug)]
pub struct SlopeList(pub Vec<f64>);

/// Names, checked.
#[derive(Clone, Debug)]
pub struct NameList(pub Vec<String>);

fn slopes(text: &str) -> Result<SlopeList, String> {
    each_within(text, 0.0, 25.0, " deg").map(SlopeList)
}

fn modes(text: &str) -> Result<NameList, String> {
    let names: Vec<String> = text.split(',').map(|s| s.trim().to_string()).collect();
    for n in &names {
        if !MODES.contains(&n.as_str()) {
            return Err(format!(
                "\"{n}\" is not a mode (one of {})",
                MODES.join(", ")
            ));
        }
    }
    Ok(NameList(names))
}

fn distance(text: &str) -> Result<f64, String> {
    within(text, 0.5, 8.0, " m")
}

/// One case: a mode on a soil up a slope.
#[derive(Clone, Debug)]
pub struct Case {
    /// The mode.
    pub mode: String,
    /// The soil preset.
    pub soil: String,
    /// The slope (deg).
    pub slope_deg: f64,
}

/// Where the incline begins (m) and where the rover starts on it (x, y).
const RAMP_FROM_X: f64 = 1.0;
const START: [f64; 2] = [3.0, 2.0];

impl Case {
    fn name(&self) -> String {
        format!("{}_{}_{:02.0}deg", self.mode, self.soil, self.slope_deg)
    }

    /// The world: a 4 m wide incline rising along +x from x = 1 m.
    pub fn world_toml(&self, distance: f64) -> String {
        let length = START[0] + distance + 3.0;
        format!(
            "# An incline of {slope} deg along +x for `mammoth report soft-soil`.\n\
             name = \"incline {slope} deg\"\n\
             size = [{length:.1}, 4.0]\n\n\
             [terrain]\nresolution = 0.05\nfriction = 0.8\n\n\
             [[terrain.patches]]\nname = \"incline\"\nmin = [0.0, 0.0]\nmax = [{length:.1}, 4.0]\n\
             taper = 0.0\nramps = [{{ from_x = {RAMP_FROM_X}, to_x = {top:.1}, angle_deg = {slope} }}]\n",
            slope = self.slope_deg,
            top = length - 0.5,
        )
    }

    /// The scenario: the mode from (3, 2) m up the slope, the body pitched with it.
    pub fn scenario_toml(&self, distance: f64, world: &str) -> String {
        let (start, task, duration) = match self.mode.as_str() {
            "drive" => (
                String::new(),
                format!(
                    "kind = \"waypoints\"\nmax_speed_mps = 0.1\n\
                     waypoints = [{{ x = {:.2}, y = {:.2}, height_m = 0.7 }}]",
                    START[0] + distance,
                    START[1]
                ),
                // 0.1 m/s, and a window's length to tell a stall.
                distance / 0.1 + IMMOBILISED_WINDOW_S,
            ),
            "row" => (
                "thighs_deg = [55.0, 55.0, 55.0, 55.0]\n".to_string(),
                format!(
                    "kind = \"rowing\"\ndirection_deg = 0.0\ncycles = {}\nhip_rate_dps = 6.0",
                    (distance / 0.36).ceil()
                ),
                // Rowing's 0.36 m in about 42 s a cycle on level ground.
                (distance / 0.36).ceil() * 42.0 + IMMOBILISED_WINDOW_S,
            ),
            _ => (
                "hips_deg = [-45.0, 45.0, -45.0, 45.0]\nthighs_deg = [10.0, 10.0, 10.0, 10.0]\n\
                 steer_deg = [90.0, 90.0, 90.0, 90.0]\n"
                    .to_string(),
                format!(
                    "kind = \"inchworming\"\ndirection_deg = 0.0\ncycles = {}\n\
                     thigh_rate_mm_s = 11.2",
                    (distance / 0.3).ceil()
                ),
                // Inchworming's 0.3 m in about 12 s a cycle on level ground.
                (distance / 0.3).ceil() * 12.0 + IMMOBILISED_WINDOW_S,
            ),
        };
        format!(
            "name = \"{name}\"\n\
             description = \"{mode} up {slope} deg of {soil} (mammoth report soft-soil)\"\n\
             world = \"{world}\"\nsoil = {{ preset = \"{soil}\" }}\n\
             duration_s = {duration:.0}\nstop_when_done = true\n\n\
             [start]\nposition = [{x}, {y}]\npitch_deg = {pitch}\n{start}\n\
             [task]\n{task}\n",
            name = self.name(),
            mode = self.mode,
            slope = self.slope_deg,
            soil = self.soil,
            x = START[0],
            y = START[1],
            pitch = -self.slope_deg,
        )
    }
}

/// The body's progress up the slope over time.
#[derive(Default)]
struct Progress {
    samples: Vec<(f64, f64)>,
}

impl Observer for Progress {
    fn cycle(&mut self, view: &CycleView) {
        self.samples.push((view.time, view.state.pose.position.x));
    }
}

impl Progress {
    /// Whether some window of [`IMMOBILISED_WINDOW_S`] gained less than
    /// [`IMMOBILISED_GAIN_M`] up the slope.
    fn immobilised(&self) -> bool {
        let end = self.samples.last().map_or(0.0, |s| s.0);
        self.samples.iter().enumerate().any(|(i, &(t, x))| {
            t + IMMOBILISED_WINDOW_S <= end
                && self.samples[i..]
                    .iter()
                    .take_while(|s| s.0 <= t + IMMOBILISED_WINDOW_S)
                    .map(|s| s.1)
                    .fold(f64::NEG_INFINITY, f64::max)
                    - x
                    < IMMOBILISED_GAIN_M
        })
    }
}

/// One case's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    /// The mode.
    pub mode: String,
    /// The soil.
    pub soil: String,
    /// The slope (deg).
    pub slope_deg: f64,
    /// Progress up the slope over the run (m/min).
    pub progress_m_per_min: f64,
    /// How far up the slope it got (m).
    pub gain_m: f64,
    /// Mean slip ratio of the wheels in the soil.
    pub slip_mean: f64,
    /// Mean sinkage of the wheels (m).
    pub sinkage_mean_m: f64,
    /// Electrical energy per metre gained (kJ/m), where it gained 1 cm or more.
    pub energy_kj_per_m: Option<f64>,
    /// Whether a 60 s window gained less than 5 cm.
    pub immobilised: bool,
    /// The run's metrics.
    pub result: RunResult,
}

/// Run the cases of `args` and write the report; the outcomes in the cases' order.
pub fn run_cases(args: &SoftSoilArgs) -> Result<Vec<Outcome>> {
    let worlds = args.out.join("worlds");
    let scenarios = args.out.join("scenarios");
    for dir in [&worlds, &scenarios] {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut cases = Vec::new();
    for mode in &args.modes.0 {
        for soil in &args.soils.0 {
            for &slope_deg in &args.slopes.0 {
                cases.push(Case {
                    mode: mode.clone(),
                    soil: soil.name.clone(),
                    slope_deg,
                });
            }
        }
    }
    let mut work = Vec::new();
    for case in cases {
        let world_name = format!("incline_{:02.0}deg.toml", case.slope_deg);
        super::output::write_file(&worlds.join(&world_name), &case.world_toml(args.distance))?;
        let text = case.scenario_toml(args.distance, &format!("../worlds/{world_name}"));
        let path = scenarios.join(format!("{}.toml", case.name()));
        super::output::write_file(&path, &text)?;
        let scenario = Scenario::from_toml(&text, &path)?;
        work.push((case, scenario));
    }
    let outcomes = super::parallel::in_parallel(
        work,
        super::parallel::jobs_or_cores(args.jobs),
        |(case, scenario)| {
            let mut progress = Progress::default();
            let result = run(&scenario, &RunOptions::default(), &mut [&mut progress])
                .with_context(|| scenario.source.display().to_string())?;
            let start = progress.samples.first().map_or(START[0], |s| s.1);
            let end = progress.samples.last().map_or(start, |s| s.1);
            let gain = end - start;
            let minutes = progress.samples.last().map_or(0.0, |s| s.0) / 60.0;
            let soil = result.metrics.soil.clone().unwrap_or_default();
            let energy = result.metrics.energy_j_total;
            Ok(Outcome {
                mode: case.mode,
                soil: case.soil,
                slope_deg: case.slope_deg,
                progress_m_per_min: if minutes > 0.0 { gain / minutes } else { 0.0 },
                gain_m: gain,
                slip_mean: soil.wheel_slip_mean,
                sinkage_mean_m: soil.sinkage_mean_m,
                energy_kj_per_m: (gain >= 0.01).then(|| energy / 1e3 / gain),
                immobilised: progress.immobilised() || gain < IMMOBILISED_GAIN_M,
                result,
            })
        },
    );
    outcomes.into_iter().collect()
}

/// The report as Markdown.
pub fn table(outcomes: &[Outcome], distance: f64) -> String {
    let mut out = format!(
        "# Which mode climbs soft sand (sec. 5.2.4), as the twin predicts it\n\n\
         Each case aims {distance} m up an incline from rest; immobilised: a 60 s window gained \
         less than 5 cm up the slope.\n\n\
         | mode | soil | slope deg | progress m/min | gain m | mean slip | mean sinkage mm | energy kJ/m | immobilised |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---|\n"
    );
    for o in outcomes {
        out += &format!(
            "| {} | {} | {:.0} | {:.3} | {:.2} | {:.3} | {:.1} | {} | {} |\n",
            o.mode,
            o.soil,
            o.slope_deg,
            o.progress_m_per_min,
            o.gain_m,
            o.slip_mean,
            o.sinkage_mean_m * 1e3,
            o.energy_kj_per_m
                .map_or_else(|| "-".to_string(), |e| format!("{e:.1}")),
            if o.immobilised { "yes" } else { "no" }
        );
    }
    out
}

/// Run `mammoth report soft-soil`.
pub fn run_report(args: &SoftSoilArgs) -> Result<ExitCode> {
    let outcomes = run_cases(args)?;
    let md = table(&outcomes, args.distance);
    super::output::write_file(&args.out.join("soft_soil.md"), &md)?;
    super::output::write_file(
        &args.out.join("soft_soil.json"),
        &(serde_json::to_string_pretty(&outcomes)? + "\n"),
    )?;
    mobility_map(&args.out.join("mobility_map.png"), &outcomes, args)?;
    print!("{md}");
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Slope against mode, one panel per soil, each cell coloured by progress (red at none or
/// backwards, green at the fastest, on a logarithmic scale so that the slow modes' differences
/// show), crossed where immobilised.
fn mobility_map(path: &Path, outcomes: &[Outcome], args: &SoftSoilArgs) -> Result<()> {
    register_font();
    let soils: Vec<&str> = args.soils.0.iter().map(|p| p.name.as_str()).collect();
    let modes = &args.modes.0;
    let slopes = &args.slopes.0;
    let root = BitMapBackend::new(path, (420 * soils.len() as u32 + 40, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let best = outcomes
        .iter()
        .map(|o| o.progress_m_per_min)
        .fold(0.01, f64::max);
    let scale = |p: f64| ((1.0 + p.max(0.0) / 0.1).ln() / (1.0 + best / 0.1).ln()).clamp(0.0, 1.0);
    let panels = root.split_evenly((1, soils.len()));
    for (panel, soil) in panels.iter().zip(soils) {
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{soil}: progress up the slope (m/min)"),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            // A segmented a..b has a segment for each of a..=b.
            .build_cartesian_2d(
                (0..modes.len() - 1).into_segmented(),
                (0..slopes.len() - 1).into_segmented(),
            )
            .map_err(plot_error(path))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&|x| match x {
                SegmentValue::CenterOf(i) => modes.get(*i).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .y_label_formatter(&|y| match y {
                SegmentValue::CenterOf(k) => slopes
                    .get(*k)
                    .map_or_else(String::new, |s| format!("{s:.0} deg")),
                _ => String::new(),
            })
            .x_desc("mode")
            .y_desc("slope")
            .draw()
            .map_err(plot_error(path))?;
        for (i, mode) in modes.iter().enumerate() {
            for (k, slope) in slopes.iter().enumerate() {
                let Some(o) = outcomes
                    .iter()
                    .find(|o| &o.mode == mode && o.soil == soil && o.slope_deg == *slope)
                else {
                    continue;
                };
                let t = scale(o.progress_m_per_min);
                let colour = RGBColor(
                    (225.0 * (1.0 - t) + 40.0 * t) as u8,
                    (70.0 * (1.0 - t) + 175.0 * t) as u8,
                    (60.0 * (1.0 - t) + 70.0 * t) as u8,
                );
                let corner = |a: usize, b: usize| (SegmentValue::Exact(a), SegmentValue::Exact(b));
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [corner(i, k), corner(i + 1, k + 1)],
                        colour.filled(),
                    )))
                    .map_err(plot_error(path))?;
                if o.immobilised {
                    for (a, b) in [
                        (corner(i, k), corner(i + 1, k + 1)),
                        (corner(i, k + 1), corner(i + 1, k)),
                    ] {
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![a, b],
                                RGBColor(90, 20, 20).stroke_width(1),
                            )))
                            .map_err(plot_error(path))?;
                    }
                }
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{:.2}", o.progress_m_per_min),
                        (SegmentValue::CenterOf(i), SegmentValue::CenterOf(k)),
                        ("sans-serif", 18).into_font().color(&WHITE).pos(
                            plotters::style::text_anchor::Pos::new(
                                plotters::style::text_anchor::HPos::Center,
                                plotters::style::text_anchor::VPos::Center,
                            ),
                        ),
                    )))
                    .map_err(plot_error(path))?;
            }
        }
    }
    root.present().map_err(plot_error(path))?;
    Ok(())
}
