//! PNG plots of a merged sweep: against each numeric swept field, the pass rate (with its Wilson
//! 95 % interval) and each summary metric (median, with bars from 10 % to 90 %), a colour per
//! scenario.

use std::path::{Path, PathBuf};

use anyhow::Result;
use mammoth::sweep::Merged;
use mammoth::sweep::merge::PointSummary;
use plotters::prelude::*;

use super::planner_plots::{
    colour, legend_and_present, plot_error, register_font, top_with_legend_room,
};

/// Draw every plot of `merged` into `dir`; the files written.
pub fn draw(dir: &Path, merged: &Merged) -> Result<Vec<PathBuf>> {
    register_font();
    let mut written = Vec::new();
    let scenarios: Vec<String> = {
        let mut s: Vec<String> = merged.points.iter().map(|p| p.scenario.clone()).collect();
        s.dedup();
        s
    };
    for field in &merged.manifest.fields {
        let x_of = |p: &PointSummary| {
            p.overrides
                .iter()
                .find(|(f, _)| f == field)
                .and_then(|(_, v)| v.as_f64())
        };
        let xs: Vec<Option<f64>> = merged.points.iter().map(x_of).collect();
        if xs.iter().any(Option::is_none) || xs.iter().all(|x| *x == xs[0]) {
            continue; // not numeric, or not varied: the table has it
        }
        let rate = |p: &PointSummary| {
            let r = p.passed as f64 / p.cases as f64;
            Some((r, p.interval.0, p.interval.1))
        };
        let stem = field.replace('.', "_");
        let path = dir.join(format!("pass_rate_vs_{stem}.png"));
        plot(&path, field, "pass rate", &scenarios, merged, &x_of, &rate)?;
        written.push(path);
        for (m, name) in merged.manifest.summary.iter().enumerate() {
            let path = dir.join(format!("{}_vs_{stem}.png", name.replace('.', "_")));
            let q = |p: &PointSummary| p.quantiles[m];
            plot(&path, field, name, &scenarios, merged, &x_of, &q)?;
            written.push(path);
        }
    }
    Ok(written)
}

type Of<'a, T> = &'a dyn Fn(&PointSummary) -> Option<T>;

fn plot(
    path: &Path,
    field: &str,
    what: &str,
    scenarios: &[String],
    merged: &Merged,
    x_of: Of<f64>,
    y_of: Of<(f64, f64, f64)>,
) -> Result<()> {
    let pts: Vec<(usize, f64, (f64, f64, f64))> = merged
        .points
        .iter()
        .filter_map(|p| {
            let s = scenarios.iter().position(|s| *s == p.scenario)?;
            Some((s, x_of(p)?, y_of(p)?))
        })
        .collect();
    let (mut x0, mut x1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (mut y0, mut y1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.2.1), b.max(p.2.2))
    });
    if pts.is_empty() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a {
            0.05 * (b - a)
        } else {
            0.05 * a.abs().max(1.0)
        };
        (a - d, b + d)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    let y1 = top_with_legend_room(y0, y1, scenarios.len(), 490.0);
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{what} against {field}"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc(field)
        .y_desc(what)
        .draw()
        .map_err(plot_error(path))?;
    for (s, name) in scenarios.iter().enumerate() {
        let c = colour(s);
        let mine: Vec<&(usize, f64, (f64, f64, f64))> = pts.iter().filter(|p| p.0 == s).collect();
        chart
            .draw_series(
                mine.iter()
                    .map(|p| PathElement::new(vec![(p.1, p.2.1), (p.1, p.2.2)], c.stroke_width(2))),
            )
            .map_err(plot_error(path))?;
        let label = Path::new(name)
            .file_stem()
            .map_or(name.clone(), |s| s.to_string_lossy().into_owned());
        chart
            .draw_series(
                mine.iter()
                    .map(|p| Circle::new((p.1, p.2.0), 4, c.filled())),
            )
            .map_err(plot_error(path))?
            .label(label)
            .legend(move |(x, y)| Circle::new((x, y), 4, c.filled()));
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight, path)
}
