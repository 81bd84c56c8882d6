//! The state a step writes ([`StrapdownState`]: the core's output row,
//! `strapdown_core::computer::OUTPUT_FIELDS`, as named C fields) and the names of its columns
//! as the FMU's outputs, which are those of `trajectory.csv` (spec section 8 for the
//! coordinates).

use strapdown_core::computer::{OutputRow, OUTPUT_FIELDS, OUTPUT_WIDTH};

/// The navigation state of one sample: the fields of the core's output row, in its order.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrapdownState {
    /// Time of the sample this state belongs to (s): for angles in, the compensation's latency
    /// behind the last sample stepped in.
    pub t_s: f64,
    /// Total acceleration C_IBᵀ W + g_I (m/s², I axes).
    pub a_i_m_s2: [f64; 3],
    /// Velocity in I (m/s).
    pub v_i_m_s: [f64; 3],
    /// Position in I (m; x north, y up, z east at launch).
    pub r_i_m: [f64; 3],
    /// Quaternion of C_IB (w, x, y, z), w ≥ 0.
    pub q_ib: [f64; 4],
    /// Yaw (rad).
    pub yaw_rad: f64,
    /// Pitch (rad).
    pub pitch_rad: f64,
    /// Roll (rad).
    pub roll_rad: f64,
    /// Planetocentric latitude (rad).
    pub latitude_rad: f64,
    /// Longitude (rad).
    pub longitude_rad: f64,
    /// Planetocentric height (m).
    pub height_m: f64,
    /// Geodetic latitude (rad); NaN on a triaxial ellipsoid.
    pub geodetic_latitude_rad: f64,
    /// Geodetic height (m); NaN on a triaxial ellipsoid.
    pub geodetic_height_m: f64,
    /// Earth-relative velocity (m/s, P axes).
    pub v_rel_p_m_s: [f64; 3],
    /// Body rate ω (rad/s, body axes).
    pub omega_b_rad_s: [f64; 3],
    /// Apparent acceleration W (m/s², body axes).
    pub w_b_m_s2: [f64; 3],
    /// Geodetic (= planetocentric) east longitude (rad); NaN on a triaxial ellipsoid.
    pub geodetic_longitude_rad: f64,
    /// Position in the Earth-fixed frame P (ECEF), m.
    pub r_p_m: [f64; 3],
    /// Earth-relative velocity north (m/s); NaN on a triaxial ellipsoid.
    pub v_north_m_s: f64,
    /// Earth-relative velocity east (m/s); NaN on a triaxial ellipsoid.
    pub v_east_m_s: f64,
    /// Earth-relative velocity down (m/s); NaN on a triaxial ellipsoid.
    pub v_down_m_s: f64,
    /// Heading of the forward axis clockwise from north, [0, 2π) (rad); NaN on a triaxial
    /// ellipsoid.
    pub local_heading_rad: f64,
    /// Pitch of the forward axis above local level (rad); NaN on a triaxial ellipsoid.
    pub local_pitch_rad: f64,
    /// Roll about the forward axis, right side down positive (rad); NaN on a triaxial ellipsoid.
    pub local_roll_rad: f64,
    /// Per-sample flags (bits of `docs/architecture.md`).
    pub flags: u32,
}

impl StrapdownState {
    /// The state of an output row (its doubles are the first `OUTPUT_WIDTH` fields, in order;
    /// checked by the tests against `OUTPUT_FIELDS`).
    pub fn from_row(row: &OutputRow, flags: u32) -> Self {
        let three = |at: usize| [row[at], row[at + 1], row[at + 2]];
        Self {
            t_s: row[0],
            a_i_m_s2: three(1),
            v_i_m_s: three(4),
            r_i_m: three(7),
            q_ib: [row[10], row[11], row[12], row[13]],
            yaw_rad: row[14],
            pitch_rad: row[15],
            roll_rad: row[16],
            latitude_rad: row[17],
            longitude_rad: row[18],
            height_m: row[19],
            geodetic_latitude_rad: row[20],
            geodetic_height_m: row[21],
            v_rel_p_m_s: three(22),
            omega_b_rad_s: three(25),
            w_b_m_s2: three(28),
            geodetic_longitude_rad: row[31],
            r_p_m: three(32),
            v_north_m_s: row[35],
            v_east_m_s: row[36],
            v_down_m_s: row[37],
            local_heading_rad: row[38],
            local_pitch_rad: row[39],
            local_roll_rad: row[40],
            flags,
        }
    }
}

/// The FMU output name of column `column` of the output row: `t_s` is `state_time_s`; component
/// `<axis>` of a vector `<quantity>_<frame>_<unit>` is `<quantity>_<frame>_<axis>_<unit>` as in
/// `trajectory.csv` (`a_i_x_m_s2`, `omega_b_y_rad_s`, `v_rel_p_x_m_s`); the quaternion is
/// `q_ib_w` … `q_ib_z`.
pub fn output_name(column: usize) -> String {
    let mut offset = 0;
    for (field, width, ..) in OUTPUT_FIELDS {
        if column < offset + width {
            let k = column - offset;
            return match (field, width) {
                ("t_s", _) => "state_time_s".to_string(),
                (_, 1) => field.to_string(),
                (_, 4) => format!("{field}_{}", ["w", "x", "y", "z"][k]),
                _ => {
                    let axis = ["x", "y", "z"][k];
                    let (stem, rest) = split_frame(field);
                    format!("{stem}_{axis}_{rest}")
                }
            };
        }
        offset += width;
    }
    panic!("column {column} is beyond the output row ({OUTPUT_WIDTH} columns)")
}

