//! `mammoth rig wheel`: the single-wheel test rig ([`mammoth::twin::terramechanics::wheel_rig`])
//! over a list of slips on one or more soils: a table, JSON rows and a plot of drawbar pull over
//! load and sinkage against slip, one curve per soil.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use mammoth::twin::terramechanics::wheel_rig::{RigResult, RigTest, run_rig};
use mammoth::twin::terramechanics::{Tyre, wheel_soil::TYRE_STIFFNESS};
use mammoth_world::{SOIL_PRESETS, Soil, SoilParameters};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::list_arg::{each_within, within};
use crate::report::planner_plots::{
    colour, draw_legend, legend_and_present, plot_error, register_font, top_with_legend_room,
};

/// Arguments of `mammoth rig`.
#[derive(Debug, clap::Args)]
pub struct RigArgs {
    /// Which rig.
    #[command(subcommand)]
    pub what: RigWhat,
}

/// The rigs.
#[derive(Debug, clap::Subcommand)]
pub enum RigWhat {
    /// A wheel on a carriage over a soil bin: drawbar pull, driving torque and sinkage against
    /// slip at a constant load and speed.
    Wheel(WheelRigArgs),
}

/// Arguments of `mammoth rig wheel`.
#[derive(Debug, clap::Args)]
pub struct WheelRigArgs {
    /// Soil presets, comma-separated (mars_lab, dry_sand, lunar_regolith_simulant, sandy_loam).
    #[arg(long, value_parser = deformable_soils, default_value = "dry_sand")]
    pub soil: SoilList,
    /// Vertical load on the wheel (N): 184 N is a quarter of the rover's weight.
    #[arg(long = "load-n", value_parser = load, default_value_t = 184.0)]
    pub load: f64,
    /// Slip ratios, comma-separated, each in [0, 0.95].
    #[arg(long, value_parser = slips, default_value = "0,0.05,0.1,0.2,0.4,0.6,0.8")]
    pub slip: SlipList,
    /// Carriage speed (m/s).
    #[arg(long = "speed-mps", value_parser = speed, default_value_t = 0.1)]
    pub speed: f64,
    /// Wheel radius (m).
    #[arg(long = "radius-m", value_parser = radius, default_value_t = 0.1)]
    pub radius: f64,
    /// Wheel width (m).
    #[arg(long = "width-m", value_parser = width, default_value_t = 0.08)]
    pub width: f64,
    /// Write the rows as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Draw drawbar pull / load and sinkage against slip to this PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// Soils by name, in the order given.
#[derive(Clone, Debug)]
pub struct SoilList(pub Vec<SoilParameters>);

/// Slip ratios.
#[derive(Clone, Debug)]
pub struct SlipList(pub Vec<f64>);

/// Comma-separated deformable soil presets (the rig's and the soft-soil report's flag).
pub fn deformable_soils(text: &str) -> Result<SoilList, String> {
    let mut out = Vec::new();
    for name in text.split(',').map(str::trim) {
        match Soil::preset(name) {
            Some(Soil::Deformable(p)) => out.push(p),
            Some(Soil::Rigid) => {
                return Err("`rigid` has no Bekker parameters: give deformable soils".into());
            }
            None => {
                return Err(format!(
                    "unknown soil \"{name}\" (one of {})",
                    SOIL_PRESETS.join(", ")
                ));
            }
        }
    }
    Ok(SoilList(out))
}

fn slips(text: &str) -> Result<SlipList, String> {
    each_within(text, 0.0, 0.95, "").map(SlipList)
}

fn load(text: &str) -> Result<f64, String> {
    within(text, 1.0, 10_000.0, " N")
}

fn speed(text: &str) -> Result<f64, String> {
    within(text, 0.01, 2.0, " m/s")
}

fn radius(text: &str) -> Result<f64, String> {
    within(text, 0.02, 1.0, " m")
}

fn width(text: &str) -> Result<f64, String> {
    within(text, 0.01, 1.0, " m")
}

/// One soil's rows.
#[derive(Debug, serde::Serialize)]
struct SoilRows<'a> {
    soil: &'a str,
    rows: Vec<RigResult>,
}

