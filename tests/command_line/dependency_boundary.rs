//! The on-board crates run on the rover: their dependency trees must hold no physics engine, no
//! recorder and no viewer (mammoth-control, mammoth-planner), and the controller no world files.

use std::collections::{BTreeSet, HashMap};
use std::process::Command;

const ENGINES_AND_VIEWERS: [&str; 9] = [
    "rapier", "rerun", "re_", "bevy", "kiss3d", "egui", "wgpu", "winit", "three-d",
];

/// The names of every package `krate` depends on through normal (not dev, not build) edges.
fn normal_dependencies(krate: &str) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--manifest-path",
            manifest,
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: HashMap<&str, &str> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    let nodes = meta["resolve"]["nodes"].as_array().unwrap();
    let node = |id: &str| nodes.iter().find(|n| n["id"] == id).unwrap();
    let root = names
        .iter()
        .find(|(_, n)| **n == krate)
        .map(|(id, _)| *id)
        .unwrap();
    let mut seen = BTreeSet::new();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        for dep in node(id)["deps"].as_array().unwrap() {
            let normal = dep["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k["kind"].is_null());
            let dep_id = dep["pkg"].as_str().unwrap();
            if normal && seen.insert(names[dep_id].to_string()) {
                stack.push(dep_id);
            }
        }
    }
    seen
}

fn forbidden<'a>(deps: &'a BTreeSet<String>, prefixes: &[&str]) -> Vec<&'a String> {
    deps.iter()
        .filter(|n| prefixes.iter().any(|f| n.starts_with(f)))
        .collect()
}

#[test]
fn no_physics_engine_recorder_viewer_or_world_file_below_mammoth_control() {
    let deps = normal_dependencies("mammoth-control");
    assert!(deps.contains("mammoth-kinematics") && deps.contains("nalgebra"));
    let mut prefixes = ENGINES_AND_VIEWERS.to_vec();
    prefixes.push("mammoth-world");
    let bad = forbidden(&deps, &prefixes);
    assert!(bad.is_empty(), "mammoth-control depends on {bad:?}");
}

#[test]
fn no_physics_engine_recorder_or_viewer_below_mammoth_planner() {
    let deps = normal_dependencies("mammoth-planner");
    assert!(deps.contains("mammoth-kinematics") && deps.contains("parry3d-f64"));
    let bad = forbidden(&deps, &ENGINES_AND_VIEWERS);
    assert!(bad.is_empty(), "mammoth-planner depends on {bad:?}");
}
