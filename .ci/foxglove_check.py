#!/usr/bin/env python3
"""The Foxglove view checked from outside, with Python packages from PyPI (issue: see the robot
in 3D, live and recorded).

1. Live: a physics robot walks (held by `stoch-operator hold --walk`); `stoch-operator foxglove`
   bridges it; a client of the Foxglove WebSocket protocol (`websockets`, with the protocol's
   opcodes from `foxglove-websocket` and the messages from `foxglove-schemas-protobuf`)
   subscribes to the transforms, the scene and the robot's JSON telemetry, and checks that every
   foot composed from the transforms is where the robot's own kinematics put it, within 1 mm:
   the commanded chain against the foot the controller handed its IK (`telemetry/cpg`), the
   measured chain against the forward kinematics of the measured joints (`telemetry/joints`).
2. Recorded: `stoch-operator record` writes an MCAP while the robot walks; the `mcap` reader
   finds the transform and scene channels with their protobuf schemas, decodes them, and their
   timestamps cover the recording.
3. The URDF (`stoch-robot describe --urdf`) parses with `urdf_parser_py`; its joint limits and
   link lengths equal the configuration's.

Usage: foxglove_check.py --bin target/release [--seconds 8]
"""

import argparse
import asyncio
import json
import math
import os
import re
import socket
import struct
import subprocess
import sys
import tempfile
import time
import tomllib

import websockets
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_websocket.types import BinaryOpcode
from mcap.reader import make_reader
from urdf_parser_py.urdf import URDF

LEGS = ["fl", "fr", "hl", "hr"]
ROBOT = "fgci"
TOLERANCE_M = 1e-3


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# --- geometry: quaternions and the robot's own kinematics ------------------------------------

def q_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def q_rotate(q, v):
    x, y, z, w = q
    p = q_mul(q_mul(q, (v[0], v[1], v[2], 0.0)), (-x, -y, -z, w))
    return p[:3]


def compose(transforms, parent, child):
    """parent→child from the edges {child: (parent, translation, rotation)}."""
    chain = []
    frame = child
    while frame != parent:
        if frame not in transforms:
            raise AssertionError(f"no transform chain from {parent} to {child} (stuck at {frame})")
        chain.append(transforms[frame])
        frame = transforms[frame][0]
    point = (0.0, 0.0, 0.0)
    for _, t, r in chain:  # innermost first
        rotated = q_rotate(r, point)
        point = tuple(rotated[i] + t[i] for i in range(3))
    return point


def hip_offset(config, leg):
    dx, dy = config["hardware"]["sim"]["physics"]["hip_spacing_m"]
    return (0.5 * dx if leg in ("fl", "fr") else -0.5 * dx,
            0.5 * dy if leg in ("fl", "hl") else -0.5 * dy, 0.0)


def forward(config, leg, hip_rad, knee_rad):
    """The controller's FK (docs/control-law.md): x = l1 sin q_h + l2 sin q_s, y = -l1 cos q_h - l2 cos q_s."""
    g = config["control"]["geometry"]
    x = g["thigh_m"] * math.sin(hip_rad) + g["shank_m"] * math.sin(knee_rad)
    y = -g["thigh_m"] * math.cos(hip_rad) - g["shank_m"] * math.cos(knee_rad)
    return sagittal(config, leg, x, y)


def sagittal(config, leg, x, y):
    h = hip_offset(config, leg)
    return (h[0] + x, h[1], h[2] + y)


def distance(a, b):
    return math.sqrt(sum((a[i] - b[i]) ** 2 for i in range(3)))


# --- processes --------------------------------------------------------------------------------

class Processes:
    def __init__(self, logdir):
        self.procs = []
        self.logdir = logdir

    def start(self, name, args):
        log = open(os.path.join(self.logdir, f"{name}.log"), "w+")
        proc = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        self.procs.append((name, proc, log))
        return proc, log

    def stop_all(self):
        for _, proc, _ in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
        for name, proc, _ in reversed(self.procs):
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                print(f"{name} did not stop on SIGTERM; killing it", file=sys.stderr)
                proc.kill()

    def dump(self):
        for name, _, log in self.procs:
            log.seek(0)
            print(f"--- {name} log ---\n{log.read()[-4000:]}", file=sys.stderr)


