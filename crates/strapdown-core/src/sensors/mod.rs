//! Blocks 1 and 2, the instruments: parameters of the three spring-restrained rate gyros and the
//! three pendulous accelerometers (spec sections 2 and 9), and their forward physics
//! ([`forward`], spec section 3).
//!
//! The instruments are indexed in the paper's order, G1, G2, G3 and A1, A2, A3, whose output
//! (hinge) axes are Z, X, Y (spec section 2). For output axis k the input axis is i = k + 1 and
//! the third axis j = k + 2 (cyclically), so G1 (k = Z) senses ω_X and A1 senses W_X. Each
//! instrument's constants stay with the instrument; [`OUTPUT_AXIS`] maps the paper's index to the
//! body axis and [`INSTRUMENT_OF_AXIS`] back.

pub mod forward;

pub use forward::{
    deflection_angles, deflection_angles_turned, AngleSlices, Motion, Physics, Reading,
    SampledMotion, SensorSimulator, Start, Turns, ALIGNED, DEFAULT_MAX_STEP_S,
};

use crate::math::sqrt;
use thiserror::Error;

/// Body axis (0 = X, 1 = Y, 2 = Z) of the output axis of instrument n (G1–G3 or A1–A3).
pub const OUTPUT_AXIS: [usize; 3] = [2, 0, 1];
/// Instrument index n (0 for G1/A1) whose output axis is body axis k.
pub const INSTRUMENT_OF_AXIS: [usize; 3] = [1, 2, 0];

/// (input axis i, third axis j) of output axis k: (k + 1, k + 2) modulo 3.
#[inline(always)]
pub const fn input_and_third_axis(k: usize) -> (usize, usize) {
    ((k + 1) % 3, (k + 2) % 3)
}

/// Which instrument model (spec sections 3 and 4): the physics the forward model simulates and
/// the model the compensation inverts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Level {
    /// ω_i = C β/H and W_i = k_Y φ/(m L): what known schemes do.
    Naive,
    /// The paper's steady-state equations (its eqs. 3 and 4).
    Paper,
    /// Every term of spec section 3.
    Full,
}

impl Level {
    /// All levels, from the simplest.
    pub const ALL: [Level; 3] = [Level::Naive, Level::Paper, Level::Full];

    /// `"naive"`, `"paper"` or `"full"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Naive => "naive",
            Self::Paper => "paper",
            Self::Full => "full",
        }
    }

    /// The level of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|level| level.name() == name)
    }
}

/// Damping ratio ζ the project assumes for every instrument (spec section 9).
pub const PAPER_DAMPING_RATIO: f64 = 0.7;
/// Angle stop of the paper's gyros (rad, assumption): ±0.5 rad, i.e. |ω| up to about
/// C·0.5/H ≈ 5.9 rad/s; Table 2's largest gyro angle is 0.13 rad.
pub const PAPER_GYRO_STOP_RAD: f64 = 0.5;
/// Angle stop of the paper's accelerometers (rad, assumption): ±1.2 rad, above the 1 rad that
/// φ_Z reaches in Table 2 and clear of the π/2 at which a pendulum loses its input axis.
pub const PAPER_ACCELEROMETER_STOP_RAD: f64 = 1.2;

