//! Sweep files (`sweeps/*.toml`): the scenarios to run, the seeds, and the grid or random sample
//! over scenario fields; read, checked against every scenario, and expanded into cases.
//!
//! ```toml
//! description = "Energy per metre against speed (Table 5.2)"
//! scenarios = ["../scenarios/driving_trial1.toml"]
//! seeds = [1, 2]                    # or { first = 1, count = 20 }
//! summary = ["energy_per_distance_kj_m"]
//!
//! [[grid]]                          # every combination of the grids' values
//! field = "task.max_speed_mps"
//! values = [0.05, 0.1]              # or range = [0.05, 0.16] with steps = 12
//!
//! [random]                          # and/or points drawn uniformly
//! samples = 10
//! seed = 7
//! fields = [{ field = "controller.beta_min_deg", range = [3.0, 10.0] }]
//! ```

use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use toml::{Table, Value};

use super::overrides;
use crate::scenario::Scenario;
use crate::scenario::criteria::parse_criterion;

/// A sweep file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    #[serde(default)]
    description: String,
    scenarios: Vec<String>,
    seeds: SeedsFile,
    #[serde(default)]
    summary: Vec<String>,
    #[serde(default)]
    grid: Vec<GridFile>,
    random: Option<RandomFile>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum SeedsFile {
    List(Vec<u64>),
    Range { first: u64, count: u64 },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    field: String,
    values: Option<Vec<Value>>,
    range: Option<[f64; 2]>,
    steps: Option<u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RandomFile {
    samples: u64,
    #[serde(default)]
    seed: u64,
    fields: Vec<RandomFieldFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RandomFieldFile {
    field: String,
    range: [f64; 2],
}

/// Field values that make one point of the sweep: (dotted path, value).
pub type Overrides = Vec<(String, Value)>;

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Its place in the sweep, from 0.
    pub index: usize,
    /// The scenario file.
    pub scenario_path: PathBuf,
    /// The seed.
    pub seed: u64,
    /// The point of the grid (or sample) it runs at.
    pub overrides: Overrides,
    /// Which point that is, from 0, across the scenarios.
    pub point: usize,
}

/// A bad sweep file: the file, and what is wrong (naming the field).
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct SweepError {
    /// The sweep file.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

/// A checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The file it was read from.
    pub path: PathBuf,
    /// What it is for.
    pub description: String,
    /// The metrics whose quantiles the summary shows.
    pub summary: Vec<String>,
    /// The swept fields, in order.
    pub fields: Vec<String>,
    /// Every case.
    pub cases: Vec<Case>,
}

/// Most cases a sweep may have.
pub const MAX_CASES: usize = 1_000_000;

impl Sweep {
    /// Read, check and expand a sweep file. Every scenario is read at every point, so that a
    /// field the scenarios do not have, or a value they refuse, is reported before anything
    /// runs.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, SweepError> {
        let path = path.as_ref();
        let fail = |message: String| SweepError {
            path: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| fail(format!("cannot read the sweep: {e}")))?;
        let file: SweepFile = toml::from_str(&text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            fail(match line {
                Some(l) => format!("line {l}: {}", e.message()),
                None => e.message().to_string(),
            })
        })?;
        if file.scenarios.is_empty() {
            return Err(fail("`scenarios`: name at least one scenario file".into()));
        }
        let seeds: Vec<u64> = match file.seeds {
            SeedsFile::List(s) => s,
            SeedsFile::Range { first, count } => (0..count).map(|i| first + i).collect(),
        };
        if seeds.is_empty() {
            return Err(fail("`seeds`: give at least one seed".into()));
        }
        for m in &file.summary {
            parse_criterion(&format!("{m} > 0")).map_err(|e| fail(format!("`summary`: {e}")))?;
        }
        let mut fields = Vec::new();
        let mut points: Vec<Overrides> = vec![Vec::new()];
        for (i, g) in file.grid.iter().enumerate() {
            let at = format!("`grid[{i}]` (`{}`)", g.field);
            let values = match (&g.values, g.range, g.steps) {
                (Some(v), None, None) if !v.is_empty() => v.clone(),
                (None, Some([a, b]), Some(n)) if n >= 2 && a.is_finite() && b.is_finite() => (0..n)
                    .map(|k| Value::Float(a + (b - a) * k as f64 / (n - 1) as f64))
                    .collect(),
                _ => {
                    return Err(fail(format!(
                        "{at}: give `values = [...]` (at least one) or `range = [FROM, TO]` \
                         with `steps` of 2 or more"
                    )));
                }
            };
            if fields.contains(&g.field) {
                return Err(fail(format!("{at}: the field is swept twice")));
            }
            fields.push(g.field.clone());
            points = points
                .into_iter()
                .flat_map(|p| {
                    values.iter().map(move |v| {
                        let mut q = p.clone();
                        q.push((g.field.clone(), v.clone()));
                        q
                    })
                })
                .collect();
        }
        if let Some(r) = &file.random {
            if r.samples == 0 || r.fields.is_empty() {
                return Err(fail(
                    "`random`: give `samples` of 1 or more and at least one field".into(),
                ));
            }
            for f in &r.fields {
                let [a, b] = f.range;
                if !(a.is_finite() && b.is_finite() && a <= b) {
                    return Err(fail(format!(
                        "`random` field `{}`: `range` must be [FROM, TO] with FROM <= TO",
                        f.field
                    )));
                }
                if fields.contains(&f.field) {
                    return Err(fail(format!("`random` field `{}` is swept twice", f.field)));
                }
                fields.push(f.field.clone());
            }
            let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
            let draws: Vec<Overrides> = (0..r.samples)
                .map(|_| {
                    r.fields
                        .iter()
                        .map(|f| {
                            let [a, b] = f.range;
                            let v = if a == b { a } else { rng.random_range(a..b) };
                            (f.field.clone(), Value::Float(v))
                        })
                        .collect()
                })
                .collect();
            points = points
                .into_iter()
                .flat_map(|p| {
                    draws.iter().map(move |d| {
                        let mut q = p.clone();
                        q.extend(d.iter().cloned());
                        q
                    })
                })
                .collect();
        }
        let total = file.scenarios.len() * points.len() * seeds.len();
        if total > MAX_CASES {
            return Err(fail(format!(
                "{total} cases: at most {MAX_CASES} (split the sweep)"
            )));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        let mut cases = Vec::with_capacity(total);
        for (s, name) in file.scenarios.iter().enumerate() {
            let scenario_path = base.join(name);
            let text = std::fs::read_to_string(&scenario_path).map_err(|e| {
                fail(format!(
                    "`scenarios`: cannot read {}: {e}",
                    scenario_path.display()
                ))
            })?;
            let doc: Table = toml::from_str(&text).map_err(|e| {
                fail(format!(
                    "`scenarios`: {}: {}",
                    scenario_path.display(),
                    e.message()
                ))
            })?;
            for (p, point) in points.iter().enumerate() {
                scenario_at(&doc, &scenario_path, point).map_err(&fail)?;
                for &seed in &seeds {
                    cases.push(Case {
                        index: cases.len(),
                        scenario_path: scenario_path.clone(),
                        seed,
                        overrides: point.clone(),
                        point: s * points.len() + p,
                    });
                }
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            description: file.description,
            summary: file.summary,
            fields,
            cases,
        })
    }
}

