//! The robot crate's one integration-test binary (each extra binary would link everything again).

mod alloc_counter;
mod attitude;
mod authority;
mod authority_props;
mod authority_rig;
mod calibration;
mod common;
mod control_config;
mod cpg_and_gaits;
mod describe;
mod docs_examples;
mod estop_race;
mod filter_and_turning;
mod flight_recorder;
mod kinematics_and_basis;
mod loop_modes;
mod loop_rig;
mod loop_safety;
mod loop_scheduler;
mod odometry;
mod odometry_physics;
mod operator_tokens;
mod plan_script;
mod process_signals;
mod recorder_triggers;
mod safety_properties;
mod tick_allocations;
mod velocity;
mod velocity_map;
mod velocity_node;
mod velocity_support;
mod zenoh_node;
mod zenoh_support;

#[global_allocator]
static ALLOCATOR: alloc_counter::MeteringAllocator = alloc_counter::MeteringAllocator;
