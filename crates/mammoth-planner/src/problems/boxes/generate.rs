//! The shipped abstract problems, each generated from a seed (`mammoth problem ...`).

use rand::RngExt;
use rand::seq::SliceRandom;

use super::file::{BOX_PROBLEM_FORMAT, BoxProblemFile, ObstacleBox};

/// Wall thickness of [`maze`] (cells are 1 wide).
const WALL: f64 = 0.1;
/// Share of a maze's inner walls taken out after it is carved, so that it has loops and more
/// than one way through (a perfect maze has exactly one, and nothing to optimise).
const BRAID: f64 = 0.1;

/// A 2-D maze of `cells` x `cells` unit cells in [0, cells]^2: a maze carved by a randomised
/// depth-first search from the first cell, a tenth of the remaining inner walls taken out,
/// each wall a box 0.1 thick; from the centre of the first cell to the centre of the last,
/// motions checked every 0.01.
pub fn maze(cells: usize, seed: u64) -> BoxProblemFile {
    let n = cells.max(2);
    let mut rng = crate::rng(seed);
    // open_east[i][j]: the wall between (i, j) and (i + 1, j) is gone; open_north likewise.
    let mut open_east = vec![vec![false; n]; n];
    let mut open_north = vec![vec![false; n]; n];
    let mut seen = vec![vec![false; n]; n];
    let mut stack = vec![(0usize, 0usize)];
    seen[0][0] = true;
    while let Some(&(i, j)) = stack.last() {
        let mut next: Vec<(usize, usize)> = [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .map(|&(di, dj)| (i as i64 + di, j as i64 + dj))
            .filter(|&(a, b)| (0..n as i64).contains(&a) && (0..n as i64).contains(&b))
            .map(|(a, b)| (a as usize, b as usize))
            .filter(|&(a, b)| !seen[a][b])
            .collect();
        if next.is_empty() {
            stack.pop();
            continue;
        }
        next.shuffle(&mut rng);
        let (a, b) = next[0];
        match (a.cmp(&i), b.cmp(&j)) {
            (std::cmp::Ordering::Greater, _) => open_east[i][j] = true,
            (std::cmp::Ordering::Less, _) => open_east[a][b] = true,
            (_, std::cmp::Ordering::Greater) => open_north[i][j] = true,
            _ => open_north[a][b] = true,
        }
        seen[a][b] = true;
        stack.push((a, b));
    }
    let size = n as f64;
    let h = 0.5 * WALL;
    let mut obstacles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (i as f64, j as f64);
            if i + 1 < n && !open_east[i][j] && rng.random::<f64>() >= BRAID {
                obstacles.push(ObstacleBox {
                    min: vec![x + 1.0 - h, (y - h).max(0.0)],
                    max: vec![x + 1.0 + h, (y + 1.0 + h).min(size)],
                });
            }
            if j + 1 < n && !open_north[i][j] && rng.random::<f64>() >= BRAID {
                obstacles.push(ObstacleBox {
                    min: vec![(x - h).max(0.0), y + 1.0 - h],
                    max: vec![(x + 1.0 + h).min(size), y + 1.0 + h],
                });
            }
        }
    }
    BoxProblemFile {
        format: BOX_PROBLEM_FORMAT.into(),
        name: format!("maze-{n}x{n}-seed{seed}"),
        generator: Some(format!("mammoth problem maze --cells {n} --seed {seed}")),
        lower: vec![0.0, 0.0],
        upper: vec![size, size],
        start: vec![0.5, 0.5],
        goal: vec![size - 0.5, size - 0.5],
        resolution: 0.01,
        obstacles,
    }
}

/// A cluttered unit hypercube [0, 1]^dim from 0.1 in every coordinate to 0.9: `count` boxes,
/// each bounded in two or three axes drawn at random (widths 0.15 to 0.35) and spanning the
/// others, every second one centred near the start-goal diagonal so that the straight line is
/// blocked; boxes holding the start or the goal are drawn again. Motions checked every 0.01.
pub fn cluttered_hypercube(dim: usize, count: usize, seed: u64) -> BoxProblemFile {
    let d = dim.clamp(2, 16);
    let mut rng = crate::rng(seed);
    let start = vec![0.1; d];
    let goal = vec![0.9; d];
    let mut obstacles = Vec::with_capacity(count);
    let mut axes: Vec<usize> = (0..d).collect();
    while obstacles.len() < count {
        let bounded = if d == 2 { 2 } else { rng.random_range(2..=3) };
        axes.shuffle(&mut rng);
        let on_diagonal = obstacles.len() % 2 == 0;
        let t = rng.random_range(0.2..0.8);
        let mut min = vec![0.0; d];
        let mut max = vec![1.0; d];
        for &i in &axes[..bounded] {
            let width = rng.random_range(0.15..0.35);
            let centre = if on_diagonal {
                0.1 + 0.8 * t + rng.random_range(-0.1..0.1)
            } else {
                rng.random::<f64>()
            };
            min[i] = (centre - 0.5 * width).max(0.0);
            max[i] = (centre + 0.5 * width).min(1.0);
        }
        let holds = |p: &[f64]| (0..d).all(|i| min[i] <= p[i] && p[i] <= max[i]);
        if !holds(&start) && !holds(&goal) {
            obstacles.push(ObstacleBox { min, max });
        }
    }
    BoxProblemFile {
        format: BOX_PROBLEM_FORMAT.into(),
        name: format!("cluttered-{d}d-seed{seed}"),
        generator: Some(format!(
            "mammoth problem cluttered --dim {d} --obstacles {count} --seed {seed}"
        )),
        lower: vec![0.0; d],
        upper: vec![1.0; d],
        start,
        goal,
        resolution: 0.01,
        obstacles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MotionValidator, Problem};

    #[test]
    fn generated_problems_are_valid_and_one_seed_is_one_problem() {
        for f in [
            maze(8, 3),
            cluttered_hypercube(8, 40, 1),
            cluttered_hypercube(16, 40, 2),
        ] {
            f.check().unwrap();
        }
        assert_eq!(maze(8, 3), maze(8, 3));
        assert_ne!(maze(8, 3), maze(8, 4));
        assert_eq!(cluttered_hypercube(8, 40, 1), cluttered_hypercube(8, 40, 1));
    }

    #[test]
    fn the_straight_line_is_blocked() {
        for f in [
            maze(8, 3),
            cluttered_hypercube(8, 40, 1),
            cluttered_hypercube(16, 40, 2),
        ] {
            let p = f.problem().unwrap();
            let mut c = crate::Counters::default();
            assert!(!p.motion_valid(p.start(), p.goal(), &mut c), "{}", f.name);
        }
    }
}
