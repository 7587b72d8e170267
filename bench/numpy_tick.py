#!/usr/bin/env python3
"""The Stoch control tick in Python with numpy, for `stoch-bench tick`.

This is the four-leg tick of docs/control-law.md written the way the Stoch group's own Python
controller is written: numpy arrays per leg and a numpy CPG, one call per tick. Per tick:

- CPG: four phase oscillators with all-to-all coupling K sin(phi_j - phi_i - (Phi_j - Phi_i)),
  the frequency filter (integrated exactly) and the phase-offset filter;
- the six-term basis [1, cos, sin, cos 2, sin 2, sin 3] for x and y, with amplitude and turning
  (alpha filtered) scaling the stride about the neutral x0 = W_x[0], and the height shift;
- the modified low-pass filter with the exact error update (path at the old and new phase);
- IK on the knee-back branch with atan2, projecting targets onto the reachable annulus;
- joint limits about the standing pose, the branch fold, and the servo rate clamp;
- the servo map to microseconds and PCA9685 counts.

It starts from the same steady trot at 2 Hz as the Rust benchmark (defaults of
robot/default-config.toml) and prints one JSON object: the median time per tick over batches,
and the servo pulses after --check-ticks ticks, which the Rust side compares with its own.
"""

import argparse
import json
import math
import platform
import sys
import time

try:
    import numpy as np
except ImportError as error:  # the bench reports this and leaves the ratio unknown
    print(json.dumps({"error": f"numpy is not installed for {sys.executable}: {error}"}))
    sys.exit(2)

TAU = 2.0 * np.pi

# docs/control-law.md: default gains, geometry and limits, the trot of the gait table;
# robot/default-config.toml servos.
K_COUPLING = 2.0
A_OMEGA = 1.25
A_OFFSET = 1.25
A_FOOT = 10.0
A_TURN = 3.0
THIGH = 0.12
SHANK = 0.12
REACH_MARGIN = 0.002
NOMINAL_HEIGHT = 0.20
HIP_RANGE = np.deg2rad(45.0)
KNEE_RANGE = np.deg2rad(70.0)
MAX_SPEED = np.deg2rad(461.0)
TROT_OFFSETS = np.array([0.0, 0.5, 0.5, 0.0]) * TAU
W_X = np.array([0.0, 0.0638, 0.0173, 0.0045, -0.0075, 0.0015])
W_Y = np.array([-0.20342, 0.00231, -0.0108, -0.00572, -0.00242, 0.00156])
HIP_SERVO = (1500.0, 5.925925925925926, 700.0, 2300.0)  # neutral, us/deg, min, max
KNEE_SERVO = (1500.0, 5.555555555555555, 1000.0, 2000.0)
DIRECTIONS = [(1.0, 1.0), (-1.0, -1.0), (1.0, 1.0), (-1.0, -1.0)]  # FL, FR, HL, HR
OSCILLATOR_HZ = 25e6
PWM_HZ = 50.0


def wrap_to_tau(angle):
    wrapped = np.mod(angle, TAU)
    return np.where(wrapped >= TAU, 0.0, wrapped)


def inverse_kinematics(foot):
    """Knee-back branch; a target outside the annulus is projected radially onto it."""
    r_min = abs(THIGH - SHANK) + REACH_MARGIN
    r_max = THIGH + SHANK - REACH_MARGIN
    clamped = False
    if not np.all(np.isfinite(foot)):
        foot, clamped = np.array([0.0, -0.5 * (r_min + r_max)]), True
    r = np.hypot(foot[0], foot[1])
    if r < 1e-9:
        foot, clamped = np.array([0.0, -max(r_min, 1e-9)]), True
    elif r < r_min or r > r_max:
        foot, clamped = foot * (np.clip(r, r_min, r_max) / r), True
    r_sq = foot[0] * foot[0] + foot[1] * foot[1]
    cos_flexion = np.clip((r_sq - THIGH**2 - SHANK**2) / (2.0 * THIGH * SHANK), -1.0, 1.0)
    flexion = np.arccos(cos_flexion)
    theta = np.arctan2(foot[0], -foot[1])
    beta = np.arctan2(SHANK * np.sin(flexion), THIGH + SHANK * np.cos(flexion))
    hip = theta - beta
    return np.array([hip, hip + flexion]), clamped


