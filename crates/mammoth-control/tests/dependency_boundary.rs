//! mammoth-control runs on the rover: its dependency tree must hold no physics engine, no
//! recorder and no viewer.

use std::collections::{BTreeSet, HashMap};
use std::process::Command;

const FORBIDDEN: [&str; 10] = [
    "rapier",
    "rerun",
    "re_",
    "bevy",
    "kiss3d",
    "egui",
    "wgpu",
    "winit",
    "three-d",
    "mammoth-world",
];

#[test]
fn no_physics_engine_recorder_or_viewer_below_mammoth_control() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../../Cargo.toml");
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
        .find(|(_, n)| **n == "mammoth-control")
        .map(|(id, _)| *id)
        .unwrap();
    // Walk the normal (non-dev, non-build) dependencies.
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
            if normal && seen.insert(names[dep_id]) {
                stack.push(dep_id);
            }
        }
    }
    assert!(seen.contains("mammoth-kinematics") && seen.contains("nalgebra"));
    let bad: Vec<_> = seen
        .iter()
        .filter(|n| FORBIDDEN.iter().any(|f| n.starts_with(f)))
        .collect();
    assert!(bad.is_empty(), "mammoth-control depends on {bad:?}");
}
