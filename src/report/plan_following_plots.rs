//! The plots of `mammoth report plan-following`, in the style of the thesis's: Fig. 7.4 (NRMSE
//! and RMSE of the accumulated work per sub-space per trial), Fig. 7.5 (work per sub-space,
//! plan beside twin, stacked), Fig. 7.6 (electrical energy per actuator group) and Fig. 7.7
//! (x-y path of plan and twin among the obstacles; hip angles and accumulated work against tau)
//! for each trial.

use std::path::Path;

use anyhow::Result;
use mammoth_planner::SubspaceCost;
use plotters::prelude::*;

use super::plan_following::TrialRun;
use super::planner_plots::{colour, legend_and_present, plot_error, top_with_legend_room};

/// Every plot into `dir`.
pub fn draw_all(dir: &Path, runs: &[TrialRun]) -> Result<()> {
    super::planner_plots::register_font();
    grouped(
        &dir.join("fig7_4a_nrmse.png"),
        "NRMSE of accumulated work per sub-space (eq. 7.1)",
        "NRMSE [-]",
        runs,
        |r, i| {
            r.plan()
                .nrmse_by_subspace
                .get(SubspaceCost::NAMES[i])
                .copied()
                .flatten()
                .unwrap_or(0.0)
        },
    )?;
    grouped(
        &dir.join("fig7_4b_rmse.png"),
        "RMSE of accumulated work per sub-space (eq. 7.1)",
        "RMSE [J]",
        runs,
        |r, i| {
            r.plan()
                .rmse_by_subspace_j
                .get(SubspaceCost::NAMES[i])
                .copied()
                .unwrap_or(0.0)
        },
    )?;
    work_bars(&dir.join("fig7_5_work.png"), runs)?;
    energy_bars(&dir.join("fig7_6_energy.png"), runs)?;
    for r in runs {
        path_and_hips(&dir.join(format!("fig7_7_trial{}.png", r.trial)), r)?;
    }
    Ok(())
}

/// Label category k (of `labels`) under its centre at x = k + 0.5: every one, where the mesh's
/// own labels fall only where its ticks do.
fn label_categories(
    chart: &ChartContext<
        '_,
        BitMapBackend<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    labels: &[String],
    path: &Path,
) -> Result<()> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let style = ("sans-serif", 14)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (k, label) in labels.iter().enumerate() {
        let (x, y) = chart.backend_coord(&(k as f64 + 0.5, 0.0));
        root.draw_text(label, &style, (x, y + 6))
            .map_err(plot_error(path))?;
    }
    Ok(())
}

/// Fig. 7.4: a bar per trial in each sub-space.
fn grouped(
    path: &Path,
    title: &str,
    y_desc: &str,
    runs: &[TrialRun],
    value: impl Fn(&TrialRun, usize) -> f64,
) -> Result<()> {
    let n = runs.len().max(1);
    let y_max = (0..11)
        .flat_map(|i| runs.iter().map(move |r| (r, i)))
        .map(|(r, i)| value(r, i))
        .fold(1e-6, f64::max);
    let y_max = top_with_legend_room(0.0, y_max, runs.len(), 420.0);
    let root = BitMapBackend::new(path, (1100, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..11.0, 0.0..y_max)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_desc)
        .draw()
        .map_err(plot_error(path))?;
    let names: Vec<String> = SubspaceCost::NAMES.iter().map(|s| s.to_string()).collect();
    label_categories(&chart, &root, &names, path)?;
    let width = 0.8 / n as f64;
    for (k, r) in runs.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series((0..11).map(|i| {
                let x0 = i as f64 + 0.1 + k as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width, value(r, i))], c.filled())
            }))
            .map_err(plot_error(path))?
            .label(format!("trial {}", r.trial))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], c.filled()));
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight, path)
}

/// Stacked bars: `bars` of (label, parts), the parts named by `names`.
fn stacked(
    path: &Path,
    title: &str,
    y_desc: &str,
    names: &[&str],
    bars: &[(String, Vec<f64>)],
) -> Result<()> {
    // The legend sits in the top right above the tallest bar.
    let y_max = bars
        .iter()
        .map(|(_, v)| v.iter().sum::<f64>())
        .fold(1e-6, f64::max);
    let y_max = top_with_legend_room(0.0, y_max, names.len(), 420.0);
    let n = bars.len().max(1) as f64;
    let root = BitMapBackend::new(path, (1100, 550)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..n, 0.0..y_max)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_desc)
        .draw()
        .map_err(plot_error(path))?;
    let labels: Vec<String> = bars.iter().map(|b| b.0.clone()).collect();
    label_categories(&chart, &root, &labels, path)?;
    for (part, name) in names.iter().enumerate() {
        let c = colour(part);
        chart
            .draw_series(bars.iter().enumerate().map(|(k, (_, v))| {
                let below: f64 = v[..part].iter().sum();
                let x0 = k as f64 + 0.15;
                Rectangle::new([(x0, below), (x0 + 0.7, below + v[part])], c.filled())
            }))
            .map_err(plot_error(path))?
            .label(*name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], c.filled()));
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight, path)
}

