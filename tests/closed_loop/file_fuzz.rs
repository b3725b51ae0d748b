//! Mutated copies of every shipped scenario and world file — numbers replaced by NaN, infinities,
//! negative or huge values, lines dropped or duplicated, values of the wrong type — never make
//! the loader (or the run, or the twin and planner built from a loaded world) panic: they load,
//! or they fail with an error that names the field or the line.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use mammoth::scenario::{RunOptions, Scenario, run};
use mammoth::twin::{RoverBuild, StartState, Twin};
use mammoth_world::World;
use proptest::prelude::*;

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Byte ranges of the numbers of a TOML text, outside strings and comments.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += 1;
                }
                i += 1;
            }
            c if c.is_ascii_digit()
                || ((c == b'-' || c == b'+') && i + 1 < b.len() && b[i + 1].is_ascii_digit()) =>
            {
                // Not part of a bare key (leg1_hip) or a name.
                let before = if i > 0 { b[i - 1] } else { b' ' };
                let start = i;
                i += 1;
                while i < b.len() && (b[i].is_ascii_digit() || b"._eE+-".contains(&b[i])) {
                    i += 1;
                }
                if !(before.is_ascii_alphanumeric() || before == b'_') {
                    out.push((start, i));
                }
            }
            _ => i += 1,
        }
    }
    out
}

/// The lines that set a value (`key = value`), by byte range.
fn assignments(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if !t.starts_with('#') && !t.starts_with('[') && t.contains('=') {
            out.push((at, at + line.len()));
        }
        at += line.len();
    }
    out
}

#[derive(Clone, Debug)]
enum Mutation {
    /// The k-th number becomes this.
    Number(usize, &'static str),
    /// The k-th assignment line goes.
    Drop(usize),
    /// The k-th assignment line is written twice.
    Duplicate(usize),
    /// The k-th number becomes a value of another type.
    Mistype(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let value = prop::sample::select(vec![
        "nan", "inf", "-inf", "-1", "-1e9", "1e9", "1e300", "0", "-0.0", "1e-300",
    ]);
    let other = prop::sample::select(vec!["\"text\"", "true", "[1, 2]", "{ a = 1 }"]);
    prop_oneof![
        (any::<usize>(), value).prop_map(|(k, v)| Mutation::Number(k, v)),
        any::<usize>().prop_map(Mutation::Drop),
        any::<usize>().prop_map(Mutation::Duplicate),
        (any::<usize>(), other).prop_map(|(k, v)| Mutation::Mistype(k, v)),
    ]
}

fn mutate(text: &str, m: &Mutation) -> String {
    let replace = |range: (usize, usize), with: &str| {
        format!("{}{with}{}", &text[..range.0], &text[range.1..])
    };
    let pick = |v: Vec<(usize, usize)>, k: usize| (!v.is_empty()).then(|| v[k % v.len()]);
    match m {
        Mutation::Number(k, v) | Mutation::Mistype(k, v) => {
            pick(numbers(text), *k).map_or(text.to_string(), |r| replace(r, v))
        }
        Mutation::Drop(k) => {
            pick(assignments(text), *k).map_or(text.to_string(), |r| replace(r, ""))
        }
        Mutation::Duplicate(k) => pick(assignments(text), *k).map_or(text.to_string(), |r| {
            let line = &text[r.0..r.1];
            let line = if line.ends_with('\n') {
                line.to_string()
            } else {
                format!("{line}\n")
            };
            format!("{}{line}{}", &text[..r.1], &text[r.1..])
        }),
    }
}

/// Whether an error message says where: a field, or a line of the file.
fn located(message: &str, file: &Path) -> bool {
    let name = file.file_name().unwrap().to_string_lossy();
    message.contains("field `") || message.contains(&format!("{name}:"))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    #[test]
    fn a_mutated_scenario_loads_or_is_refused_with_its_field_and_never_panics(
        which in any::<usize>(),
        m in mutation(),
    ) {
        let all = files("scenarios");
        let path = &all[which % all.len()];
        let text = mutate(&std::fs::read_to_string(path).unwrap(), &m);
        let loaded = catch_unwind(|| Scenario::from_toml(&text, path));
        prop_assert!(loaded.is_ok(), "{m:?} of {}: the loader panicked", path.display());
        match loaded.unwrap() {
            Err(e) => {
                let message = e.to_string();
                prop_assert!(located(&message, path), "{m:?}: {message}");
            }
            Ok(mut s) => {
                // A short stretch of the run: it must not panic either.
                s.duration = s.duration.min(0.3);
                s.faults.retain(|f| f.at <= s.duration);
                let ran = catch_unwind(AssertUnwindSafe(|| {
                    let _ = run(&s, &RunOptions::default(), &mut []);
                }));
                prop_assert!(ran.is_ok(), "{m:?} of {}: the run panicked", path.display());
            }
        }
    }

    #[test]
    fn a_mutated_world_loads_or_is_refused_with_its_field_and_never_panics(
        which in any::<usize>(),
        m in mutation(),
    ) {
        let all = files("worlds");
        let path = &all[which % all.len()];
        let text = mutate(&std::fs::read_to_string(path).unwrap(), &m);
        let loaded = catch_unwind(|| World::from_toml(&text, path));
        prop_assert!(loaded.is_ok(), "{m:?} of {}: the loader panicked", path.display());
        match loaded.unwrap() {
            Err(e) => {
                let message = e.to_string();
                prop_assert!(located(&message, path), "{m:?}: {message}");
            }
            Ok(world) => {
                // The twin on it, and its planning problem: no panic (errors are fine).
                let built = catch_unwind(AssertUnwindSafe(|| {
                    let start = StartState::table_7_1();
                    if world.extent().contains(start.pose.position.x, start.pose.position.y) {
                        let _ = Twin::new(
                            world.clone(),
                            &mammoth::default_robot(),
                            RoverBuild::default(),
                            &start,
                            1,
                        );
                    }
                    if let Some(p) = &world.planning {
                        let options = mammoth_planner::RoverOptions {
                            hip_range: p.hip_range,
                            z_range: p.z_range,
                            yaw_range: p.yaw_range,
                            xy_range: Some([p.x_range, p.y_range]),
                            obstacle_margin: p.obstacle_margin,
                            ..mammoth_planner::RoverOptions::default()
                        };
                        let _ = mammoth_planner::RoverProblem::new(&world, &p.start, &p.goal, options);
                    }
                }));
                prop_assert!(built.is_ok(), "{m:?} of {}: building on it panicked", path.display());
            }
        }
    }
}

#[test]
fn the_mutations_reach_numbers_lines_and_types() {
    let text = "name = \"a1\" # 3\nsize = [17.0, -7e2]\n[task]\nat_s = 4\n";
    let n = numbers(text);
    assert_eq!(
        n.iter().map(|&(a, b)| &text[a..b]).collect::<Vec<_>>(),
        ["17.0", "-7e2", "4"]
    );
    assert_eq!(assignments(text).len(), 3);
    assert_eq!(
        mutate(text, &Mutation::Number(1, "nan")),
        text.replace("-7e2", "nan")
    );
    assert!(!mutate(text, &Mutation::Drop(2)).contains("at_s"));
    assert_eq!(
        mutate(text, &Mutation::Duplicate(0))
            .matches("name =")
            .count(),
        2
    );
}
