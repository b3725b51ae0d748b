//! Which wheel-ground contacts the solver handles: on deformable soil the tyre meets the ground
//! through [`super::wheel_soil`], so rapier's rigid contact between a tyre and the floor or a
//! terrain patch is dropped there; on rigid soil, obstacles and walls it stays.

use mammoth_world::{Soil, SoilMap};
use rapier3d_f64::prelude::*;

/// A rapier contact-pair filter for the tyres on the world's soils.
pub struct SoilContactFilter {
    /// The tyres' colliders.
    pub tyres: Vec<ColliderHandle>,
    /// The ground's colliders (floor pieces and terrain patches), which carry
    /// [`ActiveHooks::FILTER_CONTACT_PAIRS`].
    pub ground: Vec<ColliderHandle>,
    /// The world's soils.
    pub soil: SoilMap,
}

impl PhysicsHooks for SoilContactFilter {
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        let (a, b) = (context.collider1, context.collider2);
        let tyre = if self.ground.contains(&a) && self.tyres.contains(&b) {
            b
        } else if self.ground.contains(&b) && self.tyres.contains(&a) {
            a
        } else {
            return Some(SolverFlags::COMPUTE_RIGID_IMPULSES);
        };
        let at = context.colliders.get(tyre)?.position().translation;
        match self.soil.at(at.x, at.y) {
            Soil::Rigid => Some(SolverFlags::COMPUTE_RIGID_IMPULSES),
            Soil::Deformable(_) => None,
        }
    }
}
