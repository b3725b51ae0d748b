//! The rapier world: the sets, the pipeline and the fixed colliders of a [`World`].

use mammoth_world::{ShapeRole, World};

use crate::twin::terramechanics::SoilContactFilter;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;

/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// The physics step: 500 Hz. It is the slowest rate that keeps the explicit servo loops (about
/// 15 Hz velocity bandwidth on the reflected rotor inertia) and the wheel-soil contacts well
/// resolved, and it divides into the bus periods (20 Hz rotary = 25 steps, 10 Hz linear = 50).
pub const PHYSICS_DT: f64 = 0.002;

/// A fixed collider of the world, with the name and role of the part it comes from.
#[derive(Clone, Debug)]
pub struct FixedPart {
    /// Its collider.
    pub collider: ColliderHandle,
    /// The part's name (an obstacle's, a wall's, `floor`, a terrain patch's).
    pub name: String,
    /// What it is.
    pub role: ShapeRole,
}

/// The contact forces rapier reports during a step (colliders with
/// [`ActiveEvents::CONTACT_FORCE_EVENTS`]: every fixed part of the world), as (collider,
/// collider, total force N).
#[derive(Default)]
struct ForceLog(std::sync::Mutex<Vec<(ColliderHandle, ColliderHandle, f64)>>);

impl EventHandler for ForceLog {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
    }

    fn handle_contact_force_event(
        &self,
        _dt: f64,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        pair: &ContactPair,
        total_force_magnitude: f64,
    ) {
        if let Ok(mut log) = self.0.lock() {
            log.push((pair.collider1, pair.collider2, total_force_magnitude));
        }
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// A body's contact with the world's fixed parts over one step (see
/// [`PhysicsWorld::ground_contact`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundContact {
    /// Load-weighted contact point (m).
    pub point: Vector,
    /// The normal into the body (unit).
    pub normal: Vector,
    /// Normal force (N).
    pub load: f64,
    /// Friction coefficient of the fixed part(s) touched, load-weighted.
    pub friction: f64,
    /// The body's velocity at the point (m/s).
    pub velocity: Vector,
    /// The body's centre-of-mass velocity (m/s).
    pub centre_velocity: Vector,
}

/// Everything rapier needs, owned together.
pub struct PhysicsWorld {
    /// Rigid bodies.
    pub bodies: RigidBodySet,
    /// Colliders.
    pub colliders: ColliderSet,
    /// Impulse joints (unused by the rover, kept for the pipeline).
    pub impulse_joints: ImpulseJointSet,
    /// Multibody joints: the rover.
    pub multibodies: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    ccd: CCDSolver,
    /// Solver parameters.
    pub parameters: IntegrationParameters,
    /// The world's fixed parts, in the order they were added.
    pub fixed: Vec<FixedPart>,
    forces: ForceLog,
    tyre_filter: Option<SoilContactFilter>,
}

impl PhysicsWorld {
    /// An empty world stepping at `dt` (s).
    pub fn new(dt: f64) -> Self {
        let parameters = IntegrationParameters {
            dt,
            // One substep at 500 Hz: the multibody's mass matrix is rebuilt per substep and
            // dominates the cost; more substeps did not change the standing or driving results.
            num_solver_iterations: 1,
            // Let the tyres sink at most 1 mm into the ground before the solver pushes back.
            normalized_allowed_linear_error: 0.001,
            // The velocity-product (Coriolis, centripetal, gyroscopic) forces explicit, damping,
            // armature and the ballscrews' springs implicit, as MuJoCo's `implicitfast`: the
            // rover's links turn at a few rad/s (2.3 for the wheels at 22.1 RPM), so `dt` times
            // their rates is about 0.5 %, and the free accelerations reuse the constraints' tree
            // factorization instead of the Coriolis derivative and a dense LU (a quarter of a
            // step's instructions). `tests/closed_loop/twin_acceptance.rs` compares the two.
            multibody_implicit_coriolis: false,
            // No continuous collision detection: at 2 ms steps no part of the rover moves a
            // tenth of its thinnest collider (the 0.06 m thigh bars) per step below 3 m/s, and
            // every scenario gives the same bits without it.
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        };
        Self {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibodies: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            parameters,
            fixed: Vec::new(),
            forces: ForceLog::default(),
            tyre_filter: None,
        }
    }

    /// Add the world's floor, terrain patches, walls and obstacles as fixed colliders (as they
    /// are: the planner's inflation is its own margin); the terrain's friction is the world's
    /// wheel-soil coefficient. Each reports its contact forces ([`PhysicsWorld::drain_forces`]).
    pub fn add_world(&mut self, world: &World) {
        for shape in world.collision_shapes(0.0) {
            let friction = match shape.role {
                ShapeRole::Floor | ShapeRole::Terrain => world.terrain.friction,
                ShapeRole::Wall | ShapeRole::Obstacle => 0.6,
            };
            let collider = self.colliders.insert(
                ColliderBuilder::new(shape.shape)
                    .position(shape.pose)
                    .friction(friction)
                    .active_events(ActiveEvents::CONTACT_FORCE_EVENTS),
            );
            self.fixed.push(FixedPart {
                collider,
                name: shape.name,
                role: shape.role,
            });
        }
    }

