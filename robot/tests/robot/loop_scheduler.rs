use crate::loop_rig::LoopRig;
use stoch_robot::runtime::clock::ManualClock;
use stoch_robot::runtime::scheduler;

#[test]
fn deadlines_are_absolute_and_stalls_are_skipped_and_counted() {
    let mut rig = LoopRig::new();
    let mut clock = ManualClock::new(5_000_000_000);
    clock.set_lateness_ns(150_000);
    let summary = scheduler::run(&mut rig.control, &mut clock, Some(50));
    assert_eq!(summary.ticks, 50);
    assert_eq!(summary.missed_ticks, 0);
    assert!((rig.control.stats.lateness_total.quantile_us(0.99) - 151.0).abs() < 1.5);
    // A stall of 3.5 periods: three deadlines are skipped, not run in a burst.
    clock.set_lateness_ns(70_000_000);
    let summary = scheduler::run(&mut rig.control, &mut clock, Some(2));
    assert_eq!(summary.missed_ticks, 3 * 2);
}
