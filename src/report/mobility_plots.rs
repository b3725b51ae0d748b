//! The plots of `mammoth report mobility-modes`, in the style of the thesis's: Fig. 5.5 (body
//! translation along the direction of travel against time, per rowing trial, twin and kinematic
//! model), Fig. 5.7 (hip positions, rates and currents over one rowing cycle) and Fig. 5.9
//! (thigh positions over two inchworming cycles).

use std::path::Path;

use anyhow::Result;
use mammoth_kinematics::LEG_COUNT;
use plotters::prelude::*;

use super::mobility_modes::{ModeRun, Sample};
use super::planner_plots::{
    colour, draw_legend, legend_and_present, plot_error, top_with_legend_room,
};

/// One per-leg quantity of a sample.
type PerLeg = fn(&Sample) -> [f64; LEG_COUNT];

/// Every plot into `dir`.
pub fn draw_all(dir: &Path, runs: &[ModeRun]) -> Result<()> {
    super::planner_plots::register_font();
    translation(&dir.join("fig5_5_rowing_translation.png"), runs)?;
    if let Some(r) = runs
        .iter()
        .find(|r| r.trial.name == "rowing_trial1" && !r.kinematic)
    {
        rowing_cycle(&dir.join("fig5_7_rowing_cycle.png"), r)?;
    }
    for (name, file) in [
        ("inchworming_trial2", "fig5_9_inchworming_thighs.png"),
        ("inchworming_trial1", "fig5_9_inchworming_trial1_thighs.png"),
    ] {
        let twin = runs.iter().find(|r| r.trial.name == name && !r.kinematic);
        let kin = runs.iter().find(|r| r.trial.name == name && r.kinematic);
        if let (Some(t), Some(k)) = (twin, kin) {
            inchworm_thighs(&dir.join(file), name, t, k)?;
        }
    }
    Ok(())
}

/// The samples of completed cycles `from..from + n` (from the start of cycle `from`).
fn cycles(series: &[Sample], from: u32, n: u32) -> Vec<Sample> {
    series
        .iter()
        .filter(|s| s.cycles >= from && s.cycles < from + n)
        .copied()
        .collect()
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo.is_finite() && hi > lo {
        (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    } else {
        (0.0, 1.0)
    }
}

/// Fig. 5.5.
fn translation(path: &Path, runs: &[ModeRun]) -> Result<()> {
    let rows: Vec<&ModeRun> = runs
        .iter()
        .filter(|r| r.trial.name.starts_with("rowing"))
        .collect();
    let t_max = rows
        .iter()
        .flat_map(|r| r.series.last())
        .map(|s| s.t)
        .fold(1.0, f64::max);
    let (y0, y1) = range(rows.iter().flat_map(|r| r.series.iter().map(|s| s.along)));
    let y1 = top_with_legend_room(y0, y1, 2 * rows.len(), 490.0);
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Rowing: body translation along the direction of travel (Fig. 5.5)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_max, y0..y1)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("x_B along psi [m]")
        .draw()
        .map_err(plot_error(path))?;
    for (i, r) in rows.iter().enumerate() {
        let c = colour(i / 2);
        let label = format!(
            "{} ({})",
            r.trial.name,
            if r.kinematic { "kinematic" } else { "twin" }
        );
        let points = r.series.iter().map(|s| (s.t, s.along));
        if r.kinematic {
            chart
                .draw_series(DashedLineSeries::new(points, 6, 4, c.stroke_width(2)))
                .map_err(plot_error(path))?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        } else {
            chart
                .draw_series(LineSeries::new(points, c.stroke_width(2)))
                .map_err(plot_error(path))?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperLeft, path)
}

/// Fig. 5.7: the second cycle of rowing trial 1 (body motion then hip motion).
fn rowing_cycle(path: &Path, r: &ModeRun) -> Result<()> {
    let cycle = cycles(&r.series, 1, 1);
    let Some(t0) = cycle.first().map(|s| s.t) else {
        return Ok(());
    };
    let t1 = cycle.last().map_or(t0 + 1.0, |s| s.t);
    let root = BitMapBackend::new(path, (1000, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let panels = root.split_evenly((3, 1));
    let series: [(&str, PerLeg); 3] = [
        ("q_H [deg]", |s| s.hips),
        ("q_H rate [deg/s]", |s| s.hip_rates),
        ("hip current [A]", |s| s.hip_currents),
    ];
    for (k, (panel, (label, value))) in panels.iter().zip(series).enumerate() {
        let (y0, y1) = range(cycle.iter().flat_map(value));
        // The legs' legend once, in the top panel, above its data.
        let y1 = if k == 0 {
            top_with_legend_room(y0, y1, LEG_COUNT, 220.0)
        } else {
            y1
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                if k == 0 {
                    "Rowing trial 1, one cycle in the twin (Fig. 5.7): body motion, then hip motion"
                } else {
                    ""
                },
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..(t1 - t0), y0..y1)
            .map_err(plot_error(path))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(label)
            .draw()
            .map_err(plot_error(path))?;
        for leg in 0..LEG_COUNT {
            let c = colour(leg);
            chart
                .draw_series(LineSeries::new(
                    cycle.iter().map(|s| (s.t - t0, value(s)[leg])),
                    c.stroke_width(2),
                ))
                .map_err(plot_error(path))?
                .label(format!("leg {}", leg + 1))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        if k == 0 {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight, path)?;
        }
    }
    root.present().map_err(plot_error(path))?;
    Ok(())
}

/// Fig. 5.9: thigh angles over the second and third inchworming cycles, twin solid, kinematic
/// model dashed, each from its own cycle start.
fn inchworm_thighs(path: &Path, name: &str, twin: &ModeRun, kin: &ModeRun) -> Result<()> {
    let t = cycles(&twin.series, 1, 2);
    let k = cycles(&kin.series, 1, 2);
    let (Some(t0), Some(k0)) = (t.first().map(|s| s.t), k.first().map(|s| s.t)) else {
        return Ok(());
    };
    let span = t
        .last()
        .map_or(1.0, |s| s.t - t0)
        .max(k.last().map_or(1.0, |s| s.t - k0));
    let root = BitMapBackend::new(path, (1000, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{name}: thighs over two cycles (Fig. 5.9; kinematic dashed)"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(
            0.0..span,
            0.0..top_with_legend_room(0.0, 60.0, LEG_COUNT, 410.0),
        )
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("q_U [deg]")
        .draw()
        .map_err(plot_error(path))?;
    for leg in 0..LEG_COUNT {
        let c = colour(leg);
        chart
            .draw_series(LineSeries::new(
                t.iter().map(|s| (s.t - t0, s.thighs[leg])),
                c.stroke_width(2),
            ))
            .map_err(plot_error(path))?
            .label(format!("leg {}", leg + 1))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                k.iter().map(|s| (s.t - k0, s.thighs[leg])),
                6,
                4,
                c.stroke_width(1),
            ))
            .map_err(plot_error(path))?;
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight, path)
}