/// `a_i_m_s2` → (`a_i`, `m_s2`); `v_rel_p_m_s` → (`v_rel_p`, `m_s`): the quantity with its
/// frame, and the unit.
fn split_frame(field: &str) -> (&str, &str) {
    for frame in ["_i_", "_b_", "_p_"] {
        if let Some(at) = field.find(frame) {
            return (&field[..at + 2], &field[at + frame.len()..]);
        }
    }
    (field, "")
}

/// The SI unit of output column `column` as FMI writes it.
pub fn output_unit(column: usize) -> &'static str {
    unit_of_name(&output_name(column))
}

/// The SI unit that a variable name ends in (`_m_s2` → `m/s2`), `""` for none.
pub fn unit_of_name(name: &str) -> &'static str {
    for (suffix, unit) in [
        ("_m_s2", "m/s2"),
        ("_m_s", "m/s"),
        ("_rad_s2", "rad/s2"),
        ("_rad_s", "rad/s"),
        ("_rad", "rad"),
        ("_time_s", "s"),
        ("_m", "m"),
    ] {
        if name.ends_with(suffix) {
            return unit;
        }
    }
    ""
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{offset_of, size_of};

    #[test]
    fn state_fields_sit_at_the_columns_of_output_fields() {
        let offsets = [
            ("t_s", offset_of!(StrapdownState, t_s)),
            ("a_i_m_s2", offset_of!(StrapdownState, a_i_m_s2)),
            ("v_i_m_s", offset_of!(StrapdownState, v_i_m_s)),
            ("r_i_m", offset_of!(StrapdownState, r_i_m)),
            ("q_ib", offset_of!(StrapdownState, q_ib)),
            ("yaw_rad", offset_of!(StrapdownState, yaw_rad)),
            ("pitch_rad", offset_of!(StrapdownState, pitch_rad)),
            ("roll_rad", offset_of!(StrapdownState, roll_rad)),
            ("latitude_rad", offset_of!(StrapdownState, latitude_rad)),
            ("longitude_rad", offset_of!(StrapdownState, longitude_rad)),
            ("height_m", offset_of!(StrapdownState, height_m)),
            (
                "geodetic_latitude_rad",
                offset_of!(StrapdownState, geodetic_latitude_rad),
            ),
            (
                "geodetic_height_m",
                offset_of!(StrapdownState, geodetic_height_m),
            ),
            ("v_rel_p_m_s", offset_of!(StrapdownState, v_rel_p_m_s)),
            ("omega_b_rad_s", offset_of!(StrapdownState, omega_b_rad_s)),
            ("w_b_m_s2", offset_of!(StrapdownState, w_b_m_s2)),
            (
                "geodetic_longitude_rad",
                offset_of!(StrapdownState, geodetic_longitude_rad),
            ),
            ("r_p_m", offset_of!(StrapdownState, r_p_m)),
            ("v_north_m_s", offset_of!(StrapdownState, v_north_m_s)),
            ("v_east_m_s", offset_of!(StrapdownState, v_east_m_s)),
            ("v_down_m_s", offset_of!(StrapdownState, v_down_m_s)),
            (
                "local_heading_rad",
                offset_of!(StrapdownState, local_heading_rad),
            ),
            (
                "local_pitch_rad",
                offset_of!(StrapdownState, local_pitch_rad),
            ),
            ("local_roll_rad", offset_of!(StrapdownState, local_roll_rad)),
        ];
        let mut column = 0;
        for ((field, width, ..), (name, offset)) in OUTPUT_FIELDS.iter().zip(offsets) {
            assert_eq!(*field, name);
            assert_eq!(offset, column * size_of::<f64>(), "{name}");
            column += width;
        }
        assert_eq!(column, OUTPUT_WIDTH);
        assert_eq!(
            offset_of!(StrapdownState, flags),
            OUTPUT_WIDTH * size_of::<f64>()
        );
        // Every column lands in its own field.
        let row: OutputRow = core::array::from_fn(|i| i as f64);
        let state = StrapdownState::from_row(&row, 7);
        // SAFETY: repr(C), the first OUTPUT_WIDTH fields are f64 without padding (checked above).
        let doubles: &[f64; OUTPUT_WIDTH] =
            unsafe { &*(&state as *const StrapdownState).cast::<[f64; OUTPUT_WIDTH]>() };
        assert_eq!(doubles, &row);
        assert_eq!(state.flags, 7);
    }

    #[test]
    fn output_names_are_the_trajectory_csv_columns() {
        let names: Vec<String> = (0..OUTPUT_WIDTH).map(output_name).collect();
        for expected in [
            "state_time_s",
            "a_i_x_m_s2",
            "v_i_z_m_s",
            "r_i_y_m",
            "q_ib_w",
            "yaw_rad",
            "height_m",
            "v_rel_p_x_m_s",
            "omega_b_z_rad_s",
            "w_b_x_m_s2",
        ] {
            assert!(
                names.iter().any(|n| n == expected),
                "{expected} in {names:?}"
            );
        }
        assert_eq!(output_unit(1), "m/s2");
        assert_eq!(output_unit(0), "s");
        assert_eq!(output_unit(10), "");
    }
}
