//! A C² spline through user knots of (time, position in I, Euler angles).
//!
//! Every coordinate (the three components of r_I and yaw, pitch, roll) is interpolated on each
//! interval by the quintic Hermite polynomial that matches the value, the first and the second
//! derivative at both ends. Those knot derivatives are taken from the quadratic through the knot
//! and its two neighbours (one-sided at the ends), so the spline passes through every knot, is C²
//! (ω̇ and W are continuous), reproduces motion quadratic in time exactly, and needs no storage
//! beyond the knots: each evaluation reads at most four of them. ω and ω̇ follow from the angle
//! jets through [`euler_kinematics`]; angles must be given unwrapped (no 2π jumps).

use super::jet::{euler_kinematics, Jet};
use super::{check_finite, Kinematics, TruthError};
use crate::Vec3;

/// Knots borrowed from the caller: `t_s` (s, strictly increasing), `r_i_m` (m, I axes) and
/// `euler_rad` (yaw, pitch, roll in rad), one row per knot, at least 3 knots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoints<'a> {
    t_s: &'a [f64],
    r_i_m: &'a [[f64; 3]],
    euler_rad: &'a [[f64; 3]],
}

impl<'a> Waypoints<'a> {
    /// Checks the knots: at least 3, equal lengths, finite values, strictly increasing times.
    pub fn new(
        t_s: &'a [f64],
        r_i_m: &'a [[f64; 3]],
        euler_rad: &'a [[f64; 3]],
    ) -> Result<Self, TruthError> {
        let n = t_s.len();
        if n < 3 {
            return Err(TruthError::TooFewWaypoints { count: n });
        }
        for (argument, len) in [("r_i_m", r_i_m.len()), ("euler_rad", euler_rad.len())] {
            if len != n {
                return Err(TruthError::LengthMismatch {
                    argument,
                    len,
                    expected: n,
                });
            }
        }
        for &t in t_s {
            check_finite("t_s", t)?;
        }
        for (argument, rows) in [("r_i_m", r_i_m), ("euler_rad", euler_rad)] {
            for &x in rows.iter().flatten() {
                check_finite(argument, x)?;
            }
        }
        for index in 1..n {
            if t_s[index] <= t_s[index - 1] {
                return Err(TruthError::NotIncreasing {
                    index,
                    t_s: t_s[index],
                    previous_t_s: t_s[index - 1],
                });
            }
        }
        Ok(Self {
            t_s,
            r_i_m,
            euler_rad,
        })
    }

    /// First and last knot times (s).
    pub fn span_s(&self) -> (f64, f64) {
        (self.t_s[0], self.t_s[self.t_s.len() - 1])
    }

    /// Slope and curvature at knot `at` of the quadratic through knots `first`..`first + 2` of
    /// the coordinate `value(knot)`.
    fn knot_derivatives(
        &self,
        first: usize,
        at: usize,
        value: &impl Fn(usize) -> f64,
    ) -> (f64, f64) {
        let t = &self.t_s[first..first + 3];
        let slope_01 = (value(first + 1) - value(first)) / (t[1] - t[0]);
        let slope_12 = (value(first + 2) - value(first + 1)) / (t[2] - t[1]);
        let curvature_half = (slope_12 - slope_01) / (t[2] - t[0]);
        let tau = self.t_s[at];
        (
            slope_01 + curvature_half * ((tau - t[0]) + (tau - t[1])),
            2.0 * curvature_half,
        )
    }

    fn knot_jet(&self, knot: usize, value: &impl Fn(usize) -> f64) -> Jet {
        let first = knot.saturating_sub(1).min(self.t_s.len() - 3);
        let (rate, accel) = self.knot_derivatives(first, knot, value);
        Jet::new(value(knot), rate, accel)
    }

    /// The quintic Hermite interpolant on interval `segment` of one coordinate, at `t_s`.
    fn coordinate(&self, segment: usize, t_s: f64, value: impl Fn(usize) -> f64) -> Jet {
        let start = self.knot_jet(segment, &value);
        let end = self.knot_jet(segment + 1, &value);
        let h = self.t_s[segment + 1] - self.t_s[segment];
        let s = (t_s - self.t_s[segment]) / h;
        let c1 = h * start.rate;
        let c2 = 0.5 * h * h * start.accel;
        let gap = end.value - start.value - c1 - c2;
        let gap_rate = h * end.rate - c1 - 2.0 * c2;
        let gap_accel = h * h * end.accel - 2.0 * c2;
        let c3 = 10.0 * gap - 4.0 * gap_rate + 0.5 * gap_accel;
        let c4 = -15.0 * gap + 7.0 * gap_rate - gap_accel;
        let c5 = 6.0 * gap - 3.0 * gap_rate + 0.5 * gap_accel;
        let y = start.value + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
        let dy_ds = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)));
        let d2y_ds2 = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5));
        Jet::new(y, dy_ds / h, d2y_ds2 / (h * h))
    }

    pub(super) fn kinematics(&self, t_s: f64) -> Result<Kinematics, TruthError> {
        let (start_s, end_s) = self.span_s();
        if !(start_s..=end_s).contains(&t_s) {
            return Err(TruthError::TimeOutsideSpan {
                t_s,
                start_s,
                end_s,
            });
        }
        let segment = self
            .t_s
            .partition_point(|&knot| knot <= t_s)
            .saturating_sub(1)
            .min(self.t_s.len() - 2);
        let position = |axis: usize| self.coordinate(segment, t_s, |k| self.r_i_m[k][axis]);
        let angle = |axis: usize| self.coordinate(segment, t_s, |k| self.euler_rad[k][axis]);
        let [x, y, z] = [position(0), position(1), position(2)];
        let (c_ib, omega_b_rad_s, omega_dot_b_rad_s2) =
            euler_kinematics(angle(0), angle(1), angle(2));
        Ok(Kinematics {
            c_ib,
            omega_b_rad_s,
            omega_dot_b_rad_s2,
            r_i_m: Vec3::new(x.value, y.value, z.value),
            v_i_m_s: Vec3::new(x.rate, y.rate, z.rate),
            a_i_m_s2: Vec3::new(x.accel, y.accel, z.accel),
        })
    }
}
