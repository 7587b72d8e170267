#!/usr/bin/env python3
"""A Python client of a Stoch robot, through its JSON mirror (protocol/PROTOCOL.md).

It subscribes to ``stoch/<id>/json/telemetry/**``, ``stoch/<id>/json/status`` and
``stoch/<id>/json/events``, checks the JSON shape of every message it receives, sends two JSON
commands (``cmd/frequency`` ``1.5`` and ``cmd/gait`` ``"walk"``, encoding application/json) and
waits until the robot's status shows both in force; then sends ``cmd/gait`` ``"trot"`` (a gait
with a velocity map) and ``cmd/velocity`` ``{"forward_m_s": 0.2, "yaw_rate_rad_s": 0.0}`` and
waits until the status shows ``drive_mode: velocity`` with that velocity. It stops as soon as
both are in force and every telemetry kind was seen, or gives up after ``--seconds``.

Exit codes: 0 with one summary line; 1 when a message has the wrong shape or the robot
rejected a command; 2 when no robot answered; 3 when the commands were not in force in time.

    python3 stoch_client.py --connect tcp/127.0.0.1:7447 --robot stoch --seconds 10

Needs ``eclipse-zenoh`` 1.10.2 (``pip install eclipse-zenoh==1.10.2``).
"""

import argparse
import json
import queue
import sys
import time

import zenoh

MODES = {"relax", "stand", "walk", "sit", "estop"}
TELEMETRY = ("joints", "cpg", "imu", "limits", "loop", "odometry")
JOINT_FIELDS = ("target_rad", "commanded_rad", "measured_rad", "pulse_us")
CPG_LEG_FIELDS = ("phase_rad", "offset_rad", "turn_alpha", "foot_x_m", "foot_y_m")
STATUS_NUMBERS = ("frequency_hz", "amplitude", "turn", "height_m")
COMMANDS = (("frequency", 1.5, "frequency_hz"), ("gait", "walk", "gait"))
VELOCITY = {"forward_m_s": 0.2, "yaw_rate_rad_s": 0.0}
# Sent after COMMANDS are in force: the gait first, as only a gait with a velocity map takes
# cmd/velocity (cmd/gait keeps the drive mode).
VELOCITY_COMMANDS = (("gait", "trot"), ("velocity", VELOCITY))
DRIVE_MODES = {"setpoints", "velocity"}


class ShapeError(Exception):
    """A message that does not have the shape protocol/PROTOCOL.md promises."""


def is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def need(condition, what):
    if not condition:
        raise ShapeError(what)


def check_stamped(msg):
    need(isinstance(msg, dict), "is not a JSON object")
    for field in ("tick", "stamp_ns"):
        need(is_int(msg.get(field)) and msg[field] >= 0, f"`{field}` is not a non-negative integer")


def check_numbers(obj, fields, where):
    for field in fields:
        need(is_number(obj.get(field)), f"{where}`{field}` is not a number")


def check_joints(msg):
    joints = msg.get("joints")
    need(isinstance(joints, list) and len(joints) == 8, "`joints` is not an array of 8")
    for i, joint in enumerate(joints):
        need(isinstance(joint, dict), f"joints[{i}] is not an object")
        check_numbers(joint, JOINT_FIELDS, f"joints[{i}].")


def check_cpg(msg):
    check_numbers(msg, ("omega_rad_s",), "")
    for field in CPG_LEG_FIELDS:
        values = msg.get(field)
        need(isinstance(values, list) and len(values) == 4, f"`{field}` is not an array of 4")
        need(all(is_number(v) for v in values), f"`{field}` holds a non-number")


def check_status(msg):
    need(msg.get("mode") in MODES, f"`mode` {msg.get('mode')!r} is not one of {sorted(MODES)}")
    need(isinstance(msg.get("gait"), str), "`gait` is not a string")
    check_numbers(msg, STATUS_NUMBERS, "")
    faults = msg.get("faults")
    need(isinstance(faults, list) and all(isinstance(f, str) for f in faults),
         "`faults` is not an array of strings")
    need(isinstance(msg.get("watchdog"), str), "`watchdog` is not a string")
    need(msg.get("drive_mode") in DRIVE_MODES,
         f"`drive_mode` {msg.get('drive_mode')!r} is not one of {sorted(DRIVE_MODES)}")
    velocity = msg.get("velocity", "absent")
    need(velocity is None or isinstance(velocity, dict), "`velocity` is not an object or null")
    if isinstance(velocity, dict):
        check_numbers(velocity, tuple(VELOCITY), "velocity.")


