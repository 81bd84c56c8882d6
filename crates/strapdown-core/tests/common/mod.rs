//! Helpers shared by the sensor-block tests and benchmarks.
#![allow(dead_code)] // each test binary uses its own subset

use strapdown_core::compensation::{recover, Level, RecoveredSlices};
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

/// The batch inversion's outputs, rows by sample.
pub struct Recovered {
    pub omega: Vec<[f64; 3]>,
    pub omega_dot: Vec<[f64; 3]>,
    pub w: Vec<[f64; 3]>,
    pub flags: Vec<u32>,
}

/// `recover` of the angles `beta`, `phi` at `t_s` at `level`.
pub fn recovered(
    block: &SensorBlock,
    level: Level,
    t_s: &[f64],
    beta: &[[f64; 3]],
    phi: &[[f64; 3]],
) -> Recovered {
    let n = t_s.len();
    let mut out = Recovered {
        omega: vec![[0.0; 3]; n],
        omega_dot: vec![[0.0; 3]; n],
        w: vec![[0.0; 3]; n],
        flags: vec![0; n],
    };
    recover(
        block,
        level,
        t_s,
        beta,
        phi,
        RecoveredSlices {
            omega_b_rad_s: &mut out.omega,
            omega_dot_b_rad_s2: &mut out.omega_dot,
            w_b_m_s2: &mut out.w,
            flags: &mut out.flags,
        },
    )
    .expect("valid inversion");
    out
}
