//! The wheel in soil (issue 38): the single-wheel rig against a Wong-Reece rigid-wheel model
//! written here, the memory of ruts, and the layer over the Mars Lab's hard base.

use crate::common;
use mammoth::twin::terramechanics::Tyre;
use mammoth::twin::terramechanics::wheel_rig::{Carriage, RigTest, run_rig};
use mammoth_world::{Soil, SoilParameters};

fn soil(name: &str) -> SoilParameters {
    Soil::preset(name).unwrap().parameters().unwrap().clone()
}

/// Wong and Reece's driven rigid wheel (J. Terramechanics 4(1), 1967; Wong 2008, sec. 4.1.1),
/// in steady state at slip `s`: the normal stress of Bekker's law ahead of theta_m =
/// (c1 + c2 s) theta_1 and mirrored behind it down to theta_2 = 0, the shear of Mohr-Coulomb
/// and Janosi-Hanamoto with j(theta) = r[(theta_1 - theta) - (1 - s)(sin theta_1 - sin theta)];
/// the sinkage found by bisection so that the vertical force carries `load`. Returns (sinkage
/// m, drawbar pull N, torque N m).
fn wong_reece(p: &SoilParameters, tyre: &Tyre, load: f64, s: f64) -> (f64, f64, f64) {
    let (r, b) = (tyre.radius, tyre.width);
    let k = p.k_c / b + p.k_phi;
    let tan_phi = p.friction_angle_deg.to_radians().tan();
    let forces = |z: f64| {
        let t1 = (1.0 - z / r).acos();
        let tm = (p.theta_m_c1 + p.theta_m_c2 * s) * t1;
        let front = |t: f64| k * (r * (t.cos() - t1.cos())).max(0.0).powf(p.n);
        let n = 2000;
        let h = t1 / n as f64;
        let (mut w, mut dp, mut torque) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let t = (i as f64 + 0.5) * h;
            let sigma = if t >= tm {
                front(t)
            } else {
                front(t1 - t / tm * (t1 - tm))
            };
            let j = r * ((t1 - t) - (1.0 - s) * (t1.sin() - t.sin()));
            let tau = (p.cohesion + sigma * tan_phi)
                * (1.0 - (-j.abs() / p.shear_modulus).exp())
                * j.signum();
            w += r * b * (sigma * t.cos() + tau * t.sin()) * h;
            dp += r * b * (tau * t.cos() - sigma * t.sin()) * h;
            torque += r * r * b * tau * h;
        }
        (w, dp, torque)
    };
    let (mut lo, mut hi) = (1e-5, 0.99 * r);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if forces(mid).0 > load {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let z = 0.5 * (lo + hi);
    let (_, dp, torque) = forces(z);
    (z, dp, torque)
}

#[test]
fn the_rig_agrees_with_wong_and_reece_on_dry_sand_and_lunar_simulant() {
    let tyre = Tyre::mammoth();
    let load = 184.0;
    for name in ["dry_sand", "lunar_regolith_simulant"] {
        let p = soil(name);
        for slip in [0.1, 0.2, 0.4] {
            let rig = run_rig(
                &p,
                &tyre,
                &RigTest {
                    load,
                    slip,
                    speed: 0.1,
                },
            );
            let (z, dp, torque) = wong_reece(&p, &tyre, load, slip);
            println!(
                "{name} s {slip}: sinkage {:.1} / {:.1} mm, torque {:.2} / {:.2} N m, \
                 drawbar pull {:.1} / {:.1} N (rig / Wong-Reece)",
                rig.sinkage_m * 1e3,
                z * 1e3,
                rig.torque_nm,
                torque,
                rig.drawbar_pull_n,
                dp
            );
            let what =
                format!("{name} at s = {slip}: rig {rig:?}, Wong-Reece z {z} DP {dp} T {torque}");
            assert!((rig.sinkage_m / z - 1.0).abs() < 0.2, "sinkage: {what}");
            assert!((rig.torque_nm / torque - 1.0).abs() < 0.2, "torque: {what}");
            assert!(
                (rig.drawbar_pull_n - dp).abs() < 0.05 * load,
                "drawbar pull: {what}"
            );
        }
    }
}