def check_body(msg):
    """telemetry/body: the physics plant's ground truth (simulation only)."""
    for field, length in (("position_m", 3), ("velocity_m_s", 3), ("torque_n_m", 8)):
        values = msg.get(field)
        need(isinstance(values, list) and len(values) == length,
             f"`{field}` is not an array of {length}")
        need(all(is_number(v) for v in values), f"`{field}` holds a non-number")
    check_numbers(msg, ("roll_rad", "pitch_rad", "yaw_rad", "yaw_rate_rad_s"), "")
    contacts = msg.get("contacts")
    need(isinstance(contacts, list) and len(contacts) == 4
         and all(isinstance(c, bool) for c in contacts), "`contacts` is not an array of 4 booleans")


def check_odometry(msg):
    """telemetry/odometry: the robot's own estimate of its planar motion (start frame)."""
    for field in ("position_m", "velocity_m_s"):
        values = msg.get(field)
        need(isinstance(values, list) and len(values) == 2, f"`{field}` is not an array of 2")
        need(all(is_number(v) for v in values), f"`{field}` holds a non-number")
    check_numbers(msg, ("yaw_rad", "yaw_rate_rad_s", "distance_m"), "")
    stance = msg.get("stance")
    need(isinstance(stance, list) and len(stance) == 4
         and all(isinstance(c, bool) for c in stance), "`stance` is not an array of 4 booleans")


def check_event(msg):
    need(isinstance(msg.get("kind"), str), "`kind` is not a string")
    need(isinstance(msg.get("message"), str), "`message` is not a string")


CHECKS = {
    "telemetry/joints": check_joints,
    "telemetry/cpg": check_cpg,
    "telemetry/imu": lambda msg: None,
    "telemetry/limits": lambda msg: None,
    "telemetry/loop": lambda msg: None,
    "telemetry/body": check_body,
    "telemetry/odometry": check_odometry,
    "status": check_status,
    "events": check_event,
}


def validate(prefix, key, encoding, payload):
    """Returns (suffix, message) after checking its shape; raises ShapeError."""
    suffix = key[len(prefix):] if key.startswith(prefix) else key
    where = f"{key}: "
    check = CHECKS.get(suffix)
    if check is None:
        raise ShapeError(f"{where}not a key of the JSON mirror")
    if not encoding.startswith("application/json"):
        raise ShapeError(f"{where}encoding {encoding!r} is not application/json")
    try:
        msg = json.loads(payload)
        check_stamped(msg)
        check(msg)
    except (ValueError, ShapeError) as error:
        raise ShapeError(f"{where}{error}") from None
    return suffix, msg


def open_session(args, deadline):
    """Opens the session, retrying until `deadline` while nothing listens at --connect yet."""
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(args.mode))
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    while True:
        try:
            return zenoh.open(conf)
        except zenoh.ZError:
            if time.monotonic() + 0.2 >= deadline:
                raise
            time.sleep(0.2)


class Checker:
    """Everything received, checked in the main thread, and what it proved."""

    def __init__(self, robot):
        self.prefix = f"stoch/{robot}/json/"
        self.counts = {}
        self.sent_at = None
        self.in_force_after = None
        self.velocity_sent_at = None
        self.velocity_in_force_after = None

    def take(self, sample):
        key, encoding, payload = sample
        suffix, msg = validate(self.prefix, key, encoding, payload)
        self.counts[suffix] = self.counts.get(suffix, 0) + 1
        if suffix == "events" and msg["kind"] == "rejected" and self.sent_at is not None:
            ours = {f"cmd/{name}" for name, _, _ in COMMANDS}
            ours |= {f"cmd/{name}" for name, _ in VELOCITY_COMMANDS}
            if msg.get("key") in ours:
                raise ShapeError(f"the robot rejected a command: {msg['message']}")
        if suffix == "status" and self.sent_at is not None and self.in_force_after is None:
            if all(msg[field] == value for _, value, field in COMMANDS):
                self.in_force_after = time.monotonic() - self.sent_at
        if (suffix == "status" and self.velocity_sent_at is not None
                and self.velocity_in_force_after is None and velocity_in_force(msg)):
            self.velocity_in_force_after = time.monotonic() - self.velocity_sent_at

    def done(self):
        seen_all = all(self.counts.get(f"telemetry/{k}") for k in TELEMETRY)
        return self.velocity_in_force_after is not None and seen_all

    def summary(self, robot):
        telemetry = ", ".join(f"{k} {self.counts.get('telemetry/' + k, 0)}" for k in TELEMETRY)
        return (f"ok: robot {robot}: JSON shapes valid in {sum(self.counts.values())} messages "
                f"({telemetry}, status {self.counts.get('status', 0)}, "
                f"events {self.counts.get('events', 0)}); cmd/frequency 1.5 and cmd/gait walk "
                f"in force {self.in_force_after:.2f} s after sending; cmd/velocity "
                f"{VELOCITY['forward_m_s']} m/s {VELOCITY['yaw_rate_rad_s']} rad/s in force "
                f"(drive_mode velocity) {self.velocity_in_force_after:.2f} s after sending")


