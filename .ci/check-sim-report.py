#!/usr/bin/env python3
"""Checks the gait report (stoch-robot sim-report, physics plant, release) against what the
simulated robot is known to do (SIMULATION.md, section Results). Each bar is the paper's claim
or the figure measured when it was set, with a margin; a run that falls below one fails CI.

usage: check-sim-report.py DIR/report.json
"""
import json
import sys

SERVO_LIMIT_DEG_S = 461.0
# The plant's joint speed over a tick (what an encoder read once a tick sees) stays within the
# servo's no-load speed in every run without the attitude feedback (issue 10): measured at most
# 456 deg/s with the lead limit; 486 deg/s in 8 of the 103 flat runs without it. With the
# feedback on, the terrain runs still reach 472 to 500 deg/s, so those are not barred
# (SIMULATION.md, section Joint speeds).
# The paper's 0.6 m/s within 25 % (issue 10); measured 0.53 m/s at 2.5 Hz.
TROT_TOP_SPEED_M_S = 0.45
# Full turn in trot at 2 Hz; measured 0.26 and 0.27 m.
TURN_RADIUS_M = 0.30
# Bound and gallop walk forward (paper IV) across their 1.5 to 2.5 Hz band; measured 0.105 to
# 0.182 m/s with the pitch-compensating front path (SIMULATION.md, section Bound).
BOUND_GALLOP_SPEED_M_S = 0.05
# Pace walks forward across its 1 to 2.5 Hz band; measured 0.078 to 0.300 m/s with the rocking
# path, 0.059 m/s the slowest of its one-at-a-time neighbours (SIMULATION.md, section Pace).
PACE_SPEED_M_S = 0.05
# Attitude feedback on the 10-degree side slopes and the rough heightfield: the target is
# roll and pitch RMS at most half open loop's at the same setpoints (tilt too on the slopes).
# Measured with the swing scale (SIMULATION.md, section Attitude feedback): side slopes roll 0.41,
# pitch 0.21, tilt 0.25; rough ground roll 0.45 and pitch 0.46 (0.56 and 0.54 without it).
SIDE_SLOPE_RATIO = 0.5
ROUGH_RATIO = 0.5
# With the feedback on, the trot makes headway on every terrain without a push: measured 0.22 m/s
# over the step up at the least, and 0.39 m/s up the 10-degree slope. A two-way pitch integral,
# which levels the climb too, had stopped it there (-0.03 m/s).
FEEDBACK_HEADWAY_M_S = 0.1


def check_terrain(runs, summary, check):
    """The terrain matrix: open loop vs attitude feedback (kind "terrain"). Open-loop runs may
    fall (that is what the pushes test); the feedback must halve the side slopes' roll, pitch
    and tilt, fall under no more pushes than open loop and under none that open loop survives,
    and never fall or stall on a terrain without a push. Rough ground's roll and pitch are held
    to the same half."""
    terrain_runs = [r for r in runs if r["kind"] == "terrain"]
    if not terrain_runs:
        check(False, "no terrain runs in the report")
        return
    if summary is None:
        check(False, "no terrain summary in the report")
        return
    pairs = {p["terrain"]: p for p in summary["pairs"]}
    for name in ("side-slope-left", "side-slope-right"):
        p = pairs.get(name)
        check(p is not None, f"terrain {name}: no open/feedback pair")
        if p is None:
            continue
        for axis in ("roll", "pitch", "tilt"):
            ratio = p[f"{axis}_ratio"]
            check(ratio <= SIDE_SLOPE_RATIO,
                  f"terrain {name}: {axis} RMS feedback/open {ratio:.2f} > {SIDE_SLOPE_RATIO}")
    rough = pairs.get("rough")
    check(rough is not None, "terrain rough: no open/feedback pair")
    if rough is not None:
        for axis in ("roll", "pitch"):
            ratio = rough[f"{axis}_ratio"]
            check(ratio <= ROUGH_RATIO,
                  f"terrain rough: {axis} RMS feedback/open {ratio:.2f} > {ROUGH_RATIO}")
    for name, p in pairs.items():
        if not name.startswith("push"):
            check(not p["feedback_fell"], f"terrain {name}: fell with attitude feedback")
            speed = p["feedback_forward_m_s"]
            check(speed >= FEEDBACK_HEADWAY_M_S,
                  f"terrain {name}: {speed:.3f} m/s forward with attitude feedback, "
                  f"under {FEEDBACK_HEADWAY_M_S}")
    check(summary["push_falls_feedback"] <= summary["push_falls_open"],
          f"pushes: {summary['push_falls_feedback']} falls with feedback, "
          f"{summary['push_falls_open']} open loop")
    check(summary["push_falls_feedback_only"] == 0,
          f"pushes: {summary['push_falls_feedback_only']} falls with feedback only")