STAND_POSE, _ = inverse_kinematics(np.array([0.0, -NOMINAL_HEIGHT]))
PRESCALE = min(max(round(OSCILLATOR_HZ / (4096.0 * PWM_HZ)) - 1.0, 3.0), 255.0)
COUNTS_PER_US = 4096.0 * (OSCILLATOR_HZ / (4096.0 * (PRESCALE + 1.0))) / 1e6


class Leg:
    """One leg's path weights, foot filter state, joint limits and servo maps, as arrays."""

    def __init__(self, index, phase, stride):
        self.w_x = W_X.copy()
        self.w_y = W_Y.copy()
        self.lower = STAND_POSE - np.array([HIP_RANGE, KNEE_RANGE])
        self.upper = STAND_POSE + np.array([HIP_RANGE, KNEE_RANGE])
        self.neutral_us = np.array([HIP_SERVO[0], KNEE_SERVO[0]])
        self.us_per_rad = np.rad2deg(np.array([HIP_SERVO[1], KNEE_SERVO[1]])) * np.array(
            DIRECTIONS[index])
        self.min_us = np.array([HIP_SERVO[2], KNEE_SERVO[2]])
        self.max_us = np.array([HIP_SERVO[3], KNEE_SERVO[3]])
        self.foot = self.path(phase, stride, 0.0)
        self.joints = self.clamp_to_box(inverse_kinematics(self.foot)[0])
        self.delta = np.zeros(2)  # sensory feedback input of the foot filter (zero)
        self.pulse_us = self.servo_pulses(self.joints)
        self.counts = self.servo_counts(self.pulse_us)

    def path(self, phase, stride, height_shift):
        basis = np.array([1.0, np.cos(phase), np.sin(phase), np.cos(2.0 * phase),
                          np.sin(2.0 * phase), np.sin(3.0 * phase)])
        x0 = self.w_x[0]
        return np.array([x0 + stride * (np.dot(basis, self.w_x) - x0),
                         np.dot(basis, self.w_y) + height_shift])

    def clamp_to_box(self, target):
        joints = np.clip(target, self.lower, self.upper)
        if joints[1] < joints[0]:  # would cross onto the other branch: fold onto flexion 0
            lo = max(self.lower[0], self.lower[1])
            hi = min(self.upper[0], self.upper[1])
            common = np.clip(0.5 * (joints[0] + joints[1]), lo, hi)
            joints = np.array([common, common])
        return joints

    def servo_pulses(self, joints):
        pulse = self.neutral_us + self.us_per_rad * (joints - STAND_POSE)
        return np.clip(pulse, self.min_us, self.max_us)

    @staticmethod
    def servo_counts(pulse_us):
        return np.clip(np.floor(pulse_us * COUNTS_PER_US + 0.5), 0, 4095).astype(np.int64)

    def step(self, phase_old, phase_new, stride, height_shift, decay, dt):
        target_old = self.path(phase_old, stride, height_shift)
        target_new = self.path(phase_new, stride, height_shift)
        self.foot = target_new + (self.foot - target_old) * decay + self.delta * (1.0 - decay) / A_FOOT
        ik, _ = inverse_kinematics(self.foot)
        boxed = self.clamp_to_box(ik)
        max_step = MAX_SPEED * max(dt, 0.0)
        self.joints = self.joints + np.clip(boxed - self.joints, -max_step, max_step)
        self.pulse_us = self.servo_pulses(self.joints)
        self.counts = self.servo_counts(self.pulse_us)


