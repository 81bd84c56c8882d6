//! The navigation benchmarks' data and runs, shared by the criterion benches (`navigation`) and
//! the best-of-N timing (`best_of`): 10^4 samples at 1 kHz of a smooth tumbling motion, as rates
//! (ω, W) and as the Table 2 instruments' angles from the forward model.

#![allow(dead_code)] // each bench binary uses its own subset

#[path = "../../tests/common/mod.rs"]
pub mod common;

use core::hint::black_box;
use strapdown_core::compensation::{CompensatedSample, Level, StreamingCompensator};
use strapdown_core::computer::{
    AnglesComputer, IncrementComputer, NavigationComputer, NavigationConfig,
};
use strapdown_core::sensors::{Motion, SensorBlock};
use strapdown_core::Vec3;

/// Samples per run.
pub const SAMPLES: usize = 10_000;
/// Sampling rate (Hz).
pub const RATE_HZ: f64 = 1000.0;

/// The motion: rates of 0.07–0.13 rad/s and about 1 g of specific force, each varying at its
/// own frequency.
pub fn motion(t: f64) -> Motion {
    Motion {
        omega_b_rad_s: Vec3::new(
            0.1 * (0.8 * t).sin(),
            0.07 * t.cos(),
            0.13 * (0.2 * t).sin(),
        ),
        omega_dot_b_rad_s2: Vec3::new(
            0.08 * (0.8 * t).cos(),
            -0.07 * t.sin(),
            0.026 * (0.2 * t).cos(),
        ),
        w_b_m_s2: Vec3::new(
            0.5 * (0.6 * t).sin(),
            9.8 + 0.2 * t.cos(),
            0.3 * (1.1 * t).sin(),
        ),
    }
}

/// One run's inputs.
pub struct ChainData {
    pub block: SensorBlock,
    pub config: NavigationConfig,
    pub t_s: Vec<f64>,
    pub omega_b_rad_s: Vec<[f64; 3]>,
    pub w_b_m_s2: Vec<[f64; 3]>,
    pub beta_rad: Vec<[f64; 3]>,
    pub phi_rad: Vec<[f64; 3]>,
}

impl ChainData {
    /// The rates of [`motion`] and the angles the Table 2 block reads for it (`paper` physics).
    pub fn new() -> Self {
        let block = SensorBlock::paper();
        let t_s: Vec<f64> = (0..SAMPLES).map(|k| k as f64 / RATE_HZ).collect();
        let (beta_rad, phi_rad, _) = common::forward_angles(&block, Level::Paper, &motion, &t_s);
        Self {
            block,
            config: NavigationConfig::default(),
            omega_b_rad_s: t_s
                .iter()
                .map(|&t| motion(t).omega_b_rad_s.into())
                .collect(),
            w_b_m_s2: t_s.iter().map(|&t| motion(t).w_b_m_s2.into()).collect(),
            t_s,
            beta_rad,
            phi_rad,
        }
    }

    /// The mechanization alone, rates in; returns the last position.
    pub fn mechanization(&self) -> Vec3 {
        let mut computer = NavigationComputer::new(&self.config).expect("valid config");
        for ((&t, omega), w) in self.t_s.iter().zip(&self.omega_b_rad_s).zip(&self.w_b_m_s2) {
            computer
                .step_rates(t, &Vec3::from(*omega), &Vec3::from(*w))
                .expect("finite samples");
        }
        black_box(computer.state().r_i_m)
    }

    /// The mechanization alone, increments in (Δθ = ω h, Δv = W h of the same samples; the
    /// cost does not depend on their accuracy); returns the last position.
    pub fn increments(&self) -> Vec3 {
        let h = 1.0 / RATE_HZ;
        let mut computer = IncrementComputer::new(&self.config).expect("valid config");
        for ((&t, omega), w) in self.t_s.iter().zip(&self.omega_b_rad_s).zip(&self.w_b_m_s2) {
            computer
                .step_increments(t, &(Vec3::from(*omega) * h), &(Vec3::from(*w) * h))
                .expect("finite samples");
        }
        black_box(computer.computer().state().r_i_m)
    }

    /// The `paper` compensation alone, streaming; returns the last sample out.
    pub fn compensation(&self) -> Option<CompensatedSample> {
        self.compensation_at(Level::Paper)
    }

    /// The compensation at `level` alone, streaming; returns the last sample out.
    pub fn compensation_at(&self, level: Level) -> Option<CompensatedSample> {
        let mut compensator =
            StreamingCompensator::new(&self.block, level, 1.0 / RATE_HZ).expect("valid");
        let mut last = None;
        for ((&t, beta), phi) in self.t_s.iter().zip(&self.beta_rad).zip(&self.phi_rad) {
            last = compensator
                .push(t, &Vec3::from(*beta), &Vec3::from(*phi))
                .or(last);
        }
        black_box(last)
    }

    /// The chain: every sample through every block, angles → `paper` compensation →
    /// attitude → navigation → gravity → planetocentric coordinates; returns the sum of the
    /// heights and latitudes, so that none of them is optimised away.
    pub fn chain_with_coordinates(&self) -> f64 {
        let mut chain = AnglesComputer::new(&self.config, &self.block, Level::Paper, 1.0 / RATE_HZ)
            .expect("valid chain");
        let mut height_sum_m = 0.0;
        for ((&t, beta), phi) in self.t_s.iter().zip(&self.beta_rad).zip(&self.phi_rad) {
            let stepped = chain
                .step_angles(t, &Vec3::from(*beta), &Vec3::from(*phi))
                .expect("a valid sample");
            if stepped.is_some() {
                let coordinates = chain.computer().planetocentric().expect("above ground");
                height_sum_m += coordinates.height_m + coordinates.latitude_rad;
            }
        }
        black_box(height_sum_m)
    }
}