#[test]
fn a_wheel_coming_back_over_its_rut_meets_compacted_soil() {
    let p = soil("dry_sand");
    let tyre = Tyre::mammoth();
    let mut carriage = Carriage::new(&tyre, 184.0);
    carriage.settle(&p, &tyre, 1.0);
    let (speed, spin) = (0.1, 0.1 / tyre.radius);
    let mut first = Vec::new();
    for _ in 0..3000 {
        first.push(carriage.step(&p, &tyre, speed, spin).sinkage);
    }
    let rut = carriage.ruts.sinkage_at(carriage.centre.x - 0.3, 0.0);
    // Back over the middle of the rut.
    let mut second = Vec::new();
    for _ in 0..1500 {
        second.push(carriage.step(&p, &tyre, -speed, -spin).sinkage);
    }
    let first_pass = first[1000..].iter().sum::<f64>() / 2000.0;
    let second_pass = second[500..].iter().sum::<f64>() / 1000.0;
    // The first pass leaves its rut as deep as it sank; coming back, the wheel rides in it and
    // sinks less than a fifth as far again below its floor.
    assert!(
        (rut / first_pass - 1.0).abs() < 0.1,
        "rut {rut}, first pass {first_pass}"
    );
    assert!(
        second_pass - rut < 0.2 * first_pass,
        "second pass {second_pass}, rut {rut}, first pass {first_pass}"
    );
    assert!(second_pass >= rut - 0.005);
}

#[test]
fn on_the_mars_lab_the_sand_ends_at_the_hard_base() {
    let tyre = Tyre::mammoth();
    let lab = soil("mars_lab");
    let deep = soil("dry_sand");
    let depth = lab.layer_depth.unwrap();
    let sink = |p: &SoilParameters, load: f64| {
        let mut c = Carriage::new(&tyre, load);
        c.settle(p, &tyre, 2.0);
        c.step(p, &tyre, 0.0, 0.0).sinkage
    };
    // A quarter of the rover standing: its sand carries it above the base, as deep sand does.
    let (on_lab, in_deep_sand) = (sink(&lab, 184.0), sink(&deep, 184.0));
    assert!(on_lab < depth, "{on_lab} m");
    assert!(
        (on_lab - in_deep_sand).abs() < 1e-3,
        "{on_lab} / {in_deep_sand} m"
    );
    // Under 600 N the sand gives out at the base, and the tyre takes the rest (5 mm at 184 N by
    // its definition, W ~ delta^1.5 above); deep sand sinks on.
    let (on_lab, in_deep_sand) = (sink(&lab, 600.0), sink(&deep, 600.0));
    let tyre_deflection = 0.005 * (600.0f64 / 184.0).powf(1.0 / 1.5);
    assert!(
        on_lab > depth && on_lab < depth + tyre_deflection,
        "{on_lab} m"
    );
    assert!(
        in_deep_sand > on_lab + 0.01,
        "{in_deep_sand} m in deep sand"
    );
}

