//! The per-sample numerics of the evaluation chain that a Monte Carlo run repeats (issue 14; the
//! chain of `strapdown.evaluation`, measured against the truth as in docs/model.md section 11):
//! the pick-off errors of an instrument's angle reading, and the attitude, velocity and position
//! errors of a navigation output row against the true state at its time.
//!
//! The pick-off reading is that of `strapdown.instruments.apply_pickoff_errors`, operation for
//! operation: ((1 + k) θ + b) + σ n, then q · round(· / q) with ties to even (numpy's `round`).
//! The noise n is a standard normal draw that the caller supplies (the run's counter-based
//! stream lives with the draws, in Python), so the core stays free of random number generation.

use nalgebra::{Quaternion, UnitQuaternion};
use thiserror::Error;

use crate::computer::{OutputRow, OUTPUT_FIELDS};
use crate::math::round_ties_even;
use crate::Vec3;

/// The first column of the output field `name` in an [`OutputRow`].
const fn column_of(name: &str) -> usize {
    let mut column = 0;
    let mut index = 0;
    while index < OUTPUT_FIELDS.len() {
        let field = OUTPUT_FIELDS[index].0.as_bytes();
        let wanted = name.as_bytes();
        if field.len() == wanted.len() {
            let mut same = true;
            let mut k = 0;
            while k < field.len() {
                if field[k] != wanted[k] {
                    same = false;
                }
                k += 1;
            }
            if same {
                return column;
            }
        }
        column += OUTPUT_FIELDS[index].1;
        index += 1;
    }
    panic!("no such output field")
}

const T_S: usize = column_of("t_s");
const V_I_M_S: usize = column_of("v_i_m_s");
const R_I_M: usize = column_of("r_i_m");
const Q_IB: usize = column_of("q_ib");

/// Why pick-off errors or a comparison with the truth were refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum EvaluationError {
    /// A pick-off error outside its allowed range.
    #[error("pickoff[{element}].{name} must be {allowed}, got {value}")]
    BadPickoff {
        /// The element of the forward model (gyros by body axis, then accelerometers).
        element: usize,
        /// The error's name.
        name: &'static str,
        /// What is allowed.
        allowed: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Two inputs that must have one length differ.
    #[error("{argument} has {len} rows, expected {expected}")]
    LengthMismatch {
        /// The argument that is too short or too long.
        argument: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// An output row's time is not that of the true state it is compared with.
    #[error("output row {row} is at t_s = {t_s} s but its true state is at {truth_t_s} s")]
    OutOfStep {
        /// The row.
        row: usize,
        /// The row's time (s).
        t_s: f64,
        /// The true state's time (s).
        truth_t_s: f64,
    },
}

/// Errors of one instrument's angle reading (`strapdown.instruments.PickoffErrors`); the default
/// is none.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PickoffErrors {
    /// Standard deviation σ ≥ 0 of the white noise per sample (rad).
    pub noise_std_rad: f64,
    /// Bias b (rad).
    pub bias_rad: f64,
    /// Scale factor error k > −1: the reading is (1 + k) θ.
    pub scale_factor_error: f64,
    /// Quantization step q ≥ 0 (rad; 0 is none).
    pub quantization_rad: f64,
}

impl PickoffErrors {
    /// Refuses a non-finite error, σ < 0, q < 0 or k ≤ −1, naming `element`.
    pub fn validate(&self, element: usize) -> Result<(), EvaluationError> {
        let bad = |name, allowed, value| EvaluationError::BadPickoff {
            element,
            name,
            allowed,
            value,
        };
        for (name, value) in [
            ("noise_std_rad", self.noise_std_rad),
            ("bias_rad", self.bias_rad),
            ("scale_factor_error", self.scale_factor_error),
            ("quantization_rad", self.quantization_rad),
        ] {
            if !value.is_finite() {
                return Err(bad(name, "finite", value));
            }
        }
        if self.noise_std_rad < 0.0 {
            return Err(bad("noise_std_rad", "≥ 0", self.noise_std_rad));
        }
        if self.quantization_rad < 0.0 {
            return Err(bad("quantization_rad", "≥ 0", self.quantization_rad));
        }
        if self.scale_factor_error <= -1.0 {
            return Err(bad("scale_factor_error", "> -1", self.scale_factor_error));
        }
        Ok(())
    }

    /// Whether the reading needs a noise draw.
    pub fn is_noisy(&self) -> bool {
        self.noise_std_rad > 0.0
    }

    /// The reading of the true angle `angle_rad` (rad) with the standard normal draw
    /// `standard_normal` (used only when σ > 0).
    #[inline]
    pub fn reading(&self, angle_rad: f64, standard_normal: f64) -> f64 {
        let mut reading = (1.0 + self.scale_factor_error) * angle_rad + self.bias_rad;
        if self.noise_std_rad > 0.0 {
            reading += self.noise_std_rad * standard_normal;
        }
        if self.quantization_rad > 0.0 {
            reading = self.quantization_rad * round_ties_even(reading / self.quantization_rad);
        }
        reading
    }
}

