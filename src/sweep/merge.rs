//! Gathering a sweep's cases, from one run or many shards, into `cases.csv` (one row per case:
//! its fields, pass, and every scalar metric) and `summary.md` (per point: the pass rate with its
//! Wilson 95 % interval, outcome counts, and the median and 10-90 % quantiles of the chosen
//! metrics).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::case::{CaseRecord, case_file};
use super::file::Sweep;

/// What a sweep's directory says about the sweep: written by every shard, read by the merge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sweep file.
    pub sweep: String,
    /// What it is for.
    pub description: String,
    /// Cases in the whole sweep.
    pub cases: usize,
    /// The swept fields.
    pub fields: Vec<String>,
    /// The metrics the summary shows.
    pub summary: Vec<String>,
}

/// The manifest's file in a sweep's directory.
pub fn manifest_file(dir: &Path) -> PathBuf {
    dir.join("sweep.json")
}

impl Manifest {
    /// The manifest of `sweep`.
    pub fn of(sweep: &Sweep) -> Self {
        Self {
            sweep: sweep.path.display().to_string(),
            description: sweep.description.clone(),
            cases: sweep.cases.len(),
            fields: sweep.fields.clone(),
            summary: sweep.summary.clone(),
        }
    }
}

/// One point of the sweep, summarised.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSummary {
    /// The point's index.
    pub point: usize,
    /// Its scenario.
    pub scenario: String,
    /// Its fields' values, as written.
    pub overrides: Vec<(String, Value)>,
    /// Cases run there.
    pub cases: usize,
    /// Cases that passed.
    pub passed: usize,
    /// Wilson 95 % interval of the pass rate.
    pub interval: (f64, f64),
    /// Per summary metric: (median, 10 %, 90 %), over the cases that have it.
    pub quantiles: Vec<Option<(f64, f64, f64)>>,
    /// Counts of each outcome (string metrics named `...outcome`, and `tip-over` for a true
    /// `...tipped_over`).
    pub outcomes: BTreeMap<String, usize>,
}

/// A merged sweep.
#[derive(Clone, Debug)]
pub struct Merged {
    /// The sweep's manifest.
    pub manifest: Manifest,
    /// Every case, by index.
    pub records: Vec<CaseRecord>,
    /// Each case's metrics as scalar leaves by dotted path ([`leaves`]), in the records' order.
    pub leaves: Vec<BTreeMap<String, Value>>,
    /// Every point.
    pub points: Vec<PointSummary>,
}

/// Wilson's score interval for `k` successes in `n` trials at 95 % (z = 1.96).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let z = 1.959_963_984_540_054;
    let p = k / n;
    let d = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / d;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The `q` quantile (0..1) of sorted `v`, linearly interpolated.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let x = q * (v.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    if i + 1 < v.len() {
        v[i] + f * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// Every scalar leaf of `v` by dotted path (numbers; booleans as 0 and 1; strings kept).
pub fn leaves(v: &Value, prefix: &str, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(x, &p, out);
            }
        }
        Value::Bool(b) => {
            out.insert(prefix.to_string(), Value::from(u8::from(*b)));
        }
        Value::Number(_) | Value::String(_) => {
            out.insert(prefix.to_string(), v.clone());
        }
        Value::Array(_) | Value::Null => {}
    }
}

/// Read every case in `dir` and summarise them; an error names what is missing or bad.
pub fn merge(dir: &Path) -> Result<Merged, String> {
    let mpath = manifest_file(dir);
    let manifest: Manifest = serde_json::from_str(
        &std::fs::read_to_string(&mpath).map_err(|e| format!("{}: {e}", mpath.display()))?,
    )
    .map_err(|e| format!("{}: {e}", mpath.display()))?;
    let mut records = Vec::with_capacity(manifest.cases);
    let mut missing = Vec::new();
    for i in 0..manifest.cases {
        let path = case_file(dir, i);
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let r: CaseRecord =
                    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
                if r.index != i {
                    return Err(format!("{}: holds case {}", path.display(), r.index));
                }
                records.push(r);
            }
            Err(_) => missing.push(i),
        }
    }
    if !missing.is_empty() {
        let first: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        return Err(format!(
            "{}: {} of {} cases are missing (cases {}{}): run their shards first",
            dir.display(),
            missing.len(),
            manifest.cases,
            first.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        ));
    }
    let flat: Vec<BTreeMap<String, Value>> = records
        .iter()
        .map(|r| {
            let mut m = BTreeMap::new();
            leaves(&r.metrics, "", &mut m);
            m
        })
        .collect();
    let mut by_point: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, r) in records.iter().enumerate() {
        by_point.entry(r.point).or_default().push(i);
    }
    let points = by_point
        .into_iter()
        .map(|(point, cases)| {
            let rs: Vec<&CaseRecord> = cases.iter().map(|&i| &records[i]).collect();
            let passed = rs.iter().filter(|r| r.pass).count();
            let mut outcomes = BTreeMap::new();
            for m in cases.iter().map(|&i| &flat[i]) {
                for (k, v) in m {
                    if let (true, Some(s)) = (k.ends_with("outcome"), v.as_str()) {
                        *outcomes.entry(s.to_string()).or_insert(0) += 1;
                    }
                    if k.ends_with("tipped_over") && v.as_f64() == Some(1.0) {
                        *outcomes.entry("tip-over".to_string()).or_insert(0) += 1;
                    }
                }
            }
            let quantiles = manifest
                .summary
                .iter()
                .map(|name| {
                    let mut v: Vec<f64> = rs
                        .iter()
                        .filter_map(|r| r.summary.get(name).copied().flatten())
                        .filter(|x| x.is_finite())
                        .collect();
                    v.sort_by(f64::total_cmp);
                    (!v.is_empty())
                        .then(|| (quantile(&v, 0.5), quantile(&v, 0.1), quantile(&v, 0.9)))
                })
                .collect();
            PointSummary {
                point,
                scenario: rs[0].scenario.clone(),
                overrides: rs[0]
                    .overrides
                    .iter()
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect(),
                cases: rs.len(),
                passed,
                interval: wilson(passed, rs.len()),
                quantiles,
                outcomes,
            }
        })
        .collect();
    Ok(Merged {
        manifest,
        records,
        leaves: flat,
        points,
    })
}

