//! One case of a sweep: its scenario at its point and seed, run alone, and its result written
//! atomically as `case-NNNNNN.json` in the sweep's directory, so that an interrupted or re-run
//! shard finds what is done and skips it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Table;

use super::file::{Case, scenario_at};
use crate::scenario::{RunOptions, run};

/// What a case's file holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseRecord {
    /// The case's place in the sweep.
    pub index: usize,
    /// The grid point (or sample) it ran at.
    pub point: usize,
    /// The scenario file, as the sweep names it.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// The swept fields' values, by dotted path.
    pub overrides: serde_json::Map<String, serde_json::Value>,
    /// Whether every criterion held.
    pub pass: bool,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall time (s): the one field that differs between two runs of a case.
    pub wall_time_s: f64,
    /// The sweep's summary metrics by their criterion names (`Metrics::value`; null where the
    /// run has none).
    pub summary: std::collections::BTreeMap<String, Option<f64>>,
    /// The run's metrics, as `mammoth run --json` writes them.
    pub metrics: serde_json::Value,
}

impl CaseRecord {
    /// Whether this record is of `case` (the same place, scenario, seed and point).
    pub fn is_of(&self, case: &Case) -> bool {
        self.index == case.index
            && self.seed == case.seed
            && self.scenario == case.scenario_path.display().to_string()
            && self.overrides == overrides_json(case)
    }
}

/// The file of case `index` in `dir`.
pub fn case_file(dir: &Path, index: usize) -> PathBuf {
    dir.join(format!("case-{index:06}.json"))
}

/// The swept fields of `case` as JSON.
pub fn overrides_json(case: &Case) -> serde_json::Map<String, serde_json::Value> {
    case.overrides
        .iter()
        .map(|(f, v)| {
            let j = serde_json::to_value(v).unwrap_or(serde_json::Value::Null);
            (f.clone(), j)
        })
        .collect()
}

/// The record already in `dir` for `case`, if there is a whole one.
pub fn finished(dir: &Path, case: &Case) -> Option<CaseRecord> {
    let text = std::fs::read_to_string(case_file(dir, case.index)).ok()?;
    let record: CaseRecord = serde_json::from_str(&text).ok()?;
    record.is_of(case).then_some(record)
}

/// Run `case` alone (its scenario with the case's fields set, at its seed) and write its record
/// in `dir`, with the `summary` metrics by name.
pub fn run_case(dir: &Path, case: &Case, summary: &[String]) -> Result<CaseRecord, String> {
    let text = std::fs::read_to_string(&case.scenario_path)
        .map_err(|e| format!("{}: {e}", case.scenario_path.display()))?;
    let doc: Table = toml::from_str(&text)
        .map_err(|e| format!("{}: {}", case.scenario_path.display(), e.message()))?;
    let scenario = scenario_at(&doc, &case.scenario_path, &case.overrides)?;
    let options = RunOptions {
        seed: Some(case.seed),
        ..RunOptions::default()
    };
    let result = run(&scenario, &options, &mut []).map_err(|e| {
        format!(
            "case {} ({}): {e}",
            case.index,
            case.scenario_path.display()
        )
    })?;
    let record = CaseRecord {
        index: case.index,
        point: case.point,
        scenario: case.scenario_path.display().to_string(),
        seed: case.seed,
        overrides: overrides_json(case),
        pass: result.pass,
        sim_time_s: result.sim_time_s,
        wall_time_s: result.wall_time_s,
        summary: summary
            .iter()
            .map(|m| (m.clone(), result.metrics.value(m).filter(|v| v.is_finite())))
            .collect(),
        metrics: serde_json::to_value(&result.metrics).map_err(|e| e.to_string())?,
    };
    let json = serde_json::to_vec_pretty(&record).map_err(|e| e.to_string())?;
    let path = case_file(dir, case.index);
    crate::output_file::write(&path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(record)
}
