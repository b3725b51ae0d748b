//! The planners on problems whose answers are known: a point in a plane among rectangles.

use mammoth_planner::MotionValidator;
use mammoth_planner::{
    AxisBox, BoxProblem, PlannerConfig, PlannerKind, Problem, Termination, bfmt_star, plan,
};

/// A 10 m x 10 m plane with a wall from the floor to y = 7 m at x in [4.5, 5.5]; from (1, 1) to
/// (9, 1) the shortest path runs over the wall's two top corners.
fn wall_problem() -> (BoxProblem, f64) {
    let wall = AxisBox::rectangle([4.5, 0.0], [5.5, 7.0]);
    let p = BoxProblem::plane([10.0, 10.0], vec![wall], [1.0, 1.0], [9.0, 1.0]);
    let optimum = 2.0 * 3.5f64.hypot(6.0) + 1.0;
    (p, optimum)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

#[test]
fn the_fmt_family_comes_within_three_percent_of_the_optimum_at_20000_samples() {
    let (mut problem, optimum) = wall_problem();
    problem.hierarchical = true;
    for kind in [PlannerKind::Fmt, PlannerKind::Bfmt, PlannerKind::Hbfmt] {
        let costs: Vec<f64> = (0..20)
            .map(|seed| {
                let c = PlannerConfig {
                    samples: 20_000,
                    sub_samples: 1000,
                    r_singe: 1.0,
                    r_tunnel: 0.5,
                    seed,
                    ..PlannerConfig::default()
                };
                let o = plan(&problem, kind, &c);
                assert!(o.success, "{kind} seed {seed} found no path");
                // Never below the optimum: every path is a real path.
                assert!(o.cost >= optimum - 1e-9, "{kind}: {} < {optimum}", o.cost);
                o.cost
            })
            .collect();
        let m = median(costs);
        assert!(
            m <= 1.03 * optimum,
            "{kind}: median {m} vs optimum {optimum}"
        );
    }
}

#[test]
fn the_anytime_baselines_find_near_optimal_paths_with_enough_iterations() {
    let (problem, optimum) = wall_problem();
    for kind in [
        PlannerKind::RrtStar,
        PlannerKind::InformedRrtStar,
        PlannerKind::BitStar,
    ] {
        let c = PlannerConfig {
            samples: 5000,
            seed: 3,
            ..PlannerConfig::default()
        };
        let o = plan(&problem, kind, &c);
        assert!(o.success, "{kind} found no path");
        assert!(o.cost >= optimum - 1e-9);
        assert!(o.cost <= 1.05 * optimum, "{kind}: {} vs {optimum}", o.cost);
        // The anytime planners report their best cost over time, improving.
        assert!(!o.cost_history.is_empty());
        assert!(o.cost_history.windows(2).all(|w| w[1].1 < w[0].1));
        assert!((o.cost_history.last().unwrap().1 - o.cost).abs() < 1e-9);
    }
}

#[test]
fn every_planner_is_deterministic_for_its_seed() {
    let (mut problem, _) = wall_problem();
    problem.hierarchical = true;
    for kind in PlannerKind::ALL {
        let c = PlannerConfig {
            samples: 1500,
            seed: 11,
            threads: 2,
            ..PlannerConfig::default()
        };
        let a = plan(&problem, kind, &c);
        let b = plan(
            &problem,
            kind,
            &PlannerConfig {
                threads: 1,
                ..c.clone()
            },
        );
        assert!(a.success, "{kind}");
        let bits =
            |p: &Vec<Vec<f64>>| -> Vec<u64> { p.iter().flatten().map(|v| v.to_bits()).collect() };
        assert_eq!(bits(&a.path), bits(&b.path), "{kind}: paths differ");
        assert_eq!(a.cost.to_bits(), b.cost.to_bits());
        // The same work but for the neighbourhoods: one thread finds only those it needs.
        assert_eq!(a.counters.collision_checks, b.counters.collision_checks);
        assert_eq!(a.counters.sample_attempts, b.counters.sample_attempts);
        assert!(
            b.counters.nearest_queries <= a.counters.nearest_queries,
            "{kind}"
        );
        let other = plan(
            &problem,
            kind,
            &PlannerConfig {
                seed: 12,
                ..c.clone()
            },
        );
        assert_ne!(
            bits(&a.path),
            bits(&other.path),
            "{kind}: the seed changes nothing"
        );
    }
}

#[test]
fn paths_are_collision_free_at_a_finer_resolution_than_planned() {
    let (mut problem, _) = wall_problem();
    let o = plan(
        &problem,
        PlannerKind::Bfmt,
        &PlannerConfig {
            samples: 3000,
            seed: 5,
            ..PlannerConfig::default()
        },
    );
    assert!(o.success);
    assert_eq!(o.path.first().unwrap().as_slice(), problem.start());
    assert_eq!(o.path.last().unwrap().as_slice(), problem.goal());
    problem.resolution /= 10.0;
    let mut counters = Default::default();
    for w in o.path.windows(2) {
        assert!(problem.motion_valid(&w[0], &w[1], &mut counters));
    }
}

#[test]
fn exhaustive_bfmt_returns_one_path_per_homotopy_class() {
    // A block in the middle: over it or under it, two classes of equal cost.
    let block = AxisBox::rectangle([4.0, 3.0], [6.0, 7.0]);
    let problem = BoxProblem::plane([10.0, 10.0], vec![block], [1.0, 5.0], [9.0, 5.0]);
    let c = PlannerConfig {
        samples: 3000,
        seed: 2,
        r_singe: 1.5,
        ..PlannerConfig::default()
    };
    let best = bfmt_star(&problem, Termination::Best, &c);
    let first = bfmt_star(&problem, Termination::First, &c);
    assert!(best.success && first.success);
    // FIRST stops at the first meeting, which is never better than BEST's.
    assert!(first.cost >= best.cost - 1e-9);
    // HBFMT* runs the exhaustive search on its sub-space: here the plane itself.
    let mut h = problem.clone();
    h.hierarchical = true;
    let o = plan(
        &h,
        PlannerKind::Hbfmt,
        &PlannerConfig {
            sub_samples: 3000,
            ..c
        },
    );
    assert!(o.success);
    assert!(
        o.subspace_paths >= 2,
        "found {} sub-space paths",
        o.subspace_paths
    );
}

#[test]
fn an_enclosed_goal_is_a_failure_not_a_hang() {
    let walls = vec![
        AxisBox::rectangle([7.0, 7.0], [10.0, 7.5]),
        AxisBox::rectangle([7.0, 7.0], [7.5, 10.0]),
    ];
    let problem = BoxProblem::plane([10.0, 10.0], walls, [1.0, 1.0], [9.0, 9.0]);
    for kind in PlannerKind::ALL {
        let o = plan(
            &problem,
            kind,
            &PlannerConfig {
                samples: 800,
                seed: 1,
                time_limit_s: Some(5.0),
                ..PlannerConfig::default()
            },
        );
        assert!(!o.success, "{kind}");
        assert!(o.cost.is_infinite() && o.path.is_empty());
    }
}

/// Informed RRT*'s sampler on a Euclidean cost draws straight from the prolate hyperspheroid
/// (every candidate accepted where the spheroid lies inside the bounds), uniformly: the second
/// moments of a uniform n-ball's coordinates are 1/(n + 2) of its radius squared (a textbook
/// fact), so along the major axis a^2/(n + 2) and across it b^2/(n + 2).
#[test]
fn informed_samples_fill_the_prolate_hyperspheroid_uniformly() {
    use mammoth_planner::Deadline;
    use mammoth_planner::informed::{DrawCount, InformedSet};
    let n = 8;
    let p = BoxProblem::new(
        "cube",
        &[0.0; 8],
        &[1.0; 8],
        &[],
        &[0.3; 8],
        &[0.7; 8],
        0.01,
    );
    let set = InformedSet::new(&p);
    let c_min = 0.4 * (n as f64).sqrt();
    assert!((set.least() - c_min).abs() < 1e-12);
    let best = 1.05 * c_min;
    let (a, f) = (0.5 * best, 0.5 * c_min);
    let b = (a * a - f * f).sqrt();
    let mut rng = mammoth_planner::rng(3);
    let mut count = DrawCount::default();
    let mut x = vec![0.0; n];
    let draws = 40_000;
    let (mut along, mut across) = (0.0, 0.0);
    let axis = 1.0 / (n as f64).sqrt();
    for _ in 0..draws {
        assert!(set.sample(&p, &mut rng, best, &mut x, &Deadline::new(None), &mut count));
        let h = p.space().distance(p.start(), &x) + p.space().distance(&x, p.goal());
        assert!(h < best);
        let d: Vec<f64> = x.iter().map(|v| v - 0.5).collect();
        let u = d.iter().sum::<f64>() * axis;
        along += u * u;
        // Across: the component along (1, -1, 0, ...) / sqrt 2, which is orthogonal to the axis.
        let w = (d[0] - d[1]) / 2f64.sqrt();
        across += w * w;
    }
    assert_eq!(count.accepted, count.drawn, "no candidate rejected");
    let (along, across) = (along / draws as f64, across / draws as f64);
    let want = |r: f64| r * r / (n as f64 + 2.0);
    assert!(
        (along / want(a) - 1.0).abs() < 0.03,
        "{along} vs {}",
        want(a)
    );
    assert!(
        (across / want(b) - 1.0).abs() < 0.03,
        "{across} vs {}",
        want(b)
    );
}