/// The scenario in `doc` (read from `path`) with `point`'s fields set, checked as any scenario
/// file is; the message names the swept field when the scenario refuses it.
pub fn scenario_at(doc: &Table, path: &Path, point: &Overrides) -> Result<Scenario, String> {
    let mut doc = doc.clone();
    for (field, value) in point {
        overrides::set(&mut doc, field, value.clone()).map_err(|e| format!("field {e}"))?;
    }
    let text = toml::to_string(&doc).map_err(|e| format!("{}: {e}", path.display()))?;
    Scenario::from_toml(&text, path).map_err(|e| {
        let fields: Vec<&str> = point.iter().map(|(f, _)| f.as_str()).collect();
        let value_of = |f: &str| {
            point
                .iter()
                .find(|(g, _)| g == f)
                .map(|(_, v)| v.to_string())
        };
        // The scenario's own error names the field; the line is of the rewritten text, so it
        // is left out.
        let field = e.field.clone().unwrap_or_default();
        match value_of(&field) {
            Some(v) => format!(
                "{}: swept field `{field}` = {v}: {}",
                path.display(),
                e.message
            ),
            None => format!(
                "{}: with {} set: {}{}",
                path.display(),
                if fields.is_empty() {
                    "nothing".to_string()
                } else {
                    fields.join(", ")
                },
                e.field.map(|f| format!("`{f}`: ")).unwrap_or_default(),
                e.message
            ),
        }
    })
}