def wait_for_line(log, pattern, timeout_s, proc):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        log.seek(0)
        m = re.search(pattern, log.read())
        if m:
            return m
        if proc.poll() is not None:
            raise AssertionError(f"process exited ({proc.returncode}) before printing {pattern!r}")
        time.sleep(0.2)
    raise AssertionError(f"no line matching {pattern!r} within {timeout_s} s")


# --- 1. live ----------------------------------------------------------------------------------

async def live_check(url, config, seconds):
    transforms, cpg, joints = {}, {}, {}
    scenes = 0
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None) as ws:
        channels = {}
        wanted = {"viz/transforms", "viz/scene",
                  f"stoch/{ROBOT}/telemetry/cpg", f"stoch/{ROBOT}/telemetry/joints"}
        deadline = time.monotonic() + 20
        server_info = None
        while not wanted <= set(channels) and time.monotonic() < deadline:
            msg = json.loads(await asyncio.wait_for(ws.recv(), 20))
            if msg.get("op") == "serverInfo":
                server_info = msg
            if msg.get("op") == "advertise":
                for ch in msg["channels"]:
                    channels[ch["topic"]] = ch
        # Every channel is advertised at once; take what else comes in the next moments.
        try:
            while True:
                msg = json.loads(await asyncio.wait_for(ws.recv(), 1.0))
                if msg.get("op") == "advertise":
                    for ch in msg["channels"]:
                        channels[ch["topic"]] = ch
        except asyncio.TimeoutError:
            pass
        missing = wanted - set(channels)
        assert not missing, f"the bridge did not advertise {missing}"
        layout_check(set(channels))
        # Started without --allow-teleop: clients may not publish (no teleop, no commands).
        assert server_info is not None, "the bridge sent no serverInfo"
        assert "clientPublish" not in server_info.get("capabilities", []), server_info
        for topic in ("viz/transforms", "viz/scene"):
            ch = channels[topic]
            assert ch["encoding"] == "protobuf" and ch["schemaEncoding"] == "protobuf", ch
        assert channels["viz/transforms"]["schemaName"] == "foxglove.FrameTransforms"
        assert channels["viz/scene"]["schemaName"] == "foxglove.SceneUpdate"
        subs = {i: topic for i, topic in enumerate(sorted(wanted))}
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in subs.items()]}))
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            data = await asyncio.wait_for(ws.recv(), 10)
            if isinstance(data, str):
                continue
            assert data[0] == BinaryOpcode.MESSAGE_DATA, f"unexpected opcode {data[0]}"
            sub, stamp = struct.unpack_from("<IQ", data, 1)
            payload = data[13:]
            topic = subs[sub]
            if topic == "viz/transforms":
                transforms[stamp] = FrameTransforms.FromString(payload)
            elif topic == "viz/scene":
                scene = SceneUpdate.FromString(payload)
                ids = {e.id for e in scene.entities}
                assert {"trunk", "fl_thigh", "fl_shank", "fl_path", "track"} <= ids, ids
                scenes += 1
            elif topic.endswith("/cpg"):
                cpg[stamp] = json.loads(payload)
            else:
                joints[stamp] = json.loads(payload)
    return compare_feet(config, transforms, cpg, joints, scenes)