/// Fig. 7.5: work per sub-space, plan (P) beside twin (T).
fn work_bars(path: &Path, runs: &[TrialRun]) -> Result<()> {
    let mut bars = Vec::new();
    for r in runs {
        let p = r.plan();
        let of = |m: &std::collections::BTreeMap<String, f64>| {
            SubspaceCost::NAMES
                .iter()
                .map(|n| m.get(*n).copied().unwrap_or(0.0))
                .collect::<Vec<f64>>()
        };
        bars.push((format!("P{}", r.trial), of(&p.plan_cost_by_subspace_kj)));
        bars.push((
            format!("T{}", r.trial),
            of(&p.mechanical_work_kj_by_subspace),
        ));
    }
    stacked(
        path,
        "Mechanical work by sub-space (eq. 6.2): P plan, T twin",
        "work [kJ]",
        &SubspaceCost::NAMES,
        &bars,
    )
}

/// Fig. 7.6: electrical energy per actuator group.
fn energy_bars(path: &Path, runs: &[TrialRun]) -> Result<()> {
    let bars: Vec<(String, Vec<f64>)> = runs
        .iter()
        .map(|r| {
            let g = r.plan().electrical_energy_kj_by_group;
            (
                format!("{}", r.trial),
                vec![g.hips, g.thighs, g.ankles, g.wheels],
            )
        })
        .collect();
    stacked(
        path,
        "Electrical energy per actuator group over the traverse (eq. 7.2)",
        "energy [kJ]",
        &["hips", "thighs", "ankles", "wheels"],
        &bars,
    )
}

/// `--attempts`: each trial's share of attempts by outcome, the twin's overall, and the
/// rover's over the attempts sec. 7.2 classifies.
pub fn attempts(path: &Path, runs: &[TrialRun]) -> Result<()> {
    use super::plan_following::ROVER_ATTEMPTS as ROVER;
    super::planner_plots::register_font();
    let names = ROVER.map(|(o, _)| o.name());
    let share = |mine: &[&TrialRun]| -> Vec<f64> {
        super::plan_following::outcome_counts(mine.iter().map(|r| r.plan().outcome))
            .iter()
            .map(|&k| k as f64 / mine.len().max(1) as f64)
            .collect()
    };
    let mut trials: Vec<u32> = runs.iter().map(|r| r.trial).collect();
    trials.dedup();
    let mut bars: Vec<(String, Vec<f64>)> = trials
        .iter()
        .map(|t| {
            let mine: Vec<&TrialRun> = runs.iter().filter(|r| r.trial == *t).collect();
            (t.to_string(), share(&mine))
        })
        .collect();
    bars.push(("twin".into(), share(&runs.iter().collect::<Vec<_>>())));
    let total: u32 = ROVER.iter().map(|r| r.1).sum();
    bars.push((
        "rover".into(),
        ROVER
            .iter()
            .map(|r| f64::from(r.1) / f64::from(total))
            .collect(),
    ));
    stacked(
        path,
        "Outcomes over the attempts, by trial (sec. 7.2)",
        "share of attempts",
        &names,
        &bars,
    )
}

/// An obstacle's footprint on the ground, grown by `margin` (m), as a closed polygon: a box's
/// turned rectangle, a cylinder's circle, a sphere's circle where it meets the ground.
fn footprint(o: &mammoth_world::Obstacle, margin: f64) -> Vec<(f64, f64)> {
    use mammoth_world::ObstacleShape;
    let [cx, cy, cz] = o.center;
    let circle = |r: f64| -> Vec<(f64, f64)> {
        (0..=36)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 36.0;
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .collect()
    };
    match o.shape {
        ObstacleShape::Box { size, yaw } => {
            let (hx, hy) = (0.5 * size[0] + margin, 0.5 * size[1] + margin);
            let (s, c) = yaw.sin_cos();
            [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]
                .iter()
                .map(|&(x, y)| (cx + c * x - s * y, cy + s * x + c * y))
                .collect()
        }
        ObstacleShape::Cylinder { radius, .. } => circle(radius + margin),
        ObstacleShape::Sphere { radius } => {
            let r = (radius + margin).powi(2) - cz.min(radius + margin).powi(2);
            circle(r.max(0.0).sqrt())
        }
    }
}