fn cell(v: &Value) -> String {
    match v {
        Value::String(s) if s.contains([',', '"', '\n']) => {
            format!("\"{}\"", s.replace('"', "\"\""))
        }
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

impl Merged {
    /// `cases.csv`: a row per case; the wall time is left out, so that the same sweep gives the
    /// same file however it was sharded.
    pub fn csv(&self) -> String {
        let flat: Vec<BTreeMap<String, Value>> = self
            .records
            .iter()
            .zip(&self.leaves)
            .map(|(r, leaves)| {
                let mut m = leaves.clone();
                // The summary metrics by their criterion names, computed ones included.
                for (k, v) in &r.summary {
                    m.entry(k.clone())
                        .or_insert_with(|| v.map_or(Value::Null, Value::from));
                }
                m
            })
            .collect();
        let mut columns: Vec<&String> = flat.iter().flat_map(BTreeMap::keys).collect();
        columns.sort();
        columns.dedup();
        let mut out = String::from("index,point,scenario,seed");
        for f in &self.manifest.fields {
            let _ = write!(out, ",{f}");
        }
        out.push_str(",pass,sim_time_s");
        for c in &columns {
            let _ = write!(out, ",{c}");
        }
        out.push('\n');
        for (r, m) in self.records.iter().zip(&flat) {
            let _ = write!(
                out,
                "{},{},{},{}",
                r.index,
                r.point,
                cell(&Value::from(r.scenario.clone())),
                r.seed
            );
            for f in &self.manifest.fields {
                let _ = write!(out, ",{}", r.overrides.get(f).map(cell).unwrap_or_default());
            }
            let _ = write!(out, ",{},{}", u8::from(r.pass), r.sim_time_s);
            for c in &columns {
                let _ = write!(out, ",{}", m.get(*c).map(cell).unwrap_or_default());
            }
            out.push('\n');
        }
        out
    }

    /// `summary.md`: a table with a row per point.
    pub fn summary_markdown(&self) -> String {
        let m = &self.manifest;
        let mut out = format!("# Sweep `{}`\n\n", m.sweep);
        if !m.description.is_empty() {
            let _ = writeln!(out, "{}\n", m.description);
        }
        let _ = writeln!(
            out,
            "{} cases at {} points. Pass rates with Wilson 95 % intervals; metrics as median \
             [10 %, 90 %].\n",
            self.records.len(),
            self.points.len()
        );
        out.push_str("| scenario |");
        for f in &m.fields {
            let _ = write!(out, " {f} |");
        }
        out.push_str(" cases | pass rate | 95 % |");
        for s in &m.summary {
            let _ = write!(out, " {s} |");
        }
        out.push_str(" outcomes |\n|---|");
        for _ in 0..m.fields.len() + 3 + m.summary.len() + 1 {
            out.push_str("---|");
        }
        out.push('\n');
        for p in &self.points {
            let name = Path::new(&p.scenario)
                .file_stem()
                .map_or(p.scenario.clone(), |s| s.to_string_lossy().into_owned());
            let _ = write!(out, "| {name} |");
            for f in &m.fields {
                let v = p
                    .overrides
                    .iter()
                    .find(|(g, _)| g == f)
                    .map_or(String::new(), |(_, v)| match v.as_f64() {
                        // A range's steps to six decimals; the CSV keeps every digit.
                        Some(x) if v.is_f64() => ((x * 1e6).round() / 1e6).to_string(),
                        _ => cell(v),
                    });
                let _ = write!(out, " {v} |");
            }
            let _ = write!(
                out,
                " {} | {:.2} | {:.2}-{:.2} |",
                p.cases,
                p.passed as f64 / p.cases as f64,
                p.interval.0,
                p.interval.1
            );
            for q in &p.quantiles {
                match q {
                    Some((med, lo, hi)) => {
                        let _ = write!(out, " {med:.4} [{lo:.4}, {hi:.4}] |");
                    }
                    None => out.push_str(" - |"),
                }
            }
            let outcomes: Vec<String> =
                p.outcomes.iter().map(|(k, n)| format!("{k} {n}")).collect();
            let _ = writeln!(out, " {} |", outcomes.join(", "));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_its_published_values() {
        // Newcombe (1998), Table I: 81 of 263 gives 0.2553-0.3662.
        let (lo, hi) = wilson(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4,
            "{lo} {hi}"
        );
        // 0 of 10: 0-0.2775; 10 of 10: 0.7225-1.
        let (lo, hi) = wilson(0, 10);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 5e-4);
        let (lo, hi) = wilson(10, 10);
        assert!((lo - 0.7225).abs() < 5e-4 && (hi - 1.0).abs() < 1e-12);
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert!((quantile(&v, 0.1) - 1.4).abs() < 1e-12);
        assert_eq!(quantile(&[7.0], 0.9), 7.0);
    }
}
