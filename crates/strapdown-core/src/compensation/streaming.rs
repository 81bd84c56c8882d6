//! The streaming driver of blocks 1 and 2 (spec section 4): one sample of angles in, the sample
//! `latency_samples` earlier out, nothing allocated per sample.
//!
//! A sample goes through up to two differentiation stages, each a five-point [`stencil`]
//! ([`super::stencil`]) of latency 2·stride:
//!
//! 1. at `full` only, the angles β and φ, for β̇, β̈, φ̇ and φ̈; then ω⁽⁰⁾ by the gyros
//!    ([`Gyros::provisional_rate`]; at `naive`, ω = C β / H);
//! 2. ω⁽⁰⁾ and β, for ω̇⁽⁰⁾, ω̈⁽⁰⁾ and β̇; then ω̇ and the final ω ([`Gyros::final_rate`]) and W
//!    ([`Accelerometers::solve`]).
//!
//! The samples in flight live in a fixed ring indexed by sample number, so the stages pass
//! only that number along. Each reading enters less its pick-off's zero offset
//! (`pickoff_bias_rad`, issue 15), before the stops are checked and the angles differentiated.
//!
//! [`stencil`]: super::stencil

use super::accelerometers::{AccelerometerState, Accelerometers};
use super::gyros::{GyroState, Gyros};
use super::stencil::{self, stride_for, Derived, Differentiator};
use super::{latency_samples, CompensatedSample, CompensationError, INTERVAL_TOLERANCE};
use crate::flags;
use crate::sensors::{Level, SensorBlock, INSTRUMENT_OF_AXIS};
use crate::Vec3;

/// Per-sample quantities carried through the stages of the streaming compensator.
#[derive(Debug, Clone, Copy, Default)]
struct Pending {
    t_s: f64,
    gyros: GyroState,
    accelerometers: AccelerometerState,
}

/// What the solves need to know of the instruments and the level.
#[derive(Debug, Clone)]
struct Model {
    level: Level,
    sample_interval_s: f64,
    gyros: Gyros,
    accelerometers: Accelerometers,
    /// The pick-off zero offsets by body axis, gyros then accelerometers (rad).
    beta_bias_rad: Vec3,
    phi_bias_rad: Vec3,
}

/// Most samples inside a compensator at once: two stages of latency 2·[`stencil::MAX_STRIDE`]
/// plus the one being pushed.
const SAMPLES_IN_FLIGHT: usize = 2 * stencil::HALF_WIDTH * stencil::MAX_STRIDE + 1;

/// The recovery of ω, ω̇ and W one sample at a time, with a fixed latency of
/// [`StreamingCompensator::latency_samples`] samples and nothing allocated per sample.
///
/// Feed samples with [`push`](Self::push); after the last one call [`finish`](Self::finish)
/// until it returns `None` to get the tail. The compensator is then ready for a new run.
#[derive(Debug, Clone)]
pub struct StreamingCompensator {
    model: Model,
    /// The samples in flight, by sample number modulo [`SAMPLES_IN_FLIGHT`]; the stages refer to
    /// them by number, so nothing larger than a few floats moves between stages.
    samples: [Pending; SAMPLES_IN_FLIGHT],
    pushed: usize,
    angles: Differentiator<usize, 6>,
    /// ω⁽⁰⁾ (at `naive`, ω) and β, for ω̇⁽⁰⁾, ω̈⁽⁰⁾ and β̇.
    provisional: Differentiator<usize, 6>,
    previous_t_s: Option<f64>,
    /// Whether to run the copy compiled for AVX2 ([`avx2_available`]): the same operations in
    /// three-operand instructions, so the same numbers.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    avx2: bool,
}

/// Whether this CPU runs code compiled for AVX2, which the compensator switches to at run time:
/// its three-operand instructions take ~15 % of the instructions off a compensated sample. Rust
/// never fuses a·b + c on its own, so both copies do the same roundings and give the same bits
/// (a test compares them). Only with `std` (which detects the feature) on x86-64.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
fn avx2_available() -> bool {
    std::is_x86_feature_detected!("avx2")
}

/// The first three and the last three components of a stencil output.
#[inline(always)]
fn halves(values: &[f64; 6]) -> (Vec3, Vec3) {
    (
        Vec3::new(values[0], values[1], values[2]),
        Vec3::new(values[3], values[4], values[5]),
    )
}

