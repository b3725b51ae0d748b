//! PNG plots of a planner benchmark in the style of Fig. 6.6: successful path cost against
//! computation time, and success rate against computation time.

use std::path::Path;

use anyhow::{Result, anyhow};
use mammoth_planner::PlannerKind;
use plotters::prelude::*;

use super::planner_bench::{Batch, PlannerRuns};

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in, so this cannot fail for want of a file.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A colour per index (tab10 and its lighter half): per leg, per trial.
pub fn colour(i: usize) -> RGBColor {
    const C: [(u8, u8, u8); 12] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
        (174, 199, 232),
        (255, 187, 120),
    ];
    let (r, g, b) = C[i % C.len()];
    RGBColor(r, g, b)
}

/// Each planner's colour in the plots.
fn planner_colour(kind: PlannerKind) -> RGBColor {
    match kind {
        PlannerKind::Hbfmt => RGBColor(214, 39, 40),
        PlannerKind::Bfmt => RGBColor(31, 119, 180),
        PlannerKind::Fmt => RGBColor(44, 160, 44),
        PlannerKind::BitStar => RGBColor(148, 103, 189),
        PlannerKind::RrtStar => RGBColor(255, 127, 14),
        PlannerKind::InformedRrtStar => RGBColor(140, 86, 75),
    }
}

pub fn plot_error<E: std::fmt::Display>(path: &Path) -> impl FnOnce(E) -> anyhow::Error + '_ {
    move |e| anyhow!("cannot draw {}: {e}", path.display())
}

/// The top of a y range from `lo` to the data's `hi` that leaves room above the data for a
/// top-corner legend of `entries` rows (about 19 px each) in a plotting area `height_px` tall,
/// so that the legend never covers data.
pub fn top_with_legend_room(lo: f64, hi: f64, entries: usize, height_px: f64) -> f64 {
    let share = ((entries as f64 * 19.0 + 20.0) / height_px).min(0.7);
    lo + (hi - lo) / (1.0 - share - 0.05)
}

/// Draw `chart`'s legend at `position`: white, with a black border.
pub fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    path: &Path,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(plot_error(path))?;
    Ok(())
}

/// Draw `chart`'s legend at `position` ([`draw_legend`]) and write `root` to `path`: how every
/// plot of the project ends.
pub fn legend_and_present<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    root: &DrawingArea<DB, plotters::coord::Shift>,
    position: SeriesLabelPosition,
    path: &Path,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    draw_legend(chart, position, path)?;
    root.present().map_err(plot_error(path))?;
    Ok(())
}

/// Every successful run's (time, cost), coloured by planner; for the anytime planners the best
/// cost over time.
pub fn cost_vs_time(path: &Path, world: &str, unit: &str, runs: &PlannerRuns<'_>) -> Result<()> {
    register_font();
    let points: Vec<(PlannerKind, f64, f64)> = runs
        .iter()
        .flat_map(|(k, os)| {
            os.iter().filter(|o| o.success).flat_map(move |o| {
                let mut v: Vec<(PlannerKind, f64, f64)> =
                    o.cost_history.iter().map(|&(t, c)| (*k, t, c)).collect();
                v.push((*k, o.time_s, o.cost));
                v
            })
        })
        .collect();
    let t_max = points.iter().map(|p| p.1).fold(1e-3, f64::max) * 1.05;
    let c_max = top_with_legend_room(
        0.0,
        points.iter().map(|p| p.2).fold(1e-3, f64::max),
        runs.len(),
        490.0,
    );
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{world}: path cost of successful runs"),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_max, 0.0..c_max)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("computation time [s]")
        .y_desc(format!("path cost [{unit}]"))
        .draw()
        .map_err(plot_error(path))?;
    for (kind, _) in runs {
        let c = planner_colour(*kind);
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.0 == *kind)
                    .map(|p| Circle::new((p.1, p.2), 3, c.filled())),
            )
            .map_err(plot_error(path))?
            .label(kind.label())
            .legend(move |(x, y)| Circle::new((x, y), 4, c.filled()));
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight, path)
}

/// Success rate against time: one point per batch (median time) for the FMT* family, the
/// fraction of runs solved by each time for the anytime planners.
pub fn success_vs_time(
    path: &Path,
    world: &str,
    batches: &[Batch],
    runs: &PlannerRuns<'_>,
    time_limit: f64,
) -> Result<()> {
    register_font();
    let batch_t = batches.iter().map(|b| b.median_time).fold(1e-3, f64::max);
    let any_t = runs
        .iter()
        .filter(|(k, _)| !k.is_batch())
        .flat_map(|(_, os)| os.iter().map(|o| o.time_s))
        .fold(0.0, f64::max);
    let t_max = batch_t.max(any_t).min(time_limit.max(1e-3)) * 1.05;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{world}: success rate"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            0.0..t_max,
            0.0..top_with_legend_room(0.0, 100.0, runs.len(), 490.0),
        )
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("computation time [s]")
        .y_desc("success [%]")
        .draw()
        .map_err(plot_error(path))?;
    for (kind, outcomes) in runs {
        let c = planner_colour(*kind);
        let series: Vec<(f64, f64)> = if kind.is_batch() {
            batches
                .iter()
                .filter(|b| b.planner == *kind)
                .map(|b| {
                    (
                        b.median_time,
                        100.0 * b.successes as f64 / b.trials.max(1) as f64,
                    )
                })
                .collect()
        } else {
            let mut first: Vec<f64> = outcomes
                .iter()
                .filter_map(|o| o.cost_history.first().map(|h| h.0))
                .collect();
            first.sort_by(f64::total_cmp);
            let n = outcomes.len().max(1) as f64;
            // A step: flat until a run finds its first solution, then up.
            let mut v = vec![(0.0, 0.0)];
            for (i, t) in first.iter().enumerate() {
                v.push((*t, 100.0 * i as f64 / n));
                v.push((*t, 100.0 * (i + 1) as f64 / n));
            }
            v.push((t_max, 100.0 * first.len() as f64 / n));
            v
        };
        chart
            .draw_series(LineSeries::new(series.clone(), c.stroke_width(2)))
            .map_err(plot_error(path))?
            .label(kind.label())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if kind.is_batch() {
            chart
                .draw_series(series.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(plot_error(path))?;
        }
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight, path)
}
