//! MAMMOTH's planning problem (sec. 6.4) in the thesis environments.

use mammoth_planner::{
    Counters, PlannerConfig, PlannerKind, Problem, RoverOptions, RoverProblem, plan, rng,
};
use mammoth_planner::{Objective, StateValidityChecker};
use mammoth_world::World;

fn world(name: &str) -> World {
    World::load(format!(
        "{}/../../worlds/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn problem(name: &str, feedback: Option<bool>, fixed: Vec<(String, f64)>) -> RoverProblem {
    let w = world(name);
    let p = w.planning.clone().expect("a [planning] section");
    let options = RoverOptions {
        beta_min: p.beta_min,
        feedback_sampling: feedback.unwrap_or(p.feedback_sampling),
        obstacle_margin: p.obstacle_margin,
        xy_range: Some([p.x_range, p.y_range]),
        z_range: p.z_range,
        yaw_range: p.yaw_range,
        hip_range: p.hip_range,
        fixed,
        ..RoverOptions::default()
    };
    RoverProblem::new(&w, &p.start, &p.goal, options).unwrap()
}

/// A complete state from the 8 sampled values, or `None` if it is not valid.
fn complete(p: &RoverProblem, sampled: [f64; 8]) -> Option<Vec<f64>> {
    let mut x = vec![0.0; p.state_len()];
    x[..8].copy_from_slice(&sampled);
    p.complete(&mut x, &mut Counters::default()).then_some(x)
}

#[test]
fn the_work_cost_follows_eq_6_2_term_by_term() {
    let p = problem("mars_lab_boxes", None, vec![]);
    let a = p.start().to_vec();
    let moved = |i: usize, d: f64| {
        let mut b = a.clone();
        b[i] += d;
        p.cost(&a, &b)
    };
    let g = 9.81;
    // mu M g per metre of translation, M = 35 + 4 x 10 kg, mu = 0.1 (kJ).
    assert!((moved(0, 1.0) - 0.1 * 75.0 * g / 1e3).abs() < 1e-12);
    assert!((moved(1, -2.0) - 2.0 * 0.1 * 75.0 * g / 1e3).abs() < 1e-12);
    // (m_body + 2 m_leg) g per metre of height.
    assert!((moved(2, 0.1) - 0.1 * 55.0 * g / 1e3).abs() < 1e-12);
    // mu M g r_leg per radian of yaw (M, per the errata), r_leg = 0.7 m.
    assert!((moved(3, 0.5) - 0.5 * 0.1 * 75.0 * g * 0.7 / 1e3).abs() < 1e-12);
    // mu m_leg g r_leg per radian of each hip, (r_leg / 2) m_leg g per radian of each thigh.
    assert!((moved(5, 1.0) - 0.1 * 10.0 * g * 0.7 / 1e3).abs() < 1e-12);
    assert!((moved(10, -1.0) - 0.35 * 10.0 * g / 1e3).abs() < 1e-12);
    // The split of a path's cost by sub-space sums to its cost (Fig. 7.5).
    let mut b = a.clone();
    b[0] += 1.0;
    b[3] += 0.3;
    b[6] -= 0.4;
    let split = p.cost_by_subspace(&[a.clone(), b.clone()]);
    assert!((split.total() - p.cost(&a, &b)).abs() < 1e-12);
}

#[test]
fn every_thesis_environment_poses_a_valid_problem() {
    for name in [
        "gauntlet",
        "alternatives",
        "mars_lab_corridors",
        "mars_lab_tunnels",
        "mars_lab_boxes",
        "spin_to_win",
    ] {
        let p = problem(name, None, vec![]);
        let w = p.waypoint(p.start());
        assert!(w.raised_leg.is_none(), "{name}");
        // The thighs put every wheel on the floor: the thigh solve of the kinematics crate.
        assert!(
            w.thighs
                .iter()
                .all(|t| (-24.0..=65.0).contains(&t.to_degrees())),
            "{name}"
        );
    }
    // Table 7.1.
    let boxes = world("mars_lab_boxes").planning.unwrap();
    assert_eq!(boxes.start.position, [4.5, 4.0, 0.7]);
    assert_eq!(boxes.goal.position, [16.5, 4.0, 0.7]);
    assert_eq!(boxes.samples, 10_000);
    assert_eq!(boxes.sub_samples, 5_000);
    assert!((boxes.beta_min.to_degrees() - 23.0).abs() < 1e-12);
}

#[test]
fn a_leg_that_hits_a_step_is_raised_by_feedback_sampling() {
    // The front-right wheel (leg 4) over Corridors' Base step: every state there is invalid
    // with the wheels down; with feedback sampling some hip settings hold beta on the other
    // three legs and the state comes back with leg 4 raised to q_U min.
    let with = problem("mars_lab_corridors", Some(true), vec![]);
    let without = problem("mars_lab_corridors", Some(false), vec![]);
    let mut r = rng(4);
    let mut raised = 0;
    for _ in 0..4000 {
        let mut x = vec![0.0; 13];
        with.space().sample_uniform(&mut r, &mut x);
        let sampled = [6.386, 3.6, 0.6, 0.0, x[4], x[5], x[6], 0.0];
        assert!(complete(&without, sampled).is_none());
        if let Some(s) = complete(&with, sampled) {
            let w = with.waypoint(&s);
            assert_eq!(w.raised_leg, Some(3));
            assert!((w.thighs[3].to_degrees() + 24.0).abs() < 1e-9);
            raised += 1;
        }
    }
    assert!(raised > 0, "no stable tripod found");
}

#[test]
fn a_narrow_passage_needs_the_legs_folded() {
    // Gauntlet's 1 m passage between low walls at x = 10.5 m: with the hips at 0 the front
    // wheels (0.614 m ahead, 0.614 m to either side) cannot enter it; folded along the body
    // (wheels 0.27 m either side) they can.
    let p = problem("gauntlet", None, vec![]);
    assert!(complete(&p, [10.5 - 0.614, 7.0, 0.55, 0.0, 0.0, 0.0, 0.0, 0.0]).is_none());
    let fold = 50f64.to_radians();
    assert!(complete(&p, [9.7, 7.0, 0.55, 0.0, -fold, fold, -fold, fold]).is_some());
}

#[test]
fn spin_to_win_cannot_turn_inside_its_passage() {
    // Half-way through a turn (yaw 45 deg; the square body is the same at 0 and 90 deg) nothing
    // fits in the passage, whatever the hips and the height.
    let p = problem("spin_to_win", None, vec![]);
    let mut r = rng(9);
    let mut x = vec![0.0; 13];
    for _ in 0..3000 {
        p.space().sample_uniform(&mut r, &mut x);
        let sampled = [
            8.6,
            3.0,
            x[2],
            std::f64::consts::FRAC_PI_4,
            x[4],
            x[5],
            x[6],
            x[7],
        ];
        assert!(complete(&p, sampled).is_none());
    }
}

#[test]
fn alternatives_offers_two_homotopy_classes_to_the_sub_space_search() {
    let p = problem("alternatives", None, vec![]);
    let o = plan(
        &p,
        PlannerKind::Hbfmt,
        &PlannerConfig {
            samples: 200,
            sub_samples: 1000,
            r_singe: 3.0,
            r_tunnel: 0.75,
            seed: 1,
            ..PlannerConfig::default()
        },
    );
    assert!(
        o.subspace_paths >= 2,
        "{} sub-space paths",
        o.subspace_paths
    );
}

#[test]
fn corridors_s_is_an_unbroken_step_from_wall_to_wall() {
    // Each part touches the next, so no wheel can drive round it: every wheel must be lifted.
    use parry3d_f64::bounding_volume::BoundingVolume;
    let w = world("mars_lab_corridors");
    let aabb = |name: &str| {
        let o = w.obstacles.iter().find(|o| o.name == name).expect(name);
        o.shape(0.0).compute_aabb(&o.pose()).loosened(1e-9)
    };
    let chain = [
        "corridor wall south",
        "S base",
        "S middle",
        "S top",
        "corridor wall north",
    ];
    for pair in chain.windows(2) {
        assert!(aabb(pair[0]).intersects(&aabb(pair[1])), "{pair:?}");
    }
    // A step the wheels cannot drive up, and the rover's body can pass over.
    for part in &chain[1..4] {
        assert!((aabb(part).maxs.z - 0.2).abs() < 1e-6, "{part}");
    }
}

#[test]
fn trial_61_crosses_corridors_raising_every_leg_with_hips_1_and_4_fixed() {
    // Sec. 7.1, trial 61: q_H1 = q_H4 = 0, beta >= 14.3 deg, r_tunnel 0.2 kJ, r_singe 2 m,
    // l = 0.2 (fewer samples than the thesis's 10,000 / 5,000, to keep the suite short).
    let fixed = vec![("q_h1".to_string(), 0.0), ("q_h4".to_string(), 0.0)];
    let w = world("mars_lab_corridors");
    let setup = w.planning.clone().unwrap();
    let options = RoverOptions {
        beta_min: 14.3f64.to_radians(),
        feedback_sampling: true,
        xy_range: Some([setup.x_range, setup.y_range]),
        z_range: setup.z_range,
        fixed,
        ..RoverOptions::default()
    };
    let p = RoverProblem::new(&w, &setup.start, &setup.goal, options).unwrap();
    let c = PlannerConfig {
        samples: 3000,
        sub_samples: 2000,
        r_singe: 2.0,
        r_tunnel: 0.2,
        ell: 0.2,
        seed: 3,
        ..PlannerConfig::default()
    };
    let o = plan(&p, PlannerKind::Hbfmt, &c);
    assert!(o.success);
    let mut raised = [false; 4];
    for s in &o.path {
        let w = p.waypoint(s);
        assert!(w.hips[0].to_degrees().abs() <= 0.1 + 1e-9);
        assert!(w.hips[3].to_degrees().abs() <= 0.1 + 1e-9);
        if let Some(leg) = w.raised_leg {
            raised[leg] = true;
            assert!((w.thighs[leg].to_degrees() + 24.0).abs() < 1e-9);
        }
    }
    assert_eq!(raised, [true; 4], "every wheel is lifted over the S");
    let again = plan(&p, PlannerKind::Hbfmt, &c);
    let bits =
        |p: &Vec<Vec<f64>>| -> Vec<u64> { p.iter().flatten().map(|v| v.to_bits()).collect() };
    assert_eq!(bits(&o.path), bits(&again.path));
    assert_eq!(o.counters, again.counters);
}

#[test]
fn an_endpoint_inside_an_obstacle_is_refused_with_the_reason() {
    let w = world("mars_lab_boxes");
    let mut start = w.planning.clone().unwrap().start;
    start.position = [6.2, 3.1, 0.7]; // on box 1
    let goal = w.planning.clone().unwrap().goal;
    let err = RoverProblem::new(&w, &start, &goal, RoverOptions::default())
        .err()
        .expect("refused");
    assert!(
        err.to_string().contains("start state is not valid"),
        "{err}"
    );
}