/// Applies `errors` (per element of the forward model: gyros by body axis, then accelerometers)
/// to the angles `beta_rad`, `phi_rad` (N rows each) in place. `standard_normal` (N rows, one
/// column per element) holds the noise draws; it may be empty when no element is noisy.
pub fn apply_pickoff_errors(
    errors: &[PickoffErrors; 6],
    beta_rad: &mut [[f64; 3]],
    phi_rad: &mut [[f64; 3]],
    standard_normal: &[[f64; 6]],
) -> Result<(), EvaluationError> {
    for (element, error) in errors.iter().enumerate() {
        error.validate(element)?;
    }
    let n = beta_rad.len();
    if phi_rad.len() != n {
        return Err(EvaluationError::LengthMismatch {
            argument: "phi_rad",
            len: phi_rad.len(),
            expected: n,
        });
    }
    let noisy = errors.iter().any(PickoffErrors::is_noisy);
    if noisy && standard_normal.len() != n {
        return Err(EvaluationError::LengthMismatch {
            argument: "standard_normal",
            len: standard_normal.len(),
            expected: n,
        });
    }
    for (sample, (beta, phi)) in beta_rad.iter_mut().zip(phi_rad.iter_mut()).enumerate() {
        let draws = if noisy {
            standard_normal[sample]
        } else {
            [0.0; 6]
        };
        for axis in 0..3 {
            beta[axis] = errors[axis].reading(beta[axis], draws[axis]);
            phi[axis] = errors[axis + 3].reading(phi[axis], draws[axis + 3]);
        }
    }
    Ok(())
}

/// The true state at an output time: time (s), the quaternion of C_IB (scalar first), velocity
/// and position in I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueState {
    /// Time (s).
    pub t_s: f64,
    /// Quaternion of C_IB, scalar first.
    pub q_ib: [f64; 4],
    /// Velocity in I (m/s).
    pub v_i_m_s: [f64; 3],
    /// Position in I (m).
    pub r_i_m: [f64; 3],
}

/// The errors of one output row against its true state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateErrors {
    /// Rotation vector of C(q_true) C(q_nav)ᵀ (rad), angle in [0, π].
    pub attitude_error_rad: [f64; 3],
    /// Navigated minus true velocity in I (m/s).
    pub velocity_error_m_s: [f64; 3],
    /// Navigated minus true position in I (m).
    pub position_error_m: [f64; 3],
}

fn unit(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// The errors of output row number `index`, `row`, against `truth` (the true state at its time;
/// a time that differs by more than 1 ns means the two are out of step).
pub fn state_errors(
    index: usize,
    row: &OutputRow,
    truth: &TrueState,
) -> Result<StateErrors, EvaluationError> {
    let t_s = row[T_S];
    let apart_s = (t_s - truth.t_s).abs();
    if apart_s.is_nan() || apart_s > 1e-9 {
        return Err(EvaluationError::OutOfStep {
            row: index,
            t_s,
            truth_t_s: truth.t_s,
        });
    }
    let turn = unit(&truth.q_ib) * unit(&row[Q_IB..Q_IB + 4]).inverse();
    let difference = |column: usize, true_value: &[f64; 3]| -> [f64; 3] {
        core::array::from_fn(|axis| row[column + axis] - true_value[axis])
    };
    let attitude: Vec3 = turn.scaled_axis();
    Ok(StateErrors {
        attitude_error_rad: attitude.into(),
        velocity_error_m_s: difference(V_I_M_S, &truth.v_i_m_s),
        position_error_m: difference(R_I_M, &truth.r_i_m),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::computer::OUTPUT_WIDTH;

    #[test]
    fn a_reading_is_scaled_biased_noisy_and_quantized_in_that_order() {
        let error = PickoffErrors {
            noise_std_rad: 0.5,
            bias_rad: 0.25,
            scale_factor_error: 1.0,
            quantization_rad: 1.0,
        };
        // (1 + 1) · 1 + 0.25 + 0.5 · 0.5 = 2.5, a tie: to the even 2.
        assert_eq!(error.reading(1.0, 0.5), 2.0);
        // 2 · 1.5 + 0.25 + 0.25 = 3.5: to 4.
        assert_eq!(error.reading(1.5, 0.5), 4.0);
        assert_eq!(PickoffErrors::default().reading(0.123, 7.0), 0.123);
    }

    #[test]
    fn bad_pickoff_errors_are_named() {
        let error = PickoffErrors {
            scale_factor_error: -1.0,
            ..PickoffErrors::default()
        };
        let mut errors = [PickoffErrors::default(); 6];
        errors[4] = error;
        let message = apply_pickoff_errors(&errors, &mut [], &mut [], &[])
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "pickoff[4].scale_factor_error must be > -1, got -1"
        );
    }

    #[test]
    fn a_quarter_turn_about_z_is_an_attitude_error_of_pi_over_two() {
        let mut row = [0.0; OUTPUT_WIDTH];
        row[Q_IB] = 1.0;
        row[V_I_M_S + 1] = 2.0;
        row[R_I_M + 2] = -3.0;
        let half = core::f64::consts::FRAC_PI_4;
        let truth = TrueState {
            t_s: 0.0,
            q_ib: [half.cos(), 0.0, 0.0, half.sin()],
            v_i_m_s: [0.0, 1.0, 0.0],
            r_i_m: [0.0, 0.0, 1.0],
        };
        let errors = state_errors(0, &row, &truth).unwrap();
        assert!((errors.attitude_error_rad[2] - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(errors.velocity_error_m_s, [0.0, 1.0, 0.0]);
        assert_eq!(errors.position_error_m, [0.0, 0.0, -4.0]);
        let late = TrueState { t_s: 0.1, ..truth };
        assert!(matches!(
            state_errors(3, &row, &late),
            Err(EvaluationError::OutOfStep { row: 3, .. })
        ));
    }
}