impl StreamingCompensator {
    /// A compensator for `block` at `level`, for samples `sample_interval_s` (s) apart.
    pub fn new(
        block: &SensorBlock,
        level: Level,
        sample_interval_s: f64,
    ) -> Result<Self, CompensationError> {
        block.validate()?;
        if !(sample_interval_s.is_finite() && sample_interval_s > 0.0) {
            return Err(CompensationError::BadSampleInterval {
                value_s: sample_interval_s,
            });
        }
        let stride = stride_for(sample_interval_s);
        Ok(Self {
            model: Model {
                level,
                sample_interval_s,
                gyros: Gyros::new(block),
                accelerometers: Accelerometers::new(block, stride as f64 * sample_interval_s),
                beta_bias_rad: Vec3::from_fn(|k, _| {
                    block.gyros[INSTRUMENT_OF_AXIS[k]].pickoff_bias_rad
                }),
                phi_bias_rad: Vec3::from_fn(|k, _| {
                    block.accelerometers[INSTRUMENT_OF_AXIS[k]].pickoff_bias_rad
                }),
            },
            samples: [Pending::default(); SAMPLES_IN_FLIGHT],
            pushed: 0,
            angles: Differentiator::new(sample_interval_s, stride),
            provisional: Differentiator::new(sample_interval_s, stride),
            previous_t_s: None,
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            avx2: avx2_available(),
        })
    }

    /// The level this compensator inverts.
    pub fn level(&self) -> Level {
        self.model.level
    }

    /// The sampling interval it expects (s).
    pub fn sample_interval_s(&self) -> f64 {
        self.model.sample_interval_s
    }

    /// Samples between a push and the output for that sample (see [`latency_samples`]).
    pub fn latency_samples(&self) -> usize {
        latency_samples(self.model.level, self.model.sample_interval_s)
    }

