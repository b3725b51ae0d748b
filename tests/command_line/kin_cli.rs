//! `mammoth kin` end to end: the JSON it prints, and exit status 2 with an empty stdout and a
//! message naming the flag for bad input.

use std::process::{Command, Output};

fn mammoth(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(args)
        .output()
        .expect("the mammoth binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = mammoth(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

#[test]
fn fk_json_has_every_frame_of_every_leg_and_the_start_beta() {
    let v = json(&[
        "kin",
        "fk",
        "--pose",
        "4.5,4,0.7,0,0,0",
        "--hips",
        "0,0,0,0",
        "--thighs",
        "43.5,43.5,43.5,43.5",
        "--json",
    ]);
    let legs = v["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 4);
    for (i, leg) in legs.iter().enumerate() {
        assert_eq!(leg["leg"], i + 1);
        for frame in ["H", "U", "Lo", "S", "A", "C"] {
            let f = &leg["frames"][frame];
            assert_eq!(f["position"].as_array().unwrap().len(), 3, "{frame}");
            assert_eq!(f["rotation"].as_array().unwrap().len(), 3, "{frame}");
        }
        // The contact lies 0.614 m out along x and y from (4.5, 4.0), on the ground.
        let c = &leg["frames"]["C"]["position"];
        let (x, y, z) = (
            c[0].as_f64().unwrap(),
            c[1].as_f64().unwrap(),
            c[2].as_f64().unwrap(),
        );
        assert!(((x - 4.5).abs() - 0.614).abs() < 1e-3 && ((y - 4.0).abs() - 0.614).abs() < 1e-3);
        assert!(z.abs() < 1e-3);
    }
    let beta = v["beta_deg"].as_f64().unwrap();
    assert!((beta - 52.8).abs() < 0.1, "{beta}");
    assert_eq!(v["eta_deg"].as_array().unwrap().len(), 4);
    assert_eq!(v["com"].as_array().unwrap().len(), 3);
}

#[test]
fn fk_with_three_contacts_lists_three_edges() {
    let v = json(&["kin", "fk", "--contacts", "1,2,4", "--json"]);
    assert_eq!(v["eta_deg"].as_array().unwrap().len(), 3);
    assert_eq!(v["edges"], serde_json::json!([[1, 2], [2, 4], [4, 1]]));
}

#[test]
fn jacobian_json_is_six_by_ten_with_named_columns() {
    let v = json(&[
        "kin",
        "jacobian",
        "--leg",
        "2",
        "--hips=-30,10,0,0",
        "--json",
    ]);
    assert_eq!(v["rows"], 6);
    assert_eq!(
        v["columns"],
        serde_json::json!([
            "x", "y", "z", "roll", "pitch", "yaw", "q_h", "q_u", "q_s", "delta"
        ])
    );
    let data = v["data"].as_array().unwrap();
    assert_eq!(data.len(), 6);
    assert!(data.iter().all(|r| r.as_array().unwrap().len() == 10));
    // The pose's translation columns are the identity on the linear rows.
    assert_eq!(data[0][0], 1.0);
    assert_eq!(data[2][2], 1.0);
}

#[test]
fn stroke_converts_both_ways() {
    let v = json(&["kin", "stroke", "--thigh-deg", "30", "--json"]);
    assert!((v["stroke_mm"].as_f64().unwrap() - 80.0).abs() < 1.0);
    let v = json(&["kin", "stroke", "--stroke-mm", "95", "--json"]);
    assert!((v["thigh_deg"].as_f64().unwrap() - 45.0).abs() < 1.0);
}

#[test]
fn mobility_prints_m_r() {
    let out = mammoth(&["kin", "mobility", "--contacts", "1,2,4"]);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).lines().next(),
        Some("11")
    );
    assert_eq!(json(&["kin", "mobility", "--json"])["m_r"], 10);
}

#[test]
fn bad_input_exits_2_names_the_flag_and_prints_nothing() {
    let cases: &[(&[&str], &str)] = &[
        (&["kin", "fk", "--hips", "0,0,0"], "--hips"),
        (&["kin", "fk", "--pose", "1,2,x,0,0,0"], "--pose"),
        (&["kin", "fk", "--hips", "0,0,0,136"], "--hips"),
        (&["kin", "fk", "--thighs", "-25,0,0,0"], "--thighs"),
        (&["kin", "fk", "--thighs", "0,0,0,66", "--json"], "--thighs"),
        (&["kin", "fk", "--contacts", "1,5"], "--contacts"),
        (&["kin", "fk", "--pose", "0,0,2,0,0,0", "--json"], "--pose"),
        (&["kin", "jacobian", "--leg", "0"], "--leg"),
        (&["kin", "stroke", "--thigh-deg", "70"], "--thigh-deg"),
        (&["kin", "stroke", "--stroke-mm", "200"], "--stroke-mm"),
        (&["kin", "stroke", "--stroke-mm", "abc"], "--stroke-mm"),
    ];
    for (args, flag) in cases {
        let out = mammoth(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
        assert!(
            stderr.contains(flag),
            "{args:?}: message {stderr:?} does not name {flag}"
        );
    }
}