def velocity_in_force(status):
    """The status shows velocity drive tracking VELOCITY, on the gait sent with it."""
    velocity = status.get("velocity") or {}
    return (status.get("drive_mode") == "velocity" and status.get("gait") == "trot"
            and all(abs(velocity.get(k, float("nan")) - v) <= 1e-9 for k, v in VELOCITY.items()))


def send_commands(session, robot, commands):
    for name, value in commands:
        session.put(f"stoch/{robot}/cmd/{name}", json.dumps(value),
                    encoding=zenoh.Encoding.APPLICATION_JSON)


def run(args):
    inbox = queue.Queue()

    def on_sample(sample):
        inbox.put((str(sample.key_expr), str(sample.encoding), sample.payload.to_bytes()))

    checker = Checker(args.robot)
    deadline = time.monotonic() + args.seconds
    with open_session(args, deadline) as session:
        keys = [f"{checker.prefix}telemetry/**", f"{checker.prefix}status",
                f"{checker.prefix}events"]
        subscribers = [session.declare_subscriber(k, on_sample) for k in keys]
        while not checker.done():
            left = deadline - time.monotonic()
            if left <= 0:
                break
            try:
                checker.take(inbox.get(timeout=left))
            except queue.Empty:
                break
            if checker.sent_at is None and checker.counts.get("status"):
                send_commands(session, args.robot, [(name, value) for name, value, _ in COMMANDS])
                checker.sent_at = time.monotonic()
            if checker.in_force_after is not None and checker.velocity_sent_at is None:
                send_commands(session, args.robot, VELOCITY_COMMANDS)
                checker.velocity_sent_at = time.monotonic()
        for subscriber in subscribers:
            subscriber.undeclare()
    return checker


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--connect", default="tcp/127.0.0.1:7447", help="zenoh endpoint")
    parser.add_argument("--robot", default="stoch", help="robot id")
    parser.add_argument("--seconds", type=float, default=10.0, help="give up after this long")
    parser.add_argument("--mode", choices=("client", "peer"), default="client",
                        help="zenoh session mode")
    args = parser.parse_args()
    if not args.seconds > 0:
        parser.error("--seconds must be positive")
    try:
        checker = run(args)
    except ShapeError as error:
        print(f"stoch_client: {error}", file=sys.stderr)
        return 1
    except zenoh.ZError as error:
        print(f"stoch_client: could not reach {args.connect} within {args.seconds} s; is the "
              f"robot running there? (zenoh: {error})", file=sys.stderr)
        return 2
    if not checker.counts.get("status"):
        print(f"stoch_client: no status from robot {args.robot} within {args.seconds} s; "
              f"is it running, and does --connect {args.connect} reach it?", file=sys.stderr)
        return 2
    if not checker.done():
        missing = [k for k in TELEMETRY if not checker.counts.get(f"telemetry/{k}")]
        if checker.in_force_after is None:
            what = "the commands were not in force"
        elif checker.velocity_in_force_after is None:
            what = "cmd/velocity was not in force (no status with drive_mode velocity)"
        else:
            what = f"no {', '.join(missing)} telemetry arrived"
        print(f"stoch_client: robot {args.robot}: {what} within {args.seconds} s", file=sys.stderr)
        return 3
    print(checker.summary(args.robot))
    return 0


if __name__ == "__main__":
    sys.exit(main())