    /// Takes the sample at `t_s` (s), angles ordered by body axis: `beta_rad` = (β_X, β_Y, β_Z),
    /// `phi_rad` = (φ_X, φ_Y, φ_Z) (rad). Returns the sample `latency_samples()` earlier once
    /// there is one. A NaN angle or a time stamp off the sampling grid flags `INVALID_INPUT`.
    #[inline]
    pub fn push(&mut self, t_s: f64, beta_rad: &Vec3, phi_rad: &Vec3) -> Option<CompensatedSample> {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the CPU has AVX2.
            return unsafe { self.push_avx2(t_s, beta_rad, phi_rad) };
        }
        self.push_sample(t_s, beta_rad, phi_rad)
    }

    /// [`push`](Self::push) compiled for AVX2.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    fn push_avx2(
        &mut self,
        t_s: f64,
        beta_rad: &Vec3,
        phi_rad: &Vec3,
    ) -> Option<CompensatedSample> {
        self.push_sample(t_s, beta_rad, phi_rad)
    }

    /// `INVALID_INPUT` if the stamp `t_s` is off the sampling grid or an angle is not finite,
    /// `SATURATED` if an angle is at or beyond its stop; moves the grid on.
    #[inline(always)]
    fn input_flags(&mut self, t_s: f64, beta_rad: &Vec3, phi_rad: &Vec3) -> u32 {
        let model = &self.model;
        let mut sample_flags = 0;
        let on_grid = match self.previous_t_s {
            None => t_s.is_finite(),
            Some(previous) => {
                let interval = t_s - previous;
                (interval - model.sample_interval_s).abs()
                    <= INTERVAL_TOLERANCE * model.sample_interval_s
            }
        };
        // A NaN stamp stands for the expected one, so the samples after it are judged normally.
        self.previous_t_s = match self.previous_t_s {
            Some(previous) if !t_s.is_finite() => Some(previous + model.sample_interval_s),
            _ if !t_s.is_finite() => None,
            _ => Some(t_s),
        };
        let finite = beta_rad.iter().chain(phi_rad.iter()).all(|x| x.is_finite());
        if !(on_grid && finite) {
            sample_flags |= flags::INVALID_INPUT;
        }
        let saturated = model.gyros.saturated(beta_rad) | model.accelerometers.saturated(phi_rad);
        if saturated != 0 {
            sample_flags |= flags::SATURATED | saturated;
        }
        sample_flags
    }

    #[inline(always)]
    fn push_sample(
        &mut self,
        t_s: f64,
        beta_rad: &Vec3,
        phi_rad: &Vec3,
    ) -> Option<CompensatedSample> {
        // Less a zero offset of 0 the angles are the same bits.
        let beta_rad = &(beta_rad - self.model.beta_bias_rad);
        let phi_rad = &(phi_rad - self.model.phi_bias_rad);
        let sample_flags = self.input_flags(t_s, beta_rad, phi_rad);
        let number = self.pushed;
        self.pushed += 1;
        // The other fields are all written by the stages before they are read.
        let slot = &mut self.samples[number % SAMPLES_IN_FLIGHT];
        (slot.t_s, slot.gyros.beta, slot.accelerometers.phi) = (t_s, *beta_rad, *phi_rad);
        if self.model.level == Level::Full {
            let value = [
                beta_rad.x, beta_rad.y, beta_rad.z, phi_rad.x, phi_rad.y, phi_rad.z,
            ];
            let derived = self.angles.push(number, value, sample_flags)?;
            self.after_angles(derived)
        } else {
            self.after_angles(Derived {
                payload: number,
                value: [0.0; 6],
                first: [0.0; 6],
                second: [0.0; 6],
                flags: sample_flags,
            })
        }
    }

    /// After the last [`push`](Self::push): the samples still inside the compensator, one per
    /// call, then `None` (and the compensator is empty, ready for a new run).
    pub fn finish(&mut self) -> Option<CompensatedSample> {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the CPU has AVX2.
            return unsafe { self.finish_avx2() };
        }
        self.finish_sample()
    }

    /// [`finish`](Self::finish) compiled for AVX2.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    fn finish_avx2(&mut self) -> Option<CompensatedSample> {
        self.finish_sample()
    }

    #[inline(always)]
    fn finish_sample(&mut self) -> Option<CompensatedSample> {
        loop {
            if let Some(derived) = self.angles.drain() {
                if let Some(out) = self.after_angles(derived) {
                    return Some(out);
                }
                continue;
            }
            if let Some(derived) = self.provisional.drain() {
                return Some(self.after_provisional(derived));
            }
            self.previous_t_s = None;
            self.pushed = 0;
            return None;
        }
    }

    /// Stage 1: the angles and their derivatives are known (zero below `full`); solve ω⁽⁰⁾
    /// without B ω̇, and pass ω⁽⁰⁾ and β on to the second stencil.
    #[inline(always)]
    fn after_angles(&mut self, derived: Derived<usize, 6>) -> Option<CompensatedSample> {
        let model = &self.model;
        let pending = &mut self.samples[derived.payload % SAMPLES_IN_FLIGHT];
        let mut sample_flags = derived.flags;
        let (beta_dot, phi_dot) = halves(&derived.first);
        let (beta_ddot, phi_ddot) = halves(&derived.second);
        let accelerometers = &mut pending.accelerometers;
        (accelerometers.phi_dot, accelerometers.phi_ddot) = (phi_dot, phi_ddot);
        if model.level == Level::Full {
            sample_flags |= model.accelerometers.mark_stuck(accelerometers);
        }
        let gyros = &mut pending.gyros;
        if model.level == Level::Naive {
            model.gyros.naive_rate(gyros);
        } else {
            sample_flags |=
                model
                    .gyros
                    .provisional_rate(gyros, &beta_dot, &beta_ddot, sample_flags);
        }
        let (omega, beta) = (gyros.omega, gyros.beta);
        let value = [omega.x, omega.y, omega.z, beta.x, beta.y, beta.z];
        let derived = self
            .provisional
            .push(derived.payload, value, sample_flags)?;
        Some(self.after_provisional(derived))
    }

    /// Stage 2: ω̇⁽⁰⁾, ω̈⁽⁰⁾ and β̇ are known; ω̇, then the final ω and W (or finish a `naive`
    /// sample, whose ω̇ is ω̇⁽⁰⁾).
    #[inline(always)]
    fn after_provisional(&self, derived: Derived<usize, 6>) -> CompensatedSample {
        let model = &self.model;
        let pending = &self.samples[derived.payload % SAMPLES_IN_FLIGHT];
        let (provisional_rate, beta_dot) = halves(&derived.first);
        if model.level == Level::Naive {
            return CompensatedSample {
                t_s: pending.t_s,
                omega_b_rad_s: pending.gyros.omega,
                omega_dot_b_rad_s2: provisional_rate,
                w_b_m_s2: model.accelerometers.naive(&pending.accelerometers),
                flags: derived.flags,
            };
        }
        let (provisional_acceleration, _) = halves(&derived.second);
        let (omega, omega_dot, solve_flags) = model.gyros.final_rate(
            &pending.gyros,
            &provisional_rate,
            &provisional_acceleration,
            &beta_dot,
            derived.flags,
        );
        let (w, accelerometer_flags) =
            model
                .accelerometers
                .solve(model.level, &pending.accelerometers, &omega, &omega_dot);
        CompensatedSample {
            t_s: pending.t_s,
            omega_b_rad_s: omega,
            omega_dot_b_rad_s2: omega_dot,
            w_b_m_s2: w,
            flags: derived.flags | solve_flags | accelerometer_flags,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `naive` is ω_i = C (β − b)/H and W_i = k_Y (φ − b)/(m L) with b the pick-off's zero
    /// offset: G1 (output Z) senses ω_X, A2 (output X) W_Y.
    #[test]
    fn the_pickoff_zero_offset_is_subtracted_before_the_solve() {
        let mut block = SensorBlock::paper();
        block.gyros[0].pickoff_bias_rad = 2e-3;
        block.accelerometers[1].pickoff_bias_rad = -3e-3;
        let (g1, a2) = (block.gyros[0], block.accelerometers[1]);
        let beta = Vec3::new(0.0, 0.0, 0.05);
        let phi = Vec3::new(0.02, 0.0, 0.0);
        let mut compensator = StreamingCompensator::new(&block, Level::Naive, 1e-3).unwrap();
        let mut outputs = (0..8).filter_map(|k| compensator.push(k as f64 * 1e-3, &beta, &phi));
        let sample = outputs.next().unwrap();
        let omega_x = g1.spring_rate_n_m_rad * (0.05 - 2e-3) / g1.angular_momentum_kg_m2_s;
        let w_y = a2.spring_rate_n_m_rad * (0.02 + 3e-3) / (a2.mass_kg * a2.arm_m);
        assert!((sample.omega_b_rad_s.x - omega_x).abs() < 1e-12 * omega_x.abs());
        assert!((sample.w_b_m_s2.y - w_y).abs() < 1e-12 * w_y.abs());
    }

    /// The copy compiled for AVX2 against the plain copy on the same angles, bit for bit, at
    /// every level: Table 2-sized angles, φ_Z out to 2.5 rad (past the stop and past 3π/4,
    /// where sin/cos leave the inlined kernels), friction stick-slip at `full`, a NaN angle and
    /// the one-sided stencils of both ends. Skipped where the CPU has no AVX2.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[test]
    fn avx2_and_plain_copies_give_the_same_bits() {
        if !avx2_available() {
            return;
        }
        let mut block = SensorBlock::paper();
        for accelerometer in &mut block.accelerometers {
            accelerometer.friction_n_m = 1e-7;
        }
        let angles = |t: f64| {
            let wave = |amplitude: f64, rate: f64| amplitude * (rate * t).sin();
            (
                Vec3::new(wave(0.12, 1.3), wave(0.05, 0.7), wave(0.09, 2.1)),
                Vec3::new(wave(0.3, 0.9), wave(0.2, 1.7), wave(2.5, 0.4)),
            )
        };
        let bits = |sample: &CompensatedSample| {
            let vectors = [
                sample.omega_b_rad_s,
                sample.omega_dot_b_rad_s2,
                sample.w_b_m_s2,
            ];
            vectors.map(|v| v.map(f64::to_bits))
        };
        for level in Level::ALL {
            let mut avx2 = StreamingCompensator::new(&block, level, 1e-3).unwrap();
            assert!(avx2.avx2);
            let mut plain = avx2.clone();
            plain.avx2 = false;
            let mut compared = 0;
            let mut compare = |a: CompensatedSample, b: CompensatedSample| {
                assert_eq!(a.flags, b.flags, "{level:?} at {} s", a.t_s);
                assert_eq!(bits(&a), bits(&b), "{level:?} at {} s: {a:?} {b:?}", a.t_s);
                compared += 1;
            };
            for k in 0..4000 {
                let t = k as f64 * 1e-3;
                let (mut beta, phi) = angles(t);
                if k == 1234 {
                    beta.y = f64::NAN;
                }
                let outputs = (avx2.push(t, &beta, &phi), plain.push(t, &beta, &phi));
                match outputs {
                    (Some(a), Some(b)) => compare(a, b),
                    (None, None) => {}
                    _ => panic!("{level:?}: one copy returned a sample, the other none"),
                }
            }
            loop {
                match (avx2.finish(), plain.finish()) {
                    (Some(a), Some(b)) => compare(a, b),
                    (None, None) => break,
                    _ => panic!("{level:?}: the copies' tails differ in length"),
                }
            }
            assert_eq!(compared, 4000);
        }
    }

    /// An angle held at its stop and read with noise just inside it (0.49999 rad on a 0.5 rad
    /// gyro stop, 1.19999 on a 1.2 rad pendulum stop) is flagged `SATURATED` (issue 12), and so is
    /// every sample whose stencils reach it: one stencil of ±2 samples at `paper`, the angle
    /// stencil and the ω⁽⁰⁾ stencil, ±4 samples, at `full`.
    #[test]
    fn a_sample_at_a_stop_flags_the_samples_whose_stencils_reach_it() {
        let block = SensorBlock::paper();
        for (level, reach) in [(Level::Paper, 2), (Level::Full, 4)] {
            for (gyro, angle) in [(true, 0.49999), (true, -0.5), (false, 1.19999)] {
                let mut compensator = StreamingCompensator::new(&block, level, 1e-3).unwrap();
                let mut saturated = [false; 40];
                let mut index = 0;
                let mut record = |sample: CompensatedSample| {
                    saturated[index] = sample.flags & flags::SATURATED != 0;
                    index += 1;
                };
                for n in 0..40 {
                    let (mut beta, mut phi) = (Vec3::new(0.01, 0.02, 0.03), Vec3::repeat(0.01));
                    if n == 20 {
                        if gyro {
                            beta.y = angle;
                        } else {
                            phi.z = angle;
                        }
                    }
                    if let Some(sample) = compensator.push(n as f64 * 1e-3, &beta, &phi) {
                        record(sample);
                    }
                }
                while let Some(sample) = compensator.finish() {
                    record(sample);
                }
                for (n, &flagged) in saturated.iter().enumerate() {
                    let expected = (20 - reach..=20 + reach).contains(&n);
                    assert_eq!(flagged, expected, "{level:?} {angle} sample {n}");
                }
            }
        }
    }

    /// A bad stamp flags its own sample and the samples whose stencils use it, not the rest of
    /// the run.
    #[test]
    fn a_bad_time_stamp_flags_only_its_neighbourhood() {
        let block = SensorBlock::paper();
        for bad_stamp in [f64::NAN, 0.0105] {
            let mut compensator = StreamingCompensator::new(&block, Level::Paper, 1e-3).unwrap();
            let mut invalid = [false; 40];
            let mut index = 0;
            let mut record = |sample: CompensatedSample| {
                invalid[index] = sample.flags & flags::INVALID_INPUT != 0;
                index += 1;
            };
            for n in 0..40 {
                let t = if n == 20 { bad_stamp } else { n as f64 * 1e-3 };
                let angles = Vec3::new(0.01, 0.02, 0.03);
                if let Some(sample) = compensator.push(t, &angles, &angles) {
                    record(sample);
                }
            }
            while let Some(sample) = compensator.finish() {
                record(sample);
            }
            // One stencil of ±2 samples around the bad one; a shifted stamp also spoils the
            // interval to the next sample.
            let last = if bad_stamp.is_nan() { 22 } else { 23 };
            for (n, &flagged) in invalid.iter().enumerate() {
                assert_eq!(flagged, (18..=last).contains(&n), "{bad_stamp} {n}");
            }
        }
    }
}
