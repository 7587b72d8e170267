//! The controller: one call per tick turns setpoints into joint targets (docs/control-law.md).
//!
//! Order each tick: sanitise the setpoints, retarget the CPG on a gait change, advance the CPG
//! and the turning filter, ask the speed envelope for the stride factor, then per leg: the path
//! at the old and new phase, the foot filter, IK, joint and speed limits, FK of the result and
//! the servo map. The same setpoint sequence always gives bit-identical outputs, and nothing
//! here allocates after [`Controller::new`].

use super::attitude::AttitudeMemory;
use super::config::{ConfigError, ControlConfig};
use super::cpg::{Cpg, CpgDecays};
use super::foot_filter::FootFilter;
use super::geometry::{FootPosition, LegJoints, LEG_COUNT};
use super::output::{LegFlags, LegOutput, TickOutput};
use super::params::{standing_pose, ControlParams};
use super::speed::StrideLimit;
use super::trajectory::LegPath;
use super::turning::{desired_alpha, TurnFilter};
use std::f64::consts::TAU;
use stoch_protocol::setpoint::range;
use stoch_protocol::Setpoints;

/// The longest time step a tick accepts; a longer gap (a stalled loop) is taken as this much.
pub const MAX_DT_S: f64 = 0.1;

/// exp(−a dt) of every filter, cached for the last dt so a fixed-rate loop computes them once.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Decays {
    dt_s: f64,
    cpg: CpgDecays,
    foot: f64,
    turn: f64,
}

impl Decays {
    fn new(params: &ControlParams, dt_s: f64) -> Self {
        Decays {
            dt_s,
            cpg: CpgDecays::new(&params.cpg, dt_s),
            foot: libm::exp(-params.foot_filter_gain_per_s * dt_s),
            turn: libm::exp(-params.turn_gain_per_s * dt_s),
        }
    }
}

/// The controller's tick-to-tick state without its parameters: `Copy`, so the loop can take it
/// without allocating, and serialisable, so a recording can start from it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ControllerState {
    setpoints: Setpoints,
    cpg: Cpg,
    turn: TurnFilter,
    feet: [FootFilter; LEG_COUNT],
    commanded: [LegJoints; LEG_COUNT],
    feedback: [FootPosition; LEG_COUNT],
    attitude: AttitudeMemory,
    inner_side_backward: bool,
    decays: Decays,
    out: TickOutput,
}

/// The walking controller.
#[derive(Clone, Debug)]
pub struct Controller {
    params: ControlParams,
    setpoints: Setpoints,
    cpg: Cpg,
    turn: TurnFilter,
    feet: [FootFilter; LEG_COUNT],
    commanded: [LegJoints; LEG_COUNT],
    /// Δ of the foot filter per leg, m/s: the hook for sensory feedback (zero by default).
    feedback: [FootPosition; LEG_COUNT],
    /// The attitude feedback's integral: here so that keyframes carry it and a restart of the
    /// walk clears it with the feet's offsets.
    attitude: AttitudeMemory,
    /// The turn law in force: the configured one, or the velocity drive's map's while it
    /// drives (its yaw table was measured under that law).
    inner_side_backward: bool,
    decays: Decays,
    out: TickOutput,
}

impl Controller {
    /// Validates and resolves `config`; the controller starts walking `Setpoints::default()`.
    pub fn new(config: &ControlConfig) -> Result<Self, ConfigError> {
        let params = ControlParams::resolve(config)?;
        let stand = standing_pose(&params);
        let decays = Decays::new(&params, 0.02);
        let mut controller = Controller {
            setpoints: Setpoints::default(),
            cpg: Cpg::locked([0.0; LEG_COUNT], 0.0),
            turn: TurnFilter::new([1.0; LEG_COUNT]),
            feet: stand.map(|j| FootFilter::new(params.kinematics.forward(j))),
            commanded: stand,
            feedback: [FootPosition::default(); LEG_COUNT],
            attitude: AttitudeMemory::default(),
            inner_side_backward: params.inner_side_backward,
            decays,
            out: TickOutput::default(),
            params,
        };
        controller.start_walking(&Setpoints::default());
        Ok(controller)
    }

    pub fn params(&self) -> &ControlParams {
        &self.params
    }

    /// Whether a turn steps the inner side backwards (α = 1 − 2|turn|) rather than stopping it
    /// (α = 1 − |turn|): the law in force.
    pub fn inner_side_backward(&self) -> bool {
        self.inner_side_backward
    }

    /// Chooses the turn law from the next tick on; the turning filter carries α smoothly across
    /// the switch. The loop sets it every tick (the velocity drive's map's law while it drives).
    pub fn set_inner_side_backward(&mut self, on: bool) {
        self.inner_side_backward = on;
    }

    /// The last tick's output.
    pub fn output(&self) -> &TickOutput {
        &self.out
    }