/// Run `mammoth rig`.
pub fn run(args: &RigArgs) -> Result<ExitCode> {
    let RigWhat::Wheel(a) = &args.what;
    let tyre = Tyre {
        radius: a.radius,
        width: a.width,
        stiffness: TYRE_STIFFNESS,
    };
    let mut all = Vec::new();
    println!(
        "wheel r {} m, b {} m, load {} N, carriage {} m/s",
        a.radius, a.width, a.load, a.speed
    );
    for soil in &a.soil.0 {
        println!("{}", soil.name);
        println!("  slip   drawbar pull N   DP/W    torque N m   sinkage mm");
        let rows: Vec<RigResult> = a
            .slip
            .0
            .iter()
            .map(|&slip| {
                let test = RigTest {
                    load: a.load,
                    slip,
                    speed: a.speed,
                };
                run_rig(soil, &tyre, &test)
            })
            .collect();
        for r in &rows {
            println!(
                "  {:4.2}   {:14.1}   {:5.3}   {:11.2}   {:10.1}",
                r.slip,
                r.drawbar_pull_n,
                r.drawbar_pull_n / r.load_n,
                r.torque_nm,
                r.sinkage_m * 1e3
            );
        }
        all.push(SoilRows {
            soil: &soil.name,
            rows,
        });
    }
    if let Some(path) = &a.json {
        let rows: Vec<_> = all
            .iter()
            .flat_map(|s| {
                s.rows.iter().map(move |r| {
                    serde_json::json!({
                        "soil": s.soil,
                        "slip": r.slip,
                        "drawbar_pull_n": r.drawbar_pull_n,
                        "torque_nm": r.torque_nm,
                        "sinkage_m": r.sinkage_m,
                        "load_n": r.load_n,
                    })
                })
            })
            .collect();
        super::write_file(path, &(serde_json::to_string_pretty(&rows)? + "\n"))?;
    }
    if let Some(path) = &a.plot {
        plot(path, &all)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Drawbar pull / load (left) and sinkage (right) against slip.
fn plot(path: &Path, soils: &[SoilRows]) -> Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (1200, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let (left, right) = root.split_horizontally(600);
    let rows = || soils.iter().flat_map(|s| s.rows.iter());
    let ratio = |r: &RigResult| r.drawbar_pull_n / r.load_n;
    let lo = rows().map(ratio).fold(0.0, f64::min) - 0.05;
    let hi = rows().map(ratio).fold(0.0, f64::max) + 0.05;
    let depth = rows().map(|r| r.sinkage_m * 1e3).fold(1.0, f64::max) * 1.1;
    // Room above the curves for each panel's legend of the soils.
    let hi = top_with_legend_room(lo, hi, soils.len(), 390.0);
    let depth = top_with_legend_room(0.0, depth, soils.len(), 390.0);
    let mut pull = ChartBuilder::on(&left)
        .caption("Drawbar pull / load against slip", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(plot_error(path))?;
    pull.configure_mesh()
        .x_desc("slip s")
        .y_desc("DP / W")
        .draw()
        .map_err(plot_error(path))?;
    let mut sink = ChartBuilder::on(&right)
        .caption("Sinkage against slip", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, 0.0..depth)
        .map_err(plot_error(path))?;
    sink.configure_mesh()
        .x_desc("slip s")
        .y_desc("sinkage [mm]")
        .draw()
        .map_err(plot_error(path))?;
    for (i, s) in soils.iter().enumerate() {
        let c = colour(i);
        let pulls = s.rows.iter().map(|r| (r.slip, ratio(r))).collect();
        curve(&mut pull, pulls, c, s.soil, path)?;
        let sinkages = s.rows.iter().map(|r| (r.slip, r.sinkage_m * 1e3)).collect();
        curve(&mut sink, sinkages, c, s.soil, path)?;
    }
    draw_legend(&mut pull, SeriesLabelPosition::UpperRight, path)?;
    legend_and_present(&mut sink, &root, SeriesLabelPosition::UpperRight, path)
}

/// One soil's curve on a chart: the line, labelled, and a dot at each slip.
fn curve<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: Vec<(f64, f64)>,
    c: RGBColor,
    label: &str,
    path: &Path,
) -> Result<()> {
    chart
        .draw_series(LineSeries::new(points.clone(), c.stroke_width(2)))
        .map_err(plot_error(path))?
        .label(label)
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 3, c.filled())))
        .map_err(plot_error(path))?;
    Ok(())
}
