//! The OMPL benchmark log of `mammoth bench planners` (the EBNF of OMPL's
//! doc/markdown/benchmark.md), which `ompl_benchmark_statistics.py` loads into a database for
//! Planner Arena.

use std::path::Path;

use mammoth_planner::{PlanOutcome, PlannerConfig, PlannerKind};

use super::planner_bench::Run;

/// Days since 1970-01-01 as a civil date (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64);
    let (y, m, d) = civil_from_days(secs.div_euclid(86_400));
    let t = secs.rem_euclid(86_400);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        t / 3600,
        t / 60 % 60,
        t % 60
    )
}

fn hostname() -> String {
    std::fs::read_to_string("/etc/hostname")
        .ok()
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// The OMPL benchmark log (the EBNF of OMPL's doc/markdown/benchmark.md): one planner entry
/// per planner and sample count, named like OMPL's (`geometric_HBFMT*_n5000`).
#[allow(clippy::too_many_arguments)]
pub(super) fn ompl_log(
    world: &str,
    path: &Path,
    runs: &[Run],
    outcomes: &[PlanOutcome],
    base: &PlannerConfig,
    trials: u64,
    total_s: f64,
    time_limit: f64,
) -> String {
    let mut s = format!("MAMMOTH-twin version {}\n", env!("CARGO_PKG_VERSION"));
    s += &format!("Experiment {}\n", world.replace(' ', "_"));
    s += &format!("Running on {}\n", hostname());
    s += &format!("Starting at {}\n", now_utc());
    s += &format!(
        "<<<|\nproblem {}\nsub-space samples n# = {}\nr_singe = {} m\nr_tunnel = {} kJ\nl = {}\n|>>>\n",
        path.display(),
        base.sub_samples,
        base.r_singe,
        base.r_tunnel,
        base.ell
    );
    s += &format!(
        "<<<|\n{} cores\n|>>>\n",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    s += "0 is the random seed\n";
    s += &format!("{time_limit} seconds per run\n");
    s += "0 MB per run\n";
    s += &format!("{trials} runs per planner\n");
    s += &format!("{total_s} seconds spent to collect the data\n");
    let mut configs: Vec<(PlannerKind, Option<usize>)> = Vec::new();
    for r in runs {
        if !configs.contains(&(r.planner, r.samples)) {
            configs.push((r.planner, r.samples));
        }
    }
    s += &format!("{} planners\n", configs.len());
    for (planner, samples) in configs {
        let name = match samples {
            Some(n) => format!("geometric_{}_n{n}", planner.label().replace(' ', "_")),
            None => format!("geometric_{}", planner.label().replace(' ', "_")),
        };
        s += &format!("{name}\n");
        let mut common = vec![format!(
            "samples INTEGER = {}",
            samples.map_or(-1, |n| n as i64)
        )];
        if planner == PlannerKind::Hbfmt {
            common.push(format!("sub_samples INTEGER = {}", base.sub_samples));
            common.push(format!("r_singe REAL = {}", base.r_singe));
            common.push(format!("r_tunnel REAL = {}", base.r_tunnel));
            common.push(format!("ell REAL = {}", base.ell));
        }
        s += &format!("{} common properties\n", common.len());
        for c in &common {
            s += &format!("{c}\n");
        }
        let props = [
            "time REAL",
            "solved BOOLEAN",
            "best cost REAL",
            "graph states INTEGER",
            "collision checks INTEGER",
            "nearest neighbour queries INTEGER",
            "seed INTEGER",
        ];
        s += &format!("{} properties for each run\n", props.len());
        for p in props {
            s += &format!("{p}\n");
        }
        let mine: Vec<(&Run, &PlanOutcome)> = runs
            .iter()
            .zip(outcomes)
            .filter(|(r, _)| r.planner == planner && r.samples == samples)
            .collect();
        s += &format!("{} runs\n", mine.len());
        for (r, o) in &mine {
            let cost = if o.success {
                o.cost.to_string()
            } else {
                "inf".into()
            };
            s += &format!(
                "{}; {}; {}; {}; {}; {}; {}; \n",
                o.time_s,
                u8::from(o.success),
                cost,
                o.samples,
                o.counters.collision_checks,
                o.counters.nearest_queries,
                r.seed
            );
        }
        if !planner.is_batch() {
            s += "2 progress properties for each run\ntime REAL\nbest cost REAL\n";
            s += &format!("{} runs\n", mine.len());
            for (_, o) in &mine {
                // Every sample ends "t,c,;", the last one too: OMPL's reader splits the line
                // on ';' and drops the (empty) piece after the last.
                let line: String = o
                    .cost_history
                    .iter()
                    .map(|(t, c)| format!("{t},{c},;"))
                    .collect();
                s += &format!("{line}\n");
            }
        }
        s += ".\n";
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_civil() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(20_801), (2026, 12, 14));
    }
}
