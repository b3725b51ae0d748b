//! One full-rover evaluation: the four legs' frames and contact Jacobians, the centre of mass and
//! beta. Target (issue 2): at most 2 us on the project's 2-core CI machine. Run with
//! `cargo bench -p mammoth-kinematics --bench full_rover`; the measured figure is in BENCHMARKS.md.

use criterion::{Criterion, criterion_group, criterion_main};
use mammoth_kinematics::{BodyPose, ContactSet, LegJoints, RoverGeometry, RoverState};
use std::hint::black_box;

fn full_rover(c: &mut Criterion) {
    let g = RoverGeometry::mammoth();
    let deg = f64::to_radians;
    let mut state = RoverState::uniform(
        BodyPose::new(4.5, 4.0, 0.7, deg(3.0), deg(-2.0), deg(20.0)),
        0.0,
        0.0,
    );
    for (leg, (h, u)) in
        state
            .legs
            .iter_mut()
            .zip([(10.0, 40.0), (-20.0, 45.0), (35.0, 42.0), (0.0, 44.0)])
    {
        *leg = LegJoints::new(deg(h), deg(u));
    }
    c.bench_function("full_rover_evaluation", |b| {
        b.iter(|| g.evaluate(black_box(&state), black_box(ContactSet::ALL)))
    });
    c.bench_function("thigh_solve_four_legs_on_a_height_field", |b| {
        let terrain = |x: f64, y: f64| 0.05 * (x * 2.0).sin() * (y * 1.5).cos();
        b.iter(|| {
            g.solve_thighs_on_terrain(black_box(&state.pose), [0.0; 4], [0.0; 4], terrain)
                .unwrap()
        })
    });
}

criterion_group!(benches, full_rover);
criterion_main!(benches);