/// Why a sensor parameter or forward-model input was refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum SensorError {
    /// An instrument parameter outside its allowed range.
    #[error("{instrument}.{parameter} must be {requirement}, got {value} {unit}")]
    BadParameter {
        /// The instrument, e.g. `gyros[0] (G1)`.
        instrument: &'static str,
        /// The field name, e.g. `angular_momentum_kg_m2_s`.
        parameter: &'static str,
        /// What is allowed, e.g. `> 0`.
        requirement: &'static str,
        /// The offending value.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A forward-model option or input outside its allowed range.
    #[error("{argument} must be {requirement}, got {value} {unit}")]
    BadArgument {
        /// The argument's name.
        argument: &'static str,
        /// What is allowed.
        requirement: &'static str,
        /// The offending value.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// Time stamps that do not increase.
    #[error("t_s must increase strictly: t_s[{index}] = {t_s} s follows {previous_s} s")]
    NotIncreasing {
        /// Index of the offending sample.
        index: usize,
        /// Its time stamp (s).
        t_s: f64,
        /// The previous time stamp (s).
        previous_s: f64,
    },
    /// The forward model produced a non-finite angle: the motion overflows the instrument
    /// equations (ω² or W beyond the range of f64).
    #[error("the forward model gave a non-finite angle at t_s[{index}] = {t_s} s: the motion is too large for the instrument equations")]
    NonFiniteAngle {
        /// Index of the first such sample.
        index: usize,
        /// Its time (s).
        t_s: f64,
    },
    /// Arrays of different lengths.
    #[error("{argument} has {len} samples but t_s has {expected}")]
    LengthMismatch {
        /// The argument's name.
        argument: &'static str,
        /// Its length.
        len: usize,
        /// The length of `t_s`.
        expected: usize,
    },
}

/// What an instrument parameter must satisfy (every value must also be finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// Any finite value.
    Finite,
    /// An angle stop in (0, π/2].
    Stop,
}

impl Rule {
    /// The rule as the error messages state it, e.g. `> 0`.
    pub const fn requirement(self) -> &'static str {
        match self {
            Rule::Positive => "> 0",
            Rule::NonNegative => ">= 0",
            Rule::Finite => "finite",
            Rule::Stop => "in (0, pi/2]",
        }
    }

    /// Whether `value` satisfies the rule (NaN never does; infinities are refused by the caller).
    pub fn allows(self, value: f64) -> bool {
        match self {
            Rule::Positive => value > 0.0,
            Rule::NonNegative => value >= 0.0,
            Rule::Finite => true,
            Rule::Stop => value > 0.0 && value <= core::f64::consts::FRAC_PI_2,
        }
    }
}

/// One instrument parameter: the field name (which carries the unit), the unit as printed, the
/// allowed range and the symbol and meaning of spec section 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parameter {
    /// Field name, e.g. `angular_momentum_kg_m2_s`.
    pub name: &'static str,
    /// Unit as printed in messages and docs, e.g. `kg·m²/s`.
    pub unit: &'static str,
    /// Allowed values.
    pub rule: Rule,
    /// Symbol and meaning, e.g. `H, rotor angular momentum`.
    pub description: &'static str,
}