    /// Hand the tyres' contacts with the ground on deformable soil to the soil model
    /// ([`SoilContactFilter`]).
    pub fn filter_tyres(&mut self, filter: SoilContactFilter) {
        for &c in &filter.ground {
            if let Some(collider) = self.colliders.get_mut(c) {
                collider.set_active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
            }
        }
        self.tyre_filter = Some(filter);
    }

    /// Advance by one step.
    pub fn step(&mut self) {
        let hooks: &dyn PhysicsHooks = match &self.tyre_filter {
            Some(filter) => filter,
            None => &(),
        };
        self.pipeline.step(
            Vector::new(0.0, 0.0, -GRAVITY),
            &self.parameters,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibodies,
            &mut self.soft_bodies,
            &mut self.ccd,
            hooks,
            &self.forces,
        );
    }

    /// The contact forces with the world's fixed parts since the last call, drained: (collider,
    /// collider, total force N) per touching pair and step.
    pub fn drain_forces(&mut self) -> std::vec::Drain<'_, (ColliderHandle, ColliderHandle, f64)> {
        let log = match self.forces.0.get_mut() {
            Ok(log) => log,
            Err(poisoned) => poisoned.into_inner(),
        };
        log.drain(..)
    }

    /// The least distance from the colliders of `body` to the world's fixed colliders, if one
    /// of them lies within `within` (m): 0 when touching.
    pub fn clearance(&self, body: RigidBodyHandle, within: f64) -> Option<f64> {
        let rb = self.bodies.get(body)?;
        let mut best: Option<f64> = None;
        for &handle in rb.colliders() {
            let Some(ours) = self.colliders.get(handle) else {
                continue;
            };
            let reach = ours.compute_aabb().loosened(within);
            for (_, other) in self.colliders.iter() {
                if other.parent().is_some() || !reach.intersects(&other.compute_aabb()) {
                    continue;
                }
                let Ok(d) = rapier3d_f64::parry::query::distance(
                    ours.position(),
                    ours.shape(),
                    other.position(),
                    other.shape(),
                ) else {
                    continue;
                };
                if d.distance <= within {
                    best = Some(best.map_or(d.distance, |b: f64| b.min(d.distance)));
                }
            }
        }
        best
    }

    /// `visit` every point of `body`'s colliders touching (within 1 mm) in the last step: the
    /// other collider, the contact normal into `body`, the point in the world (m) and the normal
    /// impulse it took (N s).
    fn for_each_touching_point(
        &self,
        body: RigidBodyHandle,
        mut visit: impl FnMut(&Collider, Vector, Vector, f64),
    ) {
        let Some(rb) = self.bodies.get(body) else {
            return;
        };
        for &collider in rb.colliders() {
            let Some(ours) = self.colliders.get(collider) else {
                continue;
            };
            for pair in self.narrow_phase.contact_pairs_with(collider) {
                let Some(rigid) = pair.rigid() else {
                    continue;
                };
                let ours_first = pair.collider1 == collider;
                let other = if ours_first {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let Some(theirs) = self.colliders.get(other) else {
                    continue;
                };
                for manifold in &rigid.manifolds {
                    // The manifold's normal points from collider 1 to collider 2.
                    let into_us = if ours_first {
                        -manifold.data.normal
                    } else {
                        manifold.data.normal
                    };
                    for point in manifold.points.iter().filter(|p| p.dist <= 1e-3) {
                        let local = if ours_first {
                            point.local_p1
                        } else {
                            point.local_p2
                        };
                        let at = ours.position().transform_point(local);
                        visit(theirs, into_us, at, point.data.impulse);
                    }
                }
            }
        }
    }

    /// The contact of `body` with the world's fixed parts in the last step, for the soil model:
    /// the load-weighted contact point (m), the normal into the body, the normal force (N), the
    /// fixed part's friction coefficient, the body's velocity at the point and at its centre of
    /// mass (m/s). `None` when it touches nothing fixed.
    pub fn ground_contact(&self, body: RigidBodyHandle) -> Option<GroundContact> {
        let (mut load, mut point, mut normal, mut friction) =
            (0.0, Vector::ZERO, Vector::ZERO, 0.0);
        self.for_each_touching_point(body, |theirs, into_us, at, impulse| {
            let f = impulse / self.parameters.dt;
            if theirs.parent().is_none() && f > 0.0 {
                point += at * f;
                normal += into_us * f;
                friction += theirs.friction() * f;
                load += f;
            }
        });
        if load <= 0.0 {
            return None;
        }
        let rb = self.bodies.get(body)?;
        let point = point / load;
        Some(GroundContact {
            point,
            normal: normal.normalize_or_zero(),
            load,
            friction: friction / load,
            velocity: rb.velocity_at_point(point),
            centre_velocity: rb.linvel(),
        })
    }

    /// The touching contact points of the colliders of `body` (world frame, m), each with the
    /// normal impulse it took in the last step (N s).
    pub fn contacts_of(&self, body: RigidBodyHandle) -> Vec<(Vector, f64)> {
        let mut out = Vec::new();
        self.for_each_touching_point(body, |_, _, at, impulse| out.push((at, impulse)));
        out
    }
}