    /// Everything that changes from tick to tick, for the flight recorder's keyframes.
    pub fn state(&self) -> ControllerState {
        ControllerState {
            setpoints: self.setpoints,
            cpg: self.cpg,
            turn: self.turn,
            feet: self.feet,
            commanded: self.commanded,
            feedback: self.feedback,
            attitude: self.attitude,
            inner_side_backward: self.inner_side_backward,
            decays: self.decays,
            out: self.out,
        }
    }

    /// Puts back a state taken by [`Controller::state`] (the parameters stay this controller's).
    pub fn restore(&mut self, state: &ControllerState) {
        self.setpoints = state.setpoints;
        self.cpg = state.cpg;
        self.turn = state.turn;
        self.feet = state.feet;
        self.commanded = state.commanded;
        self.feedback = state.feedback;
        self.attitude = state.attitude;
        self.inner_side_backward = state.inner_side_backward;
        self.decays = state.decays;
        self.out = state.out;
    }

    /// Restarts at tick 0 already walking `setpoints` in steady state: phases locked, ω at the
    /// commanded frequency, α at the commanded turn, feet on the path.
    pub fn start_walking(&mut self, setpoints: &Setpoints) -> &TickOutput {
        self.setpoints = sanitise(&Setpoints::default(), setpoints);
        let gait = self.params.gaits.get(self.setpoints.gait);
        self.cpg = Cpg::locked(gait.offsets_rad, TAU * self.setpoints.frequency_hz);
        self.turn = TurnFilter::new(desired_alpha(self.setpoints.turn, self.inner_side_backward));
        let (paths, limit) = self.leg_paths();
        let desired = positions_at(&paths, self.cpg.phases_rad());
        for (leg, foot) in desired.iter().enumerate() {
            self.feet[leg] = FootFilter::new(*foot);
            let ik = self.params.kinematics.inverse(*foot).joints;
            self.commanded[leg] = self.params.limits.clamp_to_box(ik).0;
        }
        self.restart_output();
        self.finish_legs(&desired, limit, 0.0);
        &self.out
    }

    /// Restarts at tick 0 from a measured or commanded pose, with ω at zero: the frequency
    /// filter ramps the stride in and the foot filter draws the feet onto the path.
    pub fn start_from_pose(
        &mut self,
        setpoints: &Setpoints,
        pose: &[LegJoints; LEG_COUNT],
    ) -> &TickOutput {
        self.setpoints = sanitise(&Setpoints::default(), setpoints);
        let gait = self.params.gaits.get(self.setpoints.gait);
        self.cpg = Cpg::locked(gait.offsets_rad, 0.0);
        self.turn = TurnFilter::new(desired_alpha(self.setpoints.turn, self.inner_side_backward));
        self.commanded = pose.map(|joints| self.params.limits.clamp_to_box(joints).0);
        self.feet = self
            .commanded
            .map(|joints| FootFilter::new(self.params.kinematics.forward(joints)));
        let (paths, limit) = self.leg_paths();
        self.restart_output();
        self.finish_legs(&positions_at(&paths, self.cpg.phases_rad()), limit, 0.0);
        &self.out
    }

    /// Sets Δ, the sensory-feedback input of the foot filter, per leg (m/s).
    pub fn set_foot_feedback(&mut self, delta: [FootPosition; LEG_COUNT]) {
        self.feedback = delta.map(|d| {
            if d.x_m.is_finite() && d.y_m.is_finite() {
                d
            } else {
                FootPosition::default()
            }
        });
    }

    /// Each foot filter's offset from its path made by Δ, m (what feedback has moved the feet).
    pub fn foot_feedback_offsets(&self) -> [FootPosition; LEG_COUNT] {
        self.feet.map(|f| f.feedback_offset())
    }

    /// The attitude feedback's memory (kept here, set by the loop's attitude tap).
    pub fn attitude_memory(&self) -> AttitudeMemory {
        self.attitude
    }

    pub fn set_attitude_memory(&mut self, memory: AttitudeMemory) {
        self.attitude = memory;
    }

    /// Advances one tick of `dt_s` following `requested` and returns the tick's output.
    ///
    /// Non-finite setpoint fields keep the value in force and finite ones are clamped into the
    /// protocol's ranges, so no input can drive the joints outside their limits.
    pub fn step(&mut self, requested: &Setpoints, dt_s: f64) -> &TickOutput {
        let dt_s = if dt_s.is_finite() {
            dt_s.clamp(0.0, MAX_DT_S)
        } else {
            0.0
        };
        let previous_gait = self.setpoints.gait;
        self.setpoints = sanitise(&self.setpoints, requested);
        if self.setpoints.gait != previous_gait {
            self.cpg
                .set_offset_targets(self.params.gaits.get(self.setpoints.gait).offsets_rad);
        }
        if self.decays.dt_s != dt_s {
            self.decays = Decays::new(&self.params, dt_s);
        }
        let phases_old = self.cpg.phases_rad();
        self.cpg.step(
            TAU * self.setpoints.frequency_hz,
            dt_s,
            &self.params.cpg,
            &self.decays.cpg,
        );
        self.turn.step(
            desired_alpha(self.setpoints.turn, self.inner_side_backward),
            self.decays.turn,
        );
        let (paths, limit) = self.leg_paths();
        let desired = positions_at(&paths, self.cpg.phases_rad());
        for leg in 0..LEG_COUNT {
            let old = paths[leg].position(phases_old[leg]);
            let gain = self.params.foot_filter_gain_per_s;
            self.feet[leg].update(
                old,
                desired[leg],
                self.decays.foot,
                gain,
                self.feedback[leg],
            );
        }
        self.out.tick += 1;
        self.out.time_s += dt_s;
        self.finish_legs(&desired, limit, dt_s);
        &self.out
    }

