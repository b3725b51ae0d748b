//! The twin's speed: one simulated second (500 physics steps with all 16 actuator models) of
//! the rover standing at Table 7.1's start and driving the highway at 22.1 RPM. The real-time
//! factor is 1 s divided by the time per iteration. Target (issue 3): 100x on one core.
//! Run with `cargo bench --bench twin`; the measured figures are in BENCHMARKS.md.

use std::f64::consts::TAU;

use criterion::{Criterion, criterion_group, criterion_main};
use mammoth::twin::actuators::dxl_pro::DxlCommand;
use mammoth::twin::rover_build::RoverBuild;
use mammoth::twin::{ActuatorId, ActuatorRole, StartState, Twin};

fn twin(drive: bool) -> Twin {
    let mut start = StartState::table_7_1();
    start.pose.position.x = 1.5;
    if drive {
        start.steer = [-45.0f64, 45.0, 135.0, -135.0].map(f64::to_radians);
    }
    let mut t = Twin::new(
        mammoth::default_world(),
        &mammoth::default_robot(),
        RoverBuild::default(),
        &start,
        1,
    )
    .expect("the Table 7.1 start stands");
    if drive {
        for leg in 0..4 {
            let id = ActuatorId {
                leg,
                role: ActuatorRole::Wheel,
            };
            t.command_rotary(
                id,
                DxlCommand {
                    position: 0.0,
                    velocity: 22.1 * TAU / 60.0,
                },
            );
        }
    }
    t.advance(1.0);
    t
}

fn one_simulated_second(c: &mut Criterion) {
    let mut group = c.benchmark_group("twin_one_simulated_second");
    group.sample_size(10);
    for (name, drive) in [("standing", false), ("driving", true)] {
        let mut t = twin(drive);
        group.bench_function(name, |b| {
            b.iter(|| {
                // Keep driving along the highway: restart before the far wall.
                if t.body_pose().position.x > 14.0 {
                    t = twin(drive);
                }
                t.advance(1.0)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, one_simulated_second);
criterion_main!(benches);
