//! Defects of the planner found by review, each pinned: the time limit holds for every planner
//! and option, hip limits hold, a motion's checks bound every part's motion, and informed
//! sampling draws from the informed set itself.

use std::time::Instant;

use mammoth_kinematics::{BodyPose, LegJoints, RoverGeometry, RoverState};
use mammoth_planner::informed::{DrawCount, InformedSet};
use mammoth_planner::{
    Deadline, PartReach, PlannerConfig, PlannerKind, Problem, RoverOptions, RoverProblem,
    RoverProblemError, plan, rng,
};
use mammoth_world::World;
use proptest::prelude::*;

fn world(name: &str) -> World {
    World::load(format!(
        "{}/../../worlds/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn problem(
    name: &str,
    change: impl FnOnce(&mut RoverOptions),
) -> Result<RoverProblem, RoverProblemError> {
    let w = world(name);
    let p = w.planning.clone().expect("a [planning] section");
    let mut options = RoverOptions {
        beta_min: p.beta_min,
        feedback_sampling: p.feedback_sampling,
        obstacle_margin: p.obstacle_margin,
        xy_range: Some([p.x_range, p.y_range]),
        z_range: p.z_range,
        yaw_range: p.yaw_range,
        hip_range: p.hip_range,
        ..RoverOptions::default()
    };
    change(&mut options);
    RoverProblem::new(&w, &p.start, &p.goal, options)
}

#[test]
// 25 % for the VM's drift: the roadmap now looks at the clock while indexing its samples and
// between blocks of at most 16,384 neighbours, and BFMT* stops within 0.04 s of a 1 s limit
// (2026-12-18, four runs of this file); it had overshot by 0.31 s in a full `cargo test`, its
// 200,000 samples drawn just inside the limit and then indexed (0.17 s) and their neighbourhoods
// found 256 nodes of 1,062 neighbours at a time (0.09 s) unchecked.
fn every_planner_stops_within_25_percent_of_its_time_limit_whatever_the_options() {
    // Far more samples than the limit allows, a tunnel so wide that nearly every biased draw
    // leaves the bounds, a fixed body height that a Gaussian draw of z almost never meets, and
    // feedback sampling: each of these once kept a planner running far past its limit.
    let limit = 1.0;
    type Case = (&'static str, PlannerKind, f64, Vec<(String, f64)>, bool);
    let cases: Vec<Case> = vec![
        ("plain", PlannerKind::Hbfmt, 0.2, vec![], false),
        ("wide tunnel", PlannerKind::Hbfmt, 1e6, vec![], false),
        (
            "fixed z",
            PlannerKind::Hbfmt,
            0.2,
            vec![("z".into(), 0.55)],
            false,
        ),
        ("feedback", PlannerKind::Hbfmt, 0.2, vec![], true),
        ("plain", PlannerKind::Bfmt, 0.2, vec![], false),
        ("plain", PlannerKind::Fmt, 0.2, vec![], true),
        ("plain", PlannerKind::RrtStar, 0.2, vec![], false),
        ("plain", PlannerKind::InformedRrtStar, 0.2, vec![], false),
        (
            "plain",
            PlannerKind::BitStar,
            0.2,
            vec![("q_h1".into(), 0.0)],
            false,
        ),
    ];
    for (what, kind, r_tunnel, fixed, feedback) in cases {
        let p = problem("gauntlet", |o| {
            o.fixed = fixed.clone();
            o.feedback_sampling = feedback;
        })
        .unwrap();
        let config = PlannerConfig {
            samples: 200_000,
            sub_samples: 100_000,
            r_tunnel,
            time_limit_s: Some(limit),
            threads: 2,
            ..PlannerConfig::default()
        };
        let start = Instant::now();
        let outcome = plan(&p, kind, &config);
        let took = start.elapsed().as_secs_f64();
        println!(
            "{} ({what}): {took:.3} s, reported {:.3} s",
            kind.name(),
            outcome.time_s
        );
        assert!(
            took <= 1.25 * limit,
            "{} ({what}) took {took} s",
            kind.name()
        );
    }
}

#[test]
fn hip_ranges_and_fixes_beyond_the_joint_limits_are_refused_or_kept_inside() {
    let beyond = problem("gauntlet", |o| {
        o.hip_range = [-140f64.to_radians(), 135f64.to_radians()];
    });
    assert!(matches!(
        beyond.err(),
        Some(RoverProblemError::BeyondLimits { .. })
    ));
    // A hip fixed at its limit is sampled on the limit's inner side only.
    let p = problem("gauntlet", |o| {
        o.fixed = vec![("q_h1".into(), 135f64.to_radians())]
    })
    .unwrap();
    let mut r = rng(5);
    let mut x = vec![0.0; p.state_len()];
    for _ in 0..2000 {
        p.space().sample_uniform(&mut r, &mut x);
        assert!(x[4] <= 135f64.to_radians() + 1e-12, "{}", x[4].to_degrees());
        assert!(x[4] >= 134.9f64.to_radians() - 1e-12);
    }
}

/// Every point whose motion the parts' boxes follow: the frame origins of each leg and the
/// wheel's rim, at a complete rover state (x, y, z, yaw, hips, thighs).
fn part_points(g: &RoverGeometry, s: &[f64]) -> Vec<nalgebra::Vector3<f64>> {
    let legs = std::array::from_fn(|leg| LegJoints {
        hip: s[4 + leg],
        thigh: s[8 + leg],
        steer: 0.0,
        contact_angle: 0.0,
    });
    let state = RoverState {
        pose: BodyPose::new(s[0], s[1], s[2], 0.0, 0.0, s[3]),
        legs,
    };
    let f = g.forward_kinematics(&state);
    let mut points = vec![f.body.position];
    for leg in &f.legs {
        for frame in [
            &leg.hip,
            &leg.upper_thigh,
            &leg.lower_thigh,
            &leg.steering,
            &leg.wheel,
        ] {
            points.push(frame.position);
        }
        // The rim: the wheel's centre plus its radius along the wheel frame's x and y.
        for (cx, cy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let r = leg.wheel.rotation * nalgebra::Vector3::new(cx, cy, 0.0) * g.wheel_radius;
            points.push(leg.wheel.position + r);
        }
    }
    points
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn no_part_moves_further_than_the_motion_bound(
        a in prop::collection::vec(-1.0f64..1.0, 12),
        b in prop::collection::vec(-1.0f64..1.0, 12),
    ) {
        let g = RoverGeometry::mammoth();
        let reach = PartReach::of(&g);
        let p = problem("gauntlet", |_| {}).unwrap();
        // States: x, y, z, yaw anywhere; hips within ±135 deg; thighs within their limits.
        let state = |v: &[f64]| {
            let mut s = vec![0.0; 12];
            s[0] = 5.0 + v[0];
            s[1] = 4.0 + v[1];
            s[2] = 0.5 + 0.2 * v[2];
            s[3] = std::f64::consts::PI * v[3];
            for leg in 0..4 {
                s[4 + leg] = 135f64.to_radians() * v[4 + leg];
                s[8 + leg] = 20f64.to_radians() + 44f64.to_radians() * v[8 + leg];
            }
            s
        };
        let (sa, sb) = (state(&a), state(&b));
        let bound = reach.motion_bound(p.space(), &sa, &sb);
        let start = part_points(&g, &sa);
        for k in 1..=20 {
            let t = k as f64 / 20.0;
            let mut s = vec![0.0; 12];
            p.space().interpolate(&sa[..8], &sb[..8], t, &mut s[..8]);
            for i in 8..12 {
                s[i] = sa[i] + t * (sb[i] - sa[i]);
            }
            for (p0, p1) in start.iter().zip(part_points(&g, &s)) {
                prop_assert!((p1 - p0).norm() <= bound + 1e-9, "moved {} > {}", (p1 - p0).norm(), bound);
            }
        }
    }
}

#[test]
fn informed_samples_come_from_the_informed_set_uniformly_and_cheaply() {
    let p = problem("gauntlet", |_| {}).unwrap();
    let space = p.space();
    let set = InformedSet::new(&p);
    let deadline = Deadline::new(None);
    let d = space.dim();
    let h = |x: &[f64]| space.distance(p.start(), x) + space.distance(x, p.goal());
    let mut x = vec![0.0; p.state_len()];
    // Acceptance against plain rejection from the whole space, as the set shrinks.
    for factor in [1.3, 1.1, 1.02] {
        let best = factor * set.least();
        let mut r = rng(11);
        let mut count = DrawCount::default();
        for _ in 0..2_000 {
            assert!(set.sample(&p, &mut r, best, &mut x, &deadline, &mut count));
            assert!(h(&x[..d]) < best && space.contains(&x[..d]));
        }
        let mut r = rng(12);
        let tries = 1_000_000;
        let hits = (0..tries)
            .filter(|_| {
                space.sample_uniform(&mut r, &mut x);
                h(&x[..d]) < best
            })
            .count();
        let direct = count.accepted as f64 / count.drawn as f64;
        let plain = hits as f64 / tries as f64;
        println!(
            "c = {factor} c_min: informed draws accepted {:.2} %, uniform draws {:.4} %",
            100.0 * direct,
            100.0 * plain
        );
        assert!(direct > plain, "{direct} vs {plain}");
        // The figures BENCHMARKS.md quotes (seeded draws: they repeat).
        let (lo, hi) = match factor {
            1.3 => (0.08, 0.13),
            1.1 => (0.01, 0.025),
            _ => (1e-4, 2e-3),
        };
        assert!((lo..hi).contains(&direct), "{factor}: {direct}");
    }
    // The same distribution as plain rejection: ten bins of x, each within 1.5 points.
    let best = 1.3 * set.least();
    let mut r = rng(13);
    let mut count = DrawCount::default();
    let direct: Vec<f64> = (0..20_000)
        .map(|_| {
            assert!(set.sample(&p, &mut r, best, &mut x, &deadline, &mut count));
            x[0]
        })
        .collect();
    let mut r = rng(14);
    let mut uniform = Vec::new();
    while uniform.len() < 20_000 {
        space.sample_uniform(&mut r, &mut x);
        if h(&x[..d]) < best {
            uniform.push(x[0]);
        }
    }
    let (lo, hi) = (space.dims()[0].lo, space.dims()[0].hi);
    let hist = |v: &[f64]| {
        let mut b = [0.0; 10];
        for &x in v {
            b[(((x - lo) / (hi - lo) * 10.0) as usize).min(9)] += 1.0 / v.len() as f64;
        }
        b
    };
    let (a, b) = (hist(&direct), hist(&uniform));
    for k in 0..10 {
        assert!(
            (a[k] - b[k]).abs() < 0.015,
            "bin {k}: {:.4} vs {:.4}",
            a[k],
            b[k]
        );
    }
}
