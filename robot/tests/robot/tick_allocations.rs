use crate::alloc_counter::allocations_on_this_thread;
use crate::common::{controller, DT_S};
use stoch_protocol::{Gait, Setpoints};

#[test]
fn a_tick_allocates_nothing_after_warm_up() {
    let mut c = controller();
    let mut sp = Setpoints::default();
    for _ in 0..10 {
        c.step(&sp, DT_S);
    }
    let before = allocations_on_this_thread();
    for tick in 0..5_000u32 {
        // Exercise every branch: gait changes, speed scaling, turning, height, odd dt.
        sp.gait = Gait::ALL[(tick / 500) as usize % Gait::ALL.len()];
        sp.frequency_hz = if tick % 700 < 350 { 2.9 } else { 1.0 };
        sp.turn = ((tick % 300) as f64 / 150.0) - 1.0;
        sp.height_m = 0.16 + 0.06 * ((tick % 400) as f64 / 400.0);
        sp.amplitude = if tick % 1000 < 500 { 1.0 } else { -0.5 };
        let dt = if tick % 97 == 0 { 0.013 } else { DT_S };
        std::hint::black_box(c.step(&sp, dt));
    }
    assert_eq!(
        allocations_on_this_thread() - before,
        0,
        "the tick allocated"
    );
}

#[test]
fn the_counter_does_count() {
    let before = allocations_on_this_thread();
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    drop(v);
    assert!(allocations_on_this_thread() > before);
}
