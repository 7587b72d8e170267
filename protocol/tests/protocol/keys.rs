//! Key builders, the key parser and id validation.

use proptest::prelude::*;
use stoch_protocol::*;

#[test]
fn builders_give_the_keys_of_section_3() {
    let k = Keys::new("stoch").unwrap();
    assert_eq!(k.robot_id(), "stoch");
    let cmds: Vec<String> = CommandKind::ALL.iter().map(|c| k.cmd(*c)).collect();
    assert_eq!(
        cmds,
        [
            "stoch/stoch/cmd/gait",
            "stoch/stoch/cmd/frequency",
            "stoch/stoch/cmd/amplitude",
            "stoch/stoch/cmd/turn",
            "stoch/stoch/cmd/height",
            "stoch/stoch/cmd/mode",
            "stoch/stoch/cmd/heartbeat",
            "stoch/stoch/cmd/take-control",
            "stoch/stoch/cmd/velocity",
        ]
    );
    let tel: Vec<String> = TelemetryKind::ALL.iter().map(|t| k.telemetry(*t)).collect();
    assert_eq!(
        tel,
        [
            "stoch/stoch/telemetry/joints",
            "stoch/stoch/telemetry/cpg",
            "stoch/stoch/telemetry/imu",
            "stoch/stoch/telemetry/limits",
            "stoch/stoch/telemetry/loop",
            "stoch/stoch/telemetry/body",
            "stoch/stoch/telemetry/odometry",
        ]
    );
    assert_eq!(k.cmd_all(), "stoch/stoch/cmd/**");
    assert_eq!(k.telemetry_all(), "stoch/stoch/telemetry/**");
    assert_eq!(
        k.json("telemetry/joints"),
        "stoch/stoch/json/telemetry/joints"
    );
    assert_eq!(
        k.json_telemetry(TelemetryKind::Imu),
        "stoch/stoch/json/telemetry/imu"
    );
    assert_eq!(k.json_telemetry_all(), "stoch/stoch/json/telemetry/**");
    assert_eq!(k.status(), "stoch/stoch/status");
    assert_eq!(k.events(), "stoch/stoch/events");
    assert_eq!(k.info(), "stoch/stoch/info");
    assert_eq!(k.alive(), "stoch/stoch/alive");
    assert_eq!(
        k.operator("laptop").unwrap(),
        "stoch/stoch/operators/laptop"
    );
    assert_eq!(k.operators_all(), "stoch/stoch/operators/*");
    assert_eq!(Keys::all_alive(), "stoch/*/alive");
    assert_eq!(k.mirror(Schema::Status).unwrap(), "stoch/stoch/json/status");
    assert_eq!(k.mirror(Schema::Command(CommandKind::Gait)), None);
    assert_eq!(k.key(Schema::Info), k.info());
    assert_eq!(DEFAULT_ROBOT_ID, "stoch");
}

#[test]
fn every_built_key_parses_back() {
    let k = Keys::new("dog_2").unwrap();
    for schema in Schema::all() {
        let p = parse_key(&k.key(schema)).unwrap();
        assert_eq!(
            (p.robot_id.as_str(), p.json, p.kind.schema()),
            ("dog_2", false, Some(schema))
        );
        if let Some(m) = k.mirror(schema) {
            let p = parse_key(&m).unwrap();
            assert_eq!((p.json, p.kind.schema()), (true, Some(schema)));
        }
    }
    assert_eq!(parse_key(&k.alive()).unwrap().kind, KeyKind::Alive);
    let op = parse_key(&k.operator("op1").unwrap()).unwrap();
    assert_eq!(op.kind, KeyKind::Operator("op1".into()));
    assert_eq!(op.kind.schema(), None);
}

