//! The wheel in soil (issue 38): the single-wheel rig against a Wong-Reece rigid-wheel model
//! written here, the memory of ruts, and the layer over the Mars Lab's hard base.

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
    for load in [184.0, 500.0] {
        let on_lab = sink(&lab, load);
        // The sand's centimetre and the tyre's deflection on the base (5 mm at 184 N by its
        // definition, W ~ delta^1.5 above).
        let tyre_deflection = 0.005 * (load / 184.0).powf(1.0 / 1.5);
        assert!(
            on_lab < depth + 1.2 * tyre_deflection,
            "{load} N: {on_lab} m on the Mars Lab"
        );
        assert!(on_lab > depth, "{load} N: the tyre reaches the base");
        let in_deep_sand = sink(&deep, load);
        assert!(
            in_deep_sand > on_lab + 0.01,
            "{load} N: deep sand sinks further ({in_deep_sand} m)"
        );
    }
}
