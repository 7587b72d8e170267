use super::*;

#[test]
fn stand_holds_its_height_without_saturating_and_relax_sags_to_the_ground() {
    let mut sim = standing(1.0);
    let commanded_m = Setpoints::default().height_m;
    let mut worst_m: f64 = 0.0;
    let mut saturated = 0;
    assert!(sim.run_for(10.0, |s| {
        // The ball's lowest point is the IK's foot point when the shank is vertical (at the
        // standing shank angle it is r·(1 − cos q) ≈ 1.6 mm lower).
        let height = s.truth.position_m[2];
        worst_m = worst_m.max((height - commanded_m).abs());
        saturated += s.truth.saturated.iter().filter(|&&x| x).count();
        // The loop's record carries the same ground truth for telemetry/body.
        let body = s
            .record
            .body
            .expect("a physics robot publishes telemetry/body");
        assert_eq!(body.position_m, s.truth.position_m);
    }));
    eprintln!("stand: worst height error {worst_m:.4} m");
    assert!(worst_m < 0.01, "height error {worst_m} m");
    assert_eq!(saturated, 0, "servo ticks at the torque limit");

    sim.mode(Mode::Relax);
    let mut last = TickSample::default();
    assert!(sim.run_for(3.0, |s| last = *s));
    assert!(
        last.truth.position_m[2] < 0.1,
        "a limp robot folds: hips at {} m",
        last.truth.position_m[2]
    );
}

#[test]
fn the_config_key_selects_the_plant() {
    use stoch_hardware::config::PlantKind;
    use stoch_hardware::HardwareKind;
    let mut config = RobotConfig::default();
    let kinematic = stoch_robot::launch::open_configured_hardware(&config, HardwareKind::Sim)
        .expect("the kinematic robot opens");
    assert!(
        kinematic.ground_truth().is_none(),
        "a fixed body has no ground truth"
    );
    config.hardware.sim.plant = PlantKind::Physics;
    let physics = stoch_robot::launch::open_configured_hardware(&config, HardwareKind::Sim)
        .expect("the physics robot opens");
    let truth = physics
        .ground_truth()
        .expect("the physics plant has ground truth");
    assert!(
        (truth.position_m[2] - 0.2).abs() < 0.01,
        "starts standing on its feet"
    );
    assert_eq!(
        truth.contacts, [false; 4],
        "no contact is known before the first step"
    );
}