/// Defines an instrument struct of `f64` fields together with its [`Parameter`] table, so that
/// the field list is written once: the table is what validation, the Python binding, the stub,
/// the scenario schema and the docs are generated from or checked against.
macro_rules! instrument {
    (
        $(#[$meta:meta])*
        pub struct $name:ident [$count:literal] {
            $( $field:ident : $unit:literal, $rule:ident, $description:literal; )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            $(
                #[doc = concat!($description, " (", $unit, "), ", stringify!($rule), ".")]
                pub $field: f64,
            )*
        }

        impl $name {
            /// The parameters in field order.
            pub const PARAMETERS: [Parameter; $count] = [
                $( Parameter {
                    name: stringify!($field),
                    unit: $unit,
                    rule: Rule::$rule,
                    description: $description,
                }, )*
            ];

            /// The field values in the order of [`Self::PARAMETERS`].
            pub const fn values(&self) -> [f64; $count] {
                [ $( self.$field, )* ]
            }

            /// The instrument with the values in the order of [`Self::PARAMETERS`].
            pub const fn from_values(values: [f64; $count]) -> Self {
                let [ $( $field, )* ] = values;
                Self { $( $field, )* }
            }
        }
    };
}

instrument! {
    /// One single-axis spring-restrained rate gyro (spec section 3):
    /// `B (β̈ + ω̇_k) + b β̇ + C β = H (ω_i cos β + ω_j sin β) + Q [(ω_i² − ω_j²) sin β cos β − ω_i ω_j cos 2β]`.
    pub struct Gyro [7] {
        inertia_kg_m2: "kg·m²", Positive, "B, inertia of gimbal and rotor about the output axis";
        q_kg_m2: "kg·m²", Finite, "Q = J_spin − J_in";
        angular_momentum_kg_m2_s: "kg·m²/s", Positive, "H, rotor angular momentum";
        spring_rate_n_m_rad: "N·m/rad", Positive, "C, spring rate";
        damping_n_m_s_rad: "N·m·s/rad", NonNegative, "b, viscous damping";
        stop_rad: "rad", Stop, "the gimbal stops at ±stop_rad";
        pickoff_bias_rad: "rad", Finite, "pick-off zero offset: added to the angle in the reading, subtracted by the compensation";
    }
}

instrument! {
    /// One single-axis pendulous accelerometer (spec section 3):
    /// `I (φ̈ + ω̇_k) + k_D φ̇ + k_Y φ + Q_co sgn φ̇ = m L (W_i cos φ + W_j sin φ) + D [(ω_j² − ω_i²) sin φ cos φ + ω_i ω_j cos 2φ]`.
    pub struct Accelerometer [9] {
        inertia_kg_m2: "kg·m²", Positive, "I, pendulum inertia about the hinge";
        d_kg_m2: "kg·m²", Finite, "D = I_⊥ − I_arm (m L² for a point mass)";
        damping_n_m_s_rad: "N·m·s/rad", NonNegative, "k_D, viscous damping";
        spring_rate_n_m_rad: "N·m/rad", Positive, "k_Y, spring rate";
        mass_kg: "kg", Positive, "m, pendulum mass";
        arm_m: "m", Positive, "L, pendulum arm";
        friction_n_m: "N·m", NonNegative, "Q_co, dry-friction torque in the hinge";
        stop_rad: "rad", Stop, "the pendulum stops at ±stop_rad";
        pickoff_bias_rad: "rad", Finite, "pick-off zero offset: added to the angle in the reading, subtracted by the compensation";
    }
}

/// The sensor block: gyros G1, G2, G3 and accelerometers A1, A2, A3 in the paper's order (output
/// axes Z, X, Y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorBlock {
    /// G1, G2, G3.
    pub gyros: [Gyro; 3],
    /// A1, A2, A3.
    pub accelerometers: [Accelerometer; 3],
}

const GYRO_NAMES: [&str; 3] = ["gyros[0] (G1)", "gyros[1] (G2)", "gyros[2] (G3)"];
const ACCELEROMETER_NAMES: [&str; 3] = [
    "accelerometers[0] (A1)",
    "accelerometers[1] (A2)",
    "accelerometers[2] (A3)",
];

/// Damping that gives damping ratio ζ to an oscillator of inertia J and stiffness K: 2ζ√(J K).
pub fn damping_for_ratio(damping_ratio: f64, inertia_kg_m2: f64, spring_rate_n_m_rad: f64) -> f64 {
    2.0 * damping_ratio * sqrt(inertia_kg_m2 * spring_rate_n_m_rad)
}

impl SensorBlock {
    /// Table 1 of the paper with the assumptions of spec section 9: B = Q, I = D = m L²,
    /// damping ratio 0.7 (b = 2ζ√(B C), k_D = 2ζ√(I k_Y)), Q_co = 0, and the stops
    /// [`PAPER_GYRO_STOP_RAD`] and [`PAPER_ACCELEROMETER_STOP_RAD`].
    pub fn paper() -> Self {
        Self::paper_with_damping_ratio(PAPER_DAMPING_RATIO)
    }