#[test]
fn bad_keys_are_rejected_with_clear_errors() {
    let msg = |key: &str| parse_key(key).unwrap_err().to_string();
    assert_eq!(
        msg("robot/x/cmd/gait"),
        "key \"robot/x/cmd/gait\" does not start with \"stoch/<robot-id>/\""
    );
    assert_eq!(
        msg("stoch"),
        "key \"stoch\" does not start with \"stoch/<robot-id>/\""
    );
    assert_eq!(
        msg("stoch/Dog/status"),
        "key \"stoch/Dog/status\": robot id \"Dog\" is invalid: it starts with 'D'; ids match \
         [a-z0-9][a-z0-9_-]{0,31}"
    );
    assert!(msg("stoch/*/alive").contains("it starts with '*'"));
    assert!(
        msg("stoch/dog/cmd/jump").starts_with("key \"stoch/dog/cmd/jump\" is not a Stoch v1 key")
    );
    assert!(msg("stoch/dog/status/extra").contains("is not a Stoch v1 key"));
    assert!(msg("stoch/dog/telemetry/joints/a/b/c/d/e").contains("is not a Stoch v1 key"));
    assert!(msg("stoch/dog/json/json/status").contains("is not a Stoch v1 key"));
    assert!(msg("stoch/dog/operators/Bob").contains("operator id \"Bob\""));
    assert_eq!(
        msg("stoch/dog/json/cmd/gait"),
        "key \"stoch/dog/json/cmd/gait\": only telemetry, status, events and info are mirrored \
         under json/"
    );
    assert!(matches!(
        parse_key("stoch/dog/json/alive"),
        Err(KeyError::NotMirrored { .. })
    ));
}

#[test]
fn id_rules() {
    for ok in ["a", "0", "stoch", "dog-1", "a_b", "9lives", &"z".repeat(32)] {
        assert!(validate_robot_id(ok).is_ok(), "{ok}");
        assert!(validate_operator_id(ok).is_ok(), "{ok}");
    }
    let problem = |id: &str| validate_robot_id(id).unwrap_err().problem;
    assert_eq!(problem(""), IdProblem::Empty);
    assert_eq!(problem(&"a".repeat(33)), IdProblem::TooLong { len: 33 });
    assert_eq!(problem("-a"), IdProblem::BadFirst { ch: '-' });
    assert_eq!(problem("_a"), IdProblem::BadFirst { ch: '_' });
    assert_eq!(problem("aB"), IdProblem::BadChar { ch: 'B', index: 1 });
    assert_eq!(problem("a/b"), IdProblem::BadChar { ch: '/', index: 1 });
    assert_eq!(problem("a.b"), IdProblem::BadChar { ch: '.', index: 1 });
    assert_eq!(problem("dé"), IdProblem::BadChar { ch: 'é', index: 1 });
    let err = validate_operator_id("x y").unwrap_err();
    assert_eq!(err.kind, IdKind::Operator);
    assert_eq!(
        err.to_string(),
        "operator id \"x y\" is invalid: character ' ' at position 1 is not allowed; ids match \
         [a-z0-9][a-z0-9_-]{0,31}"
    );
    assert!(Keys::new("Stoch").is_err());
    assert!(Keys::new("stoch").unwrap().operator("").is_err());
    // Hostile ids are cut short in the error.
    let err = validate_robot_id(&"A".repeat(10_000)).unwrap_err();
    assert!(err.to_string().len() < 300);
}

proptest! {
    #[test]
    fn valid_ids_build_and_parse(robot in "[a-z0-9][a-z0-9_-]{0,31}", op in "[a-z0-9][a-z0-9_-]{0,31}") {
        let k = Keys::new(&robot).unwrap();
        let p = parse_key(&k.operator(&op).unwrap()).unwrap();
        prop_assert_eq!(p.robot_id, robot);
        prop_assert_eq!(p.kind, KeyKind::Operator(op));
    }

    #[test]
    fn parse_key_never_panics(key in ".{0,80}", tail in "(cmd|telemetry|json|status|operators|/|[a-z])*") {
        let _ = parse_key(&key);
        let _ = parse_key(&format!("stoch/dog/{tail}"));
    }
}
