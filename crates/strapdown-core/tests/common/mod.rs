//! Helpers shared by the sensor-block tests and benchmarks.

use strapdown_core::compensation::Level;
use strapdown_core::sensors::{
    deflection_angles, AngleSlices, Motion, SensorBlock, Start, DEFAULT_MAX_STEP_S,
};

/// The forward model's angles at `t_s`: (β rows, φ rows, flags), started at the steady state.
pub fn forward_angles(
    block: &SensorBlock,
    physics: Level,
    motion: &impl Fn(f64) -> Motion,
    t_s: &[f64],
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<u32>) {
    let n = t_s.len();
    let (mut beta, mut phi) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    let (mut saturated, mut flags) = (vec![[false; 6]; n], vec![0; n]);
    deflection_angles(
        block,
        physics,
        motion,
        t_s,
        DEFAULT_MAX_STEP_S,
        Start::SteadyState,
        AngleSlices {
            beta_rad: &mut beta,
            phi_rad: &mut phi,
            saturated: &mut saturated,
            flags: &mut flags,
        },
    )
    .expect("valid forward run");
    (beta, phi, flags)
}
