//! The CSV layout of `plan`: one row per tick, columns per leg.

use crate::core::{Leg, TickOutput};

const PER_LEG: [&str; 16] = [
    "phase_rad",
    "offset_rad",
    "turn_alpha",
    "xd_m",
    "yd_m",
    "xf_m",
    "yf_m",
    "x_m",
    "y_m",
    "hip_rad",
    "knee_rad",
    "hip_us",
    "knee_us",
    "reach_clamped",
    "speed_scaled",
    "rate_limited",
];

/// Column names: `t_s`, `tick`, the setpoints and ω, then `L_<field>` for each leg.
pub fn header() -> Vec<String> {
    let mut columns: Vec<String> = [
        "t_s",
        "tick",
        "gait",
        "frequency_hz",
        "amplitude",
        "turn",
        "height_m",
        "omega_rad_s",
        "stride_factor",
    ]
    .iter()
    .map(|c| c.to_string())
    .collect();
    for leg in Leg::ALL {
        columns.extend(
            PER_LEG
                .iter()
                .map(|field| format!("{}_{field}", leg.name())),
        );
    }
    columns
}

fn flag(on: bool) -> String {
    u8::from(on).to_string()
}

/// Fills `row` with the fields of one tick, in [`header`] order; `t_s` is tick / rate, exact
/// rather than a running sum. Floats use Rust's shortest
/// round-trip formatting, so the text is exact and deterministic.
pub fn fill(row: &mut Vec<String>, tick: &TickOutput, rate_hz: f64) {
    row.clear();
    let sp = &tick.setpoints;
    row.extend([
        (tick.tick as f64 / rate_hz).to_string(),
        tick.tick.to_string(),
        sp.gait.to_string(),
        sp.frequency_hz.to_string(),
        sp.amplitude.to_string(),
        sp.turn.to_string(),
        sp.height_m.to_string(),
        tick.omega_rad_s.to_string(),
        tick.stride_factor.to_string(),
    ]);
    for leg in &tick.legs {
        row.extend([
            leg.phase_rad.to_string(),
            leg.offset_rad.to_string(),
            leg.turn_alpha.to_string(),
            leg.desired_foot.x_m.to_string(),
            leg.desired_foot.y_m.to_string(),
            leg.filtered_foot.x_m.to_string(),
            leg.filtered_foot.y_m.to_string(),
            leg.commanded_foot.x_m.to_string(),
            leg.commanded_foot.y_m.to_string(),
            leg.commanded.hip_rad.to_string(),
            leg.commanded.knee_rad.to_string(),
            leg.pulse_us[0].to_string(),
            leg.pulse_us[1].to_string(),
            flag(leg.flags.reach_clamped),
            flag(leg.flags.speed_scaled),
            flag(leg.flags.rate_limited),
        ]);
    }
}
