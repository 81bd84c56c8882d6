//! Block 5: the launch frame L, the launch-centred inertial frame I and the planetocentric frame P
//! (spec section 1).
//!
//! L has its origin at the launch point O. For the paper's planetocentric site ([`LaunchSite::new`])
//! O is on the ellipsoid, x_L north (horizontal, normal to the geocentric radius), y_L up along the
//! geocentric radius, z_L east. For a geodetic site ([`LaunchSite::geodetic`], biaxial ellipsoids)
//! O is at geodetic latitude, longitude and height, y_L is up along the ellipsoid normal (the
//! geodetic vertical) and x_L is horizontal at the launch azimuth A, clockwise from north seen from
//! above: x_L = cos A north + sin A east, z_L = x_L × y_L = −sin A north + cos A east. `m_lp` has
//! x_L, y_L, z_L in P as columns, so `r_P = r_O + m_lp x_L` (the paper's eq. 16). I is L frozen at t = 0; with
//! Earth rotation at rate ω_e about Z_P a point of I-coordinates x_I is at
//! `r_P(t) = R3(ω_e t) (r_O + m_lp x_I)`, with `R3(α) = [[cos α, sin α, 0], [−sin α, cos α, 0],
//! [0, 0, 1]]`.

use super::ellipsoid::direction_p;
use super::{check_finite, check_latitude, EarthError, Ellipsoid, Geodetic};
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

/// Columns north, east, down (in P) of the local-level (NED) frame at geodetic latitude φ and east
/// longitude λ; maps NED components to planetocentric (ECEF) ones.
pub fn m_ned_to_p(latitude_rad: f64, longitude_rad: f64) -> Mat3 {
    let (s_lat, c_lat) = sin_cos(latitude_rad);
    let (s_lon, c_lon) = sin_cos(longitude_rad);
    Mat3::new(
        -s_lat * c_lon,
        -s_lon,
        -c_lat * c_lon,
        -s_lat * s_lon,
        c_lon,
        -c_lat * s_lon,
        c_lat,
        0.0,
        -s_lat,
    )
}

/// How a launch site's latitude is measured, and so which vertical its launch frame's y_L is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LatitudeKind {
    /// Geocentric latitude; y_L along the geocentric radius (the paper's).
    Planetocentric,
    /// Geodetic latitude on a biaxial ellipsoid; y_L along the ellipsoid normal.
    Geodetic,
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
    /// Latitude of O (rad), of kind [`Self::kind`].
    pub latitude_rad: f64,
    /// East longitude of O (rad).
    pub longitude_rad: f64,
    /// Geodetic height of O (m); 0 for a planetocentric site (O on the surface).
    pub height_m: f64,
    /// Launch azimuth A of x_L, clockwise from north (rad); 0 for a planetocentric site.
    pub azimuth_rad: f64,
    /// Planetocentric (the paper's) or geodetic.
    pub kind: LatitudeKind,
    /// O in planetocentric axes (m): `r_s(φc, λc) · up` for a planetocentric site.
    pub r_o_p_m: Vec3,
    /// Maps launch-frame components to planetocentric ones (columns x_L, y_L, z_L in P; north, up,
    /// east for azimuth 0).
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
            height_m: 0.0,
            azimuth_rad: 0.0,
            kind: LatitudeKind::Planetocentric,
            r_o_p_m: up_p * ellipsoid.surface_radius_along_m(&up_p),
            m_lp: m_local_to_p(latitude_rad, longitude_rad),
        })
    }

    /// The launch site at geodetic latitude `latitude_rad`, east longitude `longitude_rad` and
    /// height `height_m` (m, along the normal) on the biaxial `ellipsoid`, its x_L at launch
    /// azimuth `azimuth_rad` (clockwise from north) and y_L up along the ellipsoid normal.
    pub fn geodetic(
        latitude_rad: f64,
        longitude_rad: f64,
        height_m: f64,
        azimuth_rad: f64,
        ellipsoid: &Ellipsoid,
    ) -> Result<Self, EarthError> {
        check_latitude("launch_latitude_rad", latitude_rad)?;
        check_finite("launch_longitude_rad", longitude_rad)?;
        check_finite("launch_height_m", height_m)?;
        check_finite("launch_azimuth_rad", azimuth_rad)?;
        let r_o_p_m = ellipsoid.from_geodetic(&Geodetic {
            latitude_rad,
            longitude_rad,
            height_m,
        })?;
        // (north, up, east) components of x_L, y_L, z_L: the azimuth turns x_L and z_L about up.
        let (s_az, c_az) = sin_cos(azimuth_rad);
        let m_local_l = Mat3::new(c_az, 0.0, -s_az, 0.0, 1.0, 0.0, s_az, 0.0, c_az);
        Ok(Self {
            latitude_rad,
            longitude_rad,
            height_m,
            azimuth_rad,
            kind: LatitudeKind::Geodetic,
            r_o_p_m,
            m_lp: m_local_to_p(latitude_rad, longitude_rad) * m_local_l,
        })
    }

    /// Planetocentric position (m) of the point with launch-frame coordinates `r_l_m` (m).
    #[inline]
    pub fn launch_to_planetocentric(&self, r_l_m: &Vec3) -> Vec3 {
        self.r_o_p_m + self.m_lp * r_l_m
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

    /// Planetocentric position (m) at time `t_s` of the point with I-coordinates `r_i_m`.
    #[inline]
    pub fn inertial_to_planetocentric(&self, site: &LaunchSite, r_i_m: &Vec3, t_s: f64) -> Vec3 {
        r3(self.rate_rad_s * t_s) * site.launch_to_planetocentric(r_i_m)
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

    /// I-velocity (m/s) of a point at rest on the ground at I-position `r_i_m` at t = 0:
    /// `m_lpᵀ (ω_e × r_P)`.
    pub fn ground_velocity_i_m_s(&self, site: &LaunchSite, r_i_m: &Vec3) -> Vec3 {
        let r_p_m = site.launch_to_planetocentric(r_i_m);
        site.m_lp.tr_mul(&self.omega_p_rad_s().cross(&r_p_m))
    }

    /// Earth-relative velocity in P (m/s) at time `t_s` of a point with I-position `r_i_m` and
    /// I-velocity `v_i_m_s`: `R3(ω_e t) m_lp v_I − ω_e × r_P`.
    pub fn earth_relative_velocity_p_m_s(
        &self,
        site: &LaunchSite,
        r_i_m: &Vec3,
        v_i_m_s: &Vec3,
        t_s: f64,
    ) -> Vec3 {
        let r_p_m = self.inertial_to_planetocentric(site, r_i_m, t_s);
        self.m_ip(site, t_s) * v_i_m_s - self.omega_p_rad_s().cross(&r_p_m)
    }
}