/// Fig. 7.7: the x-y path of plan and twin among the obstacles (true and as the planner's map
/// inflates them), the hips against tau, and (Fig. 7.7c) the accumulated work against tau.
fn path_and_hips(path: &Path, r: &TrialRun) -> Result<()> {
    let p = r.plan();
    let root = BitMapBackend::new(path, (1800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let (left, rest) = root.split_horizontally(600);
    let (right, work_area) = rest.split_horizontally(600);
    let all: Vec<&[f64; 6]> = p
        .path_against_tau
        .iter()
        .chain(&p.plan_path_against_tau)
        .collect();
    let range = |i: usize| {
        let lo = all.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min);
        let hi = all.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi > lo {
            (lo - 0.1 * (hi - lo) - 0.5, hi + 0.1 * (hi - lo) + 0.5)
        } else {
            (0.0, 1.0)
        }
    };
    let (x0, x1) = range(0);
    let (y0, y1) = range(1);
    let mut chart = ChartBuilder::on(&left)
        .caption(
            format!("trial {}: body path (plan dashed, twin solid)", r.trial),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(plot_error(path))?;
    // The obstacles: true footprints filled, the planner's inflated ones outlined.
    let grey = RGBColor(150, 150, 150);
    for o in &r.obstacles {
        chart
            .draw_series(std::iter::once(Polygon::new(
                footprint(o, 0.0),
                grey.mix(0.5).filled(),
            )))
            .map_err(plot_error(path))?;
        chart
            .draw_series(DashedLineSeries::new(
                footprint(o, r.margin),
                3,
                3,
                grey.stroke_width(1),
            ))
            .map_err(plot_error(path))?;
    }
    let green = RGBColor(44, 160, 44);
    let red = RGBColor(214, 39, 40);
    chart
        .draw_series(DashedLineSeries::new(
            p.plan_path_against_tau.iter().map(|v| (v[0], v[1])),
            6,
            4,
            green.stroke_width(2),
        ))
        .map_err(plot_error(path))?;
    chart
        .draw_series(LineSeries::new(
            p.path_against_tau.iter().map(|v| (v[0], v[1])),
            red.stroke_width(2),
        ))
        .map_err(plot_error(path))?;
    work_against_tau(&work_area, p, path)?;
    let mut hips = ChartBuilder::on(&right)
        .caption(
            "hips against tau (plan dashed, twin solid)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, -140.0..230.0)
        .map_err(plot_error(path))?;
    hips.configure_mesh()
        .x_desc("tau [-]")
        .y_desc("q_H [deg]")
        .draw()
        .map_err(plot_error(path))?;
    let tau = |k: usize, n: usize| k as f64 / (n.max(2) - 1) as f64;
    for leg in 0..4 {
        let c = colour(leg);
        let n = p.plan_path_against_tau.len();
        hips.draw_series(DashedLineSeries::new(
            p.plan_path_against_tau
                .iter()
                .enumerate()
                .map(|(k, v)| (tau(k, n), v[2 + leg])),
            6,
            4,
            c.stroke_width(2),
        ))
        .map_err(plot_error(path))?;
        let n = p.path_against_tau.len();
        hips.draw_series(LineSeries::new(
            p.path_against_tau
                .iter()
                .enumerate()
                .map(|(k, v)| (tau(k, n), v[2 + leg])),
            c.stroke_width(2),
        ))
        .map_err(plot_error(path))?
        .label(format!("q_H{}", leg + 1))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    // Above the hips' range (+-135 deg), where no line runs.
    legend_and_present(&mut hips, &root, SeriesLabelPosition::UpperRight, path)
}

/// Fig. 7.7c: the work accumulated along the traverse (eq. 6.2, all sub-spaces) against tau,
/// plan dashed and twin solid.
fn work_against_tau(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    p: &mammoth::plan_following::PlanFollowingMetrics,
    path: &Path,
) -> Result<()> {
    let total = |v: &[[f64; 11]]| -> Vec<f64> { v.iter().map(|w| w.iter().sum()).collect() };
    let (plan, twin) = (total(&p.plan_work_against_tau), total(&p.work_against_tau));
    let top = plan.iter().chain(&twin).copied().fold(1e-6, f64::max) * 1.15;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "work against tau (plan dashed, twin solid)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, 0.0..top)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("tau [-]")
        .y_desc("work [kJ]")
        .draw()
        .map_err(plot_error(path))?;
    let tau = |k: usize, n: usize| k as f64 / (n.max(2) - 1) as f64;
    let green = RGBColor(44, 160, 44);
    let red = RGBColor(214, 39, 40);
    chart
        .draw_series(DashedLineSeries::new(
            plan.iter()
                .enumerate()
                .map(|(k, &w)| (tau(k, plan.len()), w)),
            6,
            4,
            green.stroke_width(2),
        ))
        .map_err(plot_error(path))?;
    chart
        .draw_series(LineSeries::new(
            twin.iter()
                .enumerate()
                .map(|(k, &w)| (tau(k, twin.len()), w)),
            red.stroke_width(2),
        ))
        .map_err(plot_error(path))?;
    Ok(())
}