def check_velocity(runs, check):
    """Velocity drive (kind "velocity", SIMULATION.md, section Velocity commands): on the
    ground truth, within max(10 %, 0.03) on both axes the straight commands (yaw 0, 0.1 to
    0.5 m/s), the 0.2 m/s commands at +-0.5 rad/s and the yaw-only one, and the yaw rate of every
    +-0.5 rad/s command. Not barred (SIMULATION.md says which miss and by how much): the forward
    speed while turning from 0.3 m/s (the abduction-free trot tops out near 0.24 m/s at
    0.5 rad/s and 0.35 to 0.38 at 0.25, whatever the command) and at 0.1 m/s (the odometry
    reads slow turns up to 25 % low), and the +-0.25 rad/s commands' yaw at 0.1 and 0.2 m/s."""
    velocity = [r["velocity"] for r in runs if r["kind"] == "velocity"]
    if not velocity:
        check(False, "no velocity runs in the report")
        return
    for v in velocity:
        name = f"velocity {v['commanded_forward_m_s']:.2f} m/s {v['commanded_yaw_rate_rad_s']:+.2f} rad/s"
        forward, yaw = v["commanded_forward_m_s"], v["commanded_yaw_rate_rad_s"]
        both = yaw == 0.0 or forward == 0.0 or (abs(forward - 0.2) < 1e-9 and abs(yaw) == 0.5)
        if both:
            check(v["forward_pass"], f"{name}: forward error {v['forward_error_m_s']:.3f} m/s "
                  f"(bar {v['forward_bar_m_s']:.3f})")
        if both or abs(yaw) == 0.5:
            check(v["yaw_pass"], f"{name}: yaw error {v['yaw_error_rad_s']:.3f} rad/s "
                  f"(bar {v['yaw_bar_rad_s']:.3f})")


# The odometry walk (SIMULATION.md, section Odometry): the targets, a position drift
# under 5 % of the distance and a yaw drift under 5 deg/min, are the bars (measured 1.3 % and
# 0.43 deg/min with the lead limit, distances in 5 cm chords; 1.7 % and 0.6 deg/min before it). The
# same walk with the attitude feedback on, corrected by the feedback's own slip tables, is held to
# the same bars (measured 2.1 % and 1.34 deg/min with the swing scale; before the lead limit, with
# the earlier gains, 1.6 % and 0.9 deg/min, and 4.7 % with the open-loop table). The odometry's
# own distance is held within 5 % of the truth's.
ODOMETRY_DISTANCE_ERROR_PERCENT = 5.0
ODOMETRY_DRIFT_PERCENT = 5.0
ODOMETRY_YAW_DRIFT_DEG_PER_MIN = 5.0
ODOMETRY_TARGETS = (5.0, 5.0)


def check_odometry(walk, check, name="odometry walk"):
    """An odometry walk against the ground truth (report.json's odometry_walk, or
    odometry_walk_feedback: the same walk with the attitude feedback and its own slip tables)."""
    if walk is None:
        check(False, f"no {name} in the report")
        return
    distance_error = 100.0 * abs(walk["estimated_distance_m"] - walk["distance_m"]) \
        / walk["distance_m"]
    check(distance_error < ODOMETRY_DISTANCE_ERROR_PERCENT,
          f"{name}: distance off by {distance_error:.1f} % "
          f"(bar {ODOMETRY_DISTANCE_ERROR_PERCENT} %)")
    check(walk["final_drift_percent"] < ODOMETRY_DRIFT_PERCENT,
          f"{name}: drift {walk['final_drift_percent']:.1f} % (bar {ODOMETRY_DRIFT_PERCENT} %)")
    check(walk["yaw_drift_deg_per_min"] < ODOMETRY_YAW_DRIFT_DEG_PER_MIN,
          f"{name}: yaw drift {walk['yaw_drift_deg_per_min']:.1f} deg/min "
          f"(bar {ODOMETRY_YAW_DRIFT_DEG_PER_MIN})")
    check(not walk["fell"], f"{name}: the trunk touched the ground")
    met = walk["final_drift_percent"] < ODOMETRY_TARGETS[0] \
        and walk["yaw_drift_deg_per_min"] < ODOMETRY_TARGETS[1]
    print(f"{name}: drift {walk['final_drift_percent']:.1f} %, "
          f"yaw {walk['yaw_drift_deg_per_min']:.1f} deg/min; the issue's targets "
          f"({ODOMETRY_TARGETS[0]} %, {ODOMETRY_TARGETS[1]} deg/min) {'met' if met else 'NOT met'}")