def compare_feet(config, transforms, cpg, joints, scenes):
    commanded_checked = measured_checked = worst_cmd = worst_meas = 0.0
    walking = 0
    for stamp, tf in transforms.items():
        edges = {t.child_frame_id: (t.parent_frame_id,
                                    (t.translation.x, t.translation.y, t.translation.z),
                                    (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))
                 for t in tf.transforms}
        j = joints.get(stamp)
        c = cpg.get(stamp)
        if j is None or c is None:
            continue
        if c["omega_rad_s"] <= 0.0:
            continue
        walking += 1
        for i, leg in enumerate(LEGS):
            hip, knee = j["joints"][2 * i], j["joints"][2 * i + 1]
            measured = compose(edges, "trunk", f"{leg}_foot")
            err = distance(measured, forward(config, leg, hip["measured_rad"], knee["measured_rad"]))
            assert err <= TOLERANCE_M, f"{leg} measured foot off by {err * 1000:.3f} mm at {stamp}"
            worst_meas = max(worst_meas, err)
            measured_checked += 1
            # The commanded chain against the foot the controller gave its IK, where the limits
            # left the IK's answer as it was (then FK of the command is that foot exactly).
            same = all(abs(s["commanded_rad"] - s["target_rad"]) < 1e-9 for s in (hip, knee))
            if not same or c["reach_clamped"][i]:
                continue
            commanded = compose(edges, "trunk", f"{leg}_foot_cmd")
            err = distance(commanded, sagittal(config, leg, c["foot_x_m"][i], c["foot_y_m"][i]))
            assert err <= TOLERANCE_M, f"{leg} commanded foot off by {err * 1000:.3f} mm at {stamp}"
            worst_cmd = max(worst_cmd, err)
            commanded_checked += 1
    assert walking >= 100, f"only {walking} walking frames paired with the transforms"
    assert commanded_checked >= 0.5 * 4 * walking, (
        f"only {commanded_checked} commanded feet comparable in {walking} walking frames")
    assert scenes >= 10, f"only {scenes} scene updates"
    print(f"live: {walking} walking frames; {int(measured_checked)} measured feet within "
          f"{worst_meas * 1000:.6f} mm of FK, {int(commanded_checked)} commanded feet within "
          f"{worst_cmd * 1000:.6f} mm of the controller's; {scenes} scene updates")


def layout_check(advertised):
    """Every topic deploy/foxglove/stoch-layout.json shows is one the bridge serves (the layout is
    written for robot id `stoch`)."""
    path = os.path.join(os.path.dirname(__file__), "..", "deploy", "foxglove", "stoch-layout.json")
    with open(path) as f:
        layout = json.load(f)
    used = set()
    for panel, config in layout["configById"].items():
        if panel.startswith("3D!"):
            used |= set(config["topics"])
        for p in config.get("paths", []):
            used.add(re.match(r'"([^"]+)"', p["value"]).group(1))
        if "topicToRender" in config:
            used.add(config["topicToRender"])
        if "topicPath" in config:
            used.add(re.match(r'"([^"]+)"', config["topicPath"]).group(1))
    used = {t.replace("stoch/stoch/", f"stoch/{ROBOT}/") for t in used}
    missing = used - advertised
    assert not missing, f"the layout shows topics the bridge does not serve: {missing}"
    print(f"layout: its {len(used)} topics are all served by the bridge")


# --- 2. recorded ------------------------------------------------------------------------------