    /// This tick's path per leg, with amplitude, turning, height and the speed envelope applied.
    fn leg_paths(&self) -> ([LegPath; LEG_COUNT], StrideLimit) {
        let sp = &self.setpoints;
        let alpha = self.turn.alpha();
        let widest = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let limit = self.params.envelope.stride_limit(
            sp.gait,
            sp.height_m,
            sp.amplitude.abs() * widest,
            self.cpg.omega_rad_s(),
            self.params.stride_speed_target_rad_s,
        );
        let gait = self.params.gaits.get(sp.gait);
        let paths = std::array::from_fn(|leg| LegPath {
            weights: gait.weights[leg],
            stride_scale: sp.amplitude * alpha[leg] * limit.factor,
            height_shift_m: self.params.nominal_height_m - sp.height_m,
        });
        (paths, limit)
    }

    fn restart_output(&mut self) {
        self.attitude = AttitudeMemory::default();
        self.out.tick = 0;
        self.out.time_s = 0.0;
    }

    /// IK, limits, FK and servo mapping of the filtered feet; fills the output. `desired` is
    /// this tick's path evaluated at the current phases.
    fn finish_legs(&mut self, desired: &[FootPosition; LEG_COUNT], limit: StrideLimit, dt_s: f64) {
        let p = &self.params;
        let phases = self.cpg.phases_rad();
        let offsets = self.cpg.offsets_rad();
        let alpha = self.turn.alpha();
        for leg in 0..LEG_COUNT {
            let filtered = self.feet[leg].position();
            let ik = p.kinematics.inverse(filtered);
            let limited = p.limits.apply(ik.joints, self.commanded[leg], dt_s);
            self.commanded[leg] = limited.joints;
            self.out.legs[leg] = LegOutput {
                phase_rad: phases[leg],
                offset_rad: offsets[leg],
                turn_alpha: alpha[leg],
                desired_foot: desired[leg],
                filtered_foot: filtered,
                commanded_foot: p.kinematics.forward(limited.joints),
                target: ik.joints,
                commanded: limited.joints,
                pulse_us: [0.0; 2],
                counts: [0; 2],
                flags: LegFlags {
                    reach_clamped: ik.reach_clamped,
                    speed_scaled: limit.scaled,
                    joint_limited: limited.joint_limited,
                    rate_limited: limited.rate_limited,
                },
            };
        }
        // The one joint-to-servo map; the loop writes exactly these counts while walking.
        let frame = p.servo_frame(&self.commanded);
        for (leg, out) in self.out.legs.iter_mut().enumerate() {
            out.pulse_us = [frame.pulses_us[2 * leg], frame.pulses_us[2 * leg + 1]];
            out.counts = [frame.counts[2 * leg], frame.counts[2 * leg + 1]];
        }
        self.out.setpoints = self.setpoints;
        self.out.omega_rad_s = self.cpg.omega_rad_s();
        self.out.omega_desired_rad_s = TAU * self.setpoints.frequency_hz;
        self.out.stride_factor = limit.factor;
        self.out.max_frequency_hz = limit.max_frequency_hz;
    }
}

/// Each leg's path evaluated at its phase.
fn positions_at(
    paths: &[LegPath; LEG_COUNT],
    phases_rad: [f64; LEG_COUNT],
) -> [FootPosition; LEG_COUNT] {
    std::array::from_fn(|leg| paths[leg].position(phases_rad[leg]))
}

/// Keeps `current` for non-finite fields and clamps finite ones into the protocol ranges.
pub fn sanitise(current: &Setpoints, requested: &Setpoints) -> Setpoints {
    let pick = |now: f64, asked: f64, r: &std::ops::RangeInclusive<f64>| {
        if asked.is_finite() {
            asked.clamp(*r.start(), *r.end())
        } else {
            now
        }
    };
    Setpoints {
        gait: requested.gait,
        frequency_hz: pick(
            current.frequency_hz,
            requested.frequency_hz,
            &range::FREQUENCY_HZ,
        ),
        amplitude: pick(current.amplitude, requested.amplitude, &range::AMPLITUDE),
        turn: pick(current.turn, requested.turn, &range::TURN),
        height_m: pick(current.height_m, requested.height_m, &range::HEIGHT_M),
    }
}