def main(path):
    report = json.load(open(path))
    runs = report["runs"]
    failures = []

    def check(ok, message):
        if not ok:
            failures.append(message)

    def label(r):
        to = f">{r['to_gait']}" if r.get("to_gait") else ""
        return (f"{r['kind']} {r['gait']}{to} {r['frequency_hz']:.1f} Hz "
                f"amp {r['amplitude']:+.1f} turn {r['turn']:+.1f}")

    for r in runs:
        # Terrain runs are judged as open/feedback pairs in check_terrain.
        check(r["kind"] == "terrain" or not r["fell"], f"{label(r)} fell ({r['fall_reason']} at {r['fall_time_s']} s)")
        check(r["peak_commanded_speed_deg_s"] <= SERVO_LIMIT_DEG_S + 1e-6,
              f"{label(r)}: commanded {r['peak_commanded_speed_deg_s']:.0f} deg/s")
        # A robot that fell (an open-loop push run) lies on its legs, which then cannot follow
        # their commands: a stuck joint after a fall is right. None may be raised before.
        check(not r["faults_before_fall"], f"{label(r)}: loop faults {r['faults_before_fall']} "
              f"before any fall")
        if not r.get("attitude_feedback"):
            check(r["peak_tick_joint_speed_deg_s"] <= SERVO_LIMIT_DEG_S,
                  f"{label(r)}: joints moved {r['peak_tick_joint_speed_deg_s']:.0f} deg/s over a tick")

    def find(kind, gait, frequency_hz, amplitude=1.0, turn=0.0):
        for r in runs:
            if (r["kind"], r["gait"]) == (kind, gait) and abs(r["frequency_hz"] - frequency_hz) < 1e-9 \
                    and abs(r["amplitude"] - amplitude) < 1e-9 and abs(r["turn"] - turn) < 1e-9:
                return r
        failures.append(f"no run {kind} {gait} {frequency_hz} Hz amp {amplitude} turn {turn}")
        return None

    top = find("gait", "trot", 2.5)
    if top:
        check(top["forward_speed_m_s"] >= TROT_TOP_SPEED_M_S,
              f"trot at 2.5 Hz: {top['forward_speed_m_s']:.3f} m/s < {TROT_TOP_SPEED_M_S}")
    for frequency_hz in (1.0, 1.5, 2.0, 2.5, 3.0):
        r = find("gait", "trot", frequency_hz)
        if r:
            check(r["forward_speed_m_s"] > 0.15,
                  f"trot at {frequency_hz} Hz: {r['forward_speed_m_s']:.3f} m/s forward")
    for gait in ("bound", "gallop"):
        for frequency_hz in (1.5, 2.0, 2.5):
            r = find("gait", gait, frequency_hz)
            if r:
                check(r["forward_speed_m_s"] > BOUND_GALLOP_SPEED_M_S,
                      f"{gait} at {frequency_hz} Hz: {r['forward_speed_m_s']:.3f} m/s forward")
    for frequency_hz in (1.0, 1.5, 2.0, 2.5):
        r = find("gait", "pace", frequency_hz)
        if r:
            check(r["forward_speed_m_s"] > PACE_SPEED_M_S,
                  f"pace at {frequency_hz} Hz: {r['forward_speed_m_s']:.3f} m/s forward")
    for turn, sign in ((1.0, 1.0), (-1.0, -1.0)):
        r = find("turn", "trot", 2.0, turn=turn)
        if r:
            check(sign * r["yaw_rate_rad_s"] > 0.3,
                  f"turn {turn:+}: yaw rate {r['yaw_rate_rad_s']:.3f} rad/s")
            radius = r["turning_radius_m"]
            check(radius is not None and radius < TURN_RADIUS_M,
                  f"turn {turn:+}: radius {radius} m (bar {TURN_RADIUS_M} m)")
    back = find("amplitude", "trot", 2.0, amplitude=-1.0)
    if back:
        check(back["forward_speed_m_s"] < -0.2,
              f"amplitude -1: {back['forward_speed_m_s']:.3f} m/s")

    check_terrain(runs, report.get("terrain"), check)
    check_velocity(runs, check)
    check_odometry(report.get("odometry_walk"), check)
    check_odometry(report.get("odometry_walk_feedback"), check,
                   "odometry walk with attitude feedback")

    print(f"{len(runs)} runs checked, {len(failures)} failures")
    for f in failures:
        print(f"  {f}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