def mcap_check(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = {c.topic: c for c in summary.channels.values()}
        for topic, name in (("viz/transforms", "foxglove.FrameTransforms"),
                            ("viz/scene", "foxglove.SceneUpdate")):
            assert topic in channels, f"{path} has no {topic} channel: {sorted(channels)}"
            schema = summary.schemas[channels[topic].schema_id]
            assert schema.name == name and schema.encoding == "protobuf", (topic, schema.name)
            assert len(schema.data) > 0
        times = {}
        for schema, channel, message in reader.iter_messages():
            times.setdefault(channel.topic, []).append(message.log_time)
            if channel.topic == "viz/transforms":
                tf = FrameTransforms.FromString(message.data)
                assert len(tf.transforms) == 1 + 4 * 4 + 4 * 3, len(tf.transforms)
            elif channel.topic == "viz/scene":
                SceneUpdate.FromString(message.data)
    joints = sorted(times[f"stoch/{ROBOT}/telemetry/joints"])
    tf = sorted(times["viz/transforms"])
    start, end = joints[0], joints[-1]
    assert tf[0] - start <= 100_000_000 and end - tf[-1] <= 100_000_000, (
        f"transforms cover {tf[0]}..{tf[-1]}, the recording {start}..{end}")
    worst_gap = max(b - a for a, b in zip(tf, tf[1:]))
    # A loaded machine delays ticks; a transform missing for longer means the channel stalled.
    assert worst_gap <= 1_500_000_000, f"a {worst_gap / 1e6:.0f} ms gap in the transforms"
    assert len(tf) == len(joints), f"{len(tf)} transforms for {len(joints)} joints frames"
    assert len(times["viz/scene"]) >= 10
    print(f"recorded: {len(tf)} transforms and {len(times['viz/scene'])} scene updates over "
          f"{(end - start) / 1e9:.1f} s (joints {len(joints)}); largest gap {worst_gap / 1e6:.0f} ms")


# --- 3. URDF ----------------------------------------------------------------------------------

def urdf_check(text, config):
    robot = URDF.from_xml_string(text.encode())
    g, lim = config["control"]["geometry"], config["control"]["limits"]
    l1, l2 = g["thigh_m"], g["shank_m"]
    # The standing pose: IK of (stand_foot_x, -nominal_height) on the knee-back branch.
    x, y = g["stand_foot_x_m"], -g["nominal_height_m"]
    flexion = math.acos((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2))
    hip0 = math.atan2(x, -y) - math.atan2(l2 * math.sin(flexion), l1 + l2 * math.cos(flexion))
    knee0 = hip0 + flexion
    hr, kr = math.radians(lim["hip_range_deg"]), math.radians(lim["knee_range_deg"])
    joints = {j.name: j for j in robot.joints}
    for leg in LEGS:
        hip = joints[f"{leg}_hip_joint"]
        knee = joints[f"{leg}_knee_joint"]
        close = lambda a, b: abs(a - b) < 1e-9
        assert close(hip.limit.lower, hip0 - hr) and close(hip.limit.upper, hip0 + hr), leg
        assert close(knee.limit.lower, max(0.0, (knee0 - kr) - (hip0 + hr))), leg
        assert close(knee.limit.upper, (knee0 + kr) - (hip0 - hr)), leg
        assert close(hip.limit.velocity, math.radians(lim["servo_max_speed_deg_s"]))
        assert close(knee.origin.xyz[2], -l1), (leg, knee.origin.xyz)
        assert close(joints[f"{leg}_foot_point"].origin.xyz[2], -l2)
        mount = joints[f"{leg}_mount"].origin.xyz
        assert all(close(mount[i], hip_offset(config, leg)[i]) for i in range(3)), (leg, mount)
    print(f"urdf: {len(robot.links)} links, {len(robot.joints)} joints; hip limits "
          f"{hip0 - hr:.4f}..{hip0 + hr:.4f} rad and link lengths {l1}, {l2} m as configured")


# --- main -------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release")
    ap.add_argument("--seconds", type=float, default=8.0)
    args = ap.parse_args()
    robot_bin = os.path.join(args.bin, "stoch-robot")
    operator_bin = os.path.join(args.bin, "stoch-operator")
    config = tomllib.loads(subprocess.run([robot_bin, "--print-default-config"], check=True,
                                          capture_output=True, text=True).stdout)
    urdf_check(subprocess.run([robot_bin, "describe", "--urdf"], check=True,
                              capture_output=True, text=True).stdout, config)

    logdir = tempfile.mkdtemp(prefix="foxglove-check-")
    procs = Processes(logdir)
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    common = ["--connect", endpoint, "--robot", ROBOT]
    try:
        procs.start("robot", [robot_bin, "--physics", "--no-realtime", "--robot-id", ROBOT,
                              "--listen", endpoint])
        hold, hold_log = procs.start("hold", [operator_bin, *common, "--operator", "ci-hold",
                                              "hold", "--walk", "--timeout", "30"])
        wait_for_line(hold_log, r"holding robot .* walking", 60, hold)
        bridge, bridge_log = procs.start("foxglove", [operator_bin, *common, "foxglove",
                                                      "--port", "0", "--timeout", "30"])
        m = wait_for_line(bridge_log, r"connect to (ws://[0-9.:]+)", 60, bridge)
        asyncio.run(live_check(m.group(1), config, args.seconds))
        out = os.path.join(logdir, "walk.mcap")
        record = subprocess.run([operator_bin, *common, "record", "--out", out, "--seconds",
                                 str(args.seconds), "--timeout", "30"], capture_output=True,
                                text=True, timeout=120)
        assert record.returncode == 0, record.stderr
        mcap_check(out)
    except BaseException:
        procs.stop_all()
        procs.dump()
        raise
    procs.stop_all()
    print("foxglove checks: 4 passed, 0 failed")


if __name__ == "__main__":
    main()
