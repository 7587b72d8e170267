"""The shape checks of stoch_client.py on good and bad messages (no robot, no zenoh session).

    python3 -m unittest discover -s interop
"""

import json
import unittest

import stoch_client as client

PREFIX = "stoch/dog/json/"
JOINT = {"target_rad": 0.4, "commanded_rad": 0.4, "measured_rad": 0.39, "pulse_us": 1735.2}
GOOD = {
    "telemetry/joints": {"tick": 1, "stamp_ns": 2, "joints": [JOINT] * 8},
    "telemetry/cpg": {"tick": 1, "stamp_ns": 2, "omega_rad_s": 12.5,
                      **{f: [0.0, 1.0, 2.0, 3] for f in client.CPG_LEG_FIELDS}},
    "telemetry/loop": {"tick": 1, "stamp_ns": 2, "rate_hz": 50.0},
    "telemetry/odometry": {"tick": 1, "stamp_ns": 2, "position_m": [1.48, -0.05], "yaw_rad": 0.04,
                           "velocity_m_s": [0.3, 0.01], "yaw_rate_rad_s": 0.002,
                           "distance_m": 1.61, "stance": [True, False, False, True]},
    "status": {"tick": 1, "stamp_ns": 2, "mode": "walk", "gait": "trot", "frequency_hz": 2,
               "amplitude": 1.0, "turn": 0.0, "height_m": 0.2, "faults": ["imu-lost"],
               "watchdog": "ok", "drive_mode": "setpoints", "velocity": None},
    "events": {"tick": 1, "stamp_ns": 2, "kind": "rejected", "message": "no", "key": "cmd/turn"},
}


def check(suffix, msg, encoding="application/json;stoch/v1/x"):
    return client.validate(PREFIX, PREFIX + suffix, encoding, json.dumps(msg).encode())


def changed(suffix, **fields):
    return {**GOOD[suffix], **fields}


class Shapes(unittest.TestCase):
    def test_good_messages_pass(self):
        for suffix, msg in GOOD.items():
            self.assertEqual(check(suffix, msg), (suffix, msg))

    def test_bad_messages_are_refused_with_the_field(self):
        bad = [
            ("telemetry/joints", changed("telemetry/joints", joints=[JOINT] * 7), "array of 8"),
            ("telemetry/joints", changed("telemetry/joints", joints=[{}] * 8), "target_rad"),
            ("telemetry/cpg", changed("telemetry/cpg", phase_rad=[0.0] * 3), "phase_rad"),
            ("telemetry/cpg", changed("telemetry/cpg", foot_y_m=[0, 0, 0, "x"]), "foot_y_m"),
            ("telemetry/cpg", changed("telemetry/cpg", omega_rad_s=None), "omega_rad_s"),
            ("telemetry/loop", changed("telemetry/loop", tick=1.5), "tick"),
            ("telemetry/loop", changed("telemetry/loop", stamp_ns=True), "stamp_ns"),
            ("telemetry/odometry", changed("telemetry/odometry", position_m=[0.0]), "position_m"),
            ("telemetry/odometry", changed("telemetry/odometry", stance=[1, 0, 0, 1]), "stance"),
            ("status", changed("status", mode="reset"), "mode"),
            ("status", changed("status", faults="imu-lost"), "faults"),
            ("status", changed("status", watchdog=None), "watchdog"),
            ("status", changed("status", height_m="0.2"), "height_m"),
            ("status", changed("status", drive_mode="speed"), "drive_mode"),
            ("status", changed("status", velocity=[0.2, 0.0]), "velocity"),
            ("status", changed("status", velocity={"forward_m_s": 0.2}), "yaw_rate_rad_s"),
            ("events", changed("events", message=3), "message"),
        ]
        for suffix, msg, field in bad:
            with self.assertRaises(client.ShapeError) as caught:
                check(suffix, msg)
            self.assertIn(field, str(caught.exception))

    def test_velocity_drive_in_the_status(self):
        tracking = changed("status", gait="trot", drive_mode="velocity",
                           velocity=dict(client.VELOCITY))
        self.assertEqual(check("status", tracking), ("status", tracking))
        self.assertTrue(client.velocity_in_force(tracking))
        self.assertFalse(client.velocity_in_force(GOOD["status"]))
        other = changed("status", gait="trot", drive_mode="velocity",
                        velocity={"forward_m_s": 0.3, "yaw_rate_rad_s": 0.0})
        self.assertFalse(client.velocity_in_force(other))

    def test_wrong_encoding_key_or_json_is_refused(self):
        with self.assertRaisesRegex(client.ShapeError, "encoding"):
            check("status", GOOD["status"], encoding="zenoh/bytes")
        with self.assertRaisesRegex(client.ShapeError, "not a key"):
            check("cmd/gait", GOOD["status"])
        with self.assertRaises(client.ShapeError):
            client.validate(PREFIX, PREFIX + "status", "application/json", b"{not json")


if __name__ == "__main__":
    unittest.main()
