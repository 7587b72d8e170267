//! One four-leg control tick (CPG, trajectories, filters, IK, limits, servo mapping).
//! Target (BENCHMARKS.md, section Targets): at most 2 µs on a desktop core.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use stoch_protocol::{Gait, Setpoints};
use stoch_robot::core::{ControlConfig, Controller};

fn tick(c: &mut Criterion) {
    let mut controller = Controller::new(&ControlConfig::default()).expect("valid defaults");
    let steady = Setpoints::default();
    controller.start_walking(&steady);
    c.bench_function("tick/trot_2hz", |b| {
        b.iter(|| *black_box(controller.step(black_box(&steady), 0.02)))
    });

    let mut k = 0u64;
    c.bench_function("tick/changing_setpoints", |b| {
        b.iter(|| {
            k += 1;
            let sp = Setpoints {
                gait: Gait::ALL[((k / 500) % 8) as usize],
                frequency_hz: if k % 1000 < 500 { 2.9 } else { 1.2 },
                turn: ((k % 200) as f64 / 100.0) - 1.0,
                ..Setpoints::default()
            };
            *black_box(controller.step(black_box(&sp), 0.02))
        })
    });
}

criterion_group!(benches, tick);
criterion_main!(benches);