class Controller:
    def __init__(self, frequency_hz=2.0, amplitude=1.0, turn=0.0, height=0.20):
        self.frequency_hz, self.amplitude, self.turn, self.height = frequency_hz, amplitude, turn, height
        self.offsets = wrap_to_tau(TROT_OFFSETS)
        self.offset_targets = self.offsets.copy()
        self.phases = self.offsets.copy()
        self.omega = TAU * frequency_hz
        self.alpha = self.desired_alpha()
        stride = amplitude * self.alpha
        self.legs = [Leg(i, self.phases[i], stride[i]) for i in range(4)]
        self.dt = None

    def desired_alpha(self):
        turn = float(np.clip(self.turn, -1.0, 1.0))
        inner = 1.0 - abs(turn)
        left = np.array([True, False, True, False])
        alpha = np.ones(4)
        if turn > 0.0:
            alpha[left] = inner
        elif turn < 0.0:
            alpha[~left] = inner
        return alpha

    def step(self, dt):
        if dt != self.dt:
            self.dt = dt
            self.decay_omega = np.exp(-A_OMEGA * dt)
            self.decay_offset = np.exp(-A_OFFSET * dt)
            self.decay_foot = np.exp(-A_FOOT * dt)
            self.decay_turn = np.exp(-A_TURN * dt)
        omega_desired = TAU * self.frequency_hz
        phases_old = self.phases.copy()
        error = self.omega - omega_desired
        advance = omega_desired * dt + error * (1.0 - self.decay_omega) / A_OMEGA
        self.omega = omega_desired + error * self.decay_omega
        coupling = (self.phases[None, :] - self.phases[:, None]
                    - (self.offsets[None, :] - self.offsets[:, None]))
        rate = K_COUPLING * np.sum(np.sin(coupling), axis=1)
        self.phases = wrap_to_tau(self.phases + advance + rate * dt)
        self.offsets = self.offset_targets + (self.offsets - self.offset_targets) * self.decay_offset
        alpha_d = self.desired_alpha()
        self.alpha = alpha_d + (self.alpha - alpha_d) * self.decay_turn
        stride = self.amplitude * self.alpha
        height_shift = NOMINAL_HEIGHT - self.height
        for i, leg in enumerate(self.legs):
            leg.step(phases_old[i], self.phases[i], stride[i], height_shift, self.decay_foot, dt)
        return [leg.counts for leg in self.legs]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, default=20)
    parser.add_argument("--ticks-per-batch", type=int, default=2000)
    parser.add_argument("--check-ticks", type=int, default=500)
    parser.add_argument("--dt", type=float, default=0.02)
    args = parser.parse_args()
    if args.batches < 1 or args.ticks_per_batch < 1:
        parser.error("--batches and --ticks-per-batch must be at least 1")

    check = Controller()
    for _ in range(args.check_ticks):
        check.step(args.dt)
    pulses = [float(p) for leg in check.legs for p in leg.pulse_us]
    counts = [int(c) for leg in check.legs for c in leg.counts]

    controller = Controller()
    for _ in range(args.ticks_per_batch):  # warm-up
        controller.step(args.dt)
    per_tick_ns = []
    for _ in range(args.batches):
        start = time.perf_counter_ns()
        for _ in range(args.ticks_per_batch):
            controller.step(args.dt)
        per_tick_ns.append((time.perf_counter_ns() - start) / args.ticks_per_batch)
    per_tick_ns.sort()
    mid = len(per_tick_ns) // 2
    median = per_tick_ns[mid] if len(per_tick_ns) % 2 else 0.5 * (per_tick_ns[mid - 1] + per_tick_ns[mid])
    print(json.dumps({
        "median_tick_ns": median,
        "batch_tick_ns": per_tick_ns,
        "batches": args.batches,
        "ticks_per_batch": args.ticks_per_batch,
        "check_ticks": args.check_ticks,
        "pulses_us_after_check": pulses,
        "counts_after_check": counts,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "stand_pose_deg": [math.degrees(a) for a in STAND_POSE],
    }))


if __name__ == "__main__":
    main()
