//! Touches: every contact of a rover link with an obstacle or a wall, and of a link other than
//! a wheel with the ground, as episodes (which link, which part of the world, from when to when,
//! the peak contact force). They are what a plan that clips an obstacle, or a rover that tips
//! onto its body or a thigh, leaves in the physics.

use mammoth_world::ShapeRole;
// parry's map (foldhash): a step looks up its contacts' colliders about 16 times, and std's
// SipHash took 0.7 % of a step's instructions; only `get` and `insert` are used, no iteration.
use rapier3d_f64::parry::utils::hashmap::HashMap;
use rapier3d_f64::prelude::ColliderHandle;
use serde::Serialize;

/// Contacts of the same link and part less than this apart (s) are one touch.
pub const TOUCH_GAP_S: f64 = 0.1;

/// What a link touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TouchKind {
    /// An obstacle of the world file.
    Obstacle,
    /// A wall.
    Wall,
    /// The floor or the terrain, with a link other than a wheel.
    Ground,
}

/// One touch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Touch {
    /// The rover link (URDF name).
    pub link: String,
    /// The part of the world (its name in the world file, `floor`, a patch's name).
    pub part: String,
    /// What the part is.
    pub kind: TouchKind,
    /// First contact (s).
    pub start_s: f64,
    /// Last contact (s).
    pub end_s: f64,
    /// Largest total contact force in any step (N).
    pub peak_force_n: f64,
}

/// Turns rapier's contact forces into touches.
#[derive(Clone, Debug, Default)]
pub struct TouchLog {
    /// Link index of each rover collider, and whether the link is a wheel.
    rover: HashMap<ColliderHandle, (usize, bool)>,
    /// Index into `parts` of each fixed collider.
    fixed: HashMap<ColliderHandle, usize>,
    links: Vec<String>,
    parts: Vec<(String, ShapeRole)>,
    /// The open touch of each (link, part).
    open: HashMap<(usize, usize), usize>,
    touches: Vec<Touch>,
}

impl TouchLog {
    /// A log for rover colliders `rover` (collider, link index) with links `links` (names), and
    /// the world's fixed parts.
    pub fn new(
        rover: impl IntoIterator<Item = (ColliderHandle, usize)>,
        links: Vec<String>,
        fixed: &[crate::twin::physics_world::FixedPart],
    ) -> Self {
        let rover = rover
            .into_iter()
            .map(|(c, link)| (c, (link, links[link].ends_with("_wheel"))))
            .collect();
        Self {
            rover,
            fixed: fixed
                .iter()
                .enumerate()
                .map(|(i, p)| (p.collider, i))
                .collect(),
            links,
            parts: fixed.iter().map(|p| (p.name.clone(), p.role)).collect(),
            open: HashMap::default(),
            touches: Vec::new(),
        }
    }

    /// Account for one step's contact forces at time `t` (s).
    pub fn record(
        &mut self,
        t: f64,
        forces: impl Iterator<Item = (ColliderHandle, ColliderHandle, f64)>,
    ) {
        for (a, b, force) in forces {
            let (ours, theirs) = match (self.rover.get(&a), self.fixed.get(&b)) {
                (Some(&o), Some(&f)) => (o, f),
                _ => match (self.rover.get(&b), self.fixed.get(&a)) {
                    (Some(&o), Some(&f)) => (o, f),
                    _ => continue,
                },
            };
            let ((link, is_wheel), part) = (ours, theirs);
            let kind = match self.parts[part].1 {
                ShapeRole::Obstacle => TouchKind::Obstacle,
                ShapeRole::Wall => TouchKind::Wall,
                ShapeRole::Floor | ShapeRole::Terrain if is_wheel => continue,
                ShapeRole::Floor | ShapeRole::Terrain => TouchKind::Ground,
            };
            match self.open.get(&(link, part)) {
                Some(&i) if t - self.touches[i].end_s <= TOUCH_GAP_S => {
                    let touch = &mut self.touches[i];
                    touch.end_s = t;
                    touch.peak_force_n = touch.peak_force_n.max(force);
                }
                _ => {
                    self.open.insert((link, part), self.touches.len());
                    self.touches.push(Touch {
                        link: self.links[link].clone(),
                        part: self.parts[part].0.clone(),
                        kind,
                        start_s: t,
                        end_s: t,
                        peak_force_n: force,
                    });
                }
            }
        }
    }

    /// Every touch so far, in the order they began.
    pub fn touches(&self) -> &[Touch] {
        &self.touches
    }
}
