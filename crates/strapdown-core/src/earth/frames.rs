//! Block 5: the launch frame L, the launch-centred inertial frame I and the planetocentric frame P
//! (spec section 1).
//!
//! L has its origin at the launch point O on the ellipsoid, x_L north (horizontal, normal to the
//! geocentric radius), y_L up along the geocentric radius, z_L east. `m_lp` has as columns north,
//! up and east in P, so `r_P = r_O + m_lp x_L` (the paper's eq. 16). I is L frozen at t = 0; with
//! Earth rotation at rate ω_e about Z_P a point of I-coordinates x_I is at
//! `r_P(t) = R3(ω_e t) (r_O + m_lp x_I)`, with `R3(α) = [[cos α, sin α, 0], [−sin α, cos α, 0],
//! [0, 0, 1]]`.

use super::ellipsoid::direction_p;
use super::{check_finite, check_latitude, EarthError, Ellipsoid};
use crate::math::sin_cos;
use crate::{Mat3, Vec3};

/// The Earth's rotation rate ω_e (rad/s), WGS-84 value used by the spec.
pub const EARTH_RATE_RAD_S: f64 = 7.292_115e-5;

/// Columns north, up, east (in P) of the local geocentric frame at geocentric latitude φ and east
/// longitude λ; maps local (north, up, east) components to planetocentric ones.
pub fn m_local_to_p(latitude_rad: f64, longitude_rad: f64) -> Mat3 {
    let (s_lat, c_lat) = sin_cos(latitude_rad);
    let (s_lon, c_lon) = sin_cos(longitude_rad);
    Mat3::new(
        -s_lat * c_lon,
        c_lat * c_lon,
        -s_lon,
        -s_lat * s_lon,
        c_lat * s_lon,
        c_lon,
        c_lat,
        s_lat,
        0.0,
    )
}

/// The elementary rotation R3(α) about the third axis, as in spec section 1: it maps
/// inertial-fixed coordinates to those of axes turned by α about Z.
pub fn r3(angle_rad: f64) -> Mat3 {
    let (s, c) = sin_cos(angle_rad);
    Mat3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The launch point O and the launch frame L attached to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaunchSite {
    /// Geocentric latitude φc of O (rad).
    pub latitude_rad: f64,
    /// East longitude λc of O (rad).
    pub longitude_rad: f64,
    /// O in planetocentric axes (m): `r_s(φc, λc) · up`.
    pub r_o_p_m: Vec3,
    /// Maps launch-frame components to planetocentric ones (columns north, up, east).
    pub m_lp: Mat3,
}

impl LaunchSite {
    /// The launch site at geocentric latitude `latitude_rad`, east longitude `longitude_rad` on
    /// the surface of `ellipsoid`.
    pub fn new(
        latitude_rad: f64,
        longitude_rad: f64,
        ellipsoid: &Ellipsoid,
    ) -> Result<Self, EarthError> {
        check_latitude("launch_latitude_rad", latitude_rad)?;
        check_finite("launch_longitude_rad", longitude_rad)?;
        let up_p = direction_p(latitude_rad, longitude_rad);
        Ok(Self {
            latitude_rad,
            longitude_rad,
            r_o_p_m: up_p * ellipsoid.surface_radius_along_m(&up_p),
            m_lp: m_local_to_p(latitude_rad, longitude_rad),
        })
    }

    /// Planetocentric position (m) of the point with launch-frame coordinates `x_l_m` (m).
    #[inline]
    pub fn launch_to_planetocentric(&self, x_l_m: &Vec3) -> Vec3 {
        self.r_o_p_m + self.m_lp * x_l_m
    }

    /// Launch-frame coordinates (m) of the planetocentric position `r_p_m` (m).
    #[inline]
    pub fn planetocentric_to_launch(&self, r_p_m: &Vec3) -> Vec3 {
        self.m_lp.tr_mul(&(r_p_m - self.r_o_p_m))
    }
}

/// The rotation of P relative to I: rate ω_e about Z_P (zero when Earth rotation is off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthRotation {
    /// ω_e (rad/s); 0 switches rotation off, and then I and L coincide at all times.
    pub rate_rad_s: f64,
}

impl EarthRotation {
    /// The Earth's rotation at [`EARTH_RATE_RAD_S`].
    pub const ON: Self = Self {
        rate_rad_s: EARTH_RATE_RAD_S,
    };
    /// No rotation: I and P are fixed to each other, as in the paper.
    pub const OFF: Self = Self { rate_rad_s: 0.0 };

    /// Angular velocity of P relative to I, in P (rad/s).
    #[inline]
    pub fn omega_p_rad_s(&self) -> Vec3 {
        Vec3::new(0.0, 0.0, self.rate_rad_s)
    }

    /// Planetocentric position (m) at time `t_s` of the point with I-coordinates `x_i_m`.
    #[inline]
    pub fn inertial_to_planetocentric(&self, site: &LaunchSite, x_i_m: &Vec3, t_s: f64) -> Vec3 {
        r3(self.rate_rad_s * t_s) * site.launch_to_planetocentric(x_i_m)
    }

    /// I-coordinates (m) of the planetocentric position `r_p_m` at time `t_s`.
    #[inline]
    pub fn planetocentric_to_inertial(&self, site: &LaunchSite, r_p_m: &Vec3, t_s: f64) -> Vec3 {
        site.planetocentric_to_launch(&r3(self.rate_rad_s * t_s).tr_mul(r_p_m))
    }

    /// Maps I-components of a free vector to P-components at time `t_s`.
    #[inline]
    pub fn m_ip(&self, site: &LaunchSite, t_s: f64) -> Mat3 {
        r3(self.rate_rad_s * t_s) * site.m_lp
    }

    /// I-velocity (m/s) of a point at rest on the ground at I-position `x_i_m` at t = 0:
    /// `m_lpᵀ (ω_e × r_P)`.
    pub fn ground_velocity_i_m_s(&self, site: &LaunchSite, x_i_m: &Vec3) -> Vec3 {
        let r_p_m = site.launch_to_planetocentric(x_i_m);
        site.m_lp.tr_mul(&self.omega_p_rad_s().cross(&r_p_m))
    }

    /// Earth-relative velocity in P (m/s) at time `t_s` of a point with I-position `x_i_m` and
    /// I-velocity `v_i_m_s`: `R3(ω_e t) m_lp v_I − ω_e × r_P`.
    pub fn earth_relative_velocity_p_m_s(
        &self,
        site: &LaunchSite,
        x_i_m: &Vec3,
        v_i_m_s: &Vec3,
        t_s: f64,
    ) -> Vec3 {
        let r_p_m = self.inertial_to_planetocentric(site, x_i_m, t_s);
        self.m_ip(site, t_s) * v_i_m_s - self.omega_p_rad_s().cross(&r_p_m)
    }
}