    /// [`SensorBlock::paper`] with another damping ratio ζ (0 removes the damping).
    pub fn paper_with_damping_ratio(damping_ratio: f64) -> Self {
        let gyro = |q_kg_m2: f64| {
            let spring_rate_n_m_rad = 2.8;
            Gyro {
                inertia_kg_m2: q_kg_m2,
                q_kg_m2,
                angular_momentum_kg_m2_s: 0.237,
                spring_rate_n_m_rad,
                damping_n_m_s_rad: damping_for_ratio(damping_ratio, q_kg_m2, spring_rate_n_m_rad),
                stop_rad: PAPER_GYRO_STOP_RAD,
                pickoff_bias_rad: 0.0,
            }
        };
        let (mass_kg, arm_m, spring_rate_n_m_rad) = (30e-3, 12e-3, 15.6e-3);
        let inertia_kg_m2 = mass_kg * arm_m * arm_m;
        let accelerometer = Accelerometer {
            inertia_kg_m2,
            d_kg_m2: inertia_kg_m2,
            damping_n_m_s_rad: damping_for_ratio(damping_ratio, inertia_kg_m2, spring_rate_n_m_rad),
            spring_rate_n_m_rad,
            mass_kg,
            arm_m,
            friction_n_m: 0.0,
            stop_rad: PAPER_ACCELEROMETER_STOP_RAD,
            pickoff_bias_rad: 0.0,
        };
        Self {
            gyros: [gyro(4.3e-5), gyro(4.8e-5), gyro(5.85e-5)],
            accelerometers: [accelerometer; 3],
        }
    }

    /// Checks every parameter: B, H, C, I, k_Y, m, L > 0; b, k_D, Q_co ≥ 0; Q, D finite;
    /// stops in (0, π/2]. The error names the instrument and the field.
    pub fn validate(&self) -> Result<(), SensorError> {
        for (gyro, instrument) in self.gyros.iter().zip(GYRO_NAMES) {
            check(instrument, &Gyro::PARAMETERS, &gyro.values())?;
        }
        for (a, instrument) in self.accelerometers.iter().zip(ACCELEROMETER_NAMES) {
            check(instrument, &Accelerometer::PARAMETERS, &a.values())?;
        }
        Ok(())
    }
}

/// The first parameter of `instrument` whose value breaks its rule.
fn check(
    instrument: &'static str,
    parameters: &[Parameter],
    values: &[f64],
) -> Result<(), SensorError> {
    for (parameter, &value) in parameters.iter().zip(values) {
        if !(value.is_finite() && parameter.rule.allows(value)) {
            return Err(SensorError::BadParameter {
                instrument,
                parameter: parameter.name,
                requirement: if value.is_finite() {
                    parameter.rule.requirement()
                } else {
                    "finite"
                },
                value,
                unit: parameter.unit,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_block_is_valid_and_has_damping_ratio_0_7() {
        let block = SensorBlock::paper();
        block.validate().expect("Table 1 is valid");
        for gyro in block.gyros {
            let zeta = gyro.damping_n_m_s_rad
                / (2.0 * (gyro.inertia_kg_m2 * gyro.spring_rate_n_m_rad).sqrt());
            assert!((zeta - 0.7).abs() < 1e-15);
        }
        let a = block.accelerometers[0];
        assert!((a.inertia_kg_m2 - 30e-3 * 12e-3 * 12e-3).abs() < 1e-20);
        assert!((a.damping_n_m_s_rad - 1.4 * (4.32e-6_f64 * 15.6e-3).sqrt()).abs() < 1e-18);
    }

    #[test]
    fn output_axes_are_cyclic_inverse() {
        for n in 0..3 {
            assert_eq!(INSTRUMENT_OF_AXIS[OUTPUT_AXIS[n]], n);
        }
        // G1: output Z, input X, third Y.
        assert_eq!(input_and_third_axis(OUTPUT_AXIS[0]), (0, 1));
    }

    #[test]
    fn validation_names_instrument_field_and_value() {
        let mut block = SensorBlock::paper();
        block.gyros[0].angular_momentum_kg_m2_s = -1.0;
        let message = block.validate().unwrap_err().to_string();
        assert_eq!(
            message,
            "gyros[0] (G1).angular_momentum_kg_m2_s must be > 0, got -1 kg·m²/s"
        );
        let mut block = SensorBlock::paper();
        block.accelerometers[2].friction_n_m = -1e-6;
        assert!(block
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("accelerometers[2] (A3).friction_n_m must be >= 0"));
        let mut block = SensorBlock::paper();
        block.accelerometers[1].arm_m = f64::NAN;
        assert!(block
            .validate()
            .unwrap_err()
            .to_string()
            .contains("(A2).arm_m must be finite"));
    }
}