/// The shortened `mammoth report soft-soil`: driving up 20 deg of deep dry sand the rover is
/// immobilised, and up 15 deg its wheels slip and it crawls; the same 15 deg drive from the
/// report's own scenario file with the sand's give switched off (the same sand as a layer of no
/// depth over the rigid base: its strength, no sinkage) climbs the metre.
#[test]
fn driving_up_deep_dry_sand_stalls_and_on_hard_ground_it_climbs() {
    let dir = common::temp_dir("soil", "soft");
    let out = dir.to_str().unwrap();
    let report = common::mammoth(&[
        "report",
        "soft-soil",
        "--slopes",
        "15,20",
        "--soils",
        "dry_sand",
        "--modes",
        "drive",
        "--distance-m",
        "1",
        "--jobs",
        "2",
        "--out",
        out,
    ]);
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("soft_soil.json")).unwrap())
            .unwrap();
    let (at15, at20) = (&rows[0], &rows[1]);
    assert_eq!(at20["slope_deg"], 20.0);
    assert_eq!(at20["immobilised"], true, "{at20}");
    assert!(at15["gain_m"].as_f64().unwrap() < 0.3, "{at15}");
    assert!(at15["slip_mean"].as_f64().unwrap() > 0.3, "{at15}");
    assert!(at15["sinkage_mean_m"].as_f64().unwrap() > 0.02, "{at15}");
    // The ablation: the report's scenario with no depth of sand.
    let text = std::fs::read_to_string(dir.join("scenarios/drive_dry_sand_15deg.toml")).unwrap();
    let hard = text.replace(
        "soil = { preset = \"dry_sand\" }",
        "soil = { preset = \"dry_sand\", layer_depth = 0.0 }",
    );
    assert_ne!(hard, text);
    let path = dir.join("scenarios/drive_hard_15deg.toml");
    std::fs::write(&path, hard).unwrap();
    let json = dir.join("hard.json");
    let run = common::mammoth(&[
        "run",
        path.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        run.status.code().is_some_and(|c| c < 2),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let result = if result.is_array() {
        &result[0]
    } else {
        &result
    };
    let x = result["metrics"]["final_pose"]["x"].as_f64().unwrap();
    assert!(x > 3.0 + 0.9, "on hard ground the drive climbs: x {x}");
    let sinkage = result["metrics"]["soil"]["sinkage_mean_m"]
        .as_f64()
        .unwrap();
    assert!(sinkage < 0.01, "the tyre's deflection alone: {sinkage} m");
    std::fs::remove_dir_all(&dir).ok();
}

/// The ruts are part of the world's state: the same run leaves the same cells, bit for bit.
#[test]
fn the_same_run_leaves_the_same_ruts() {
    use mammoth::scenario::run_loop::{CycleView, Observer};
    struct Ruts(u64, usize);
    impl Observer for Ruts {
        fn cycle(&mut self, view: &CycleView) {
            if let Some(t) = view.twin {
                *self = Ruts(t.ruts().digest(), t.ruts().len());
            }
        }
    }
    let text = "name = \"ruts\"\nseed = 4\nduration_s = 8.0\n\
                [start]\nposition = [4.5, 4.0]\n\
                [task]\nkind = \"waypoints\"\nmax_speed_mps = 0.1\n\
                waypoints = [{ x = 5.2, y = 4.2, height_m = 0.7 }]\n";
    let scenario = mammoth::scenario::Scenario::from_toml(text, "ruts.toml").unwrap();
    let once = || {
        let mut ruts = Ruts(0, 0);
        mammoth::scenario::run(&scenario, &Default::default(), &mut [&mut ruts]).unwrap();
        (ruts.0, ruts.1)
    };
    let (a, b) = (once(), once());
    assert!(a.1 > 50, "the wheels pressed {} cells", a.1);
    assert_eq!(a, b);
}

/// A soil value out of range, in a world file or in a scenario's own `[soil]`, exits 2 naming
/// the file and the field.
#[test]
fn bad_soil_values_name_the_file_and_field() {
    let dir = common::temp_dir("soil", "bad");
    let world = dir.join("bad_world.toml");
    std::fs::write(
        &world,
        "name = \"bad\"\nsize = [5.0, 5.0]\n[terrain]\nresolution = 0.05\nfriction = 0.8\n\
         [soil]\npreset = \"dry_sand\"\nn = 0.0\n",
    )
    .unwrap();
    let scenario = |soil: &str, world: bool| {
        format!(
            "name = \"s\"\n{}{soil}duration_s = 1.0\n[start]\nposition = [2.0, 2.0]\n\
             [task]\nkind = \"hold\"\n",
            if world {
                "world = \"bad_world.toml\"\n"
            } else {
                ""
            }
        )
    };
    let cases = [
        (scenario("", true), "bad_world.toml", "soil.n"),
        (
            scenario(
                "soil = { preset = \"mars_lab\", friction_angle_deg = 75.0 }\n",
                false,
            ),
            "s2.toml",
            "soil.friction_angle_deg",
        ),
        (
            scenario(
                "soil = { preset = \"mars_lab\", layer_depth = -0.01 }\n",
                false,
            ),
            "s3.toml",
            "soil.layer_depth",
        ),
        (
            scenario("soil = { preset = \"quicksand\" }\n", false),
            "s4.toml",
            "soil.preset",
        ),
        (
            scenario("soil = { preset = \"mars_lab\", k_phi = nan }\n", false),
            "s5.toml",
            "soil.k_phi",
        ),
    ];
    for (i, (text, file, field)) in cases.iter().enumerate() {
        let path = dir.join(format!("s{}.toml", i + 1));
        std::fs::write(&path, text).unwrap();
        let out = common::mammoth(&["run", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(file) && err.contains(field), "{text}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
